"""`agas drop` speed: sim/wall ratio of the whole guided drop, node graph and batch engine.

    ros_ws/scripts/with_env.sh python bench/bench_drop.py [--repeat 3]

Runs `agas drop --json` (five node processes and viz_node, lock-stepped) and `agas drop
--engine core --json` on the default scenario, with each guidance law (`--law bang_bang`,
`--law pip`), and prints the `sim_speedup` figures (flight time over the wall time from the
plant's start to touchdown; process start-up is excluded). Target: >= 50x for the graph, with
either law.
"""
from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess


def speedups(engine: str, law: str, repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        proc = subprocess.run([shutil.which('agas'), 'drop', '--json', '--engine', engine,
                               '--law', law],
                              capture_output=True, text=True, timeout=300, check=True)
        out.append(json.loads(proc.stdout)['sim_speedup'])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    for law in ('bang_bang', 'pip'):
        for engine, label in (('graph', 'node graph (6 processes)'),
                              ('core', 'batch engine, 1 drop')):
            runs = speedups(engine, law, args.repeat)
            print(f'agas drop --law {law:9s} {label:26s} {statistics.median(runs):6.1f}x real '
                  f'time (runs: {", ".join(f"{r:.1f}" for r in runs)})')


if __name__ == '__main__':
    main()
