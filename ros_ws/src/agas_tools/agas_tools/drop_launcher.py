"""The drop launcher behind ``agas drop``: one guided drop through the node graph (separate
processes), all five nodes in one process (tests), or the batch engine.

The launcher resolves the scenario (seed draws, CARP from the forecast plan), writes the
drop's parameters (one file, a section per node: :func:`write_drop_params`), runs the graph's
launch file ``agas_bringup/launch/drop.launch.yaml`` with it (the one description of the
graph: ``ros2 launch`` and ``agas launch`` run the same file), waits until the graph is
connected, starts the lock-stepped plant, and
waits for the touchdown. A monitor node in this process records what the plot and the
summary need. Every process is stopped with SIGINT (SIGKILL after a grace period) whatever
happens. ``--engine core`` flies the same drop in the batch engine instead (no ROS).
"""
from __future__ import annotations

import math
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from agas_guidance.drop_parameters import DYNAMICS, NODES, PMA, drop_parameters
from agas_guidance.batch_engine import check_rates, plan_scenarios, run_drops
from agas_guidance.scenario import Scenario
from agas_sim.core.plant import period_ns
from agas_sim.core.wind import WindProfile, resolve_wind_profile

from .graph import NodeGraph
from .launch_file import load_launch

#: Wall time to wait, after touchdown, for the actuator answer of the last epoch, s.
ANSWER_WAIT_S = 5.0
#: Wall time allowed for the graph to connect, s.
CONNECT_TIMEOUT_S = 30.0
#: Wall time between the last change of a ``wait_for`` node's announcement and the release,
#: s. The announcing node sees its subscription matched, but the publisher's side of the match
#: can lag (DDS participant discovery is not symmetric: up to ~1 s measured); an epoch
#: published in between would be lost to it.
ANNOUNCE_SETTLE_S = 1.5
#: Every topic a drop publishes (besides /rosout and /parameter_events) and its type: what its
#: bag must hold.
DROP_TOPIC_TYPES = {
    '/clock': 'rosgraph_msgs/msg/Clock', '/sim/truth': 'nav_msgs/msg/Odometry',
    '/sim/wind': 'geometry_msgs/msg/Vector3Stamped',
    '/sim/touchdown': 'agas_interfaces/msg/Touchdown',
    '/pma/command': 'agas_interfaces/msg/ActuatorCommand',
    '/pma/state': 'agas_interfaces/msg/ActuatorState', '/gps/fix': 'sensor_msgs/msg/NavSatFix',
    '/gps/vel': 'geometry_msgs/msg/TwistWithCovarianceStamped',
    '/compass/heading': 'sensor_msgs/msg/Imu',
    '/guidance/status': 'agas_interfaces/msg/GuidanceStatus',
    '/guidance/plan': 'nav_msgs/msg/Path', '/viz/scene': 'visualization_msgs/msg/MarkerArray'}
DROP_TOPICS = tuple(DROP_TOPIC_TYPES)
#: Rates of the truth stream and of the actuators' periodic report in a drop, Hz. Every message
#: costs each subscriber process CPU time; these keep the graph well above 50x real time on
#: two cores while the plot and bags still get a smooth track.
TRUTH_RATE_HZ = 2.0
REPORT_RATE_HZ = 1.0
#: Wall time the plant waits for an epoch's answer when dead nodes are respawned (``respawn``),
#: s: long enough for a new process to start, configure and rebuild its state from the graph,
#: so that the drop goes on as if nothing had happened.
RESPAWN_SYNC_TIMEOUT_S = 60.0
#: Nodes ``--kill`` may name: the drop's and the bag recorder.
KILLABLE = ('dynamics_node', 'pma_node', 'gps_node', 'compass_node', 'guidance_node',
            'bag_recorder')
#: Wall time for a lifecycle transition of every drop node, s, and between re-sent requests.
TRANSITION_TIMEOUT_S = 60.0
TRANSITION_RETRY_S = 5.0


class DropFailed(Exception):
    """The run did not complete (a node died, timeout); the message says why."""

    def __init__(self, message: str, exit_code: int = 1):
        super().__init__(message)
        self.exit_code = exit_code


