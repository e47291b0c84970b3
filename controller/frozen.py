"""Frozen dataclasses built on the controller's per-step path without their generated ``__init__``.

A frozen dataclass's ``__init__`` sets each field with ``object.__setattr__`` (its own ``__setattr__`` refuses):
~39,000 instructions for the slip controller's 19-field state, built on every step, and ~22,000 with the
fields passed as keywords to a function that copies them into the instance. :func:`build` takes them as a dict
display, which becomes the instance's ``__dict__`` as it is (~12,000). The instance is the one
``cls(**fields)`` gives: the same attributes in the same order, so it compares, prints, pickles and
``dataclasses.replace``-s alike (tested against the constructor).
"""
from __future__ import annotations

from typing import Any, TypeVar

T = TypeVar("T")

_set = object.__setattr__


def build(cls: type[T], fields: dict[str, Any]) -> T:
    """``cls(**fields)`` of a frozen dataclass without a ``__post_init__``: ``fields``, a new dict of every
    field of ``cls`` in the order of its definition (nothing checks that: the callers' tests do), becomes the
    instance's ``__dict__`` (the caller must not keep it)."""
    obj = object.__new__(cls)
    _set(obj, "__dict__", fields)
    return obj
