"""Pure, vectorised physics of the traction plant: contact, creep force laws, temperature, friction, drive.

No CAN, no MCAP, no clock, no files: numpy arrays in, numpy arrays out, SI units.
"""
from .contact import EllipticContact, LineContact
from .errors import BenchError, ConvergenceError, ParameterError, ShapeError
from .laws import CreepForces, CreepLaw, get_law, list_laws
from .materials import STEEL, Steel

__all__ = [
    "BenchError", "ConvergenceError", "CreepForces", "CreepLaw", "EllipticContact", "LineContact",
    "ParameterError", "STEEL", "ShapeError", "Steel", "get_law", "list_laws",
]
