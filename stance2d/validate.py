"""Input checking shared by the 2D and 3D types, public so that stance3d and robots use it too:
clear errors that name the field instead of NaN deep inside numpy."""

from __future__ import annotations

import numpy as np

from .errors import StanceError


def vector(value: object, size: int, field: str, where: str = "") -> np.ndarray:
    """``value`` as a finite float vector of length ``size``; ``where`` names the owner."""
    prefix = f"{where}: " if where else ""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise StanceError(f"{prefix}{field} must be {size} numbers, got {value!r}") from exc
    if arr.shape != (size,):
        raise StanceError(f"{prefix}{field} must have shape ({size},), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise StanceError(f"{prefix}{field} must be finite, got {arr.tolist()}")
    return arr


def unit(value: object, size: int, field: str, where: str = "") -> np.ndarray:
    """``value`` normalised to unit length; a zero-length vector is an error."""
    arr = vector(value, size, field, where)
    norm = float(np.linalg.norm(arr))
    if not norm > 1e-12:
        prefix = f"{where}: " if where else ""
        raise StanceError(f"{prefix}{field} must be non-zero, got {arr.tolist()}")
    # a vector already unit to rounding is kept as given: normalising it again could move its
    # last bit, so a stance rebuilt from its own arrays would not be bit-identical
    return arr if abs(norm - 1.0) <= 4 * np.finfo(float).eps else arr / norm


def scalar(value: object, field: str, where: str = "", minimum: float | None = None) -> float:
    """``value`` as a finite float, optionally bounded below."""
    prefix = f"{where}: " if where else ""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise StanceError(f"{prefix}{field} must be a number, got {value!r}") from exc
    if not np.isfinite(x):
        raise StanceError(f"{prefix}{field} must be finite, got {x}")
    if minimum is not None and x < minimum:
        raise StanceError(f"{prefix}{field} must be >= {minimum}, got {x}")
    return x


def instance(value: object, kind: type, field: str, name: str, hint: str = "") -> object:
    """``value`` itself when it is a ``kind``, else an error naming ``field`` and the type
    (``name``) wanted, with ``hint`` on how to build one."""
    if not isinstance(value, kind):
        tail = f"; {hint}" if hint else ""
        raise StanceError(f"{field} must be a {name}, got {type(value).__name__}{tail}")
    return value


def points(value: object, dim: int, field: str = "points") -> tuple[np.ndarray, bool]:
    """``value`` as an ``(n, dim)`` array; the flag says whether a single point was given."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise StanceError(f"{field} must be numbers, got {value!r}") from exc
    single = arr.ndim == 1
    arr = np.atleast_2d(arr)
    if arr.ndim != 2 or arr.shape[1] != dim:
        raise StanceError(f"{field} must have shape (n, {dim}) or ({dim},), got {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise StanceError(f"{field} must be finite")
    return arr, single


def contact_list(contacts: object, kind: type, fields: str) -> list:
    """The entries of ``contacts`` as ``kind`` objects: each a ``kind`` already, a tuple of its
    constructor's arguments or a dict of them; errors name the entry (``fields`` describes the
    tuple form). Shared by the 2D and 3D stances."""
    items = []
    for i, c in enumerate(contacts):
        if isinstance(c, kind):
            items.append(c)
            continue
        try:
            name = f"contact {i}"
            items.append(kind(**c, name=name) if isinstance(c, dict) else kind(*c, name=name))
        except TypeError as exc:
            raise StanceError(f"contact {i}: expected a Contact, a ({fields}) tuple or a dict with those "
                              f"keys, got {c!r}") from exc
    if not items:
        raise StanceError("a stance needs at least one contact, got none")
    return items
