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


def array(value: object, field: str, where: str = "") -> np.ndarray:
    """``value`` as a float array (a copy), or an error naming ``field`` when it is not numbers
    or is ragged (numpy's own message would be about an "inhomogeneous shape")."""
    prefix = f"{where}: " if where else ""
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise StanceError(f"{prefix}{field} must be an array of numbers (not ragged), got "
                          f"{_short(value)}") from exc


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def unit_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Finite rows ``(n, d)`` normalised to unit length, and their lengths ``(n,)``, without
    overflow or underflow: each row is divided by its largest component before its length is
    taken (``(1e200, 0, 1e200)`` would otherwise square to inf and normalise to zero). Rows
    already unit to rounding are kept as given (normalising them again could move their last
    bit, so a stance rebuilt from its own arrays would not be bit-identical); zero rows stay
    zero with length 0, for the caller to refuse."""
    # (ndarray methods and no floating-point context unless a row can overflow: this runs for
    # every stance built, where numpy's wrappers cost more than the arithmetic)
    rows = np.asarray(rows, dtype=float)
    big = np.abs(rows).max(axis=-1, keepdims=True)
    scaled = rows / np.where(big > 0, big, 1.0)
    length = np.sqrt((scaled * scaled).sum(axis=-1, keepdims=True))  # in [1, sqrt(d)] or 0
    if big.size and not big.max() < _NO_OVERFLOW:  # (NaN rows too: the caller refuses them)
        with np.errstate(over="ignore"):
            norms = (big * length)[..., 0]
    else:
        norms = (big * length)[..., 0]
    unit_already = np.abs(norms - 1.0) <= _UNIT_EPS
    out = np.where(unit_already[..., None], rows, scaled / np.where(length > 0, length, 1.0))
    return out, norms


_UNIT_EPS = 4 * float(np.finfo(float).eps)
_NO_OVERFLOW = 1e300  # big * length (length <= sqrt(d)) cannot overflow below this


def unit(value: object, size: int, field: str, where: str = "") -> np.ndarray:
    """``value`` normalised to unit length (safely, see :func:`unit_rows`); a vector shorter
    than 1e-12 is an error."""
    arr = vector(value, size, field, where)
    out, norm = unit_rows(arr[None])
    if not norm[0] > 1e-12:
        prefix = f"{where}: " if where else ""
        raise StanceError(f"{prefix}{field} must be non-zero, got {arr.tolist()}")
    return out[0]


def scalar(value: object, field: str, where: str = "", minimum: float | None = None,
           maximum: float | None = None, why: str = "") -> float:
    """``value`` as a finite float, optionally bounded below and above (``why`` explains the
    upper bound in the message)."""
    prefix = f"{where}: " if where else ""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise StanceError(f"{prefix}{field} must be a number, got {value!r}") from exc
    if not np.isfinite(x):
        raise StanceError(f"{prefix}{field} must be finite, got {x}")
    if minimum is not None and x < minimum:
        raise StanceError(f"{prefix}{field} must be >= {minimum}, got {x}")
    if maximum is not None and x > maximum:
        raise StanceError(f"{prefix}{field} must be <= {maximum:g}{why}, got {x:g}")
    return x


def tolerance(value: object, field: str = "tol", where: str = "") -> float:
    """A tolerance: a finite number >= 0 (NaN would make every comparison false)."""
    return scalar(value, field, where, minimum=0.0)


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
    try:
        entries = list(contacts)  # type: ignore[call-overload]
    except TypeError as exc:
        raise StanceError(f"contacts must be an iterable of contacts, got {type(contacts).__name__}") from exc
    items = []
    for i, c in enumerate(entries):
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


def rotation_matrix(value: object, dim: int, where: str = "", field: str = "rotation",
                    reflections: bool = False) -> np.ndarray:
    """``value`` as a ``(dim, dim)`` orthogonal matrix (``R R^T = I`` to 1e-9), a proper rotation
    (``det R = +1``) unless ``reflections``; anything else (``2 I`` scales) is an error."""
    R = array(value, field, where)
    prefix = f"{where}: " if where else ""
    if R.shape != (dim, dim):
        raise StanceError(f"{prefix}{field} must have shape ({dim}, {dim}), got shape {R.shape}")
    if not np.all(np.isfinite(R)):
        raise StanceError(f"{prefix}{field} must be finite, got {R.tolist()}")
    if not np.max(np.abs(R @ R.T - np.eye(dim))) <= 1e-9:
        raise StanceError(f"{prefix}{field} must be orthogonal (R R^T = I), got {R.tolist()}")
    if not reflections and np.linalg.det(R) < 0:
        raise StanceError(f"{prefix}{field} must be a rotation (det +1), got a reflection {R.tolist()}")
    return R
