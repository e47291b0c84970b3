"""Frozen dataclasses built on the controller's per-step path without their generated ``__init__``.

A frozen dataclass's ``__init__`` sets each field with ``object.__setattr__`` (its own ``__setattr__`` refuses):
~3 us for the slip controller's 19-field state, built on every step. :func:`build` gives the same instance --
the same attributes in the same order, so it compares, prints, pickles and ``dataclasses.replace``-s as the
one ``cls(**fields)`` gives -- in about a tenth of that (tested against the constructor).
"""
from __future__ import annotations

from typing import Any, TypeVar

T = TypeVar("T")


def build(cls: type[T], **fields: Any) -> T:
    """``cls(**fields)`` of a frozen dataclass without a ``__post_init__``; ``fields`` must name every field
    of ``cls``, in the order of its definition (nothing checks that: the callers' tests do)."""
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj
