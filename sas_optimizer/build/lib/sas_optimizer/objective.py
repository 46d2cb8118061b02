"""The rating as a fast function of the pilot: PR(Kp, TL) and its gradient for fixed SAS
gains (thesis eqs. 1, 4-8), the inner loop of every optimisation.

The closed-loop matrices are affine in (Kp, Kp·TL, Kq, Kn, Kδ) (:func:`affine_basis`), so
a :class:`RatingObjective` assembles A, B and the output rows from six model builds and
evaluates PR with one real Schur factorisation of A shared by the Lyapunov solves of the
command and remnant parts; the gradient comes from the Lyapunov sensitivities (one more
solve per variable).  :func:`sas_optimizer.analysis.covariance` computes the same statistics
from a built model (the tests check that they agree).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .analysis import LyapunovSolver
from .models import SASGains
from .problem import PaperPilotProblem

__all__ = ['affine_basis', 'RatingObjective']


@functools.lru_cache(maxsize=64)
def affine_basis(problem: PaperPilotProblem) -> dict:
    """Closed-loop matrices as affine functions of (Kp, Kp·TL, Kq, Kn, Kδ).

    Every builder is affine in each of these with no cross terms (the pilot and the SAS
    act on different rows), so six builds give A, B and the output rows for any pilot
    and gains: X = X0 + Kp X_kp + Kp TL X_kt + Kq X_q + Kn X_n + Kδ X_d.  The tests check
    the property on the builders."""
    sas = problem.order != 5

    def build(kp, tl, kq=0.0, kn=0.0, kd=0.0):
        return problem.model(kp, tl, SASGains(kq, kn, kd) if sas else None)

    models = {'0': build(0.0, 0.0), 'kp': build(1.0, 0.0), 'kt': build(1.0, 1.0)}
    if sas:
        models.update(q=build(0.0, 0.0, kq=1.0), n=build(0.0, 0.0, kn=1.0),
                      d=build(0.0, 0.0, kd=1.0))
    m0 = models['0']
    outs = [k for k in ('stick', 'delta_e_rate') if k in m0.outputs]

    def parts(get):
        base = get(m0)
        d = {k: get(m) - base for k, m in models.items() if k != '0'}
        d['kt'] = d['kt'] - d['kp']
        return base, d

    basis = {'A': parts(lambda m: m.A), 'B': parts(lambda m: m.B)}
    for k in outs:
        basis[k] = parts(lambda m, k=k: m.output(k))
    basis.update(noise_intensity=m0.noise_intensity, noise_names=m0.noise_names,
                 remnant_ratio=m0.remnant_ratio, error=m0.output('error'),
                 rating_rows={'q': m0.outputs['q'], 'nz': m0.outputs.get('nz')})
    return basis


def _combine(part, gains: SASGains | None):
    """X0 + Kq X_q + Kn X_n + Kδ X_d, with the pilot parts returned separately."""
    base, d = part
    if gains is not None and 'q' in d:
        base = base + gains.Kq * d['q'] + gains.Kn * d['n'] + gains.Kdelta * d['d']
    return base, d['kp'], d['kt']


class RatingObjective:
    """PR(Kp, TL) for fixed SAS gains (thesis eqs. 1, 4-8), from the affine basis:
    X(Kp, TL) = X0 + Kp X1 + Kp TL X2 for X in {A, B, stick and rate rows}."""

    def __init__(self, problem: PaperPilotProblem, gains: SASGains):
        basis = affine_basis(problem)
        self.A0, self.A1, self.A2 = _combine(basis['A'], gains)
        self.B0, self.B1, self.B2 = _combine(basis['B'], gains)
        self.b_affine = bool(np.any(self.B1) or np.any(self.B2))
        W = basis['noise_intensity']
        remnant = [i for i, n in enumerate(basis['noise_names']) if n == 'remnant']
        self.k3 = basis['remnant_ratio'] if remnant else 0.0
        self.Wc = W.copy()
        self.Wc[remnant] = 0.0
        self.Wr = np.zeros_like(W)
        self.Wr[remnant] = W[remnant]
        self.Qc = (self.B0 * self.Wc) @ self.B0.T
        self.Qr = (self.B0 * self.Wr) @ self.B0.T
        self.e = basis['error']
        if self.k3 > 0.0:
            self.s0, self.s1, self.s2 = _combine(basis['stick'], gains)
        self.rate_rows = None
        if 'delta_e_rate' in basis:
            self.rate_rows = _combine(basis['delta_e_rate'], gains)
        self.command_variance = problem.command.rms ** 2
        self.weights = problem.weights
        # optional pitch-rate and n_z terms of the rating (future work; rows are constant)
        self.extra = []
        for name, weight in (('q', problem.weights.W_q), ('nz', problem.weights.W_nz)):
            if weight > 0.0:
                self.extra.append((weight, basis['rating_rows'][name]))
        self.nfev = 0

    def remnant_gain(self, Kp: float, TL: float) -> float:
        """k2·k3 at (Kp, TL): stick variance per unit remnant variance (thesis eq. 6) times
        the remnant ratio k3; the ratio is reachable (eq. 8) where this is < 1.  inf if the
        loop is unstable, 0 without remnant."""
        if self.k3 <= 0.0:
            return 0.0
        A = self.A0 + Kp * self.A1 + Kp * TL * self.A2
        try:
            solver = LyapunovSolver(A)
            if not solver.stable:
                return math.inf
            U = solver.U
            if self.b_affine:
                B = self.B0 + Kp * self.B1 + Kp * TL * self.B2
                Qr = (B * self.Wr) @ B.T
            else:
                Qr = self.Qr
            st = (self.s0 + Kp * self.s1 + Kp * TL * self.s2) @ U
            k2 = st @ solver.solve_schur(U.T @ Qr @ U) @ st
        except (np.linalg.LinAlgError, ValueError, FloatingPointError):
            return math.inf
        return float(k2 * self.k3) if math.isfinite(k2) else math.inf

    def __call__(self, Kp: float, TL: float, grad: bool = False, rate: bool = False):
        """Return (PR, dPR/d(Kp, TL) or None); PR = inf where the loop is infeasible.

        With ``rate=True`` return (PR, None, 3σ(δ̇e)) instead (no gradient)."""
        self.nfev += 1
        infeasible = (math.inf, None, math.nan) if rate else (math.inf, None)
        kt = Kp * TL
        A = self.A0 + Kp * self.A1 + kt * self.A2
        try:
            solver = LyapunovSolver(A)
            if not solver.stable:
                return infeasible
            U = solver.U
            if self.b_affine:
                B = self.B0 + Kp * self.B1 + kt * self.B2
                Qc, Qr = (B * self.Wc) @ B.T, (B * self.Wr) @ B.T
            else:
                B, Qc, Qr = self.B0, self.Qc, self.Qr
            Yc = solver.solve_schur(U.T @ Qc @ U)
            et = self.e @ U
            ev = et @ Yc @ et
            if self.k3 > 0.0:
                Yr = solver.solve_schur(U.T @ Qr @ U)
                st = (self.s0 + Kp * self.s1 + kt * self.s2) @ U
                sc, k2 = st @ Yc @ st, st @ Yr @ st
                denom = 1.0 / self.k3 - k2
                if not denom > 0.0:
                    return infeasible
                sr2 = sc / denom
                evr = et @ Yr @ et
                ev = ev + sr2 * evr
            ratio = ev / self.command_variance
            w = self.weights
            f = w.W1 * ratio + w.W2 * TL + w.constant
            extra = []   # (weight, row in Schur coordinates, r Yr r) of the extra terms
            for wk, row in self.extra:
                rt = row @ U
                jr = rt @ Yr @ rt if self.k3 > 0.0 else 0.0
                extra.append((wk, rt, jr))
                f += wk * (rt @ Yc @ rt + (sr2 * jr if self.k3 > 0.0 else 0.0)) \
                    / self.command_variance
            if not (math.isfinite(f) and ev >= 0.0):
                return infeasible
            if rate:
                if self.rate_rows is None:
                    return f, None, math.nan
                r0, r1, r2 = self.rate_rows
                rt = (r0 + Kp * r1 + kt * r2) @ U
                var = rt @ Yc @ rt + (sr2 * (rt @ Yr @ rt) if self.k3 > 0.0 else 0.0)
                return f, None, 3.0 * math.sqrt(max(var, 0.0))
            if not grad:
                return f, None
            g = np.zeros(2)
            dA = (self.A1 + TL * self.A2, Kp * self.A2)
            dB = (self.B1 + TL * self.B2, Kp * self.B2)
            for i in range(2):
                At = U.T @ dA[i] @ U
                rhs_c = At @ Yc + Yc @ At.T
                rhs_r = At @ Yr + Yr @ At.T if self.k3 > 0.0 else None
                if self.b_affine:   # Q = B W Bᵀ depends on (Kp, TL) too
                    dQ = (dB[i] * self.Wc) @ B.T
                    rhs_c = rhs_c + U.T @ (dQ + dQ.T) @ U
                    if rhs_r is not None:
                        dQ = (dB[i] * self.Wr) @ B.T
                        rhs_r = rhs_r + U.T @ (dQ + dQ.T) @ U
                dYc = solver.solve_schur(rhs_c)
                dev = et @ dYc @ et
                if self.k3 > 0.0:
                    dYr = solver.solve_schur(rhs_r)
                    dst = ((self.s1 + TL * self.s2) if i == 0 else Kp * self.s2) @ U
                    dsc = 2.0 * (st @ Yc @ dst) + st @ dYc @ st
                    dk2 = 2.0 * (st @ Yr @ dst) + st @ dYr @ st
                    dsr2 = (dsc * denom + sc * dk2) / denom ** 2
                    dev = dev + dsr2 * evr + sr2 * (et @ dYr @ et)
                g[i] = w.W1 * dev
                for wk, rt, jr in extra:
                    d = rt @ dYc @ rt
                    if self.k3 > 0.0:
                        d += dsr2 * jr + sr2 * (rt @ dYr @ rt)
                    g[i] += wk * d
                g[i] /= self.command_variance
            g[1] += w.W2
            return f, g
        except (np.linalg.LinAlgError, ValueError, FloatingPointError):
            return infeasible

