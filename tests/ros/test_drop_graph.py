"""All five nodes in one process: the guided drop, its equality with the core, outages."""
from __future__ import annotations

import dataclasses
from importlib import resources

import numpy as np
import pytest

pytest.importorskip('rclpy')
from agas_guidance.batch_engine import run_drops  # noqa: E402
from agas_guidance.scenario import GpsOutage, load_scenario  # noqa: E402
from agas_tools.drop_launcher import fly_in_process  # noqa: E402

pytestmark = pytest.mark.ros
SCENARIOS = resources.files('agas_guidance') / 'data' / 'scenarios'


def scenario(name, **changes):
    with resources.as_file(SCENARIOS / f'{name}.yaml') as path:
        return dataclasses.replace(load_scenario(path), **changes)


def impact(result):
    td = result['touchdown']
    return np.array([td.position.x, td.position.y])


def test_perfect_sensors_guided_drop_lands_within_20_m_and_equals_the_core(ros_context):
    s = scenario('perfect_sensors')
    graph = fly_in_process(s, ros_context)
    assert np.hypot(*(impact(graph) - s.target_en)) < 20.0
    core = run_drops([s])
    assert (impact(graph) == core.impact_enu_m[0, :2]).all()          # bit for bit
    assert graph['touchdown'].flight_time_s == core.flight_time_s[0]
    assert graph['control_inputs'] == core.control_inputs[0]


def test_guidance_halves_a_large_forecast_error_within_the_budget(ros_context):
    s = scenario('stale_forecast', gas_budget_inputs=6)
    uncontrolled = run_drops([dataclasses.replace(s, guidance_enabled=False)]).miss_m[0]
    assert uncontrolled > 150.0                     # the same physics, flown unguided
    graph = fly_in_process(s, ros_context)
    assert np.hypot(*(impact(graph) - s.target_en)) < 0.5 * uncontrolled
    assert graph['control_inputs'] <= 6
    assert max(m.inputs_used for m in graph['statuses']) <= 6


def test_gps_outage_mid_descent_holds_and_recovers(ros_context):
    s = scenario('default', gps_model='no_sa', gps_outage=GpsOutage(80.0, 10.0, 'no_fix'))
    graph = fly_in_process(s, ros_context)
    st = sorted(graph['statuses'], key=lambda m: m.header.stamp.sec)
    t = np.array([m.header.stamp.sec for m in st])
    valid = np.array([m.gps_valid for m in st])
    inside = (t >= 80) & (t < 90)
    assert inside.sum() == 10 and not valid[inside].any() and valid[t >= 90].all()
    held = [tuple(m.risers) for m in st if 79 <= m.header.stamp.sec < 90]
    assert len(set(held)) == 1                      # the last state holds through the outage
    core = run_drops([s])
    assert (impact(graph) == core.impact_enu_m[0, :2]).all()          # bit for bit


def test_silent_gps_outage_does_not_stop_the_drop(ros_context):
    s = scenario('default', gps_model='no_sa', gps_outage=GpsOutage(80.0, 5.0, 'silent'))
    graph = fly_in_process(s, ros_context, timeout_s=120.0)
    t = sorted(m.header.stamp.sec for m in graph['statuses'])
    assert not set(range(80, 85)) & set(t)          # no epoch processed while silent
    assert 86 in t and graph['touchdown'].flight_time_s > 150.0


def test_pip_law_flies_the_same_drop_in_the_graph_and_the_core(ros_context):
    """Same drop, same inputs; /guidance/wind and /guidance/predicted_impact carry the core's
    estimates, epoch by epoch."""
    from geometry_msgs.msg import PointStamped, TwistWithCovarianceStamped

    from agas_common.qos import SIM_STREAM
    from agas_sim.nodes.message_arrays import stamp_to_ns
    s = scenario('default', law='pip')
    winds, impacts = {}, {}

    def observe(probe):
        probe.create_subscription(TwistWithCovarianceStamped, '/guidance/wind', lambda m: winds.
                                  __setitem__(stamp_to_ns(m.header.stamp), m), SIM_STREAM)
        probe.create_subscription(PointStamped, '/guidance/predicted_impact', lambda m: impacts.
                                  __setitem__(stamp_to_ns(m.header.stamp), m), SIM_STREAM)

    graph = fly_in_process(s, ros_context, observer=observe)
    core = run_drops([s], record=True)
    assert np.linalg.norm(impact(graph) - core.impact_enu_m[0, :2]) < 1.0
    assert graph['control_inputs'] == core.control_inputs[0] > 0
    log = core.log.arrays()
    checked = 0
    for k, t in enumerate(log['t_s']):
        ns = round(t * 1e9)
        if ns in winds and ns in impacts and log['flying'][0, k]:
            w, p = winds[ns], impacts[ns]
            assert w.header.frame_id == 'map' and w.twist.covariance[0] > 0.0
            np.testing.assert_allclose([w.twist.twist.linear.x, w.twist.twist.linear.y],
                                       log['wind_en'][0, k], rtol=0, atol=1e-9)
            np.testing.assert_allclose([p.point.x, p.point.y], log['predicted_impact_en'][0, k],
                                       rtol=0, atol=1e-9)
            checked += 1
    assert checked > 100