@dataclass
class DropRecord:
    """What a drop produced: the summary numbers and the traces for the plot."""

    scenario: Scenario
    impact_enu_m: np.ndarray
    control_inputs: int
    flight_time_s: float
    wall_s: float
    release_enu_m: np.ndarray
    carp_enu_m: np.ndarray
    engine: str
    truth: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))   # t, x, y, z
    plan: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))    # x, y, z
    epochs: dict = field(default_factory=dict)   # t, estimate (E,3), planned (E,2), ...
    node_exit_codes: dict = field(default_factory=dict)
    killed: list = field(default_factory=list)    # the --kill faults: {node, t_s}
    respawns: dict = field(default_factory=dict)  # node -> restarts
    max_inputs: int = 0                           # most inputs any actuator answer reported

    @property
    def miss_m(self) -> float:
        return float(math.hypot(*(self.impact_enu_m[:2] - np.asarray(self.scenario.target_en))))

    def summary(self) -> dict:
        """The JSON summary of ``agas drop --json``."""
        s = self.scenario
        return {
            'scenario': s.name, 'seed': s.seed, 'engine': self.engine,
            'miss_m': round(self.miss_m, 3),
            'impact_enu_m': [round(float(v), 3) for v in self.impact_enu_m],
            'target_enu_m': [float(v) for v in s.target_en],
            'control_inputs': int(self.control_inputs),
            'flight_time_s': round(self.flight_time_s, 3),
            'sim_speedup': round(self.flight_time_s / self.wall_s, 1) if self.wall_s > 0 else None,
            'wall_s': round(self.wall_s, 3),
            'release_enu_m': [round(float(v), 3) for v in self.release_enu_m],
            'carp_enu_m': [round(float(v), 3) for v in self.carp_enu_m],
            'gps_model': s.gps_model, 'navigation': s.navigation,
            'node_exit_codes': self.node_exit_codes,
            **({'killed': self.killed, 'respawns': self.respawns} if self.killed else {}),
        }


def fly_core(scenario: Scenario) -> DropRecord:
    """The drop in the batch engine (pure core, one drop)."""
    t0 = time.perf_counter()
    r = run_drops([scenario], record=True)
    wall = time.perf_counter() - t0
    log = r.log.arrays()
    flying = log['flying'][0]
    plan = r.plan.trajectory
    keep = plan.altitude[0] <= r.carp_enu_m[0, 2] + 1e-6
    plan_xyz = np.column_stack([plan.values[0][keep], plan.altitude[0][keep]])[::-1]
    truth = np.column_stack([log['t_s'][flying], log['truth_enu'][0][flying]])
    truth = np.vstack([truth, [r.flight_time_s[0], *r.impact_enu_m[0]]])
    epochs = {'t_s': log['t_s'][flying], 'estimate': log['estimate_enu'][0][flying],
              'planned': log['planned_en'][0][flying], 'error_m': log['error_m'][0][flying],
              'cone_m': log['cone_m'][0][flying], 'active': log['active'][0][flying],
              'risers': log['vent'][0][flying],
              'predicted_impact': log['predicted_impact_en'][0][flying]}
    return DropRecord(scenario, r.impact_enu_m[0], int(r.control_inputs[0]),
                      float(r.flight_time_s[0]), wall, r.release_enu_m[0], r.carp_enu_m[0],
                      'core', truth, plan_xyz, epochs)


def truth_rate_hz(scenario: Scenario) -> float:
    """Truth rate of a drop: about TRUTH_RATE_HZ, a whole multiple of the GPS (sync) rate."""
    return scenario.gps_rate_hz * max(1, round(TRUTH_RATE_HZ / scenario.gps_rate_hz))


#: The scene publisher (RViz, Foxglove) the launch file adds to the drop's five nodes.
VIZ = ('agas_guidance', 'viz_node')
#: File of each wind profile a node is given, in the run directory.
WIND_FILES = {'wind_profile': 'wind_actual.yaml', 'forecast_wind': 'wind_forecast.yaml'}
#: The graph's launch file (package, file) and the name of the drop's parameters file.
DROP_LAUNCH = ('agas_bringup', 'drop.launch.yaml')
DROP_PARAMS_FILE = 'drop.params.yaml'


def _wind_parameter(profile: WindProfile, path: Path) -> str:
    """A node's wind parameter: the shipped profile's name if ``profile`` is one (so that a
    parameters file works on any machine), else ``profile`` written to ``path``."""
    try:
        shipped = resolve_wind_profile(profile.name) if profile.name else None
    except ValueError:
        shipped = None
    if shipped is not None and all(np.array_equal(getattr(shipped, a), getattr(profile, a))
                                   for a in ('altitude_m', 'east_mps', 'north_mps')):
        return profile.name
    path.write_text(profile.to_yaml(), encoding='utf-8')
    return str(path)


