"""Reconstruction of the JACC mean stability derivatives (thesis Table V).

Table V of the thesis is unreadable in the OCR.  This module rebuilds
Zα, Mα, Mq, Zδ, Mδ for the 16 flight conditions of Table IV from

1. **hard constraints** (thesis Table XII, ωsp and ζsp of FC 1, 3, 5, 9, 13),
   met exactly through −(Zα + Mq) = 2ζω and Zα Mq − Mα = ω²;
2. **legible fragments** of Table V (:data:`FRAGMENTS`), used where they are
   consistent with 3.;
3. **physical scaling**: Zα, Mq, Zδ ∝ q̄/U0 and Mα, Mδ ∝ q̄ (dimensional
   derivatives of fixed mass and inertia), with the non-dimensional
   coefficients interpolated in Mach and a linear dynamic-pressure
   (aeroelastic) correction fixed by the two Mach-3 anchors FC 9 and FC 13.

The resulting table is stored in ``data/jacc.yaml``; a test checks that the file
equals :func:`reconstruct` and meets the Table XII constraints.  ``agas sas
reconstruction [--yaml]`` prints the table and the fragment check (:func:`report`).  The
method is described in ``docs/paper_pilot.md`` (§ Table V).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .aircraft import Aircraft, load_jacc

__all__ = ['ANCHORS', 'FRAGMENTS', 'FRAGMENT_TOLERANCE', 'SPLIT_KNOTS', 'DerivativeRow',
           'reconstruct', 'fragment_check', 'report']

#: Flight conditions whose (ωsp, ζsp) are printed in thesis Table XII (hard constraints).
ANCHORS = (1, 3, 5, 9, 13)

#: A legible fragment is used when it is within this relative distance of the scaled model.
FRAGMENT_TOLERANCE = 0.25

#: Table V fragments: (fc, derivative) -> (reading, raw OCR text, tag, note).
#: Columns of Table V read as [Zα, Mq, Mα, Mδ, Zδ] (reference §3.3).  ``seed`` when the
#: OCR text is clean, ``seed-fix`` when the reading needed a correction (the note says which).
FRAGMENTS: dict[tuple[int, str], tuple[float, str, str, str]] = {
    (2, 'Z_alpha'): (-0.910, '-0,910', 'seed-fix', 'first row, label lost: FC 2'),
    (2, 'M_q'): (-0.442, '-0,442', 'seed-fix', 'first row, label lost: FC 2'),
    (2, 'M_alpha'): (-4.000, '-4.0Oo', 'seed-fix', 'first row, label lost: FC 2'),
    (2, 'M_delta'): (-9.000, '- 9.(CO', 'seed-fix', 'first row, label lost: FC 2'),
    (2, 'Z_delta'): (-0.190, '-019r0', 'seed-fix',
                     'first row, label lost: FC 2; third digit illegible, taken as 0'),
    (4, 'Z_alpha'): (-1.277, '-12.770', 'seed-fix', 'decimal point misplaced'),
    (4, 'M_q'): (-0.400, '-O,4Oo', 'seed', ''),
    (7, 'Z_alpha'): (-1.04, '_I .0 4 f', 'seed-fix', 'last digit lost'),
    (7, 'Z_delta'): (-0.018, '-. 018', 'seed', ''),
    (9, 'M_delta'): (-15.00, '-15.00', 'seed', ''),
    (10, 'M_alpha'): (-27.100, '-27,100', 'seed', ''),
    (10, 'M_delta'): (-11.205, "'-11 .2CS", 'seed-fix', '"CS" read as 05'),
    (11, 'M_alpha'): (-19.200, '-it.Z00', 'seed-fix', '"it.Z" read as 19.2'),
    (11, 'Z_delta'): (-0.0321, '-0 03,21', 'seed', ''),
    (12, 'M_alpha'): (-11.500, '- 1.500', 'seed-fix',
                      'row label "4" read as 12 (between rows 11 and 14), "- 1" as -11'),
    (14, 'Z_alpha'): (-0.0193, '-0.01 93', 'seed', ''),
}

#: Fragments that define the scaling model (knots) rather than being checked against it.
_KNOT_FRAGMENTS = {(2, 'Z_alpha'), (2, 'M_q'), (2, 'M_alpha'), (2, 'M_delta'), (2, 'Z_delta'),
                   (9, 'M_delta'), (11, 'Z_delta')}

#: Share of the short-period damping carried by Zα, s = Zα/(Zα + Mq): (Mach, s) knots.
#: FC 2 from its fragment row; FC 9 from the reading Zα = −0.700 of '0,(0Oj' (which
#: also makes FC 10's fragment '-O.42' read −0.542, see docs).  Linear in Mach, flat outside.
SPLIT_KNOTS = ((0.63, 0.910 / 1.352), (3.00, 0.700 / (2 * 0.109 * 5.51)))


@dataclass(frozen=True)
class DerivativeRow:
    """Reconstructed derivatives of one flight condition, with their provenance."""

    fc: int
    Z_alpha: float
    M_alpha: float
    M_q: float
    Z_delta: float
    M_delta: float
    tags: dict[str, tuple[str, str]]


def _interp(mach: float, knots: list[tuple[float, float]]) -> float:
    xs, ys = zip(*sorted(knots), strict=True)
    return float(np.interp(mach, xs, ys))


def _split(mach: float) -> float:
    return _interp(mach, list(SPLIT_KNOTS))


def _kappa(c9: float, c13: float, q9: float, q13: float) -> float:
    """κ of c(q̄) = c0 (1 + κ q̄) through two points at the same Mach."""
    r = c9 / c13
    return (r - 1.0) / (q9 - r * q13)


def reconstruct(aircraft: Aircraft | None = None,
                fragments: dict | None = None) -> dict[int, DerivativeRow]:
    """Reconstruct Table V for every flight condition of ``aircraft`` (default: JACC file).

    Uses only Table IV (Mach, U0, q̄), the Table XII references of the anchors
    (``reference['table_xii_omega_sp']``, ``['table_xii_zeta_sp']``) and the Table V
    fragments (default :data:`FRAGMENTS`).

    Returns
    -------
    dict of int to DerivativeRow
    """
    ac = load_jacc() if aircraft is None else aircraft
    frags = FRAGMENTS if fragments is None else fragments
    fcs = {int(fc.id): fc for fc in ac.flight_conditions}

    # 1. anchors: exact (ω, ζ); split s(M) between Zα and Mq.
    anchor = {}
    for i in ANCHORS:
        fc = fcs[i]
        w = fc.reference['table_xii_omega_sp']
        z = fc.reference['table_xii_zeta_sp']
        damping = 2.0 * z * w
        s = _split(fc.mach)
        za, mq = -s * damping, -(1.0 - s) * damping
        anchor[i] = dict(damping=damping, Z_alpha=za, M_q=mq, M_alpha=za * mq - w * w)
    frag2 = {k[1]: v[0] for k, v in frags.items() if k[0] == 2}
    anchor_like = dict(anchor)
    anchor_like[2] = dict(damping=-(frag2['Z_alpha'] + frag2['M_q']), **{
        k: frag2[k] for k in ('Z_alpha', 'M_q', 'M_alpha')})

    def scale_zq(fc):  # q̄/U0, for Zα, Mq, Zδ
        return fc.qbar / fc.U0

    # 2. coefficients c_D = D U0/q̄ and c_M = −Mα/q̄, q̄-correction from FC 9 / FC 13.
    c_d = {i: a['damping'] / scale_zq(fcs[i]) for i, a in anchor_like.items()}
    c_m = {i: -a['M_alpha'] / fcs[i].qbar for i, a in anchor_like.items()}
    q9, q13 = fcs[9].qbar, fcs[13].qbar
    k_d = _kappa(c_d[9], c_d[13], q9, q13)
    k_m = _kappa(c_m[9], c_m[13], q9, q13)
    ascent = (1, 2, 3, 5, 9)   # Mach knots (FC 13 is folded in through κ)
    knots_d = [(fcs[i].mach, c_d[i] / (1 + k_d * fcs[i].qbar)) for i in ascent]
    knots_m = [(fcs[i].mach, c_m[i] / (1 + k_m * fcs[i].qbar)) for i in ascent]
    # control derivatives: Mδ/q̄ through FC 2 and FC 9, Zδ U0/q̄ through FC 2 and FC 11.
    knots_md = [(fcs[2].mach, -frags[(2, 'M_delta')][0] / fcs[2].qbar),
                (fcs[9].mach, -frags[(9, 'M_delta')][0] / fcs[9].qbar)]
    knots_zd = [(fcs[2].mach, -frags[(2, 'Z_delta')][0] / scale_zq(fcs[2])),
                (fcs[11].mach, -frags[(11, 'Z_delta')][0] / scale_zq(fcs[11]))]

    def model(fc) -> dict[str, float]:
        d = _interp(fc.mach, knots_d) * (1 + k_d * fc.qbar) * scale_zq(fc)
        s = _split(fc.mach)
        return dict(Z_alpha=-s * d, M_q=-(1 - s) * d,
                    M_alpha=-_interp(fc.mach, knots_m) * (1 + k_m * fc.qbar) * fc.qbar,
                    Z_delta=-_interp(fc.mach, knots_zd) * scale_zq(fc),
                    M_delta=-_interp(fc.mach, knots_md) * fc.qbar)

    rows = {}
    for i, fc in fcs.items():
        values = model(fc)
        tags = {k: ('reconstructed', 'tableV-scaling') for k in values}
        if i in anchor:
            for k in ('Z_alpha', 'M_q', 'M_alpha'):
                values[k] = anchor[i][k]
                tags[k] = ('reconstructed', 'tableV-anchor')
        for (j, name), (reading, raw, tag, _) in frags.items():
            if j != i:
                continue
            if (j, name) in _KNOT_FRAGMENTS or (
                    i not in anchor and abs(reading / values[name] - 1) <= FRAGMENT_TOLERANCE):
                values[name] = reading
                tags[name] = (tag, f'Table V fragment {raw!r}')
        rows[i] = DerivativeRow(fc=i, tags=tags, **values)
    return rows


def fragment_check(aircraft: Aircraft | None = None) -> list[dict]:
    """Compare every Table V fragment with the model value computed without it.

    Returns one dict per fragment: fc, derivative, raw, reading, model, ratio
    (reading/model), used (taken into the table), knot (defines the scaling).
    """
    ac = load_jacc() if aircraft is None else aircraft
    rows = reconstruct(ac)
    out = []
    for key, (reading, raw, _, note) in sorted(FRAGMENTS.items()):
        i, name = key
        knot = key in _KNOT_FRAGMENTS
        others = {k: v for k, v in FRAGMENTS.items() if k != key}
        model = reading if knot else getattr(reconstruct(ac, others)[i], name)
        out.append(dict(fc=i, derivative=name, raw=raw, reading=reading, model=model,
                        ratio=reading / model, used=rows[i].tags[name][0] != 'reconstructed',
                        knot=knot, note=note))
    return out


def report(aircraft: Aircraft | None = None, yaml: bool = False) -> str:
    """Plain text: the reconstructed Table V with ωsp, ζsp, and the fragment check; with
    ``yaml`` also the rows in the ``data/jacc.yaml`` form (value, tag, note)."""
    ac = load_jacc() if aircraft is None else aircraft
    rows = reconstruct(ac)
    lines = ['FC   Mach   qbar    Z_alpha     M_alpha      M_q       Z_delta     M_delta'
             '    omega_sp zeta_sp']
    for i, r in rows.items():
        fc = ac[i].with_derivatives(Z_alpha=r.Z_alpha, M_alpha=r.M_alpha, M_q=r.M_q,
                                    Z_delta=r.Z_delta, M_delta=r.M_delta)
        lines.append(f'{i:2d} {fc.mach:6.2f} {fc.qbar:6.0f} {r.Z_alpha:10.5f} '
                     f'{r.M_alpha:11.5f} {r.M_q:10.5f} {r.Z_delta:10.5f} {r.M_delta:11.5f} '
                     f'{fc.omega_sp:8.4f} {fc.zeta_sp:7.4f}')
    lines.append('\nfragment check (ratio = reading / scaled model):')
    for f in fragment_check(ac):
        state = 'knot' if f['knot'] else ('used' if f['used'] else 'not used')
        lines.append(f"FC{f['fc']:>2} {f['derivative']:8s} {f['raw']!r:12s} reading "
                     f"{f['reading']:9.4f} model {f['model']:9.4f} ratio {f['ratio']:6.3f}  "
                     f'{state}')
    if yaml:
        lines.append('')
        for i, r in rows.items():
            lines.append(f'  # FC {i}')
            for name in ('Z_alpha', 'M_alpha', 'M_q', 'Z_delta', 'M_delta'):
                tag, note = r.tags[name]
                note = note if note.replace('-', '').isalnum() else json.dumps(note)
                lines.append(f'      {name}: {{value: {getattr(r, name):.10g}, tag: {tag}, '
                             f'note: {note}}}')
    return '\n'.join(lines)
