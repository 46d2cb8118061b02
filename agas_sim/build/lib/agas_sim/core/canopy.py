"""Canopy data and apparent (added) mass of a round parachute.

The AGAS paper's apparent-mass formulas (eqs 3-4) are lost in the OCR; they are functions of
the air density and the canopy diameter. This module uses the published formula implemented by
RocketPy (``rocketpy/rocket/parachute.py``, after Lingard and Knacke's *Parachute Recovery
Systems Design Manual*, NWC TP 6575 / DTIC ADA247666): the air mass of a hemisphere of the
canopy radius, scaled by a porosity coefficient,

    m_a = k_a rho (2/3) pi R^3,   k_a = 1.068 (1 - 1.465 p - 0.25975 p^2 + 1.2626 p^3),

as the **axial** (vertical) apparent mass alpha33. The paper (after Doherr & Saliaris) keeps a
separate lateral term alpha11 = alpha22, whose value is lost. For a bluff cup the lateral term
lies between the limits of a flat disc moving edgewise (zero) and of a sphere (equal to the
axial one); alpha11 = alpha22 = LATERAL_RATIO * alpha33 with LATERAL_RATIO = 0.5
[reconstructed, the mid-point].
R is half the nominal diameter (see docs/plant.md: this gives the ~1.5x payload mass the
paper's data imply for the C-9).
"""
from __future__ import annotations

import functools
import math
from importlib import resources
from typing import Literal

import yaml

from .schema_tools import InputError, StrictModel, quantity, validate

#: Lateral/axial apparent-mass ratio [reconstructed], see the module docstring.
LATERAL_RATIO = 0.5


class Canopy(StrictModel):
    """A round canopy with its default payload and control-effect parameters (SI); one entry
    of the canopy table ``agas_sim/data/canopies.yaml``."""

    name: str = quantity('', 'canopy type, the key of its table entry')
    description: str = ''
    nominal_diameter_m: float = quantity(..., 'nominal (constructed) diameter D0', 'm',
                                         ge=0.5, le=100.0)
    drag_coefficient: float = quantity(..., 'drag coefficient C_D0 on the nominal area', '',
                                       ge=0.05, le=3.0)
    porosity: float = quantity(..., 'geometric porosity (added-mass coefficient)', '',
                               ge=0.0, le=0.5)
    payload_kg: float = quantity(..., 'default suspended payload', 'kg', ge=0.1, le=20000.0)
    control_glide_ratio: float = quantity(..., 'glide ratio one vented riser commands', '',
                                          ge=0.0, le=3.0)
    dual_input_factor: float = quantity(..., 'drive scale of two risers vented at once', '',
                                        ge=0.0, le=1.0)

    @property
    def nominal_area_m2(self) -> float:
        """Nominal (constructed) area S0 = pi D0^2 / 4, m^2."""
        return math.pi * self.nominal_diameter_m ** 2 / 4.0

    @property
    def drag_area_m2(self) -> float:
        """C_D0 S0, m^2 (AGAS eq. 10 uses D = 1/2 rho V^2 S C_D)."""
        return self.drag_coefficient * self.nominal_area_m2

    @property
    def added_mass_coefficient(self) -> float:
        """Porosity coefficient k_a (Lingard/Knacke, as in RocketPy), dimensionless."""
        p = self.porosity
        return 1.068 * (1.0 - 1.465 * p - 0.25975 * p ** 2 + 1.2626 * p ** 3)

    @property
    def axial_added_volume_m3(self) -> float:
        """k_a (2/3) pi R^3, m^3: alpha33 = rho times this (AGAS eq. 4, substitute)."""
        r = self.nominal_diameter_m / 2.0
        return self.added_mass_coefficient * (2.0 / 3.0) * math.pi * r ** 3

    @property
    def lateral_added_volume_m3(self) -> float:
        """alpha11 = alpha22 = rho times this, m^3 (AGAS eq. 3, substitute)."""
        return LATERAL_RATIO * self.axial_added_volume_m3


class CanopyTable(StrictModel):
    """The canopy table file (``schema: agas.canopies/1``): canopies by name."""

    schema_: Literal['agas.canopies/1'] = quantity(..., 'document type', alias='schema')
    canopies: dict[str, Canopy] = quantity(..., 'canopies by name (the name field may be '
                                           'omitted: the key is the name)', min_length=1)


def load_canopies() -> dict[str, Canopy]:
    """The shipped canopy table (``agas_sim/data/canopies.yaml``), by name."""
    return dict(_canopy_table())


@functools.cache
def _canopy_table() -> dict[str, Canopy]:
    path = resources.files('agas_sim') / 'data' / 'canopies.yaml'
    doc = yaml.safe_load(path.read_text(encoding='utf-8'))
    if isinstance(doc, dict) and isinstance(doc.get('canopies'), dict):
        doc = {**doc, 'canopies': {name: {'name': name, **entry} if isinstance(entry, dict)
                                   else entry for name, entry in doc['canopies'].items()}}
    table = validate(CanopyTable, doc, InputError, f'canopy table {path}: ')
    return table.canopies


def get_canopy(name: str) -> Canopy:
    """Return the shipped canopy ``name``; ``ValueError`` listing the known ones otherwise."""
    canopies = load_canopies()
    if name not in canopies:
        raise ValueError(f"canopy '{name}' unknown; allowed: {', '.join(sorted(canopies))}")
    return canopies[name]
