"""``agas sas``: Paper Pilot SAS design, evaluation of fixed gains, rating calibration,
and the reports of the docs (tables and figures).

Runs the :mod:`sas_optimizer` engine in this process (several flight conditions in worker
processes), with the same request validation and results as the ``sas_design_node``
service (:mod:`sas_optimizer.service`).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

from ..cli import EXIT_FAILED, EXIT_OK, CliError, print_json

#: Thesis result table of each model order: (table, reference key of PR, of 3σ(δ̇e)).
THESIS_TABLES = {9: ('VI', 'table_vi_rating', 'table_vi_rate_3sigma'),
                 13: ('VII', 'table_vii_rating', 'table_vii_rate_3sigma'),
                 14: ('IX', 'table_ix_rating', 'table_ix_rate_3sigma')}
#: Flight conditions of the thesis's analog simulation (App. C): the n_z step figure of --all.
SIMULATED_FCS = (1, 3, 5, 9, 13)
#: CLI option of each request field (for error messages).
OPTIONS = {'fc': '--fc', 'order': '--order', 'prefilter_omega_rad_s': '--omega-p',
           'rating_w_q': '--w-q', 'rating_w_nz': '--w-nz', 'n_starts': '--starts',
           'seed': '--seed', 'hold': '--hold', 'kq': '--gains/--hold', 'kn': '--gains/--hold',
           'kdelta': '--gains/--hold', 'aircraft': '--aircraft'}
#: Request field of each gain name of --hold.
GAIN_FIELDS = {'Kq': 'kq', 'Kn': 'kn', 'Kdelta': 'kdelta'}


class _Parser(argparse.ArgumentParser):
    """The parser of the ``agas sas`` actions: a negative number is a value, exponent or not.

    argparse reads an argument that starts with '-' as an option unless it matches its
    negative-number pattern, which has no exponent before Python 3.14 (python/cpython#124693):
    ``--gains -0.1 -6.4e-06 -1e-3`` would fail with "expected 3 arguments".  No option of these
    parsers looks like a number, so whatever ``float()`` reads is a value.
    """

    def _parse_optional(self, arg_string):
        if arg_string[:1] == '-' and _is_number(arg_string):
            return None     # a positional (or an option's value), not an option
        return super()._parse_optional(arg_string)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def add_parser(sub) -> None:
    p = sub.add_parser('sas', help='Paper Pilot SAS design, evaluation and calibration',
                       description=__doc__.splitlines()[0])
    actions = p.add_subparsers(dest='sas_command', required=True, metavar='ACTION',
                               parser_class=_Parser)

    d = actions.add_parser('design', help='optimal SAS gains (thesis Table VI)',
                           description='Optimal SAS gains Kq, Kn, Kdelta with the pilot-optimal '
                                       'rating for flight conditions of the JACC aircraft '
                                       '(or of --aircraft FILE); table like thesis Table VI.')
    which = d.add_mutually_exclusive_group()
    which.add_argument('--fc', type=_fc_id, nargs='+', metavar='N',
                       help='flight condition id(s) (JACC: 1-16)')
    which.add_argument('--all', action='store_true',
                       help='every flight condition (JACC: the 15 of thesis Table VI)')
    _common(d)
    d.add_argument('--hold', nargs='+', metavar='GAIN=VALUE', default=[],
                   help='hold gains during the search, e.g. Kn=0 (the scheduling variant)')
    d.add_argument('--starts', type=int, default=0, metavar='N',
                   help='SAS search starts: the local start and the global confirmation starts '
                        '(default 3; 1: no confirmation)')
    d.add_argument('--seed', type=int, default=0,
                   help='seed of the random confirmation starts beyond the fixed ones')
    d.add_argument('--workers', type=int, default=2, metavar='N',
                   help='processes for several flight conditions (default 2)')
    d.add_argument('--out', metavar='DIR',
                   help='write sas_design.json and the PNG plots to DIR')
    d.set_defaults(func=run_design)

    e = actions.add_parser('evaluate', help='pilot-optimal rating of fixed SAS gains',
                           description='Rating and statistics of given SAS gains (the pilot '
                                       're-optimised), one JSON object with --json.')
    e.add_argument('--fc', type=_fc_id, required=True, metavar='N', help='flight condition id')
    e.add_argument('--gains', type=float, nargs=3, required=True, metavar=('KQ', 'KN', 'KD'),
                   help='Kq (s), Kn (rad/g), Kdelta')
    _common(e)
    e.set_defaults(func=run_evaluate)

    c = actions.add_parser('calibrate', help='re-run the thesis Table II calibration',
                           description='Fit the rating weights W1, W2 and the F-8 1/Ttheta2 '
                                       'to thesis Table II column b (sas_optimizer.calibration).')
    mode = c.add_mutually_exclusive_group()
    mode.add_argument('--quick', action='store_true',
                      help='evaluate the constants in use instead of refitting')
    mode.add_argument('--uncertainty', action='store_true',
                      help='profile the fit over W2 and b, the family within RMS + 0.05, '
                           'leave-one-out and the JACC ratings of the family (~3 min)')
    c.add_argument('--workers', type=int, default=2, metavar='N',
                   help='processes for --uncertainty (default 2)')
    c.add_argument('--json', action='store_true', help='print the result as JSON')
    c.add_argument('--figures', metavar='DIR', help='write the calibration figures to DIR')
    c.set_defaults(func=run_calibrate)

    r = actions.add_parser('report', help='the tables and figures of docs/paper_pilot.md',
                           description='Design all Table VI conditions (also with Kn = 0) and '
                                       'print the Markdown tables of docs/paper_pilot.md: '
                                       'Table V reconstruction, Table VI side by side, Tables '
                                       'VII and IX (sas_optimizer.report).')
    _docs_options(r)
    r.set_defaults(func=run_report)

    s = actions.add_parser('studies', help='the studies and figures of docs/sas_service.md',
                           description='Gust and step checks, the thesis future work 1-3 and '
                                       'the Table IX readings as Markdown tables '
                                       '(sas_optimizer.studies).')
    _docs_options(s)
    s.set_defaults(func=run_studies)

    t = actions.add_parser('reconstruction', help='the reconstructed thesis Table V',
                           description='The reconstructed JACC stability derivatives with '
                                       'the fragment check (sas_optimizer.reconstruction).')
    t.add_argument('--yaml', action='store_true',
                   help='also print the rows in the data/jacc.yaml form')
    t.set_defaults(func=run_reconstruction)


def _docs_options(p: argparse.ArgumentParser) -> None:
    p.add_argument('--figures', metavar='DIR', help='write the PNG figures to DIR')
    p.add_argument('--workers', type=int, default=2, metavar='N',
                   help='processes for the designs (default 2)')
    p.add_argument('--json', action='store_true', help='print the results as JSON')


def _fc_id(text: str) -> int | str:
    """A flight-condition id: an integer (JACC Table IV) or a name (e.g. F-8 'PA')."""
    value = int(text) if text.lstrip('-').isdigit() else text
    if value == 0:   # the service's custom condition: not taken on the command line
        raise argparse.ArgumentTypeError('0 is not a flight condition (custom derivatives: '
                                         'put them in an --aircraft FILE)')
    return value


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument('--aircraft', metavar='FILE', help='aircraft YAML (default: the JACC '
                   'aircraft); without --fc/--all, design every condition of the file')
    p.add_argument('--order', type=int, choices=(9, 13, 14), default=9,
                   help='model order: 9 rigid, 13 bending modes, 14 with pre-filter')
    p.add_argument('--omega-p', type=float, default=0.0, metavar='RAD_S',
                   help='pre-filter break frequency for order 14 (default 5 rad/s)')
    p.add_argument('--w-q', type=float, default=0.0, metavar='S2',
                   help='pitch-rate weight W_q of the rating, s^2 (thesis future work 1)')
    p.add_argument('--w-nz', type=float, default=0.0, metavar='RAD2_G2',
                   help='n_z weight W_nz of the rating, rad^2/g^2 (thesis future work 1)')
    p.add_argument('--optimize-ti', action='store_true',
                   help='optimise the pilot lag TI with Kp and TL (thesis future work 2)')
    p.add_argument('--json', action='store_true', help='print JSON')


def _fields(args: argparse.Namespace, fc) -> dict:
    return {'fc': fc, 'order': args.order, 'prefilter_omega_rad_s': args.omega_p,
            'rating_w_q': args.w_q, 'rating_w_nz': args.w_nz,
            'optimize_ti': args.optimize_ti}


def _request(fields: dict, aircraft: str, evaluate: bool):
    from sas_optimizer import service
    try:
        return service.parse_request(fields, evaluate=evaluate, aircraft=aircraft)
    except service.RequestError as exc:
        raise CliError(str(exc.renamed(OPTIONS.get(exc.field, exc.field)))) from None


def _bad(option: str, value, rule: str) -> CliError:
    """A usage error in the format of the engine's: ``<option> = <value>: <rule>``."""
    from sas_optimizer import SchemaError
    return CliError(str(SchemaError(option, rule, value=value)))


def _hold(items: list[str]) -> dict:
    """--hold GAIN=VALUE ... as request fields (``hold`` and the gain values)."""
    names, values = [], {}
    for item in items:
        name, sep, text = item.partition('=')
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not sep or not math.isfinite(value):
            raise _bad('--hold', item, 'expected GAIN=VALUE with a finite value')
        if name not in GAIN_FIELDS:
            raise _bad('--hold', item, f"unknown gain {name!r}; allowed {', '.join(GAIN_FIELDS)}")
        names.append(name)
        values[GAIN_FIELDS[name]] = value
    return {'hold': names, **values}


def _fc_ids(args: argparse.Namespace, aircraft) -> list:
    from sas_optimizer import TABLE_VI_FLIGHT_CONDITIONS
    if args.fc:
        return list(args.fc)
    if args.all and args.aircraft is None:
        return list(TABLE_VI_FLIGHT_CONDITIONS)
    if args.all or args.aircraft is not None:
        return list(aircraft.ids)
    raise CliError('give --fc N, --all or --aircraft FILE')


def _aircraft(args: argparse.Namespace):
    from sas_optimizer import service
    source = args.aircraft or 'jacc'
    if args.aircraft is not None and not os.path.exists(args.aircraft):
        raise _bad('--aircraft', args.aircraft, 'no such file')
    try:
        return source, service.get_aircraft(source)
    except service.RequestError as exc:
        raise CliError(str(exc.renamed('--aircraft'))) from None


def run_design(args: argparse.Namespace) -> int:
    source, ac = _aircraft(args)
    held = _hold(args.hold)
    workers = _workers(args)
    requests = []
    for fc in _fc_ids(args, ac):
        fields = _fields(args, fc)
        fields.update(held, n_starts=args.starts, seed=args.seed)
        requests.append(_request(fields, source, evaluate=False))
    results = _run(requests, workers)
    rows = [_row(r, ac) for r in results]
    if args.out:
        _write_out(args.out, rows, results, requests, ac)
    if args.json:
        print_json(rows)
    else:
        sys.stdout.write(_table(rows, ac, args.order) + '\n')
    return EXIT_OK if all(r['success'] for r in rows) else EXIT_FAILED


def run_evaluate(args: argparse.Namespace) -> int:
    from sas_optimizer import service
    source, _ = _aircraft(args)
    fields = _fields(args, args.fc)
    fields.update(kq=args.gains[0], kn=args.gains[1], kdelta=args.gains[2])
    ac = service.get_aircraft(source)
    row = _row(service.run_request(_request(fields, source, evaluate=True)), ac)
    if args.json:
        print_json(row)
    else:
        sys.stdout.write(_table([row], ac, args.order) + '\n')
        if not row['success']:
            sys.stdout.write(f"FC {row['fc']}: {row['message']}\n")
    return EXIT_OK if row['success'] else EXIT_FAILED


def run_calibrate(args: argparse.Namespace) -> int:
    from sas_optimizer import calibration
    if args.uncertainty:
        u = calibration.uncertainty(_workers(args))
        if args.json:
            print_json(u.to_dict())
        else:
            sys.stdout.write(calibration.uncertainty_report(u) + '\n')
        if args.figures:
            _wrote(calibration.uncertainty_figures(u, args.figures))
        return EXIT_OK
    result = calibration.predict_table_ii() if args.quick else calibration.calibrate()
    rms, rates = calibration.calibrate_command_rms()
    if args.json:
        print_json({**result.to_dict(), 'command_rms': rms, 'command_rms_anchor_rates': rates})
    else:
        sys.stdout.write(calibration.report(result, (rms, rates)) + '\n')
    if args.figures:
        _wrote(calibration.figures(result, args.figures))
    return EXIT_OK if result.success else EXIT_FAILED


def run_report(args: argparse.Namespace) -> int:
    from sas_optimizer import report
    return _print_report(report.jacc_report(_workers(args), args.figures), args.json)


def run_studies(args: argparse.Namespace) -> int:
    from sas_optimizer import studies
    return _print_report(studies.study_report(_workers(args), args.figures), args.json)


def run_reconstruction(args: argparse.Namespace) -> int:
    from sas_optimizer import reconstruction
    sys.stdout.write(reconstruction.report(yaml=args.yaml) + '\n')
    return EXIT_OK


def _workers(args: argparse.Namespace) -> int:
    if args.workers < 1:
        raise _bad('--workers', args.workers, 'must be >= 1')
    return args.workers


def _print_report(rep, as_json: bool) -> int:
    if as_json:
        print_json(rep.data)
    else:
        sys.stdout.write(rep.markdown + '\n')
    _wrote(rep.figures)
    return EXIT_OK if rep.success else EXIT_FAILED


def _wrote(paths: list[str]) -> None:
    for path in paths:
        sys.stderr.write(f'wrote {path}\n')


def _run(requests: list, workers: int) -> list[dict]:
    from sas_optimizer import service
    from sas_optimizer.schedule import parallel_map
    return parallel_map(service.run_request, requests, workers)


def _row(result: dict, ac) -> dict:
    """A result with the flight condition's q̄, the gust rms and the thesis values."""
    row = dict(result)
    if row['fc'] != 'custom':
        row['qbar'] = ac[row['fc']].qbar
        row['thesis'] = dict(ac[row['fc']].reference)
    return row


def _table(rows: list[dict], ac, order: int) -> str:
    name, pr_key, rate_key = THESIS_TABLES[order]

    def f(v, spec, width):
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        return (format(v, spec) if ok else '-').rjust(width)

    head = (f"{'FC':>4} {'qbar':>6} | {'Kq (s)':>7} {'VI':>6} | {'Kn (rad/g)':>10} {'VI':>7} | "
            f"{'Kdelta':>6} {'VI':>6} | {'3s rate':>7} {name:>6} | {'PR':>6} {name:>6} | "
            f"{'PR off':>6} {'Kp':>7} {'TL (s)':>6} {'TI (s)':>6} bounds")
    lines = [f'Paper Pilot SAS, order {order}; thesis columns: gains of Table VI, rate and '
             f'PR of Table {name} (3s rate = 3 sigma of the elevator rate, rad/s; bounds: '
             f'active bounds, see docs/sas_service.md)', head, '-' * len(head)]
    for r in rows:
        t = r.get('thesis', {})
        lines.append(
            f"{str(r['fc']):>4} {f(r.get('qbar'), '.0f', 6)} | {f(r['Kq'], '.3f', 7)} "
            f"{f(t.get('table_vi_Kq'), '.2f', 6)} | {f(r['Kn'], '.4f', 10)} "
            f"{f(t.get('table_vi_Kn'), '.4f', 7)} | {f(r['Kdelta'], '.2f', 6)} "
            f"{f(t.get('table_vi_Kdelta'), '.2f', 6)} | {f(r['rate_3sigma'], '.3f', 7)} "
            f"{f(t.get(rate_key), '.3f', 6)} | {f(r['rating'], '.3f', 6)} "
            f"{f(t.get(pr_key), '.3f', 6)} | {f(r.get('rating_sas_off'), '.3f', 6)} "
            f"{f(r['Kp'], '.3f', 7)} {f(r['TL'], '.3f', 6)} {f(r['TI'], '.3f', 6)} "
            f"{','.join(r.get('bound_active') or ()) or '-'}"
            + ('' if r['success'] else f"  FAILED: {r['message']}"))
    return '\n'.join(lines)


def _write_out(directory: str, rows: list[dict], results: list[dict], requests: list,
               ac) -> None:
    from sas_optimizer import (RatingWeights, SASGains, SASResult, jacc_problem, plots,
                               responses, with_lag)

    os.makedirs(directory, exist_ok=True)
    designs, problems = [], {}
    for req, res in zip(requests, results, strict=True):
        if not res['success'] or req.fc == 'custom':
            continue
        kw = dict(aircraft=ac, omega_p=req.omega_p)
        problems[req.fc] = {o: jacc_problem(req.fc, order=o, **kw) for o in (13, 14)}
        problems[req.fc]['own'] = with_lag(jacc_problem(
            req.fc, order=req.order, weights=RatingWeights(W_q=req.W_q, W_nz=req.W_nz),
            **kw), res['TI'])
        designs.append(SASResult(True, res['message'], fc=req.fc, order=req.order,
                                 **{k: res[k] for k in ('Kq', 'Kn', 'Kdelta', 'Kp', 'TL',
                                                        'TI', 'rating')}))
    for row, res in zip(rows, results, strict=True):
        if row['fc'] in problems:
            gains = SASGains(res['Kq'], res['Kn'], res['Kdelta'])
            row['gust'] = responses.gust_response(problems[row['fc']][13], gains).to_dict()
            row['nz_step'] = {
                'without_prefilter': responses.nz_step_response(
                    problems[row['fc']][13], gains).to_dict(),
                'with_prefilter': responses.nz_step_response(
                    problems[row['fc']][14], gains).to_dict()}
    path = os.path.join(directory, 'sas_design.json')
    with open(path, 'w', encoding='utf-8') as f:
        json.dump(rows, f, indent=2)
    written = [path]
    if designs:
        if len(designs) >= 2:
            written.append(plots.gain_schedule(designs, ac, os.path.join(
                directory, 'sas_gain_schedule.png')))
        first = designs[0]
        if abs(first.Kp) > 0:
            written.append(plots.pr_contour(problems[first.fc]['own'], first, os.path.join(
                directory, f'sas_pr_contour_fc{first.fc}.png')))
        shown = [r for r in designs if r.fc in SIMULATED_FCS] if len(designs) > 6 else designs
        cases = [(f'FC {r.fc}', problems[r.fc][13], problems[r.fc][14], r.gains,
                  plots.thesis_gains(ac, r.fc)) for r in shown[:6]]
        written.append(plots.nz_steps(cases, os.path.join(directory, 'sas_nz_step.png'),
                                      title='n_z step response of the augmented aircraft'))
        with_sas = [responses.gust_response(problems[r.fc][13], r.gains) for r in designs]
        off = [responses.gust_response(problems[r.fc][13], SASGains()) for r in designs]
        written.append(plots.gust_bars(with_sas, off, os.path.join(directory,
                                                                     'sas_gust.png')))
    _wrote(written)
