"""The module map of docs/architecture.md, enforced: what each layer may import.

Read from the sources (every import statement, also those inside functions), so that a change
that makes a pure core import rclpy, a core import a node shell, or Paper Pilot import the
airdrop packages fails here rather than in a review.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
ROS = ('rclpy', 'rosidl_runtime_py', 'rosbags', 'builtin_interfaces', 'agas_interfaces')
AIRDROP = ('agas_sim', 'agas_guidance', 'agas_tools')

#: Layer: (source folder, what it must not import, pure). A pure layer (its nodes/ folder
#: excluded) imports no ROS at all: no rclpy, no message or service package.
LAYERS = {
    'simulator core': ('agas_sim/agas_sim/core',
                       ('agas_common', 'agas_sim.nodes', 'agas_guidance', 'agas_tools',
                        'sas_optimizer'), True),
    'guidance core': ('agas_guidance/agas_guidance',
                      ('agas_common', 'agas_sim.nodes', 'agas_tools', 'sas_optimizer'), True),
    'Paper Pilot core': ('sas_optimizer/sas_optimizer', ('agas_common',) + AIRDROP, True),
    'simulator nodes': ('agas_sim/agas_sim/nodes', ('agas_guidance', 'agas_tools',
                                                     'sas_optimizer'), False),
    'guidance nodes': ('agas_guidance/agas_guidance/nodes', ('agas_tools', 'sas_optimizer'),
                       False),
    'Paper Pilot nodes': ('sas_optimizer/sas_optimizer/nodes', AIRDROP, False),
    'shared plumbing': ('ros_ws/src/agas_common/agas_common', AIRDROP + ('sas_optimizer',),
                        False),
}


def imports(path: Path) -> set[str]:
    """Absolute module names a file imports (relative imports resolved)."""
    parts = path.relative_to(REPO).with_suffix('').parts
    module = list(parts[3:] if parts[0] == 'ros_ws' else parts[1:])
    package = module[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            out.add('.'.join(base + ([node.module] if node.module else [])))
    return out


def forbidden(name: str, rules: tuple[str, ...], pure: bool) -> bool:
    top = name.split('.')[0]
    if pure and (top in ROS or top.endswith(('_msgs', '_srvs'))):
        return True
    return any(name == rule or name.startswith(rule + '.') for rule in rules)


@pytest.mark.parametrize('layer', list(LAYERS))
def test_layers_import_only_what_the_map_allows(layer):
    folder, rules, pure = LAYERS[layer]
    root = REPO / folder
    files = [p for p in root.rglob('*.py')
             if not (pure and 'nodes' in p.relative_to(root).parts)]
    assert files, folder
    bad = {}
    for path in files:
        names = sorted(n for n in imports(path) if forbidden(n, rules, pure))
        if names:
            bad[str(path.relative_to(REPO))] = names
    assert not bad, f'{layer} imports what it must not: {bad}'


def test_relative_imports_resolve_to_the_package():
    gps_sa = REPO / 'agas_sim/agas_sim/core/gps/sa.py'
    assert {'agas_sim.core.schema_tools', 'agas_sim.core.gps.base'} <= imports(gps_sa)


def test_every_pure_core_module_imports_with_ros_unimportable():
    """The static check above, at run time: every module of the pure layers (their nodes/
    excluded) imports in a fresh interpreter where rclpy, the message packages and the ament
    index cannot be imported (tests/noros), so no import through a third party or a package
    ``__init__`` pulls ROS in."""
    import os
    import subprocess
    import sys
    modules = []
    for folder, _, pure in LAYERS.values():
        if not pure:
            continue
        root = REPO / folder
        for path in sorted(root.rglob('*.py')):
            rel = path.relative_to(REPO / Path(folder).parts[0])
            if 'nodes' in rel.parts:
                continue
            parts = rel.with_suffix('').parts
            modules.append('.'.join(parts[:-1] if parts[-1] == '__init__' else parts))
    assert len(modules) > 50
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO / 'tests' / 'noros'), os.environ.get('PYTHONPATH', '')]))
    code = ('import importlib, sys\nfor m in sys.argv[1:]:\n    importlib.import_module(m)\n'
            "assert 'rclpy' not in sys.modules\n")
    proc = subprocess.run([sys.executable, '-c', code, *modules], capture_output=True,
                          text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr.strip().splitlines()[-1]
