"""Each node's config/<node>.yaml loads through --params-file and sets exactly its parameters."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

pytest.importorskip('rclpy')
from ament_index_python.packages import get_package_share_directory  # noqa: E402

pytestmark = pytest.mark.ros


def node_classes():
    from agas_guidance.nodes.guidance_node import GuidanceNode
    from agas_guidance.nodes.viz_node import VizNode
    from agas_sim.nodes.compass_node import CompassNode
    from agas_sim.nodes.dynamics_node import DynamicsNode
    from agas_sim.nodes.gps_node import GpsNode
    from agas_sim.nodes.pma_node import PmaNode
    from sas_optimizer.nodes.sas_design_node import SasDesignNode
    return {('agas_sim', 'dynamics_node'): DynamicsNode, ('agas_sim', 'pma_node'): PmaNode,
            ('agas_sim', 'gps_node'): GpsNode, ('agas_sim', 'compass_node'): CompassNode,
            ('agas_guidance', 'guidance_node'): GuidanceNode,
            ('agas_guidance', 'viz_node'): VizNode,
            ('sas_optimizer', 'sas_design_node'): SasDesignNode}


def test_every_node_parameter_file_belongs_to_a_node():
    classes = node_classes()
    for package in {p for p, _ in classes}:
        folder = Path(get_package_share_directory(package)) / 'config'
        for f in folder.glob('*.yaml'):
            doc = yaml.safe_load(f.read_text())
            if isinstance(doc, dict) and 'ros__parameters' in doc.get(f.stem, {}):
                assert (package, f.stem) in classes, f'{f} has no node'


@pytest.mark.parametrize('key', list(node_classes()), ids=lambda k: k[1])
def test_config_loads_and_sets_every_parameter(ros_context, key):
    package, name = key
    path = Path(get_package_share_directory(package)) / 'config' / f'{name}.yaml'
    expected = yaml.safe_load(path.read_text())[name]['ros__parameters']
    node = node_classes()[key](context=ros_context, cli_args=['--ros-args', '--params-file',
                                                              str(path)])
    try:
        for pname, value in expected.items():
            got = node.get_parameter(pname).value
            if isinstance(value, list):
                assert list(got) == pytest.approx(value), pname
            else:
                assert got == pytest.approx(value) if isinstance(value, float) else got == value
        declared = set(node._parameters) - {'use_sim_time', 'start_type_description_service'}
        assert declared == set(expected) - {'use_sim_time'}
        described = node.describe_parameters(sorted(declared))
        assert all(d.description for d in described)
    finally:
        node.destroy_node()
