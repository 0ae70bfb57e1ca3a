"""Immutable values: read-only arrays and mappings, and value equality for frozen dataclasses
that hold arrays (shared by the 2D and 3D results).

A result never changes after it is built, so it is compared and hashed by value, like a tuple:
:class:`Value` gives a frozen dataclass ``==`` that compares its fields exactly (arrays by shape
and every element, bit for bit up to the sign of zero; NaN is unequal to itself, as in numpy)
and a ``hash`` of the fields' bytes. Fields declared with ``field(compare=False)`` (how a result
was obtained: solver statistics, timings) take part in neither. Equality is of the stored
representation: two polygons that are the same set but list their half-planes differently are
unequal (compare sets with ``hausdorff``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np


def readonly(value: object, dtype: object = float) -> np.ndarray:
    """``value`` as a contiguous read-only array (a copy unless it already is one)."""
    if type(value) is np.ndarray and value.dtype.char == "d" and dtype is float:
        a = value  # the common case, without numpy's dtype conversion (a microsecond)
    else:
        a = np.asarray(value, dtype=dtype)
    if a.flags.writeable or not a.flags.c_contiguous:
        a = np.array(a, dtype=dtype, order="C")
        a.setflags(write=False)
    return a


def readonly_mapping(value: Mapping | None = None) -> Mapping:
    """A read-only view (:class:`types.MappingProxyType`) of a private copy of ``value``, with
    nested dicts read-only views too."""
    if isinstance(value, MappingProxyType):
        return value
    return MappingProxyType({k: readonly_mapping(v) if isinstance(v, dict) else v
                             for k, v in (value or {}).items()})


def _thaw(value: Mapping) -> dict:
    """The plain dicts behind a read-only mapping (for pickling: a proxy cannot be pickled)."""
    return {k: _thaw(v) if isinstance(v, MappingProxyType) else v for k, v in value.items()}


def _equal(a: object, b: object) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape
                and bool(np.array_equal(a, b)))
    if isinstance(a, tuple | list):
        return (type(a) is type(b) and len(a) == len(b)
                and all(_equal(x, y) for x, y in zip(a, b, strict=True)))
    if isinstance(a, Mapping):
        return (isinstance(b, Mapping) and a.keys() == b.keys()
                and all(_equal(a[k], b[k]) for k in a))
    return bool(a == b)


def _key(v: object) -> object:
    """A hashable stand-in for ``v`` that is equal for equal values."""
    if isinstance(v, np.ndarray):
        if v.dtype.kind == "f":
            return (v.shape, (v + 0.0).tobytes())  # + 0.0 turns -0.0 into 0.0, which == equates
        if v.dtype.kind == "O":
            return (v.shape, tuple(v.ravel().tolist()))
        return (v.shape, v.tobytes())
    if isinstance(v, tuple | list):
        return tuple(_key(x) for x in v)
    if isinstance(v, Mapping):
        return tuple(sorted((k, _key(x)) for k, x in v.items()))
    return v


class Value:
    """Mixin for ``@dataclass(frozen=True, eq=False)`` classes: value ``==`` and ``hash`` over the
    fields with ``compare=True`` (module docstring), and pickling that keeps arrays read-only and
    mappings read-only views."""

    def _compared(self) -> tuple:
        return tuple(getattr(self, f.name) for f in dataclasses.fields(self) if f.compare)  # type: ignore[arg-type]

    def __eq__(self, other: object) -> bool:
        if other is self:
            return True
        if type(other) is not type(self):
            return NotImplemented
        return _equal(self._compared(), other._compared())  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((type(self).__name__, _key(self._compared())))

    def __getstate__(self) -> dict:
        # only the fields: cached derived values are recomputed, and a mapping proxy (which
        # cannot be pickled) travels as a dict and is restored as a proxy
        names = [f.name for f in dataclasses.fields(self)]  # type: ignore[arg-type]
        state = {n: getattr(self, n) for n in names}
        proxies = [n for n, v in state.items() if isinstance(v, MappingProxyType)]
        return {"fields": {n: _thaw(v) if n in proxies else v for n, v in state.items()},
                "proxies": proxies}

    def __setstate__(self, state: dict) -> None:
        for name, v in state["fields"].items():
            if name in state["proxies"]:
                v = readonly_mapping(v)
            elif isinstance(v, np.ndarray):
                v.setflags(write=False)
            elif isinstance(v, tuple):
                for x in v:
                    if isinstance(x, np.ndarray):
                        x.setflags(write=False)
            object.__setattr__(self, name, v)
