"""Creep force laws behind one calling convention, found by name in a registry (see :mod:`.base`)."""
from .base import CreepForces, CreepLaw, ParamSpec, get_law, list_laws, register

__all__ = ["CreepForces", "CreepLaw", "ParamSpec", "get_law", "list_laws", "register"]
