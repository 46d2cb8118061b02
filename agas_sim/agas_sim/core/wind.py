"""Wind profiles: altitude look-up tables of the horizontal wind (AGAS paper eq. 16).

The paper flies its plant through an "actual" wind table and plans on a "forecast" one; both
are altitude look-up tables interpolated linearly. A profile file is YAML or CSV:

YAML (``schema: agas.wind_profile/1``)::

    schema: agas.wind_profile/1
    name: yuma_morning_actual        # optional
    description: free text           # optional
    columns: [altitude_m, east_mps, north_mps]
    points:
      - [0.0, 1.5, -0.5]
      - [500.0, 3.0, -1.0]

CSV: a header line ``altitude_m,east_mps,north_mps`` then one row per altitude; ``#`` starts
a comment line.

``altitude_m`` is height above the ground (the ENU z of the drop zone), strictly increasing,
at least two rows. ``east_mps``/``north_mps`` are the ENU components of the velocity *of the
air* (the direction the wind blows towards, not the meteorological "from"), |wind| < 100 m/s.
Outside the table the end values hold (no extrapolation).
"""
from __future__ import annotations

import csv
import io
import re
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import Field, field_validator, model_validator

from .schema_tools import InputError, StrictModel, quantity, read_text, validate
from .altitude_tables import AltitudeTable

SCHEMA = 'agas.wind_profile/1'
COLUMNS = ('altitude_m', 'east_mps', 'north_mps')
MAX_WIND_MPS = 100.0


def wind_table_problem(altitude_m, east_mps, north_mps) -> str | None:
    """Why three columns are no wind table (naming the row, 1-based), or None: at least 2
    rows of equal length, finite values, strictly increasing altitudes, speeds below
    :data:`MAX_WIND_MPS`. The one check of the file schema and of :class:`WindProfile`."""
    alt, east, north = (np.asarray(a, dtype=float) for a in (altitude_m, east_mps, north_mps))
    if alt.ndim != 1 or alt.size < 2 or east.shape != alt.shape or north.shape != alt.shape:
        return 'needs at least 2 rows of (altitude_m, east_mps, north_mps) of equal length'
    for col, values in zip(COLUMNS, (alt, east, north), strict=True):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            return f'{col} not finite at row {bad[0] + 1}'
    steps = np.flatnonzero(np.diff(alt) <= 0.0)
    if steps.size:
        i = steps[0]
        return (f'altitude_m must be strictly increasing; row {i + 2} ({alt[i + 1]:g} m) '
                f'follows {alt[i]:g} m')
    speed = np.hypot(east, north)
    if np.any(speed >= MAX_WIND_MPS):
        i = int(np.argmax(speed))
        return f'wind speed {speed[i]:.1f} m/s at row {i + 1} outside [0, {MAX_WIND_MPS:g}) m/s'
    return None


#: One table row: altitude above the ground (m), wind east and north (m/s).
WindRow = Annotated[list[float], Field(min_length=3, max_length=3)]


class WindProfileFile(StrictModel):
    """A wind profile (``schema: agas.wind_profile/1``): an altitude look-up table of the
    horizontal wind, the velocity of the air in ENU (AGAS eq. 16). A CSV file holds the same
    rows under the header ``altitude_m,east_mps,north_mps``."""

    schema_: Literal[SCHEMA] = quantity(..., 'document type', alias='schema')
    name: str | None = quantity(None, 'profile name (default: the file name)')
    description: str | None = quantity(None, 'free text')
    columns: list[str] = Field(list(COLUMNS), description='column order of points (fixed)',
                               json_schema_extra={'const': list(COLUMNS),
                                                  'allowed': repr(list(COLUMNS))})
    points: list[WindRow] = Field(
        ..., min_length=2, description='rows [altitude_m, east_mps, north_mps]: height above '
        'the drop-zone ground [m] (strictly increasing), wind towards east and north [m/s], '
        f'speed below {MAX_WIND_MPS:g} m/s; end values hold outside the table',
        json_schema_extra={'allowed': 'at least 2 rows [altitude_m, east_mps, north_mps] of '
                           'finite numbers'})

    @field_validator('columns')
    @classmethod
    def _fixed_columns(cls, value):
        if value != list(COLUMNS):
            raise ValueError(f'must be {list(COLUMNS)}')
        return value

    @model_validator(mode='after')
    def _table(self):
        problem = wind_table_problem(*np.array(self.points).T)
        if problem:
            raise ValueError(problem)
        return self


