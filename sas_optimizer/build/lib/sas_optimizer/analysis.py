"""Steady-state statistics of a closed pilot-vehicle loop (thesis ch. II, IV).

The state covariance X of ż = A z + B v, v white with intensity W, solves the
Lyapunov equation A X + X Aᵀ + B W Bᵀ = 0 (Bartels-Stewart; the same algorithm as
:func:`scipy.linalg.solve_continuous_lyapunov`, here with one real Schur
factorisation of A shared by several right-hand sides).  The remnant level is set
by thesis eqs. 4-8 before the statistics are formed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg.lapack import dgees, dtrsyl

from .models import ClosedLoopModel
from .pilot import remnant_variance

__all__ = ['LyapunovSolver', 'CovarianceResult', 'covariance', 'frequency_response']


def _no_sort(wr, wi):   # dgees select callback; unused with sort_t=0
    return None


class LyapunovSolver:
    """Solve A X + X Aᵀ + Q = 0 for several Q with one real Schur factorisation of A.

    Parameters
    ----------
    A : ndarray, shape (n, n)

    Attributes
    ----------
    T, U : ndarray
        Real Schur form A = U T Uᵀ.
    eigenvalues : ndarray of complex
    max_real : float
        Largest real part of the eigenvalues of A, 1/s.
    stable : bool
        ``max_real < 0`` and A finite.

    Notes
    -----
    LAPACK ``dgees`` is called directly (as :func:`scipy.linalg.schur` does, without its
    argument checks and workspace query): it is the most frequent call of the pilot
    optimisation.
    """

    _lwork: dict[int, int] = {}

    def __init__(self, A: np.ndarray):
        self.n = n = A.shape[0]
        self.T = self.U = None
        self.eigenvalues = np.full(n, np.nan + 0j)
        self.max_real = math.nan
        self.stable = False
        if not np.all(np.isfinite(A)):
            return
        if n not in self._lwork:
            self._lwork[n] = max(int(dgees(_no_sort, A, sort_t=0, lwork=-1)[-2][0]), 3 * n)
        T, _, wr, wi, U, _, info = dgees(_no_sort, A, sort_t=0, compute_v=1,
                                         lwork=self._lwork[n])
        if info != 0:
            return
        self.T, self.U = T, U
        self.eigenvalues = wr + 1j * wi
        self.max_real = float(np.max(wr))
        self.stable = self.max_real < 0.0

    def solve_schur(self, Qs: np.ndarray) -> np.ndarray:
        """Solve T Y + Y Tᵀ + Qs = 0 for a right-hand side already in Schur coordinates."""
        Y, scale, info = dtrsyl(self.T, self.T, -Qs, tranb='T')
        if info < 0:
            raise np.linalg.LinAlgError(f'dtrsyl: illegal argument {-info}')
        return Y / scale

    def solve(self, Q: np.ndarray) -> np.ndarray:
        """Solve A X + X Aᵀ + Q = 0 (symmetrised)."""
        U = self.U
        X = U @ self.solve_schur(U.T @ Q @ U) @ U.T
        return 0.5 * (X + X.T)


@dataclass
class CovarianceResult:
    """Steady-state statistics of a closed loop.

    Attributes
    ----------
    success : bool
        False if the loop is unstable or the remnant ratio cannot be met.
    message : str
    error_variance : float
        σe² = Var(θc − θ), rad².
    command_variance : float
        σc² = Var(θc), rad².
    error_ratio : float
        σe²/σc², the tracking term of the rating (thesis eq. 1).
    stick_variance : float
        σs², rad² (total pilot output, remnant included).
    remnant_variance : float
        σr², rad² (from eqs. 4-8; 0 without remnant).
    rate_variance : float
        Var(δ̇e), (rad/s)²; NaN without a servo.
    rate_3sigma : float
        3σ(δ̇e), rad/s.
    nz_variance : float
        Var(n_z), g²; NaN if the model has no n_z output.
    q_variance : float
        Var(q), (rad/s)².
    max_real_eigenvalue : float
        1/s.
    output_variances : dict
        Variance of every model output.
    covariance : ndarray or None
        State covariance X (None on failure).
    """

    success: bool
    message: str
    error_variance: float = math.nan
    command_variance: float = math.nan
    error_ratio: float = math.nan
    stick_variance: float = math.nan
    remnant_variance: float = math.nan
    rate_variance: float = math.nan
    rate_3sigma: float = math.nan
    nz_variance: float = math.nan
    q_variance: float = math.nan
    max_real_eigenvalue: float = math.nan
    output_variances: dict = field(default_factory=dict)
    covariance: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON-friendly dict (non-finite numbers become None; no covariance matrix)."""
        out = {}
        for key in ('success', 'message', 'error_variance', 'command_variance', 'error_ratio',
                    'stick_variance', 'remnant_variance', 'rate_variance', 'rate_3sigma',
                    'nz_variance', 'q_variance', 'max_real_eigenvalue'):
            out[key] = _json_value(getattr(self, key))
        out['output_variances'] = {k: _json_value(v) for k, v in self.output_variances.items()}
        return out


