#!/usr/bin/env bash
# The pure commands in a plain Python venv, no ROS 2: install the airdrop core, Paper Pilot and
# the agas CLI with pip (versions pinned by requirements.lock), check that rclpy is absent, and
# run `agas montecarlo` and `agas sas` (as `python -m agas_tools.cli`, the console script
# lands in lib/agas_tools, where ros2 run looks). Usage: bench/pure_install.sh [VENV_DIR]
# (default: a new temporary directory, removed afterwards). `make pure-check` runs it.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
py="$("$root/ros_ws/scripts/find_python312.sh")"
venv="${1:-}"
if [ -z "$venv" ]; then
  tmp="$(mktemp -d)"; venv="$tmp/venv"; trap 'rm -rf "$tmp"' EXIT
fi
"$py" -m venv "$venv"
pip=("$venv/bin/python" -m pip install --quiet --disable-pip-version-check)
# The pure stack only (no ros-jazzy-*), at the lock's versions.
"${pip[@]}" -c "$root/requirements.lock" setuptools numpy scipy pydantic pyyaml matplotlib \
  filterpy pymap3d tqdm numba
# Each package from a copy (setuptools builds in the source folder: keep the tree clean).
src="$(mktemp -d)"
for pkg in agas_sim agas_guidance sas_optimizer ros_ws/src/agas_tools; do
  cp -rL "$root/$pkg" "$src/"
  "${pip[@]}" --no-deps --no-build-isolation "$src/$(basename "$pkg")"
done
rm -rf "$src"
cd "$venv"                                   # not the source tree: the installed packages
if "$venv/bin/python" -c 'import rclpy' 2>/dev/null; then
  echo "pure_install: rclpy is importable in $venv; not a plain venv" >&2; exit 1
fi
agas=("$venv/bin/python" -m agas_tools.cli)
start=$(date +%s.%N)
"${agas[@]}" montecarlo --runs 60 --json > montecarlo.json
"${agas[@]}" sas evaluate --fc 1 --gains 0.3 0.05 0.0 --json > sas.json
"$venv/bin/python" - <<'PY'
import json
mc, sas = json.load(open('montecarlo.json')), json.load(open('sas.json'))
print(f"pure venv: agas montecarlo 60 drops: CEP {mc['cep_m']:.1f} m, {mc['drops_per_s']} drops/s; "
      f"agas sas evaluate fc 1: PR {sas['rating']:.3f}")
PY
echo "pure venv: $(du -sh "$venv" | cut -f1), commands took $(echo "$(date +%s.%N) - $start" | bc) s"
