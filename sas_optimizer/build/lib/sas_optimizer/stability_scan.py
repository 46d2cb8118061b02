"""Where in the pilot plane (Kp, TL) the closed loop is stable, found exactly: the fallback of
the pilot optimisation when its start grid meets no stable loop.

The pilot enters the closed loop through one row: the lag-lead state y2 of the thesis pilot
(eq. 53, ẏ2 = Kp (θc − θ) − Kp TL q − σ) or, in the original loop, the pilot output.  The
command θc and the remnant filter δr are autonomous (nothing feeds back into them; their
poles −b and −ωr are stable), so with those states dropped

    A(Kp, TL) = A0 + Kp b (c1 + TL c2)ᵀ                       (rank one in Kp)

and on a line of constant TL the characteristic polynomial is
det(sI − A0) · (1 − Kp G_TL(s)), G_TL(s) = c_TLᵀ (sI − A0)⁻¹ b = G1(s) + TL G2(s).  A root
crosses the imaginary axis only at a *crossing gain* Kp = 1/G_TL(jω) at a frequency ω ≥ 0
where G_TL(jω) is real (ω = 0: a real root through the origin).  Between consecutive
crossing gains the number of unstable roots is constant, so one eigenvalue test at a point
of each interval classifies the whole interval: the stable Kp intervals of a line are exact
(:meth:`PilotPlane.stable_intervals`).

Which lines: a stable region of the plane is bounded by the D-decomposition curve
(TL(ω), Kp(ω)) = (−Im G1/Im G2, 1/Re G_TL)(jω), the ω = 0 curve Kp = 1/G_TL(0) and the box.
Its extent in TL ends at a TL extremum of the curve (a fold), where the curve leaves the Kp
bounds, or at a TL bound; between two consecutive such *critical* TLs the pattern of
crossings on a line does not change.  Lines at every midpoint between critical TLs (plus a
regular TL grid) therefore meet every stable region of the box (:meth:`PilotPlane.lines`);
the frequency response is sampled on a log grid refined around every pole of A0.

:func:`scan` then samples PR inside each stable interval and, where no sample meets the
0.6 remnant ratio (thesis eqs. 4-8), minimises the remnant gain k2 over the widest
intervals, so that "no stable pilot" and "remnant ratio unreachable" are told apart.

The dense eigenvalue map this replaces (241 × 151 points over the default bounds) and the
scan agree exactly on the cases of ``tests/sas/test_pilot_scan.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from .objective import RatingObjective

__all__ = ['PilotPlane', 'ScanResult', 'scan']

#: Spacing of the regular TL lines, s (the critical-TL midpoints are added to them).
TL_LINE_STEP = 0.05
#: Frequency grid of the crossing search, rad/s (log-spaced; refined around the poles).
OMEGA_RANGE = (1e-3, 1e4)
OMEGA_POINTS = 1500


class PilotPlane:
    """The closed loop as a function of the pilot, A(Kp, TL) = A0 + Kp b (c1 + TL c2)ᵀ
    (autonomous states dropped), with its crossing gains.

    Parameters
    ----------
    A0, A1, A2 : ndarray
        A(Kp, TL) = A0 + Kp A1 + Kp TL A2 (the affine parts of
        :class:`~sas_optimizer.objective.RatingObjective`).

    Attributes
    ----------
    rank_one : bool
        The pilot enters through one rank-one term (True for every loop of the engine);
        otherwise :meth:`stable_intervals` falls back to eigenvalue tests on a fine Kp grid.
    fixed_stable : bool
        The dropped autonomous states are stable (otherwise no pilot can stabilise).
    """

    def __init__(self, A0: np.ndarray, A1: np.ndarray, A2: np.ndarray):
        n = A0.shape[0]
        off = ~np.eye(n, dtype=bool)
        autonomous = [i for i in range(n) if not (np.any(A0[i][off[i]]) or np.any(A1[i])
                                                  or np.any(A2[i]))]
        self.fixed_stable = all(A0[i, i] < 0.0 for i in autonomous)
        keep = [i for i in range(n) if i not in autonomous]
        ix = np.ix_(keep, keep)
        self.A0, self.A1, self.A2 = A0[ix], A1[ix], A2[ix]
        u, s, vt = np.linalg.svd(np.hstack([self.A1, self.A2]))
        m = len(keep)
        self.rank_one = bool(s[0] > 0.0 and (len(s) < 2 or s[1] <= 1e-10 * s[0]))
        self.b = u[:, 0] * s[0]
        self.c1, self.c2 = vt[0, :m], vt[0, m:]
        self._response()

    def _response(self):
        """G1, G2 on the frequency grid (refined around the poles of A0) and at ω = 0."""
        lam, V = np.linalg.eig(self.A0)
        w = list(np.logspace(math.log10(OMEGA_RANGE[0]), math.log10(OMEGA_RANGE[1]),
                             OMEGA_POINTS))
        for z in lam[lam.imag > 0]:     # resolve lightly damped poles: ±5 half-bandwidths
            half = max(abs(z.real), 1e-3 * abs(z.imag))
            w += list(z.imag + half * np.linspace(-5.0, 5.0, 41))
        w = np.unique(np.clip(w, OMEGA_RANGE[0], OMEGA_RANGE[1]))
        m = self.A0.shape[0]
        self.omega = w
        if np.linalg.cond(V) < 1e8:     # modal form: G = Σ (cᵀv_k)(u_kᵀb)/(jω − λ_k)
            beta = np.linalg.solve(V, self.b)
            poles = 1.0 / (1j * w[:, None] - lam[None, :])
            self.G1 = poles @ ((self.c1 @ V) * beta)
            self.G2 = poles @ ((self.c2 @ V) * beta)
        else:                           # (nearly) defective A0: one solve per frequency
            M = 1j * w[:, None, None] * np.eye(m) - self.A0
            try:
                x = np.linalg.solve(M, np.broadcast_to(self.b, (len(w), m))[..., None])[..., 0]
            except np.linalg.LinAlgError:   # a pole exactly on a grid frequency
                x = np.full((len(w), m), np.nan + 0j)
            self.G1, self.G2 = x @ self.c1, x @ self.c2
        # ω = 0: infinite where A0 has a pole at the origin (the attitude integrator with the
        # pilot out), i.e. the real-root crossing is at Kp = 0, outside any bounds
        try:
            x0 = np.linalg.solve(-self.A0, self.b)
            self.G1_0, self.G2_0 = float(x0 @ self.c1), float(x0 @ self.c2)
        except np.linalg.LinAlgError:
            self.G1_0 = self.G2_0 = math.inf

    def stable(self, Kp: float, TL: float) -> bool:
        """Eigenvalue test of the loop at (Kp, TL)."""
        if not self.fixed_stable:
            return False
        A = self.A0 + Kp * self.A1 + Kp * TL * self.A2
        return bool(np.all(np.isfinite(A)) and np.max(np.linalg.eigvals(A).real) < 0.0)

    def crossings(self, TL: float) -> np.ndarray:
        """Crossing gains Kp = 1/G_TL(jω) of the line TL (ω = 0 and every sign change of
        Im G_TL on the grid, located by linear interpolation)."""
        h = self.G1.imag + TL * self.G2.imag
        i = np.nonzero(np.sign(h[:-1]) * np.sign(h[1:]) < 0)[0]
        f = h[i] / (h[i] - h[i + 1])
        g = (self.G1[i] + f * (self.G1[i + 1] - self.G1[i])
             + TL * (self.G2[i] + f * (self.G2[i + 1] - self.G2[i]))).real
        if math.isfinite(self.G1_0) and math.isfinite(self.G2_0):
            g = np.append(g, self.G1_0 + TL * self.G2_0)
        g = g[np.isfinite(g) & (g != 0.0)]
        return np.sort(1.0 / g)

    def stable_intervals(self, TL: float, kp_bounds: tuple[float, float]
                         ) -> list[tuple[float, float]]:
        """Stable Kp intervals (signed, ascending) of the line TL inside ``kp_bounds``."""
        lo, hi = sorted(kp_bounds)
        if self.rank_one:
            cuts = [k for k in self.crossings(TL) if lo < k < hi]
        else:   # not rank one: classify a fine log grid instead
            mags = np.geomspace(abs(lo), abs(hi), 400)
            cuts = list(np.sort(math.copysign(1.0, lo) * mags))[1:-1]
        pts = [lo] + cuts + [hi]
        out = []
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            mid = math.copysign(math.sqrt(a * b), a)
            if self.stable(mid, TL):
                if out and out[-1][1] == a:
                    out[-1] = (out[-1][0], b)
                else:
                    out.append((a, b))
        return out

    def critical_tls(self, tl_bounds: tuple[float, float],
                     kp_bounds: tuple[float, float]) -> list[float]:
        """TLs at which the crossing pattern of a line can change: TL extrema of the
        D-decomposition curve inside the Kp bounds, its exits from the Kp bounds, the
        ω = 0 curve at the Kp bounds, and the TL bounds."""
        lo, hi = sorted(kp_bounds)
        crit = set(map(float, tl_bounds))
        with np.errstate(divide='ignore', invalid='ignore'):
            tl = -self.G1.imag / self.G2.imag
            kp = 1.0 / (self.G1 + tl * self.G2).real
        inside = np.isfinite(tl) & np.isfinite(kp) & (kp > lo) & (kp < hi)
        d = np.diff(tl)
        fold = np.nonzero(inside[1:-1] & inside[:-2] & inside[2:] & (d[:-1] * d[1:] < 0))[0]
        crit.update(tl[fold + 1].tolist())
        edge = np.nonzero(inside[1:] != inside[:-1])[0]
        edge = edge[np.isfinite(tl[edge]) & np.isfinite(tl[edge + 1])]
        crit.update((0.5 * (tl[edge] + tl[edge + 1])).tolist())
        if math.isfinite(self.G1_0) and math.isfinite(self.G2_0) and self.G2_0 != 0.0:
            crit.update(((1.0 / k - self.G1_0) / self.G2_0) for k in (lo, hi))
        return sorted(t for t in crit if math.isfinite(t) and tl_bounds[0] <= t <= tl_bounds[1])

    def lines(self, tl_bounds: tuple[float, float], kp_bounds: tuple[float, float],
              step: float = TL_LINE_STEP) -> list[float]:
        """TL lines that meet every stable region of the box: a regular grid of ``step``
        and the midpoints between consecutive critical TLs."""
        crit = self.critical_tls(tl_bounds, kp_bounds)
        grid = np.arange(tl_bounds[0], tl_bounds[1] + 0.5 * step, step)
        mids = [0.5 * (a + b) for a, b in zip(crit[:-1], crit[1:], strict=True)]
        tls = np.clip(np.concatenate([grid, mids]), tl_bounds[0], tl_bounds[1])
        return sorted(set(np.round(tls, 12).tolist()))


@dataclass
class ScanResult:
    """What :func:`scan` found.

    Attributes
    ----------
    starts : list of (float, float, float)
        (PR, Kp, TL) of feasible points (stable, remnant ratio reachable), best first.
    lines : int
        TL lines scanned.
    stable_lines : int
        Lines with a stable Kp interval.
    tl_range, kp_range : (float, float) or None
        TL (s) and |Kp| (rad/rad) extent of the stable intervals found.
    remnant_gain : float
        Smallest k2·k3 found on the stable intervals (the remnant ratio is reachable where it
        is < 1, thesis eq. 8); NaN if nothing is stable.
    """

    starts: list = field(default_factory=list)
    lines: int = 0
    stable_lines: int = 0
    tl_range: tuple[float, float] | None = None
    kp_range: tuple[float, float] | None = None
    remnant_gain: float = math.nan

    def message(self, kp_bounds, tl_bounds, remnant_ratio: float) -> str:
        """Why no pilot was found, with what was scanned (used when ``starts`` is empty)."""
        what = (f'scanned TL {tl_bounds[0]:g}-{tl_bounds[1]:g} s on {self.lines} lines, '
                f'|Kp| {min(map(abs, kp_bounds)):.3g}-{max(map(abs, kp_bounds)):.3g} exactly '
                f'(crossing gains)')
        if self.stable_lines == 0:
            return f'no stable closed loop: the pilot cannot stabilise this aircraft ({what})'
        return (f'stable pilots exist (TL {self.tl_range[0]:.2f}-{self.tl_range[1]:.2f} s, '
                f'|Kp| {self.kp_range[0]:.3g}-{self.kp_range[1]:.3g}) but the '
                f'{remnant_ratio:g} remnant ratio cannot be met anywhere in them (smallest k2·k3 '
                f'{self.remnant_gain:.3g}, needs < 1; {what})')


def scan(obj: RatingObjective, kp_bounds: tuple[float, float],
         tl_bounds: tuple[float, float], *, per_interval: int = 3,
         n_remnant: int = 5) -> ScanResult:
    """Stable region of the pilot plane and feasible starts for the pilot optimisation.

    Parameters
    ----------
    obj : RatingObjective
        PR(Kp, TL) at fixed SAS gains.
    kp_bounds, tl_bounds : (float, float)
        Signed Kp bounds (same sign), TL bounds (s).
    per_interval : int
        PR samples (log-spaced, interior) per stable interval.
    n_remnant : int
        Widest stable intervals searched for a reachable remnant ratio when no sample meets
        it (bounded Brent in ln|Kp| on k2).

    Returns
    -------
    ScanResult
    """
    plane = PilotPlane(obj.A0, obj.A1, obj.A2)
    tls = plane.lines(tl_bounds, kp_bounds)
    res = ScanResult(lines=len(tls))
    found = []
    for tl in tls:
        ivs = plane.stable_intervals(tl, kp_bounds)
        if ivs:
            res.stable_lines += 1
            found += [(tl, a, b) for a, b in ivs]
    if not found:
        return res
    mags = [m for _, a, b in found for m in (abs(a), abs(b))]
    res.tl_range = (min(t for t, _, _ in found), max(t for t, _, _ in found))
    res.kp_range = (min(mags), max(mags))
    for tl, a, b in found:
        for u in np.linspace(math.log(abs(a)), math.log(abs(b)), per_interval + 2)[1:-1]:
            kp = math.copysign(math.exp(u), a)
            f = obj(kp, tl)[0]
            if math.isfinite(f):
                res.starts.append((f, kp, tl))
    if not res.starts:
        widest = sorted(found, key=lambda x: -abs(math.log(abs(x[2] / x[1]))))[:n_remnant]
        best = math.inf
        for tl, a, b in widest:
            sign = math.copysign(1.0, a)
            la, lb = sorted((math.log(abs(a)), math.log(abs(b))))
            r = minimize_scalar(lambda u, s=sign, t=tl: min(obj.remnant_gain(s * math.exp(u), t),
                                                              1e12),
                                bounds=(la, lb), method='bounded', options={'xatol': 1e-3})
            best = min(best, float(r.fun))
            if r.fun < 1.0:
                kp = sign * math.exp(float(r.x))
                f = obj(kp, tl)[0]
                if math.isfinite(f):
                    res.starts.append((f, kp, tl))
        res.remnant_gain = best
    res.starts.sort()
    return res
