"""Material constants (steel on steel) used by default throughout the plant, SI units."""
from __future__ import annotations

from dataclasses import dataclass

from .errors import check_positive, check_range


@dataclass(frozen=True)
class Steel:
    """Elastic and thermal properties of wheel and rail steel (identical bodies).

    Attributes
    ----------
    shear_modulus : G [Pa]
    poisson : ν [-]
    conductivity : λ [W/(m K)]
    density : ρ [kg/m³]
    heat_capacity : c [J/(kg K)]
    """

    shear_modulus: float = 82e9
    poisson: float = 0.28
    conductivity: float = 50.0
    density: float = 7850.0
    heat_capacity: float = 450.0

    def __post_init__(self) -> None:
        check_positive("shear_modulus", self.shear_modulus, "Pa")
        check_range("poisson", self.poisson, 0.0, 0.5)
        check_positive("conductivity", self.conductivity, "W/(m K)")
        check_positive("density", self.density, "kg/m^3")
        check_positive("heat_capacity", self.heat_capacity, "J/(kg K)")

    @property
    def contact_modulus(self) -> float:
        """E* = G/(1−ν) for two identical bodies [Pa]."""
        return self.shear_modulus / (1.0 - self.poisson)

    @property
    def thermal_effusivity_sq(self) -> float:
        """λρc [W² s/(m⁴ K²)], the product under the square root of the moving-heat-source formulas."""
        return self.conductivity * self.density * self.heat_capacity


STEEL = Steel()