@dataclass(frozen=True)
class WindProfile:
    """One wind profile: strictly increasing altitudes (m) and ENU wind components (m/s)."""

    altitude_m: np.ndarray
    east_mps: np.ndarray
    north_mps: np.ndarray
    name: str = ''

    def __post_init__(self):
        where = f"wind profile '{self.name}'" if self.name else 'wind profile'
        problem = wind_table_problem(self.altitude_m, self.east_mps, self.north_mps)
        if problem:
            raise InputError(f'{where}: {problem}')
        alt, east, north = (np.asarray(a, dtype=float) for a in
                            (self.altitude_m, self.east_mps, self.north_mps))
        object.__setattr__(self, 'altitude_m', alt)
        object.__setattr__(self, 'east_mps', east)
        object.__setattr__(self, 'north_mps', north)

    @property
    def top_m(self) -> float:
        """Highest altitude of the table, m."""
        return float(self.altitude_m[-1])

    def at(self, altitude_m) -> np.ndarray:
        """Wind (east, north) in m/s at ``altitude_m`` (scalar or array), linear interpolation."""
        z = np.asarray(altitude_m, dtype=float)
        return np.stack([np.interp(z, self.altitude_m, self.east_mps),
                         np.interp(z, self.altitude_m, self.north_mps)], axis=-1)

    def to_yaml(self) -> str:
        """The profile as a schema-conformant YAML document."""
        points = [[float(a), float(e), float(n)]
                  for a, e, n in zip(self.altitude_m, self.east_mps, self.north_mps,
                                     strict=True)]
        doc = {'schema': SCHEMA, 'name': self.name, 'columns': list(COLUMNS), 'points': points}
        return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)


def calm(top_m: float = 20000.0) -> WindProfile:
    """No wind at any altitude up to ``top_m``."""
    return WindProfile(np.array([0.0, top_m]), np.zeros(2), np.zeros(2), name='calm')


def shipped_profiles() -> list[str]:
    """Names of the example profiles shipped in ``agas_sim/data/winds``."""
    folder = resources.files('agas_sim') / 'data' / 'winds'
    return sorted(Path(f.name).stem for f in folder.iterdir()
                  if f.name.endswith(('.yaml', '.csv')))


def as_wind_profile(spec: WindProfile | str) -> WindProfile:
    """``spec`` itself if it is a profile, else the profile it names
    (:func:`resolve_wind_profile`): what a node's wind parameter may hold."""
    return spec if isinstance(spec, WindProfile) else resolve_wind_profile(spec)


def resolve_wind_profile(spec: str, base_dir: str | Path | None = None) -> WindProfile:
    """Load a profile given as a file path or as the name of a shipped example profile.

    ``'calm'`` is no wind. A relative path is taken relative to ``base_dir`` (e.g. the folder
    of the scenario file that names it) when given, else to the working directory.
    """
    if spec == 'calm':
        return calm()
    path = Path(spec)
    if base_dir is not None and not path.is_absolute():
        path = Path(base_dir) / path
    if path.suffix in ('.yaml', '.yml', '.csv') or path.exists():
        return load_wind_profile(path)
    folder = resources.files('agas_sim') / 'data' / 'winds'
    for ext in ('.yaml', '.csv'):
        shipped = folder / f'{spec}{ext}'
        if shipped.is_file():
            with resources.as_file(shipped) as real:
                return load_wind_profile(real)
    raise ValueError(f"wind profile '{spec}': no such file and no shipped profile of that name; "
                     f"shipped: calm, {', '.join(shipped_profiles())}")


def load_wind_profile(path: str | Path) -> WindProfile:
    """Load a wind profile file (YAML or CSV, see the module docstring).

    Raises
    ------
    InputError
        Unreadable file, wrong schema or columns, too few rows, non-numeric or non-finite
        values, non-monotonic altitude or implausible speed; the message names the file, the
        field and the row (1-based).
    """
    path = Path(path)
    where = f'wind profile {path}: '
    text = read_text(path, where)
    if path.suffix.lower() == '.csv':
        doc = {'schema': SCHEMA, 'points': _csv_rows(text, where)}
    else:
        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise InputError(f'{where}not valid YAML ({str(exc).splitlines()[0]})') from None
    try:
        profile = validate(WindProfileFile, doc)
    except InputError as exc:
        raise InputError(where + _rows_named(str(exc))) from None
    arr = np.array(profile.points, dtype=float)
    return WindProfile(arr[:, 0], arr[:, 1], arr[:, 2], name=profile.name or path.stem)


def _rows_named(message: str) -> str:
    """``points[i][j]`` of a message as the row (1-based) and column a reader sees."""
    def row(m: re.Match) -> str:
        col = f' {COLUMNS[int(m[2])]}' if m[2] is not None and int(m[2]) < 3 else ''
        return f'row {int(m[1]) + 1}{col}'
    return re.sub(r'points\[(\d+)\](?:\[(\d+)\])?', row, message)


def _csv_rows(text: str, where: str) -> list:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith('#')]
    reader = csv.reader(io.StringIO('\n'.join(lines)))
    header = [h.strip() for h in next(reader, [])]
    if header != list(COLUMNS):
        raise InputError(f'{where}CSV header {header}; allowed: {",".join(COLUMNS)}')
    return [[_number(v) for v in row] for row in reader]


def _number(text: str):
    """A CSV cell as a float, or the text itself (the schema then names it)."""
    try:
        return float(text)
    except ValueError:
        return text.strip()


class WindTable(AltitudeTable):
    """The wind profiles of many drops as one :class:`AltitudeTable` of (east, north), m/s.

    For one drop it computes the same numbers as :meth:`WindProfile.at` (to rounding).
    """

    def __init__(self, profiles: Sequence[WindProfile]):
        super().__init__([p.altitude_m for p in profiles],
                         [np.stack([p.east_mps, p.north_mps], axis=1) for p in profiles])

    def kernel_wind(self) -> tuple:
        """This table and no gust: the wind :func:`agas_sim.core.dynamics.rk4_step` looks up
        inside its compiled stages."""
        return self, None
