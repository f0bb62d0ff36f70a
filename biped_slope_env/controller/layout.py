"""Named blocks of one float64 workspace: declared once, by the module that owns the data.

The compiled controller keeps its state in flat float64 arrays, so that a tick is one call with
a few arguments (each argument numba unboxes costs about 0.15 µs). Two kinds of declaration
give those arrays names, and every offset and size is derived from them:

- ``fields(name, names)``: a block of scalars, an ``IntEnum`` whose members index it
  (``gains[Gain.k4]``); ``len()`` of the enum is the block's size. numba folds the members
  into constants.
- ``Block(name, (field, shape), ...)``: a block of arrays. ``block.start`` and ``block.stop``
  are namedtuples of offsets, ``block.shape`` of shapes, ``block.size`` the total, and
  ``block.Views`` the namedtuple type whose fields are views of the block. The owner writes
  the compiled function that builds a ``Views`` from a flat buffer with those offsets (numba
  cannot generate it); ``check_views`` checks that function against the declaration, and
  the tests call it for every block. ``tail=NAME`` adds a last field that takes the rest of
  the buffer (a ring buffer whose length is set per walker).
"""

from __future__ import annotations

import math
from collections import namedtuple
from enum import IntEnum

import numpy as np

__all__ = ["fields", "Block", "check_views"]


def fields(name: str, names) -> type[IntEnum]:
    """An ``IntEnum`` of scalar fields, numbered 0, 1, ... in the order given."""
    return IntEnum(name, list(names), start=0)


class Block:
    """A block of named arrays laid end to end in a flat float64 buffer."""

    def __init__(self, name: str, *decl: tuple[str, tuple[int, ...] | int],
                 tail: str | None = None) -> None:
        names = [n for n, _ in decl]
        shapes = [(s,) if isinstance(s, int) else tuple(s) for _, s in decl]
        sizes = [math.prod(s) for s in shapes]
        starts = np.cumsum([0, *sizes[:-1]]).tolist()
        tup = namedtuple(f"{name}Offsets", names)
        self.name = name
        self.start = tup(*(int(o) for o in starts))
        self.stop = tup(*(int(o + n) for o, n in zip(starts, sizes, strict=True)))
        self.shape = namedtuple(f"{name}Shapes", names)(*shapes)
        self.size = int(sum(sizes))  # without the tail
        self.tail = tail
        self.Views = namedtuple(name, names + ([tail] if tail else []))

    def __repr__(self) -> str:
        return f"Block({self.name!r}, size={self.size}, fields={self.Views._fields})"


class LayoutError(ValueError):
    """A views function that does not build the block its owner declared."""


def check_views(block: Block, views_fn, extra: int = 0) -> None:
    """Check that ``views_fn(buf)`` returns ``block.Views`` whose fields are the declared
    slices of ``buf``, with the declared shapes (``extra``: a variable-length tail); raise
    ``LayoutError`` naming the block and field otherwise."""
    buf = np.arange(block.size + extra, dtype=np.float64)
    views = views_fn(buf)
    if type(views).__name__ != block.Views.__name__:
        raise LayoutError(f"{block.name}: the views are a {type(views).__name__}, not "
                          f"{block.Views.__name__}")
    if tuple(views._fields) != tuple(block.Views._fields):
        raise LayoutError(f"{block.name}: fields {views._fields}, declared "
                          f"{block.Views._fields}")
    if block.tail:
        tail = getattr(views, block.tail)
        if not np.array_equal(tail, np.arange(block.size, block.size + extra)):
            raise LayoutError(f"{block.name}.{block.tail}: not the buffer's last {extra} entries")
    for name in block.shape._fields:
        v = getattr(views, name)
        shape = getattr(block.shape, name)
        start = getattr(block.start, name)
        if v.shape != shape:
            raise LayoutError(f"{block.name}.{name}: shape {v.shape}, declared {shape}")
        if not np.array_equal(v.ravel(), np.arange(start, start + math.prod(shape))):
            raise LayoutError(f"{block.name}.{name}: not entries {start} to "
                              f"{start + math.prod(shape) - 1} of the buffer")
        if not np.shares_memory(v, buf):
            raise LayoutError(f"{block.name}.{name}: a copy, not a view of the buffer")