def node_parameters(scenario: Scenario, carp_enu_m: np.ndarray,
                    run_dir: Path, respawn: bool = False) -> dict[tuple[str, str], dict]:
    """Parameters of every node of the drop, by (package, executable): the drop's
    (:func:`agas_guidance.drop_parameters.drop_parameters`, the mapping the batch engine uses)
    with its wind profiles given by shipped name or written to files in ``run_dir``, and the
    graph's own (truth and report rates, lock-step, start on the service)."""
    params = drop_parameters(scenario, carp_enu_m)
    for p in params.values():
        for key, name in WIND_FILES.items():
            if key in p:
                p[key] = _wind_parameter(p[key], run_dir / name)
    outage = scenario.gps_outage
    silent = outage is not None and outage.mode == 'silent'
    params[DYNAMICS].update({
        'truth_rate_hz': truth_rate_hz(scenario), 'lockstep': True,
        'sync_rate_hz': scenario.gps_rate_hz,
        # a silent GPS answers no epoch of its outage: do not wait long for those
        'sync_timeout_s': 0.3 if silent else RESPAWN_SYNC_TIMEOUT_S if respawn else 5.0,
        'autostart': False, 'real_time_factor': 0.0})
    params[PMA]['publish_rate_hz'] = REPORT_RATE_HZ
    params[VIZ] = {'target_enu_m': [float(v) for v in scenario.target_en]}
    return params


def write_drop_params(params: dict[tuple[str, str], dict], path: Path) -> Path:
    """One ROS 2 parameters file holding every node's section (``<node>: ros__parameters``),
    the ``drop_params`` argument of drop.launch.yaml."""
    import yaml
    doc = {exe: {'ros__parameters': p} for (_, exe), p in params.items()}
    Path(path).write_text('# The parameters of one AGAS drop, a section per node (written by '
                          'agas drop; the drop_params\n# argument of agas_bringup/launch/'
                          'drop.launch.yaml).\n' + yaml.safe_dump(doc, sort_keys=False),
                          encoding='utf-8')
    return Path(path)


def drop_launch_file() -> Path:
    """The installed drop.launch.yaml."""
    from ament_index_python.packages import get_package_share_directory
    pkg, name = DROP_LAUNCH
    return Path(get_package_share_directory(pkg)) / 'launch' / name


def launch_drop_graph(graph: NodeGraph, params: dict[tuple[str, str], dict],
                      respawn: bool = False) -> list[str]:
    """Start the drop's nodes from drop.launch.yaml with ``params`` (released by the
    ``/dynamics_node/start`` service, not at touchdown's end: the monitor does both), as
    the drop's lifecycle nodes (:data:`~agas_guidance.drop_parameters.NODES`) unconfigured,
    for the monitor to configure and activate; ``respawn``: the
    launch file restarts a node that dies (not the dynamics node). Returns the node names."""
    path = write_drop_params(params, graph.run_dir / DROP_PARAMS_FILE)
    launch = load_launch(drop_launch_file(), {'drop_params': str(path),
                                              'start_when_subscribed': 'false',
                                              'exit_at_touchdown': 'false',
                                              'respawn': 'true' if respawn else 'false'})
    return [graph.launch(action, capture=True,
                         managed=(action.package, action.executable) in NODES).name
            for action in launch.nodes]


