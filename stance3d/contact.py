"""3D contacts, stances and their friction cones (section 6).

A contact is a point, an inward unit normal and ``mu >= 0``; its Coulomb cone is
``{f : ||f_t|| <= mu f.n}``. Polyhedral cones use the documented tangent frame

    t1 = unit projection of e_x on the tangent plane (e_y if the normal is within ~25 deg of e_x),
    t2 = n x t1,

and ``N`` edges ``g_j = n + mu' (cos phi_j t1 + sin phi_j t2)``:

* inscribed: ``mu' = mu``, ``phi_j = 2 pi j / N`` (edges on the exact cone). The edge angles of
  ``N`` are among those of ``2N``, so refining 4 -> 8 -> 16 nests the inscribed cones.
* circumscribed: ``mu' = mu / cos(pi/N)``, ``phi_j = (2j + 1) pi / N``: each facet touches the
  exact cone along an inscribed edge, so the circumscribed cones nest the other way and
  ``inscribed(N) ⊆ exact ⊆ circumscribed(N)``.

A contact may carry explicit ``generators`` (``(m, 3)``, any positive scale), for another
library's linearisation or a foot's corner cones; they win over ``edges``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from stance2d.contact import MU_MAX, MU_WHY
from stance2d.errors import StanceError
from stance2d.frozen import Value, readonly
from stance2d.jit import kernel
from stance2d.validate import array, contact_list, rotation_matrix, scalar, unit, unit_rows, vector

# a generator's cosine with the normal below this makes a cone wider than mu = MU_MAX allows
_MIN_COSINE = 1.0 / float(np.hypot(1.0, MU_MAX))


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis of ``(..., 3)`` arrays (np.cross costs ~20 us per call
    in axis bookkeeping, which dominates a small stance)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def tangent_frame(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The documented tangent frame ``(t1, t2)`` of unit normals ``(k, 3)``."""
    n = np.atleast_2d(normals)
    ref = np.where((np.abs(n[:, 0]) < 0.9)[:, None], [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = ref - np.sum(ref * n, axis=1, keepdims=True) * n
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, cross3(n, t1)


CONES = ("inscribed", "circumscribed")


def cone_parameters(edges: object, cone: object, where: str = "") -> tuple[float, float]:
    """The radial scale and the phase (rad) of the first edge of an ``edges``-edge polyhedral
    cone of kind ``cone`` (module docstring), after checking both: the one validator of the
    ``edges`` and ``cone`` arguments (``where`` names the caller in the error)."""
    prefix = f"{where}: " if where else ""
    if not (isinstance(edges, int | np.integer) and not isinstance(edges, bool) and edges >= 3):
        raise StanceError(f"{prefix}edges must be an integer >= 3, got {edges!r}")
    if isinstance(cone, str) and cone == "inscribed":  # (an array compared to a string is ambiguous)
        return 1.0, 0.0
    if isinstance(cone, str) and cone == "circumscribed":
        return 1.0 / np.cos(np.pi / edges), np.pi / edges
    raise StanceError(f"{prefix}cone must be 'inscribed' or 'circumscribed', got {cone!r}")


def cone_edges(normals: np.ndarray, mu: np.ndarray, edges: int = 8,
               cone: str = "inscribed") -> np.ndarray:
    """Polyhedral cone edges ``(k, N, 3)`` for unit ``normals`` ``(k, 3)`` and ``mu`` ``(k,)``."""
    scale, phase = cone_parameters(edges, cone)
    t1, t2 = tangent_frame(normals)
    phi = phase + 2 * np.pi * np.arange(edges) / edges
    radial = np.cos(phi)[None, :, None] * t1[:, None, :] + np.sin(phi)[None, :, None] * t2[:, None, :]
    return normals[:, None, :] + (scale * np.asarray(mu))[:, None, None] * radial


def _generators(value: object, normal: np.ndarray, name: str) -> np.ndarray:
    """Explicit cone edges ``(m, 3)``, normalised (safely: by the largest component first),
    each pushing along ``normal``: a generator with ``g . n <= 0`` would let the contact pull
    the body, and one flatter than a cone of ``mu = MU_MAX`` is refused as ``mu`` is."""
    g = array(value, "generators", name)
    if g.ndim != 2 or g.shape[1] != 3 or len(g) == 0:
        raise StanceError(f"{name}: generators must have shape (m, 3) with m >= 1, got {g.shape}")
    if not np.all(np.isfinite(g)):
        raise StanceError(f"{name}: generators must be finite")
    g, norms = unit_rows(g)
    if not np.all(norms > 0):  # directions of any positive scale (normalised safely above)
        j = int(np.flatnonzero(~(norms > 0))[0])
        raise StanceError(f"{name}: generators must be non-zero vectors (generator {j} is not)")
    cosine = g @ normal
    if np.any(cosine <= 0):
        j = int(np.flatnonzero(cosine <= 0)[0])
        raise StanceError(f"{name}: generator {j} {g[j].tolist()} pulls (generators . normal must be "
                          "> 0: a contact can only push)")
    if np.any(cosine < _MIN_COSINE):
        j = int(np.flatnonzero(cosine < _MIN_COSINE)[0])
        raise StanceError(f"{name}: generator {j} {g[j].tolist()} is flatter than a cone of "
                          f"mu = {MU_MAX:g}{MU_WHY}")
    g.setflags(write=False)
    return g


@kernel()
def _unit_rows3(rows):
    """:func:`stance2d.validate.unit_rows` of finite rows ``(n, 3)``, compiled, by the same
    arithmetic in the same order (the largest component, the scaled squares summed left to
    right as numpy's reduction does, the same unit test), so the same bits: ~1 us instead of
    ~20 us of numpy calls, paid for every stance built."""
    n = rows.shape[0]
    out = np.empty((n, 3))
    norms = np.empty(n)
    eps4 = 4.0 * 2.220446049250313e-16
    for i in range(n):
        # (Python's max of three written out, and math's sqrt: no generic builtins to compile)
        big = abs(rows[i, 0])
        a = abs(rows[i, 1])
        big = a if a > big else big
        a = abs(rows[i, 2])
        big = a if a > big else big
        d = big if big > 0 else 1.0
        s0, s1, s2 = rows[i, 0] / d, rows[i, 1] / d, rows[i, 2] / d
        acc = s0 * s0
        acc = acc + s1 * s1
        acc = acc + s2 * s2
        length = math.sqrt(acc)
        norms[i] = big * length
        if abs(norms[i] - 1.0) <= eps4:
            out[i, 0], out[i, 1], out[i, 2] = rows[i, 0], rows[i, 1], rows[i, 2]
        else:
            q = length if length > 0 else 1.0
            out[i, 0], out[i, 1], out[i, 2] = s0 / q, s1 / q, s2 / q
    return out, norms


@kernel()
def _checked_contacts(pos, nor, mus, g, given):
    """The numeric checks of :class:`Contact` for ``k`` contacts at once, compiled: finite
    positions ``(k, 3)`` and normals ``(k, 3)``, ``0 <= mu <= MU_MAX`` ``(k,)``, non-zero normals
    (normalised by :func:`_unit_rows3`), and the explicit generators ``g`` ``(c, m, 3)`` of the
    contacts ``given`` ``(c,)``: finite, non-zero (normalised) and each within the cone of
    ``mu = MU_MAX`` about its normal, with a margin (module of :func:`_generators`). Returns
    ``(ok, unit normals, unit generators)``."""
    k = pos.shape[0]
    for i in range(k):
        for q in range(3):
            if not (math.isfinite(pos[i, q]) and math.isfinite(nor[i, q])):
                return False, nor, g
        if not (mus[i] >= 0.0 and mus[i] <= MU_MAX):  # (NaN and inf mu fail it too)
            return False, nor, g
    normals, norms = _unit_rows3(nor)
    for i in range(k):
        if not norms[i] > 1e-12:
            return False, nor, g
    c, m = g.shape[0], g.shape[1]
    for e in range(c):
        for j in range(m):
            for q in range(3):
                if not math.isfinite(g[e, j, q]):
                    return False, nor, g
    flat, gnorms = _unit_rows3(g.reshape(c * m, 3))
    out = flat.reshape(c, m, 3)
    for e in range(c):
        n0, n1, n2 = normals[given[e], 0], normals[given[e], 1], normals[given[e], 2]
        for j in range(m):
            if not gnorms[e * m + j] > 0:
                return False, nor, g
            # (numpy's order of the same sum, as the per-contact check's dot product)
            cosine = (out[e, j, 0] * n0 + out[e, j, 1] * n1) + out[e, j, 2] * n2
            # a margin over the bound (which is positive, so no generator pulls either): a cosine
            # within rounding of it is left to the per-contact check, whose dot product may round
            # differently
            if not cosine >= _MIN_COSINE * (1.0 + 1e-12):
                return False, nor, g
    return True, normals, out


_NO_GENERATORS = np.zeros((0, 0, 3))  # (writable, as every array passed: one compiled signature)
_NO_INDEX = np.zeros(0, dtype=np.int64)


def _checked_arrays(pos: np.ndarray, nor: np.ndarray, mus: np.ndarray,
                    gens: list | None) -> tuple | None:
    """:meth:`Stance.from_arrays`'s contacts checked and normalised all at once, by the same
    arithmetic as :class:`Contact` (so the same bits), or ``None`` when any contact fails a check
    (the caller then builds them one by one, whose errors name the contact and field). One
    compiled pass (:func:`_checked_contacts`) instead of ~10 numpy calls per contact, which
    dominated a small section. ``pos``, ``nor`` ``(k, 3)`` and ``mus`` ``(k,)`` are fresh float
    arrays (the stance's own, made read-only here); ``gens`` ``None`` or one entry per contact.
    Returns the stance's four fields and, when every contact has explicit generators, the
    ``(k, m, 3)`` array their arrays are views of (else ``None``)."""
    k = len(pos)
    if not pos.flags.c_contiguous:  # (a copy keeps its source's layout: a transposed one is F)
        pos = np.ascontiguousarray(pos)
    if not nor.flags.c_contiguous:
        nor = np.ascontiguousarray(nor)
    g, given = _NO_GENERATORS, _NO_INDEX
    if gens is not None:
        idx = [i for i, x in enumerate(gens) if x is not None]
        if idx:
            try:
                g = np.array(gens if len(idx) == k else [gens[i] for i in idx], dtype=float)
            except (TypeError, ValueError):
                return None  # (generators of different counts: one by one, still correct)
            if g.ndim != 3 or g.shape[2] != 3 or g.shape[1] == 0:
                return None
            given = np.arange(k) if len(idx) == k else np.array(idx, dtype=np.int64)
    ok, normals, unit = _checked_contacts(pos, nor, mus, g, given)
    if not ok:
        return None
    for arr in (pos, normals, mus, unit):
        arr.setflags(write=False)
    if not len(given):
        return pos, normals, mus, (None,) * k, None
    if len(given) == k:
        return pos, normals, mus, tuple(unit), unit
    explicit: list = [None] * k
    for q, i in enumerate(given.tolist()):
        explicit[i] = unit[q]
    return pos, normals, mus, tuple(explicit), None


@dataclass(frozen=True, eq=False)
class Contact(Value):
    """A frictional point contact in 3D: ``position`` (m), inward ``normal`` (normalised), ``mu``,
    and optional explicit cone ``generators`` ``(m, 3)``; arrays read-only, compared by value
    (:mod:`stance2d.frozen`)."""

    position: np.ndarray
    normal: np.ndarray
    mu: float = 0.0
    generators: np.ndarray | None = None

    def __init__(self, position: Sequence[float], normal: Sequence[float], mu: float = 0.0,
                 generators: object = None, *, name: str = "contact"):
        object.__setattr__(self, "position", readonly(vector(position, 3, "position", name)))
        object.__setattr__(self, "normal", readonly(unit(normal, 3, "normal", name)))
        object.__setattr__(self, "mu", scalar(mu, "mu", name, minimum=0.0, maximum=MU_MAX, why=MU_WHY))
        g = None if generators is None else _generators(generators, self.normal, name)
        object.__setattr__(self, "generators", g)


@dataclass(frozen=True, eq=False)
class Stance(Value):
    """``k`` contacts in 3D, stored as arrays.

    ``positions`` ``(k, 3)``, ``normals`` ``(k, 3)`` unit, ``mu`` ``(k,)``, ``explicit`` a tuple
    of per-contact generator arrays or ``None`` (all read-only). An immutable value: ``==`` and
    ``hash`` compare the arrays exactly (:mod:`stance2d.frozen`).
    """

    positions: np.ndarray
    normals: np.ndarray
    mu: np.ndarray
    explicit: tuple

    def __init__(self, contacts: Iterable[Contact | dict | tuple]):
        items = contact_list(contacts, Contact, "position, normal, mu[, generators]")
        for name, val in (("positions", np.array([c.position for c in items])),
                          ("normals", np.array([c.normal for c in items])),
                          ("mu", np.array([c.mu for c in items]))):
            val.setflags(write=False)
            object.__setattr__(self, name, val)
        object.__setattr__(self, "explicit", tuple(c.generators for c in items))

    @classmethod
    def from_arrays(cls, positions: object, normals: object, mu: object,
                    generators: Sequence | None = None) -> Stance:
        """Build from ``(k, 3)`` positions and normals and ``(k,)`` (or scalar) mu."""
        pos, nor, mus = array(positions, "positions"), array(normals, "normals"), array(mu, "mu")
        if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) == 0:
            raise StanceError(f"positions must have shape (k, 3) with k >= 1, got {pos.shape}")
        if nor.shape != pos.shape:
            raise StanceError(f"normals must have the shape of positions {pos.shape}, got {nor.shape}")
        if mus.ndim > 1 or (mus.ndim == 1 and len(mus) != len(pos)):
            raise StanceError(f"mu must be a scalar or have shape ({len(pos)},), got {mus.shape}")
        if mus.ndim == 0:
            mus = mus.repeat(len(pos))  # (a fresh (k,) array of the scalar, by a method, not np.full)
        gens = None
        if generators is not None:
            try:
                gens = list(generators)
            except TypeError as exc:
                raise StanceError(f"generators must be a sequence of (m, 3) arrays or None, one per "
                                  f"contact, got {type(generators).__name__}") from exc
            if len(gens) != len(pos):
                raise StanceError(f"generators must be given for all {len(pos)} contacts, got {len(gens)}")
        fast = _checked_arrays(pos, nor, mus, gens)
        if fast is not None:
            self = cls._of(*fast[:4])
            if fast[4] is not None:  # derived, not a field: spares a section stacking them again
                self.__dict__["_stacked_generators"] = fast[4]
            return self
        # some contact fails a check: the per-contact constructors name it and the field
        return cls(Contact(p, n, m, g, name=f"contact {i}") for i, (p, n, m, g)
                   in enumerate(zip(pos, nor, mus, gens or [None] * len(pos), strict=True)))

    @classmethod
    def _of(cls, positions: np.ndarray, normals: np.ndarray, mu: np.ndarray, explicit: tuple) -> Stance:
        """A stance of arrays that passed every check of :class:`Contact` (read-only already)."""
        self = object.__new__(cls)
        self.__dict__.update(positions=positions, normals=normals, mu=mu, explicit=explicit)  # (frozen)
        return self

    def __len__(self) -> int:
        return len(self.positions)

    def __getitem__(self, i: int) -> Contact:
        return Contact(self.positions[i], self.normals[i], float(self.mu[i]), self.explicit[i])

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def generators(self, edges: int = 8, cone: str = "inscribed") -> tuple[np.ndarray, np.ndarray]:
        """All cone edges ``(m, 3)`` and the contact index of each ``(m,)``; explicit
        generators win over the polyhedral cone of ``edges`` edges."""
        if all(g is None for g in self.explicit):
            g = cone_edges(self.normals, self.mu, edges, cone)
            return g.reshape(-1, 3), np.repeat(np.arange(len(self)), g.shape[1])
        if all(g is not None for g in self.explicit):  # (one concatenation, not a loop of them)
            counts = [len(g) for g in self.explicit]
            return np.concatenate(self.explicit), np.repeat(np.arange(len(self)), counts)
        parts, owner = [], []
        poly = None
        for i, gi in enumerate(self.explicit):
            if gi is None:
                if poly is None:
                    poly = cone_edges(self.normals, self.mu, edges, cone)
                gi = poly[i]
            parts.append(gi)
            owner.append(np.full(len(gi), i))
        return np.vstack(parts), np.concatenate(owner)

    def transformed(self, rotation: object = None, translation: Sequence[float] = (0, 0, 0)) -> Stance:
        """The stance moved rigidly: ``x -> R x + t`` (``R`` a 3x3 rotation). Explicit
        generators rotate with it; polyhedral cones are rebuilt in the new tangent frame."""
        R = np.eye(3) if rotation is None else rotation_matrix(rotation, 3, "transformed")
        t = vector(translation, 3, "translation", "transformed")
        gens = [None if g is None else g @ R.T for g in self.explicit]
        return Stance.from_arrays(self.positions @ R.T + t, self.normals @ R.T, self.mu, gens)

    def with_generators(self, edges: int = 8, cone: str = "inscribed") -> Stance:
        """The same stance with its polyhedral cones frozen as explicit generators (so that a
        rigid motion moves the cones with the contacts)."""
        g, owner = self.generators(edges, cone)
        return Stance.from_arrays(self.positions, self.normals, self.mu,
                                  [g[owner == i] for i in range(len(self))])


def rotation_z(angle: float) -> np.ndarray:
    """Rotation by ``angle`` radians about the vertical axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
