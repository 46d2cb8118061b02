"""The drop's 3D scene (agas_guidance.scene): what each marker shows, in the ENU map frame."""
from __future__ import annotations

import numpy as np
import pytest

from agas_guidance import scene


def by_ns(items):
    return {i.ns: i for i in items}


def test_the_scene_draws_the_canopy_cone_wind_plan_target_and_carp():
    plan = np.column_stack([np.linspace(-900, 0, 4000), np.linspace(-400, 0, 4000),
                            np.linspace(1500, 0, 4000)])
    items = by_ns(scene.drop_scene((10.0, 20.0, 700.0), 0.5, (3.0, -4.0), plan,
                                   planned_en=(5.0, 15.0), cone_radius_m=90.0,
                                   estimate=(12.0, 18.0, 705.0), target_en=(0.0, 0.0)))
    assert set(items) == set(scene.COLORS) - {'impact'}      # impact: law pip only
    assert items['load'].position == (10.0, 20.0, 700.0) and items['load'].yaw == 0.5
    assert items['canopy'].position[2] == 700.0 + scene.RISER_LENGTH_M
    ring = np.array(items['cone'].points)
    assert np.allclose(np.hypot(ring[:, 0] - 5.0, ring[:, 1] - 15.0), 90.0)
    assert np.allclose(ring[:, 2], 700.0) and np.allclose(ring[0], ring[-1])   # closed
    start, tip = np.array(items['wind'].points)
    assert np.allclose(tip - start, [30.0, -40.0, 0.0])     # 10 m per m/s, downwind
    drawn = np.array(items['plan'].points)
    assert len(drawn) <= scene.PLAN_POINTS
    assert np.allclose(drawn[0], plan[0]) and np.allclose(drawn[-1], plan[-1])
    assert items['carp'].position == (-900.0, -400.0, 1500.0)       # the plan's top
    assert items['target'].position[:2] == (0.0, 0.0)


def test_the_predicted_impact_point_is_drawn_on_the_ground():
    items = by_ns(scene.drop_scene(predicted_impact_en=(12.0, -7.0)))
    assert set(items) == {'impact'} and items['impact'].position == (12.0, -7.0, 0.1)
    assert scene.drop_scene(predicted_impact_en=(np.nan, 0.0)) == []


def test_what_is_not_known_yet_is_left_out():
    assert scene.drop_scene() == []
    items = by_ns(scene.drop_scene((0.0, 0.0, 100.0), estimate=(np.nan, 0.0, 0.0)))
    assert set(items) == {'canopy', 'load', 'risers'}


@pytest.mark.parametrize('k', [1, 40, 41, 5000])
def test_thin_keeps_the_ends(k):
    pts = np.arange(3 * k, dtype=float).reshape(k, 3)
    out = scene.thin(pts, 40)
    assert len(out) == min(k, 40) and (out[0] == pts[0]).all() and (out[-1] == pts[-1]).all()
