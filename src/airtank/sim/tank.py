"""Tanks: by volume or by vessel geometry (cylinder with flat ends), wall material."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError
from ..units import quantity

#: wall materials: density [kg/m³], specific heat [J/(kg K)], conductivity [W/(m K)]
MATERIALS: dict[str, tuple[float, float, float]] = {
    "steel": (7800.0, 500.0, 45.0),
    "stainless": (8000.0, 500.0, 16.0),
    "aluminium": (2700.0, 900.0, 200.0),
    "aluminum": (2700.0, 900.0, 200.0),
    "composite": (1600.0, 1000.0, 0.5),
}


@dataclass
class Vessel:
    """Cylindrical vessel with flat ends.

    Parameters
    ----------
    D : inner diameter [m]
    L : inner length [m]
    wall : wall thickness [m]
    orientation : "horizontal" or "vertical"
    material : key of :data:`MATERIALS`

    >>> v = Vessel(0.2, 0.515, 0.00818)
    >>> round(v.V * 1e3, 2), round(v.A_inner, 4)
    (16.18, 0.3864)
    """

    D: float
    L: float
    wall: float = 0.005
    orientation: str = "horizontal"
    material: str = "steel"
    assumed: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        for name, v in (("D", self.D), ("L", self.L)):
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"vessel {name} must be positive, got {v:g} m", param="vessel")
        if not (math.isfinite(self.wall) and self.wall > 0):
            raise InputError(f"vessel wall thickness must be positive, got {self.wall:g} m", param="vessel")
        if self.orientation not in ("horizontal", "vertical"):
            raise InputError(f"orientation {self.orientation!r}: use horizontal or vertical", param="vessel")
        if self.material not in MATERIALS:
            raise InputError(f"unknown wall material {self.material!r}: use {', '.join(MATERIALS)}", param="vessel")

    @property
    def V(self) -> float:
        return math.pi * self.D**2 / 4.0 * self.L

    @property
    def A_inner(self) -> float:
        return math.pi * self.D * self.L + 2.0 * math.pi * self.D**2 / 4.0

    @property
    def A_outer(self) -> float:
        Do, Lo = self.D + 2 * self.wall, self.L + 2 * self.wall
        return math.pi * Do * Lo + 2.0 * math.pi * Do**2 / 4.0

    @property
    def wall_mass(self) -> float:
        Do, Lo = self.D + 2 * self.wall, self.L + 2 * self.wall
        return MATERIALS[self.material][0] * (math.pi * Do**2 / 4.0 * Lo - self.V)

    @property
    def wall_cp(self) -> float:
        return MATERIALS[self.material][1]

    @property
    def L_char(self) -> float:
        """Characteristic length for natural convection: the vertical inner extent."""
        return self.D if self.orientation == "horizontal" else self.L

    def to_dict(self) -> dict[str, Any]:
        return {"D_m": self.D, "L_m": self.L, "wall_m": self.wall, "orientation": self.orientation,
                "material": self.material, "V_m3": self.V, "A_inner_m2": self.A_inner,
                "wall_mass_kg": self.wall_mass}


def vessel_for_volume(V: float) -> Vessel:
    """Default geometry for a tank given only by volume: horizontal steel cylinder with
    L = 3 D and a 3 mm wall (reported as assumptions)."""
    D = (4.0 * V / (3.0 * math.pi)) ** (1.0 / 3.0)
    return Vessel(D, 3.0 * D, 0.003, "horizontal", "steel",
                  assumed=["vessel geometry not given: horizontal steel cylinder, L = 3 D, 3 mm wall"])


def parse_vessel(spec: Any, param: str = "vessel") -> Vessel:
    """Parse ``"D=0.2 m, L=0.515 m[, wall=8 mm][, orientation=vertical][, material=steel]"``."""
    if isinstance(spec, Vessel):
        return spec
    if isinstance(spec, dict):
        items = dict(spec)
    else:
        items = {}
        for part in str(spec).split(","):
            part = part.strip()
            if not part:
                continue
            if "=" not in part:
                if part.lower() in ("horizontal", "vertical"):
                    items["orientation"] = part.lower()
                    continue
                if part.lower() in MATERIALS:
                    items["material"] = part.lower()
                    continue
                raise InputError(f"cannot read {part!r} in vessel {spec!r}: write key=value", param=param)
            k, v = (s.strip() for s in part.split("=", 1))
            items[k.lower()] = v
    allowed = {"d", "l", "wall", "orientation", "material"}
    unknown = set(items) - allowed
    if unknown:
        raise InputError(f"unknown key {sorted(unknown)[0]!r} in vessel {spec!r}: use D, L, wall, orientation, material",
                         param=param)
    if "d" not in items or "l" not in items:
        raise InputError(f"vessel {spec!r} needs D= (inner diameter) and L= (inner length)", param=param)
    assumed = []
    D = quantity(items["d"], "m", param, what="vessel inner diameter D", positive=True)
    L = quantity(items["l"], "m", param, what="vessel inner length L", positive=True)
    if "wall" in items:
        wall = quantity(items["wall"], "m", param, what="vessel wall thickness", positive=True)
    else:
        wall = 0.005
        assumed.append("vessel wall thickness not given: 5 mm")
    orient = str(items.get("orientation", "horizontal")).lower()
    mat = re.sub(r"\s+", "", str(items.get("material", "steel")).lower())
    if "orientation" not in items:
        assumed.append("vessel orientation not given: horizontal")
    if "material" not in items:
        assumed.append("vessel wall material not given: steel")
    return Vessel(D, L, wall, orient, mat, assumed=assumed)


#: nodes through the thickness of the 1-D wall (inner surface, outer surface and between)
WALL_NODES = 6

#: the lumped wall is kept while the temperature drop across the wall it neglects,
#: ΔT_wall = q̄ t/k = Bi (T_w − T) with Bi = h̄_i t/k_w (q̄ the mean gas-side heat flux of
#: the run, h̄ its mean coefficient), stays below this [K]; above it the run is repeated
#: with the 1-D wall
WALL_DT_LIMIT_K = 1.0


def wall_drop_of(Q: Any, t_end: Any, A_inner: Any, wall: Any, material: Any) -> Any:
    """ΔT_wall = |Q|/(A_i t_end) · t_w/k_w [K] of a run that exchanged the heat Q [J] over
    t_end [s] through a wall of inner area A_i [m²], thickness t_w [m] and material (a
    :data:`MATERIALS` key, or its conductivity [W/(m K)] as a number or array)."""
    import numpy as np

    k = MATERIALS[material][2] if isinstance(material, str) else material
    return np.abs(Q) / (A_inner * t_end) * wall / k


def wall_nodes(v: Vessel, n: int = WALL_NODES) -> tuple[list[float], list[float]]:
    """Heat capacities C_j [J/K] (j = 0 the inner surface … n−1 the outer one) and the
    conductances G_j [W/K] between nodes j and j+1 of the 1-D wall of a vessel: n nodes at
    equal spacing Δx = t/(n−1) through the thickness t, half cells at the two surfaces, the
    area varying linearly from the inner to the outer one; the capacities are scaled so
    that they add up to the wall's m_w c_w (the lumped wall's), the conductance is
    k A(x)/Δx with the material's k (:data:`MATERIALS`).

    >>> C, G = wall_nodes(Vessel(0.273, 1.524, 0.025, "vertical"))
    >>> len(C), len(G), round(sum(C) / (Vessel(0.273, 1.524, 0.025).wall_mass * 500.0), 12)
    (6, 5, 1.0)
    """
    if n < 2:
        raise ValueError("a 1-D wall needs at least 2 nodes")
    t = v.wall
    k = MATERIALS[v.material][2]
    dx = t / (n - 1)

    def area(x: float) -> float:
        return v.A_inner + (v.A_outer - v.A_inner) * x / t

    C = []
    for j in range(n):
        a, b = max(0.0, (j - 0.5) * dx), min(t, (j + 0.5) * dx)
        C.append(0.5 * (area(a) + area(b)) * (b - a))
    scale = v.wall_mass * v.wall_cp / sum(C)
    C = [c * scale for c in C]
    G = [k * area((j + 0.5) * dx) / dx for j in range(n - 1)]
    return C, G


def wall_conductivity(v: Vessel) -> float:
    """Thermal conductivity of the vessel's wall material [W/(m K)]."""
    return MATERIALS[v.material][2]
