"""Pilot model, remnant level (eqs. 4-8) and steady-state statistics (Lyapunov)."""

import json
import math

import numpy as np
import pytest
import scipy.linalg

import sas_optimizer as so

COMMAND = so.CommandModel(0.2, 0.03)


def test_pade_is_first_order_with_unit_gain_and_all_pass_phase():
    num, den = so.pade_delay(0.32)
    np.testing.assert_allclose(num, [-1.0, 6.25])
    np.testing.assert_allclose(den, [1.0, 6.25])
    w = np.array([0.5, 2.0, 7.0])
    h = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    np.testing.assert_allclose(abs(h), 1.0)
    # matches e^{-jωτ} to third order at low frequency
    assert np.angle(h[0]) == pytest.approx(-0.5 * 0.32, abs=1e-3)


def test_original_pilot_has_no_lag_and_no_remnant():
    p = so.ORIGINAL_PILOT
    assert (p.structure, p.TI, p.tau, p.remnant_ratio) == ('original', 0.0, 0.42, 0.0)
    h = so.pilot_frequency_response(p, 2.0, 0.5, [1.0])
    s = 1j
    assert h[0] == pytest.approx(2.0 * (0.5 * s + 1) * (-s + 2 / 0.42) / (s + 2 / 0.42))
    with pytest.raises(ValueError, match='original structure'):
        so.PilotModel('original', TI=0.1)
    with pytest.raises(ValueError, match='remnant_ratio'):
        so.PilotModel(remnant_ratio=1.0)


def test_remnant_variance_solves_eqs_4_to_8():
    k1s, k2, k3 = 0.004, 0.9, 0.6
    sr2 = so.remnant_variance(k1s, k2, k3)
    ss2 = k1s + k2 * sr2          # eq. 4
    assert sr2 / ss2 == pytest.approx(k3)
    assert so.remnant_variance(k1s, 1 / k3, k3) == math.inf       # loop amplifies remnant
    assert so.remnant_variance(k1s, k2, 0.0) == 0.0


def test_lyapunov_solver_agrees_with_scipy(jacc):
    m = so.closed_loop_13(jacc[5], jacc.systems, -0.5, 0.1, so.SASGains(-0.06, 0.0005, -0.5),
                          command=COMMAND)
    Q = (m.B * m.noise_intensity) @ m.B.T
    ref = scipy.linalg.solve_continuous_lyapunov(m.A, -Q)
    solver = so.LyapunovSolver(m.A)
    assert solver.stable
    got = solver.solve(Q)
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(np.sort(solver.eigenvalues.real),
                               np.sort(np.linalg.eigvals(m.A).real), rtol=1e-9)


@pytest.mark.parametrize('order', [9, 13, 14])
def test_covariance_statistics(jacc, order):
    m = so.closed_loop(jacc[1], jacc.systems, -0.35, 0.15, so.SASGains(-0.3, 0.01, -0.7),
                       order=order, command=COMMAND)
    st = so.covariance(m)
    assert st.success
    assert st.command_variance == pytest.approx(COMMAND.rms ** 2, rel=1e-9)
    assert st.error_ratio == pytest.approx(st.error_variance / st.command_variance)
    # eqs. 4-8: the remnant is 60 % of the stick variance
    assert st.remnant_variance / st.stick_variance == pytest.approx(0.6, rel=1e-9)
    # the statistics are quadratic forms of the state covariance, which solves the Lyapunov eq.
    X = st.covariance
    cr = m.output('delta_e_rate')
    assert st.rate_3sigma == pytest.approx(3 * math.sqrt(cr @ X @ cr))
    W = m.noise_intensity.copy()
    W[1] *= st.remnant_variance
    resid = m.A @ X + X @ m.A.T + (m.B * W) @ m.B.T
    assert np.abs(resid).max() < 1e-10 * np.abs(X).max() * np.abs(m.A).max()
    json.dumps(st.to_dict())


def test_unstable_loop_is_a_failed_result_not_an_exception(jacc):
    m = so.closed_loop_9(jacc[5], jacc.systems, -50.0, 0.0, command=COMMAND)  # far too much gain
    st = so.covariance(m)
    assert not st.success and 'unstable' in st.message
    assert st.max_real_eigenvalue > 0 and math.isnan(st.error_ratio)
    d = st.to_dict()
    assert d['error_ratio'] is None and json.dumps(d)


def test_pilot_rating_is_eq_1():
    w = so.RatingWeights(7.5, 1.1)
    assert so.pilot_rating(0.2, 0.3, w) == pytest.approx(7.5 * 0.2 + 1.1 * 0.3 + 1.0)
    with pytest.raises(ValueError, match='W1'):
        so.RatingWeights(0.0, 1.0)


def test_json_ready_gives_strict_json_of_nested_results():
    from sas_optimizer.analysis import CovarianceResult, json_ready
    failed = CovarianceResult(False, 'closed loop unstable', max_real_eigenvalue=0.25)
    data = json_ready({'fc': np.int64(3), 'ok': np.bool_(True), 'rows': [failed],
                       'curve': np.array([1.0, np.nan, np.inf]), (5, 14): 2.5})
    text = json.dumps(data, allow_nan=False)          # raises on any NaN or inf left
    back = json.loads(text)
    assert back['fc'] == 3 and back['ok'] is True and back['curve'] == [1.0, None, None]
    assert back['rows'][0]['success'] is False and back['rows'][0]['error_variance'] is None
    assert back['rows'][0]['max_real_eigenvalue'] == 0.25 and back['(5, 14)'] == 2.5
