"""Launch files: every one parses (the ros2 launch YAML subset of agas_tools.launch_file),
bad files fail with one line, respawn and on_exit behave as in launch, and a drop flies from
drop.launch.yaml to touchdown with ``agas launch`` alone."""
from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

from agas_tools.launch_file import (LaunchFileError, NodeAction, load_launch, parse_assignments,
                                    ros_arguments)

ROOT = Path(__file__).resolve().parents[2]
LAUNCH_FILES = sorted((ROOT / 'ros_ws' / 'src').glob('*/launch/*.launch.yaml'))
DROP_LAUNCH = ROOT / 'ros_ws' / 'src' / 'agas_bringup' / 'launch' / 'drop.launch.yaml'
DROP_NODES = ['dynamics_node', 'pma_node', 'gps_node', 'compass_node', 'guidance_node',
              'viz_node']


def share(pkg: str) -> str:
    """The source tree as the share directories (config files sit at the same place)."""
    path = ROOT / 'ros_ws' / 'src' / pkg
    assert path.is_dir(), pkg
    return str(path)


def write(tmp_path, text: str) -> Path:
    path = tmp_path / 'x.launch.yaml'
    path.write_text(text)
    return path


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_every_launch_file_parses_and_names_existing_files(path):
    launch = load_launch(path, share_dir=share)
    assert launch.nodes
    for node in launch.nodes:
        for entry in node.params:
            assert isinstance(entry, dict) or entry.is_file(), (node.label, entry)


def test_drop_launch_is_the_five_nodes_and_the_scene_ending_at_touchdown():
    assert DROP_LAUNCH in LAUNCH_FILES
    launch = load_launch(DROP_LAUNCH, share_dir=share)
    assert [n.label for n in launch.nodes] == DROP_NODES
    dyn = launch.nodes[0]
    assert dyn.on_exit_shutdown and not any(n.on_exit_shutdown for n in launch.nodes[1:])
    assert dyn.params[-1] == {'use_sim_time': True, 'autostart': False,
                              'start_when_subscribed': True, 'exit_at_touchdown': True}
    for node in launch.nodes:      # package defaults, then the drop's parameters, then ours
        assert node.params[0].name == f'{node.executable}.yaml'
        assert node.params[1].name == 'default_drop.params.yaml'
    off = load_launch(DROP_LAUNCH, {'use_sim_time': 'false', 'exit_at_touchdown': 'false'},
                      share_dir=share)
    assert off.nodes[0].params[-1]['use_sim_time'] is False
    assert off.nodes[0].params[-1]['exit_at_touchdown'] is False


def test_the_default_drop_parameters_are_the_default_scenarios(tmp_path):
    """The shipped drop_params file is what agas drop gives the launch file for the default
    scenario: one description of the drop, not two."""
    from agas_guidance.batch_engine import plan_scenarios
    from agas_guidance.scenario import load_scenario
    from agas_tools.commands.drop import default_scenario
    from agas_tools.drop_launcher import node_parameters, write_drop_params
    scenario = load_scenario(default_scenario())
    carp = plan_scenarios([scenario]).carp_enu_m[0]
    made = write_drop_params(node_parameters(scenario, carp, tmp_path), tmp_path / 'd.yaml')
    shipped = ROOT / 'ros_ws' / 'src' / 'agas_bringup' / 'config' / 'default_drop.params.yaml'
    assert yaml.safe_load(shipped.read_text()) == yaml.safe_load(made.read_text()), \
        'regenerate: agas drop --write-params ros_ws/src/agas_bringup/config/' \
        'default_drop.params.yaml'
    assert not list(tmp_path.glob('wind_*'))      # shipped winds go by name: portable


def test_ros_arguments_keep_the_order_of_the_parameter_entries(tmp_path):
    node = NodeAction('agas_sim', 'pma_node', name='pma', namespace='/a',
                      params=(Path('/x.yaml'), {'p': 1, 'q': 'two'}),
                      remaps=(('/pma/state', '/s'),))
    args = ros_arguments(node, tmp_path)
    assert args[:5] == ['--ros-args', '-r', '__node:=pma', '-r', '__ns:=/a']
    assert args[5:8] == ['--params-file', '/x.yaml', '--params-file']
    assert yaml.safe_load(Path(args[8]).read_text()) == {'/**': {'ros__parameters':
                                                                 {'p': 1, 'q': 'two'}}}
    assert args[9:] == ['-r', '/pma/state:=/s']