def fly_graph(scenario: Scenario, run_dir: Path | None = None, timeout_s: float = 600.0,
              extra_nodes: dict[tuple[str, str], dict] | None = None,
              traces: bool = True, wait_for: tuple[str, ...] = (),
              rate: float = 0.0, respawn: bool = False,
              kills: tuple[tuple[str, float], ...] = (),
              connect_timeout_s: float = CONNECT_TIMEOUT_S) -> DropRecord:
    """The drop through the node graph, each node its own process (module docstring).

    ``extra_nodes`` (e.g. the bag recorder) are started first, must be up before the plant
    starts, and are stopped last, after the drop's nodes have exited (a recorder then has
    every message of the flight). ``wait_for`` names nodes (e.g. ``bag_recorder``, started
    here or elsewhere) that must announce, on the latched std_msgs/String topic
    ``/<name>/topics`` (one topic name per line), that they subscribe to every topic of
    :data:`DROP_TOPICS` before the plant starts, so they miss no epoch. The run directory
    (node params, wind files, logs) is removed on success unless ``run_dir`` was given; on
    failure it is kept and named in the error. ``rate`` paces sim time at that many times
    real time (0: as fast as it goes). ``respawn`` restarts a drop node that dies (not the
    dynamics node) and lets the plant wait for it; ``kills`` (node, t) SIGKILL the node when
    sim time reaches t s after the release (fault injection, docs/faults.md).
    """
    carp = plan_scenarios([scenario]).carp_enu_m[0]
    try:
        check_rates([drop_parameters(scenario, carp)])
    except ValueError as exc:
        raise DropFailed(str(exc), 2) from None
    keep = run_dir is not None
    run_dir = Path(run_dir) if keep else Path(tempfile.mkdtemp(prefix='agas-drop-'))
    extras, graph = NodeGraph(run_dir), NodeGraph(run_dir)
    params = node_parameters(scenario, carp, run_dir, respawn)
    params[DYNAMICS]['real_time_factor'] = float(rate)
    ok = False
    try:
        for (pkg, exe), p in (extra_nodes or {}).items():
            extras.start(pkg, exe, p)
        names = launch_drop_graph(graph, params, respawn)
        record = _monitor(scenario, (extras, graph), names +
                          [exe for _, exe in (extra_nodes or {})], timeout_s, traces, wait_for,
                          [exe for _, exe in NODES], kills, connect_timeout_s)
        record.release_enu_m = np.asarray(params[('agas_sim', 'dynamics_node')]
                                          ['release_position_m'])
        record.carp_enu_m = carp
        ok = True
    finally:
        codes = graph.stop()
        codes.update(extras.stop())
    bad = {name: code for name, code in codes.items()
           if code != 0 and not any(k['node'] == name for k in record.killed)}
    if bad:
        ok = False
        raise DropFailed(f'node(s) did not exit cleanly: {bad}; logs in {run_dir}')
    record.node_exit_codes = codes
    if ok and not keep:
        shutil.rmtree(run_dir, ignore_errors=True)
    return record


