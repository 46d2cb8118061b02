"""The pure commands need no ROS: ``agas montecarlo`` (the batch engine) and ``agas sas``
(Paper Pilot) run with rclpy, the message packages, the ament index, agas_interfaces and
agas_common unimportable (tests/noros/sitecustomize.py), and give the same numbers as with ROS
there. A real install into a plain venv: ``make pure-check`` (bench/pure_install.sh)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

NOROS = Path(__file__).resolve().parent / 'noros'
#: Keys of the JSON outputs that are timings, not results.
TIMINGS = {'compute_time_s', 'drops_per_s', 'wall_s'}


def run(*args: str, blocked: bool) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if blocked:
        env['PYTHONPATH'] = os.pathsep.join([str(NOROS), env.get('PYTHONPATH', '')])
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env,
                          timeout=300)


def agas(*args: str, blocked: bool = True) -> dict:
    if shutil.which('agas') is None:
        pytest.skip('agas is not on PATH (run inside ros_ws/scripts/env.sh)')
    proc = run('-m', 'agas_tools.cli', *args, '--json', blocked=blocked)
    assert proc.returncode == 0, proc.stderr
    return {k: v for k, v in json.loads(proc.stdout).items() if k not in TIMINGS}


def test_the_blocker_makes_ros_unimportable():
    proc = run('-c', 'import rclpy', blocked=True)
    assert proc.returncode == 1 and "No module named 'rclpy' (no ROS here)" in proc.stderr
    proc = run('-c', 'import sensor_msgs.msg', blocked=True)
    assert proc.returncode == 1 and 'no ROS here' in proc.stderr


def test_montecarlo_runs_without_ros_and_equals_the_run_with_it():
    plain = agas('montecarlo', '--runs', '30', '--seed', '7')
    assert plain['runs'] == 30
    with_ros = agas('montecarlo', '--runs', '30', '--seed', '7', blocked=False)
    assert plain == with_ros


def test_sas_evaluate_runs_without_ros():
    out = agas('sas', 'evaluate', '--fc', '1', '--gains', '0.3', '0.05', '0.0')
    assert out['success'] and out['fc'] == 1
    assert out == agas('sas', 'evaluate', '--fc', '1', '--gains', '0.3', '0.05', '0.0',
                       blocked=False)
