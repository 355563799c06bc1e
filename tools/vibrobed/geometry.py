"""Vessel, tube and grain geometry of an archive's cases (docs/MODEL.md §3),
from the stored scene text; used by the figures."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Geometry:
    """Vessel and tube geometry of one case (docs/MODEL.md §3), from the scene
    text, the campaign's [set] and the case's axis values; the model's defaults else."""
    width: float = 90.0        # Dv, side-wall centre lines at x = 0 and width
    height: float = 135.0      # Hv, top side-wall sub-particle
    wall_radius: float = 1.5   # Rv
    spacing: float = 3.0       # wall sub-particle spacing
    walls: str = "discs"
    tube: bool = True
    dc: float = 30.0           # tube centre-line width
    hs: float = 45.0           # lowest tube sub-particle (lab frame)
    hc: float = 105.0          # column length
    shape: str = "poeschel"
    centre_radius: float = 3.0
    ring_radius: float = 0.5
    disc_radius: float = 3.0

    @property
    def per_grain(self) -> int:
        return 5 if self.shape == "poeschel" else 1

    @property
    def grain_radius(self) -> float:
        return self.centre_radius if self.shape == "poeschel" else self.disc_radius

    def tube_columns(self) -> tuple[float, float]:
        return self.width / 2 - self.dc / 2, self.width / 2 + self.dc / 2


_GEOMETRY_KEYS = {
    "vessel.width": "width", "vessel.height": "height", "vessel.wall_radius": "wall_radius",
    "vessel.spacing": "spacing", "vessel.walls": "walls", "tube.dc": "dc", "tube.hs": "hs", "tube.hc": "hc",
    "grains.shape": "shape", "grains.centre_radius": "centre_radius", "grains.ring_radius": "ring_radius",
    "grains.disc_radius": "disc_radius",
}


def flatten(table: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out
