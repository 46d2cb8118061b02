"""Cost of the predicted-impact law: its decision time and the wall time of the pip study.

    ros_ws/scripts/with_env.sh python bench/bench_pip.py [--runs 600] [--repeat 2]

Flies the paper study (montecarlo_paper.yaml, its seed) with `bang_bang` and with `pip` in one
process (best of --repeat each) and prints both wall times and their ratio (target: pip <=
3x bang-bang; also the process CPU times, the fairer figure on a loaded machine), the
time of pip's decisions: per call of the law's decision (all the drops
deciding at that epoch, n x K candidates predicted at once) and per drop decision, and the two
studies' wall times with the default settings (every core, as `agas montecarlo` flies them;
its per-study costs, the pool and the sampling, are the same for both laws). The node
graph's real-time factor with pip: bench/bench_drop.py (target >= 50x).
"""
from __future__ import annotations

import argparse
import os
import time

from agas_guidance import montecarlo as mc
from agas_guidance import pip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=600)
    parser.add_argument('--repeat', type=int, default=2)
    args = parser.parse_args()
    base = mc.load_config(mc.default_config_path())
    calls = []
    decide = pip.PipGuidance._decide

    def timed(self, rows, *a):
        t0 = time.process_time()
        out = decide(self, rows, *a)
        calls.append((time.process_time() - t0, rows.size))
        return out

    pip.PipGuidance._decide = timed
    walls, cpus = {}, {}
    for law in ('bang_bang', 'pip'):
        config = mc.config_from_dict(base.to_doc(), runs=args.runs, law=law)
        best = cpu = None
        for _ in range(args.repeat):
            calls.clear()
            c0 = time.process_time()
            r = mc.run_montecarlo(config)
            c = time.process_time() - c0
            best = r.wall_s if best is None else min(best, r.wall_s)
            cpu = c if cpu is None else min(cpu, c)
        walls[law], cpus[law] = best, cpu
        s = mc.summarize(r)
        print(f"{law:9s} {args.runs} drops: {best:6.1f} s wall, {cpu:6.1f} s CPU (best of "
              f"{args.repeat}), CEP {s['cep_m']:.1f} m, inputs {s['mean_inputs']:.1f} / "
              f"{s['max_inputs']}")
    spent = sum(t for t, _ in calls)
    drops = sum(k for _, k in calls)
    print(f'pip / bang_bang: wall {walls["pip"] / walls["bang_bang"]:.2f}x, CPU '
          f'{cpus["pip"] / cpus["bang_bang"]:.2f}x (target <= 3x)')
    print(f'pip decisions: {len(calls)} calls, {drops} drop decisions, {spent:.2f} s CPU '
          f'({100 * spent / cpus["pip"]:.0f} % of the CPU); {1e3 * spent / len(calls):.2f} ms '
          f'a call ({drops / len(calls):.0f} drops x ({len(pip.PipParams().candidates()[1])} + '
          f'1 held) candidates), {1e6 * spent / drops:.0f} us a drop decision')
    pip.PipGuidance._decide = decide
    # the studies as `agas montecarlo` flies them by default: every core, the pool's fork
    # server already up (a first study warms it)
    workers = len(os.sched_getaffinity(0))
    mc.run_montecarlo(mc.config_from_dict(base.to_doc(), runs=20), workers=workers)
    default = {}
    for law in ('bang_bang', 'pip'):
        config = mc.config_from_dict(base.to_doc(), runs=args.runs, law=law)
        default[law] = min(mc.run_montecarlo(config, workers=workers).wall_s
                           for _ in range(args.repeat))
    ratio = default['pip'] / default['bang_bang']
    print(f'default settings ({workers} workers): bang_bang {default["bang_bang"]:.2f} s, pip '
          f'{default["pip"]:.2f} s wall: pip / bang_bang {ratio:.2f}x (target <= 3x)')


if __name__ == '__main__':
    main()
