"""Monte Carlo configs shared by the tests (tests/ is on the pytest pythonpath)."""
from __future__ import annotations

from agas_guidance import montecarlo as mc

PAPER = mc.load_config(mc.default_config_path())


def short(runs: int, seed: int = 5) -> mc.MonteCarloConfig:
    """The paper study released low (300-500 m): the same factors, flights of about a minute."""
    doc = PAPER.to_doc()
    doc['factors']['release_altitude_m'] = {'dist': 'uniform', 'low': 300.0, 'high': 500.0}
    return mc.config_from_dict(doc, runs=runs, seed=seed)
