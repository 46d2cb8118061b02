"""Start AGAS nodes as separate OS processes and stop them cleanly (the ``ros2 launch`` role).

Each node runs through its installed console script (``<prefix>/lib/<pkg>/<exe>``, the path
``ros2 run`` uses) with ``--ros-args``; its output goes to a log file (or, for a launch file's
``output: screen``, to the terminal). :meth:`NodeGraph.start` takes a parameter mapping,
:meth:`NodeGraph.launch` a launch file's node (:mod:`agas_tools.launch_file`);
:meth:`NodeGraph.poll` respawns the nodes marked ``respawn`` and reports the others that
exited; :meth:`NodeGraph.supervise` runs a launch until a node marked ``on_exit: shutdown``
exits. Stopping sends SIGINT (the node's Jazzy main handles it and exits 0), then SIGKILL
after a grace period.
"""
from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from agas_common.node_main import MANAGED_FLAG

from .launch_file import NodeAction, ros_arguments
from .runner import resolve_executable


@dataclass
class NodeProcess:
    """One node process."""

    package: str
    executable: str
    name: str
    log_path: Path
    proc: subprocess.Popen | None = None
    returncode: int | None = None
    args: list[str] = field(default_factory=list)
    path: str = ''                       # the executable
    screen: bool = False                 # output to the terminal, not to log_path
    respawn: bool = False
    respawn_delay_s: float = 0.0
    on_exit_shutdown: bool = False
    respawn_at: float | None = None      # monotonic time of the pending restart
    exits: list[int] = field(default_factory=list)   # exit codes of earlier runs (respawns)

    def first_error(self) -> str:
        """The first line of the node's log that looks like an error (for reports)."""
        try:
            lines = self.log_path.read_text(encoding='utf-8', errors='replace').splitlines()
        except OSError:
            return ''
        for line in lines:
            if line.startswith('error:') or '[ERROR]' in line or 'Error' in line:
                return line.strip()
        return lines[-1].strip() if lines else ''


class NodeGraph:
    """A set of node processes sharing one run directory."""

    def __init__(self, run_dir: Path):
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.nodes: list[NodeProcess] = []

    def write_params(self, node_name: str, params: dict) -> Path:
        """Write a ``--params-file`` for ``node_name``; returns its path."""
        path = self.run_dir / f'{node_name}.params.yaml'
        path.write_text(yaml.safe_dump({node_name: {'ros__parameters': params}},
                                       sort_keys=False), encoding='utf-8')
        return path

    def start(self, package: str, executable: str, params: dict) -> NodeProcess:
        """Start ``executable`` of ``package`` with ``params`` (its node name = executable)."""
        params_file = self.write_params(executable, params)
        return self._spawn(NodeProcess(
            package, executable, executable, self.run_dir / f'{executable}.log',
            args=['--ros-args', '--params-file', str(params_file)],
            path=resolve_executable(package, executable)))

    def launch(self, action: NodeAction, capture: bool = False,
               managed: bool = False) -> NodeProcess:
        """Start a launch file's node; ``capture`` sends even ``output: screen`` to its log;
        ``managed`` starts a lifecycle node unconfigured, for the caller to drive
        (:data:`agas_common.node_main.MANAGED_FLAG`; a respawn brings itself up)."""
        return self._spawn(NodeProcess(
            action.package, action.executable, action.label,
            self.run_dir / f'{action.label}.log',
            args=[MANAGED_FLAG] * managed + ros_arguments(action, self.run_dir),
            path=resolve_executable(action.package, action.executable),
            screen=action.output == 'screen' and not capture, respawn=action.respawn,
            respawn_delay_s=action.respawn_delay_s,
            on_exit_shutdown=action.on_exit_shutdown))

    def _spawn(self, node: NodeProcess) -> NodeProcess:
        """Start (or restart) ``node``'s process: the one place a node process is created."""
        respawn = node in self.nodes
        mode = 'ab' if respawn else 'wb'     # a respawn appends to its log
        log = None if node.screen else open(node.log_path, mode)
        # A respawned lifecycle node configures and activates itself: whoever drove the first
        # start's transitions does not know the new process.
        args = [a for a in node.args if a != MANAGED_FLAG] if respawn else node.args
        try:
            # Own session: a Ctrl-C on the terminal reaches the launcher, which stops the
            # nodes in order, instead of every node at once.
            node.proc = subprocess.Popen([node.path, *args], stdout=log,
                                         stderr=None if log is None else subprocess.STDOUT,
                                         stdin=subprocess.DEVNULL, start_new_session=True,
                                         env=os.environ.copy())
        finally:
            if log is not None:
                log.close()
        node.returncode, node.respawn_at = None, None
        if node not in self.nodes:
            self.nodes.append(node)
        return node

    def poll(self) -> list[NodeProcess]:
        """Nodes that exited and stay down. A node marked ``respawn`` is restarted
        ``respawn_delay_s`` after it exited (as launch does) and never reported here."""
        out = []
        now = time.monotonic()
        for n in self.nodes:
            if n.proc is None or n.proc.poll() is None:
                continue
            if not n.respawn:
                n.returncode = n.proc.returncode
                out.append(n)
            elif n.respawn_at is None:
                n.exits.append(n.proc.returncode)
                n.respawn_at = now + n.respawn_delay_s
            elif now >= n.respawn_at:
                self._spawn(n)
        return out

    def supervise(self, report=None, poll_s: float = 0.1) -> NodeProcess | None:
        """Run until a node marked ``on_exit: shutdown`` exits (returned) or every node is down
        (None); ``report(node)`` is called once for each node that exits for good. The caller
        then stops the rest."""
        reported: set[int] = set()
        while True:
            dead = self.poll()
            for n in dead:
                if id(n) not in reported and report is not None:
                    report(n)
                reported.add(id(n))
            for n in dead:
                if n.on_exit_shutdown:
                    return n
            if len(dead) == len(self.nodes):
                return None
            time.sleep(poll_s)

    def dead(self) -> list[NodeProcess]:
        """Nodes whose process has exited (and is not respawned)."""
        return self.poll()

    def stop(self, grace_s: float = 10.0) -> dict[str, int]:
        """SIGINT every live node, SIGKILL what is left after ``grace_s``; exit codes by name."""
        for n in self.nodes:
            n.respawn = False                    # no restarts once stopping
            if n.proc is not None and n.proc.poll() is None:
                try:
                    n.proc.send_signal(signal.SIGINT)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + grace_s
        for n in self.nodes:
            if n.proc is None:
                continue
            try:
                n.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                n.proc.kill()
                n.proc.wait(timeout=5.0)
            n.returncode = n.proc.returncode
        return {n.name: n.returncode for n in self.nodes}
