"""Imports every module that registers one of the project's creep laws (each module calls ``register``)."""
from __future__ import annotations

import importlib
import pkgutil

from . import __name__ as _package

_LAW_MODULES = sorted(m.name for m in pkgutil.iter_modules(__import__(_package, fromlist=["_"]).__path__)
                      if m.name not in {"base", "builtin"} and not m.name.startswith("_"))

for _module in _LAW_MODULES:
    importlib.import_module(f"{_package}.{_module}")
