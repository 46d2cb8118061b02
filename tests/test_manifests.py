"""Every package.xml declares what its code imports, so that ``rosdep install --from-paths
ros_ws/src`` on a real ROS 2 install gives a working workspace: a ROS package by its name,
a Python library by its rosdep key (``python3-numpy``, ...) or, where rosdep has none, as a
pip-only requirement (``<export><agas_pip_depend>``, docs/ros2_setup.md), and no Python
library is declared that the code does not import."""
from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = sorted(p.parent for p in (REPO / 'ros_ws' / 'src').glob('*/package.xml'))
#: Python import -> rosdep key (rosdep's base python.yaml).
ROSDEP = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
          'matplotlib': 'python3-matplotlib', 'pydantic': 'python3-pydantic',
          'pydantic_core': 'python3-pydantic', 'annotated_types': 'python3-pydantic',
          'lz4': 'python3-lz4'}
#: Python import -> pip requirement, for libraries rosdep has no key for.
PIP_ONLY = {'filterpy': 'filterpy', 'pymap3d': 'pymap3d', 'rosbags': 'rosbags',
            'tqdm': 'tqdm', 'foxglove': 'foxglove-sdk', 'backports': 'backports.zstd',
            'dask': 'dask', 'distributed': 'distributed', 'pyarrow': 'pyarrow',
            'numba': 'numba'}
#: Imports that need no declaration: the zstd module of Python >= 3.14 (backports.zstd
#: before it).
NOT_DEPENDENCIES = {'compression'}


def imported(package: Path) -> dict[str, str]:
    """Top-level modules the package's code imports (not its setup.py, not itself, not the
    standard library) -> a file that imports it."""
    own = ET.parse(package / 'package.xml').getroot().findtext('name')
    out = {}
    for path in sorted(package.rglob('*.py')):
        if path.name == 'setup.py' or 'test' in path.relative_to(package).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module] if isinstance(node, ast.ImportFrom) and not node.level
                     else [])
            for name in names:
                top = name.split('.')[0]
                if top != own and top not in sys.stdlib_module_names \
                        and top not in NOT_DEPENDENCIES:
                    out.setdefault(top, str(path.relative_to(REPO)))
    return out


def declared(package: Path) -> tuple[set[str], set[str]]:
    """(rosdep keys of exec_depend / depend, pip-only requirements) of the manifest."""
    root = ET.parse(package / 'package.xml').getroot()
    keys = {e.text.strip() for tag in ('exec_depend', 'depend') for e in root.iter(tag)}
    pip = {e.text.strip() for e in root.iter('agas_pip_depend')}
    return keys, pip


@pytest.mark.parametrize('package', PACKAGES, ids=lambda p: p.name)
def test_the_manifest_declares_every_import(package):
    keys, pip = declared(package)
    missing = {}
    for module, where in imported(package).items():
        if module in PIP_ONLY:
            ok = PIP_ONLY[module] in pip
        else:
            ok = ROSDEP.get(module, module) in keys
        if not ok:
            missing[module] = where
    assert not missing, f'{package.name}/package.xml lacks (import: file) {missing}'


@pytest.mark.parametrize('package', PACKAGES, ids=lambda p: p.name)
def test_the_manifest_declares_no_python_library_it_does_not_import(package):
    keys, pip = declared(package)
    used = imported(package)
    rosdep_used = {ROSDEP[m] for m in used if m in ROSDEP}
    pip_used = {PIP_ONLY[m] for m in used if m in PIP_ONLY}
    assert {k for k in keys if k.startswith('python3-')} <= rosdep_used
    assert pip <= pip_used


def test_every_package_is_checked():
    assert {p.name for p in PACKAGES} == {'agas_bringup', 'agas_common', 'agas_guidance',
                                          'agas_interfaces', 'agas_sim', 'agas_tools',
                                          'sas_optimizer'}