def test_substitutions_lets_and_respawn(tmp_path):
    path = write(tmp_path, """
launch:
- arg: {name: rate, default: '2.5'}
- let: {name: twice, value: $(var rate)$(var rate)}
- node:
    pkg: agas_sim
    exec: pma_node
    respawn: 'true'
    respawn_delay: 0.5
    param:
    - {name: publish_rate_hz, value: $(var rate)}
    - {name: home, value: $(env AGAS_TEST_HOME /nowhere)}
    - {name: label, value: $(var twice)}
""")
    launch = load_launch(path, {'rate': '4.0'}, share_dir=share, environ={})
    node, = launch.nodes
    assert node.respawn and node.respawn_delay_s == 0.5 and node.label == 'pma_node'
    assert node.params == ({'publish_rate_hz': 4.0, 'home': '/nowhere', 'label': '4.04.0'},)
    assert parse_assignments(['a:=1', 'b:=x:=y']) == {'a': '1', 'b': 'x:=y'}


@pytest.mark.parametrize('text, message', [
    ('launch:\n- include: {file: x}\n', "unsupported tag 'include'; supported: arg, let, node"),
    ('launch:\n- node: {pkg: a, exec: b, args: x}\n', "unsupported attribute 'args'"),
    ('launch:\n- node: {pkg: a}\n', "node needs the attribute 'exec'"),
    ('launch:\n- node: {pkg: $(command ls), exec: b}\n',
     "unsupported substitution '$(command ls)'"),
    ('launch:\n- node: {pkg: $(var nope), exec: b}\n', '$(var nope) is not defined'),
    ('launch:\n- arg: {name: need}\n', "launch argument 'need' is required"),
    ('launch:\n- node: {pkg: a, exec: b, on_exit: restart}\n', "on_exit = 'restart'"),
    ('launch:\n- node: {pkg: a, exec: b, respawn: maybe}\n', "respawn = 'maybe'"),
    ('launch:\n- node: {pkg: a, exec: b, respawn_delay: -1}\n', 'respawn_delay = -1'),
    ('launch:\n- node: {pkg: a, exec: b, output: tty}\n', "output = 'tty'"),
    ('nodes: []\n', "one mapping 'launch:'"),
])
def test_bad_launch_files_fail_with_one_line(tmp_path, text, message):
    with pytest.raises(LaunchFileError) as err:
        load_launch(write(tmp_path, text), share_dir=share)
    assert message in str(err.value) and '\n' not in str(err.value)


def test_an_unknown_launch_argument_is_refused(tmp_path):
    with pytest.raises(LaunchFileError, match='unknown launch argument.*declared: drop_params'):
        load_launch(DROP_LAUNCH, {'seed': '3'}, share_dir=share)


@pytest.mark.ros
def test_a_respawned_node_is_restarted_until_the_launch_stops(tmp_path):
    """A node marked respawn that exits is started again after respawn_delay (as launch does);
    stopping ends the restarts."""
    pytest.importorskip('rclpy')
    from agas_tools.graph import NodeGraph
    graph = NodeGraph(tmp_path)
    node = graph.launch(NodeAction('agas_sim', 'pma_node', params=({'publish_rate_hz': -1.0},),
                                   respawn=True, respawn_delay_s=0.2))
    deadline = time.monotonic() + 30.0
    while len(node.exits) < 2 and time.monotonic() < deadline:
        assert graph.poll() == []                 # a respawning node is never "dead"
        time.sleep(0.05)
    codes = graph.stop()
    assert node.exits[:2] == [2, 2]               # refused its parameter, twice
    assert 'publish_rate_hz' in node.log_path.read_text()
    assert codes['pma_node'] in (0, 2)


@pytest.mark.ros
def test_agas_launch_flies_the_drop_to_touchdown_and_returns_0(agas, tmp_path):
    from agas_guidance.scenario import load_scenario
    from agas_tools.commands.drop import default_scenario
    from agas_tools.drop_launcher import fly_core
    proc = agas('launch', 'agas_bringup', 'drop.launch.yaml', '--log-dir', str(tmp_path),
                timeout=240.0)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout + proc.stderr
    assert 'drop graph connected: starting' in out
    assert 'dynamics_node ended the launch (on_exit: shutdown)' in out
    core = fly_core(load_scenario(default_scenario()))
    x, y = core.impact_enu_m[:2]
    assert f'touchdown at ({x:.1f}, {y:.1f}) m after {core.flight_time_s:.1f} s' in out
    for name in DROP_NODES[1:]:
        assert (tmp_path / f'{name}.log').exists()


def test_agas_launch_bad_input_exits_2(agas, tmp_path):
    proc = agas('launch', 'agas_bringup', 'drop.launch.yaml', 'seed:=3')
    assert proc.returncode == 2 and 'unknown launch argument(s) seed' in proc.stderr
    proc = agas('launch', 'agas_bringup', 'nope.launch.yaml')
    assert proc.returncode == 2 and 'launch files: drop.launch.yaml' in proc.stderr
    shown = agas('launch', 'agas_bringup', 'drop.launch.yaml', '--show-args')
    assert shown.returncode == 0 and "'drop_params'" in shown.stdout