def _monitor(scenario: Scenario, graphs: tuple[NodeGraph, ...], names: list[str],
             timeout_s: float, traces: bool, wait_for: tuple[str, ...],
             managed: list[str] = (), kills: tuple[tuple[str, float], ...] = (),
             connect_timeout_s: float = CONNECT_TIMEOUT_S) -> DropRecord:
    """Drive the ``managed`` nodes to active (configure, then activate), wait for the graph
    (and the ``wait_for`` nodes), start the plant, record until touchdown; ``kills``: the
    fault schedule (:func:`fly_graph`)."""
    import os
    import signal

    import rclpy
    from agas_interfaces.msg import ActuatorState, GuidanceStatus, Touchdown
    from geometry_msgs.msg import PointStamped
    from lifecycle_msgs.msg import State, Transition
    from lifecycle_msgs.srv import ChangeState, GetState
    from rosgraph_msgs.msg import Clock
    from nav_msgs.msg import Odometry, Path as PathMsg
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import String
    from std_srvs.srv import Trigger

    from agas_common.qos import CLOCK, LATCHED, SIM_STREAM
    from agas_sim.nodes.message_arrays import odometry_to_arrays, stamp_to_ns

    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    node = Node('agas_drop_monitor', context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    truth, epochs, plan, touchdown = [], [], [], []

    def on_truth(msg):
        ns, pos, _, _ = odometry_to_arrays(msg)
        truth.append([ns * 1e-9, *pos])

    def on_status(msg):
        epochs.append(msg)

    answers = {}                                 # epoch ns -> inputs used after it
    on_state = answer_recorder(answers)

    predicted = {}                               # epoch ns -> predicted impact (law pip)
    if traces:
        node.create_subscription(Odometry, '/sim/truth', on_truth, SIM_STREAM)
        node.create_subscription(GuidanceStatus, '/guidance/status', on_status, SIM_STREAM)
        node.create_subscription(
            PointStamped, '/guidance/predicted_impact',
            lambda m: predicted.__setitem__(stamp_to_ns(m.header.stamp), (m.point.x, m.point.y)),
            SIM_STREAM)
    node.create_subscription(ActuatorState, '/pma/state', on_state, SIM_STREAM)
    # The plant's latched copy of each answer it flew with, too: a respawned pma_node's
    # answers reach the plant (it waits for them) but may not reach this node, which can
    # discover the new process late or, after a SIGKILL, not at all (docs/faults.md).
    node.create_subscription(ActuatorState, '/sim/actuators', on_state, LATCHED)
    node.create_subscription(Touchdown, '/sim/touchdown', touchdown.append, LATCHED)
    node.create_subscription(PathMsg, '/guidance/plan', plan.append, LATCHED)
    announced = {name: set() for name in wait_for}
    last_announcement = [0.0]                    # monotonic time of the last change, s

    def on_announcement(name, msg):
        announced[name].update(msg.data.split())
        last_announcement[0] = time.monotonic()

    for name in wait_for:
        node.create_subscription(String, f'/{name}/topics',
                                 lambda msg, name=name: on_announcement(name, msg), LATCHED)
    start = node.create_client(Trigger, '/dynamics_node/start')
    run_dir = graphs[0].run_dir
    processes = {n.name: n for g in graphs for n in g.nodes}
    sim_ns = [0]
    node.create_subscription(Clock, '/clock', lambda m: sim_ns.__setitem__(
        0, max(sim_ns[0], stamp_to_ns(m.clock))), CLOCK)
    pending_kills = sorted(kills, key=lambda k: k[1])
    killed = []

    def kill_due():
        """SIGKILL the nodes whose time has come (sim time after the release at 0 s)."""
        while pending_kills and started[0] and sim_ns[0] * 1e-9 >= pending_kills[0][1]:
            name, t = pending_kills.pop(0)
            proc = processes[name].proc
            if proc is not None and proc.poll() is None:
                os.kill(proc.pid, signal.SIGKILL)
                killed.append({'node': name, 't_s': round(sim_ns[0] * 1e-9, 3)})

    def check_alive():
        kill_due()
        # a recorder killed on purpose leaves its bag to `agas bag recover`; the drop goes on
        dead = [n for g in graphs for n in g.dead()
                if not (n.name == 'bag_recorder' and any(k['node'] == n.name for k in killed))]
        if dead:
            n = dead[0]
            why = (f'was killed (signal {-n.returncode})' if n.returncode < 0
                   else f'exited with code {n.returncode}')
            lost = ' (it owns the plant and /clock: it cannot be respawned)' \
                if n.name == 'dynamics_node' else ''
            error = '' if n.returncode < 0 else f': {n.first_error()}'
            raise DropFailed(f'{n.name} {why} before touchdown{lost}{error} (logs in '
                             f'{run_dir})', 2 if n.returncode == 2 else 1)

    def spin_until(predicate, wall_timeout, what):
        deadline = time.monotonic() + wall_timeout
        while not predicate():
            check_alive()
            if time.monotonic() > deadline:
                raise DropFailed(f'timed out after {wall_timeout:g} s waiting for {what} '
                                 f'(logs in {run_dir})')
            executor.spin_once(timeout_sec=0.02)

    mine = {'/pma/state', '/sim/truth'} if traces else {'/pma/state'}
    expected = {'/sim/truth': 2, '/gps/fix': 1, '/gps/vel': 1, '/compass/heading': 1,
                '/pma/command': 1, '/pma/state': 2}

    def connected():
        present = set(node.get_node_names())
        return (set(names) <= present and start.service_is_ready() and plan
                and all(node.count_subscribers(t) >= k + (t in mine) and node.count_publishers(t)
                        for t, k in expected.items())
                and all(set(DROP_TOPICS) <= topics for topics in announced.values())
                and time.monotonic() - last_announcement[0] >= ANNOUNCE_SETTLE_S)

    def transition(transition_id: int, goal: int, label: str) -> None:
        """One lifecycle transition of every managed node, at once. A request sent right after
        the service is discovered can lose its answer (the server may not match the client's
        reply reader yet), so an unanswered request is asked again after
        TRANSITION_RETRY_S, and a refused one is checked against the node's state."""
        change = {n: node.create_client(ChangeState, f'/{n}/change_state') for n in managed}
        state = {n: node.create_client(GetState, f'/{n}/get_state') for n in managed}
        spin_until(lambda: all(c.service_is_ready() for c in (*change.values(),
                                                               *state.values())),
                   CONNECT_TIMEOUT_S, 'the lifecycle services of the drop nodes')
        deadline = time.monotonic() + TRANSITION_TIMEOUT_S
        pending = set(managed)
        while pending:
            futures = {n: change[n].call_async(ChangeState.Request(
                transition=Transition(id=transition_id))) for n in pending}
            retry = min(time.monotonic() + TRANSITION_RETRY_S, deadline)
            spin_until(lambda futures=futures, retry=retry: all(
                f.done() for f in futures.values()) or time.monotonic() > retry,
                       TRANSITION_TIMEOUT_S,
                       f'the drop nodes to {label}')
            for n, f in futures.items():
                if not f.done():
                    continue
                if not f.result().success:
                    asked = state[n].call_async(GetState.Request())
                    spin_until(lambda asked=asked, retry=retry: asked.done()
                               or time.monotonic() > retry + 5.0,
                               TRANSITION_TIMEOUT_S, f'the state of {n}')
                    if not asked.done() or asked.result().current_state.id != goal:
                        raise DropFailed(f'{n}: {label} failed: '
                                         f'{processes[n].first_error()} (logs in {run_dir})', 2)
                pending.discard(n)
            if pending and time.monotonic() > deadline:
                raise DropFailed(f"timed out after {TRANSITION_TIMEOUT_S:g} s waiting for "
                                 f"{', '.join(sorted(pending))} to {label} (logs in {run_dir})")
        for c in (*change.values(), *state.values()):
            node.destroy_client(c)

    started = [False]
    try:
        transition(Transition.TRANSITION_CONFIGURE, State.PRIMARY_STATE_INACTIVE, 'configure')
        transition(Transition.TRANSITION_ACTIVATE, State.PRIMARY_STATE_ACTIVE, 'activate')
        spin_until(connected, connect_timeout_s, 'the node graph to connect' + (
            f" and {', '.join(wait_for)} to announce every drop topic" if wait_for else ''))
        future = start.call_async(Trigger.Request())
        spin_until(future.done, 10.0, 'the plant to start')
        started[0] = True
        t0 = time.perf_counter()
        spin_until(lambda: touchdown, timeout_s, 'touchdown')
        wall = time.perf_counter() - t0
        # Touchdown and the last actuator answer travel on different topics: wait for the
        # answer of the last epoch before touchdown, so the input count is the run's own.
        last = last_epoch_ns(stamp_to_ns(touchdown[0].header.stamp),
                             period_ns(scenario.gps_rate_hz, 'sensors.gps.rate_hz'))
        settle = time.monotonic() + ANSWER_WAIT_S
        spin_until(lambda: last in answers or time.monotonic() > settle, 2 * ANSWER_WAIT_S,
                   'the last actuator answer')
        if traces:
            spin_until(lambda: any(stamp_to_ns(m.header.stamp) == last for m in epochs), 10.0,
                       'the last guidance status')
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        ctx.try_shutdown()

    td = touchdown[0]
    impact = np.array([td.position.x, td.position.y, td.position.z])
    p = plan[0]
    plan_xyz = np.array([[q.pose.position.x, q.pose.position.y, q.pose.position.z]
                         for q in p.poses])
    ep = sorted(epochs, key=lambda m: stamp_to_ns(m.header.stamp))
    rec = {'t_s': np.array([stamp_to_ns(m.header.stamp) * 1e-9 for m in ep]),
           'estimate': np.array([[m.estimate.x, m.estimate.y, m.estimate.z] for m in ep]),
           'planned': np.array([[m.planned.x, m.planned.y] for m in ep]),
           'error_m': np.array([m.error_m for m in ep]),
           'cone_m': np.array([m.cone_radius_m for m in ep]),
           'active': np.array([m.control_active for m in ep]),
           'risers': np.array([list(m.risers) for m in ep], dtype=bool).reshape(-1, 4),
           'predicted_impact': np.array([predicted.get(stamp_to_ns(m.header.stamp),
                                                       (np.nan, np.nan)) for m in ep]
                                        ).reshape(-1, 2)}
    truth_arr = np.array(sorted(truth)) if truth else np.zeros((0, 4))
    record = DropRecord(scenario, impact, inputs_at(answers, last), float(td.flight_time_s),
                        wall, np.zeros(3), np.zeros(3), 'graph', truth_arr, plan_xyz, rec)
    record.killed = killed
    record.respawns = {n.name: len(n.exits) for g in graphs for n in g.nodes if n.exits}
    record.max_inputs = max(answers.values(), default=0)
    return record


def answer_recorder(answers: dict):
    """A /pma/state callback filling ``answers``: epoch (ns) -> inputs used after its command
    (actuator answers only, not the periodic reports)."""
    from agas_sim.nodes.message_arrays import stamp_to_ns

    def on_state(msg) -> None:
        if msg.command_count and msg.command_stamp == msg.header.stamp:
            answers[stamp_to_ns(msg.command_stamp)] = msg.inputs_used
    return on_state


def inputs_at(answers: dict, epoch_ns: int) -> int:
    """Inputs used after the last answered epoch up to ``epoch_ns`` (a silent GPS leaves the
    last epochs unanswered); 0 if none was answered."""
    done = [t for t in answers if t <= epoch_ns]
    return answers[max(done)] if done else 0


def last_epoch_ns(touchdown_ns: int, period_ns: int) -> int:
    """The last navigation epoch of a flight: the last multiple of the period before touchdown
    (a touchdown exactly on an epoch ends the flight before that epoch is processed)."""
    return (touchdown_ns - 1) // period_ns * period_ns


def fly_in_process(scenario: Scenario, context, timeout_s: float = 120.0,
                   run_dir: Path | None = None, observer=None) -> dict:
    """The drop with all five nodes in this process, one SingleThreadedExecutor (for tests).

    Parameters
    ----------
    context : rclpy.context.Context
        An initialised context; the nodes are created on it and destroyed before returning.
    observer : callable, optional
        ``observer(node)`` is called once with a probe node, before the start, so a caller
        can add its own subscriptions (e.g. to count messages).

    Returns
    -------
    dict
        ``touchdown`` (agas_interfaces/Touchdown), ``control_inputs``, ``statuses`` (the
        guidance status messages).
    """
    from agas_interfaces.msg import ActuatorState, GuidanceStatus, Touchdown
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from agas_common.qos import LATCHED, SIM_STREAM
    from agas_guidance.nodes.guidance_node import GuidanceNode
    from agas_guidance.nodes.viz_node import VizNode
    from agas_sim.nodes.message_arrays import stamp_to_ns
    from agas_sim.nodes.compass_node import CompassNode
    from agas_sim.nodes.dynamics_node import DynamicsNode
    from agas_sim.nodes.gps_node import GpsNode
    from agas_sim.nodes.pma_node import PmaNode

    classes = {'dynamics_node': DynamicsNode, 'pma_node': PmaNode, 'gps_node': GpsNode,
               'viz_node': VizNode,
               'compass_node': CompassNode, 'guidance_node': GuidanceNode}
    tmp = None if run_dir is not None else tempfile.TemporaryDirectory(prefix='agas-drop-')
    folder = Path(run_dir or tmp.name)
    params = node_parameters(scenario, plan_scenarios([scenario]).carp_enu_m[0], folder)
    executor = SingleThreadedExecutor(context=context)
    nodes = []
    try:
        for (_, exe), p in params.items():
            nodes.append(classes[exe](context=context, parameter_overrides=[
                Parameter(k, value=v) for k, v in p.items()]))
        probe = Node('agas_drop_probe', context=context)
        nodes.append(probe)
        touchdown, statuses, answers = [], [], {}
        probe.create_subscription(Touchdown, '/sim/touchdown', touchdown.append, LATCHED)
        probe.create_subscription(GuidanceStatus, '/guidance/status', statuses.append,
                                  SIM_STREAM)
        probe.create_subscription(ActuatorState, '/pma/state', answer_recorder(answers),
                                  SIM_STREAM)
        if observer is not None:
            observer(probe)
        for node in nodes:
            executor.add_node(node)
        nodes[0].start()            # the dynamics node; lost first epochs are re-sent
        deadline = time.monotonic() + timeout_s
        while not touchdown:
            if time.monotonic() > deadline:
                raise DropFailed(f'no touchdown within {timeout_s:g} s (in-process drop)')
            executor.spin_once(timeout_sec=0.01)
        last = last_epoch_ns(stamp_to_ns(touchdown[0].header.stamp),
                             period_ns(scenario.gps_rate_hz, 'sensors.gps.rate_hz'))
        settle = time.monotonic() + ANSWER_WAIT_S
        while last not in answers and time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.01)
        return {'touchdown': touchdown[0], 'control_inputs': inputs_at(answers, last),
                'statuses': statuses}
    finally:
        executor.shutdown(timeout_sec=1.0)
        for node in nodes:
            node.destroy_node()
        if tmp is not None:
            tmp.cleanup()