def _json_value(v):
    if isinstance(v, (bool, str)) or v is None:
        return v
    v = float(v)
    return v if math.isfinite(v) else None


def json_ready(obj):
    """``obj`` for strict JSON: floats finite or None (NaN, inf), integers kept, containers
    and numpy arrays as lists and dicts (recursively), result objects as their ``to_dict()``."""
    if hasattr(obj, 'to_dict'):
        return json_ready(obj.to_dict())
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, (int, np.integer)) and not isinstance(obj, (bool, np.bool_)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return _json_value(obj)


def covariance(model: ClosedLoopModel) -> CovarianceResult:
    """Steady-state covariance and the Paper Pilot statistics of a closed loop.

    Solves A X_c + X_c Aᵀ + B W_c Bᵀ = 0 for all inputs but the remnant, and
    A X_r + X_r Aᵀ + B W_r Bᵀ = 0 for unit remnant variance; the remnant variance
    σr² = k1 σi² / (1/k3 − k2) (thesis eq. 8, k1 σi² = c_s X_c c_sᵀ,
    k2 = c_s X_r c_sᵀ, c_s the stick output) gives X = X_c + σr² X_r.

    Parameters
    ----------
    model : ClosedLoopModel

    Returns
    -------
    CovarianceResult
        ``success=False`` with a message (and NaN statistics) if the closed loop is
        unstable or no finite remnant meets the ratio; never raises for such cases.
    """
    solver = LyapunovSolver(model.A)
    if not solver.stable:
        if math.isnan(solver.max_real):
            return CovarianceResult(False, 'closed loop matrix is not finite')
        return CovarianceResult(False, f'closed loop unstable: max Re(eig) = '
                                       f'{solver.max_real:+.4g} 1/s',
                                max_real_eigenvalue=solver.max_real)
    W = np.asarray(model.noise_intensity, dtype=float)
    remnant = [i for i, name in enumerate(model.noise_names) if name == 'remnant']
    Wc = W.copy()
    Wc[remnant] = 0.0
    Xc = solver.solve((model.B * Wc) @ model.B.T)
    sr2 = 0.0
    X = Xc
    if remnant and model.remnant_ratio > 0.0:
        Wr = np.zeros_like(W)
        Wr[remnant] = W[remnant]
        Xr = solver.solve((model.B * Wr) @ model.B.T)
        cs = model.output('stick')
        k2 = float(cs @ Xr @ cs)
        sr2 = remnant_variance(float(cs @ Xc @ cs), k2, model.remnant_ratio)
        if not math.isfinite(sr2):
            return CovarianceResult(False, f'remnant ratio {model.remnant_ratio:g} unreachable: '
                                           f'k2 = {k2:.4g} >= 1/k3 (the loop amplifies '
                                           f'remnant at the stick)',
                                    max_real_eigenvalue=solver.max_real)
        X = Xc + sr2 * Xr
    if not np.all(np.isfinite(X)):
        return CovarianceResult(False, 'covariance not finite (loop near instability)',
                                max_real_eigenvalue=solver.max_real)
    var = {name: float(c @ X @ c) for name, c in model.outputs.items()}
    ev, cv = var['error'], var['theta_c']
    rate = var.get('delta_e_rate', math.nan)
    return CovarianceResult(
        success=True, message='ok', error_variance=ev, command_variance=cv,
        error_ratio=ev / cv, stick_variance=var.get('stick', math.nan),
        remnant_variance=sr2, rate_variance=rate, rate_3sigma=3.0 * math.sqrt(rate)
        if math.isfinite(rate) else math.nan, nz_variance=var.get('nz', math.nan),
        q_variance=var['q'], max_real_eigenvalue=solver.max_real, output_variances=var,
        covariance=X)


def frequency_response(model: ClosedLoopModel, output: str, noise: str,
                       omega: float | np.ndarray) -> np.ndarray:
    """Transfer function from a noise input to an output at s = jω: c (jωI − A)⁻¹ b.

    Parameters
    ----------
    model : ClosedLoopModel
    output : str
        Output name (see :class:`ClosedLoopModel`).
    noise : str
        Input name (``'command'``, ``'remnant'``, ...).
    omega : float or array
        rad/s.

    Returns
    -------
    ndarray of complex, shape of ``omega``
    """
    c = model.output(output)
    b = model.B[:, model.noise_names.index(noise)]
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    eye = np.eye(model.A.shape[0])
    out = np.array([c @ np.linalg.solve(1j * wk * eye - model.A, b) for wk in w])
    return out.reshape(np.shape(omega))
