"""pma_node: the four pneumatic muscle actuators and the gas budget.

Thin shell over :mod:`agas_sim.core.pma`. Subscribes ``/pma/command`` (ActuatorCommand),
answers every new command with an ``/pma/state`` stamped with the command's stamp (the
lock-step answer the dynamics node waits for), and reports the state at ``publish_rate_hz``
(sim time). A vent that the remaining gas could not undo is refused with
``STATUS_REFUSED_NO_GAS``; a malformed command is ignored with ``STATUS_REFUSED_INVALID``; in
both cases the message says why. A repeated command (same stamp) is answered again without
being applied twice; an older one is ignored.

A lifecycle node (:class:`agas_common.lifecycle.ManagedNode`): configure reads the parameters,
activate starts publishing. Faults (docs/faults.md): ``stuck_riser``/``stuck_from_s`` (a stuck
valve), ``leak_rate_inputs_per_s``/``leak_from_s`` (a leaking gas supply), ``message_loss``.

**Restart.** The gas already spent is physical: the plant (dynamics_node) keeps the last
actuator answer it flew with on the latched ``/sim/actuators``. A pma_node that has answered
nothing yet and gets a command for a later epoch than the release is a restarted one: it holds
the command until that latched state arrives (at most ``recover_timeout_s`` wall time), takes
valves, contractions, inputs used and watchdog from it, and then answers the command.
"""
from __future__ import annotations

import math

import numpy as np
from agas_interfaces.msg import ActuatorCommand, ActuatorState
from rclpy.clock import Clock, ClockType

from agas_common.faults import parse_message_loss, publisher
from agas_common.lifecycle import ManagedNode
from agas_common.node_main import spin_node
from agas_common.params import Param, declare_parameters
from agas_common.qos import COMMAND, LATCHED, SIM_STREAM
from agas_common.recovery import LatchedWait
from agas_sim.core import pma
from agas_sim.core.schema_tools import param_spec
from agas_sim.core.settings import GasLeakFault, StuckRiserFault

from .message_arrays import actuator_state_from_msg, actuator_state_msg, stamp_to_ns

#: The stuck-valve fault (docs/faults.md), also given to dynamics_node, which extrapolates the
#: valves between answers.
STUCK_PARAMS = (
    Param('stuck_riser', 'integer', 'stuck PMA valve (a fault): 0-3 = risers A-D, -1 = none',
          -1, 3),
    Param('stuck_from_s', 'double', **param_spec(StuckRiserFault, 'start_s')),
)

PARAMS = (
    Param('vent_time_constant_s', 'double', **param_spec(pma.PmaParams,
                                                         'vent_time_constant_s')),
    Param('pressurise_time_constant_s', 'double', **param_spec(pma.PmaParams,
                                                               'pressurise_time_constant_s')),
    Param('gas_budget_inputs', 'integer', **param_spec(pma.PmaParams, 'gas_budget_inputs')),
    Param('enforce_budget', 'bool', **param_spec(pma.PmaParams, 'enforce_budget')),
    Param('publish_rate_hz', 'double', 'rate of the periodic /pma/state report, Hz (sim time)',
          0.1, 1000.0),
    *STUCK_PARAMS,
    Param('leak_rate_inputs_per_s', 'double', **param_spec(GasLeakFault, 'rate_inputs_per_s')),
    Param('leak_from_s', 'double', **param_spec(GasLeakFault, 'start_s')),
    Param('recover_timeout_s', 'double', 'wall time a restarted node waits for the plant\'s '
          'latched /sim/actuators before starting from a full budget, s', 0.0, 600.0),
    Param('message_loss', 'string', "lost /pma/state messages: '/pma/state=p' or '' (a "
          'fault, docs/faults.md)'),
)


class PmaNode(ManagedNode):
    """Actuator model node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('pma_node', **kwargs)

    def configure(self) -> None:
        p = declare_parameters(self, 'agas_sim', PARAMS)
        self._p = p
        self._params = pma.PmaParams.from_parameters(p)
        self._faults = pma.PmaFaults.from_parameters([p])
        self._state = pma.initial_state(1, 0.0, self._faults)
        self._count = 0
        self._last_ns = 0
        self._last_answer: ActuatorState | None = None
        self._status = pma.STATUS_OK
        self._message = ''
        self._held: ActuatorCommand | None = None     # a restart's first command
        self._wait = LatchedWait(self, '/sim/actuators', p['recover_timeout_s'])
        self._fresh = False                 # gave up waiting for the plant's state
        self._pub = publisher(self, ActuatorState, '/pma/state', SIM_STREAM,
                              parse_message_loss(p['message_loss'], ('/pma/state',)))
        self.create_subscription(ActuatorCommand, '/pma/command', self._on_command, COMMAND)
        self.create_subscription(ActuatorState, '/sim/actuators', self._on_plant_state, LATCHED)
        self.create_timer(1.0 / p['publish_rate_hz'], self._report)
        self.create_timer(0.2, self._release_held, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _release_held(self) -> None:
        if self._held is not None:
            self._on_command(self._held)

    def activated(self) -> None:
        self._report()

    def _on_plant_state(self, msg: ActuatorState) -> None:
        """The plant's latched actuator state: a restarted node takes it over (docstring)."""
        if self._count or self._fresh or not msg.command_count:
            return
        self._state = actuator_state_from_msg(msg, self._faults)
        self._count, self._last_ns = int(msg.command_count), stamp_to_ns(msg.command_stamp)
        self._last_answer, self._status, self._message = msg, int(msg.status), msg.message
        self.get_logger().info(f'restarted: took over the actuator state of t='
                               f'{self._last_ns * 1e-9:.3f} s from the plant '
                               f'({self._state.inputs_used[0]} inputs used)')
        held, self._held = self._held, None
        if held is not None:
            self._on_command(held)

    def _on_command(self, msg: ActuatorCommand) -> None:
        ns = stamp_to_ns(msg.header.stamp)
        if self._recovering(msg, ns):
            return
        if self._count and ns == self._last_ns and self._last_answer is not None:
            self._pub.publish(self._last_answer)        # a re-sent epoch: same answer
            return
        if self._count and ns < self._last_ns:
            self.get_logger().warning(
                f'ignoring a command older than the last one (t={ns * 1e-9:.3f} s)',
                throttle_duration_sec=5.0)
            return
        timeout = float(msg.timeout_s)
        if not (math.isfinite(timeout) and timeout >= 0.0):
            self._status = pma.STATUS_REFUSED_INVALID
            self._message = f'field timeout_s = {timeout!r}; allowed: finite, >= 0 s'
            self.get_logger().error(f'/pma/command refused: {self._message}',
                                    throttle_duration_sec=5.0)
            self._answer(ns)
            return
        vent = np.array([msg.vent], dtype=bool)
        self._state, status, refused = pma.apply_command(self._state, self._params,
                                                         ns * 1e-9, vent, timeout)
        self._status = int(status[0])
        self._message = ''
        if refused.any():
            names = [pma.RISERS[i] for i in np.flatnonzero(refused[0])]
            self._message = (f"vent of riser(s) {', '.join(names)} refused: no gas left to "
                             f're-pressurise ({self._state.inputs_used[0]} of '
                             f'{self._params.gas_budget_inputs} inputs used)')
            self.get_logger().warning(self._message, throttle_duration_sec=5.0)
        self._answer(ns)

    def _recovering(self, msg: ActuatorCommand, ns: int) -> bool:
        """Whether to hold ``msg``: nothing answered yet, a command after the release, and the
        plant's latched state not in yet (within ``recover_timeout_s``)."""
        if self._count or self._fresh or ns == 0:
            return False
        self._held = msg
        if self._wait.holding():
            return True
        self.get_logger().warning('no latched /sim/actuators from the plant: starting from a '
                                  'full gas budget')
        self._fresh, self._held = True, None
        return False

    def _answer(self, ns: int) -> None:
        self._count += 1
        self._last_ns = ns
        self._last_answer = actuator_state_msg(self._state, self._params, ns, ns, self._count,
                                               self._status, self._message)
        self._pub.publish(self._last_answer)

    def _report(self) -> None:
        now = self.get_clock().now().nanoseconds
        self._pub.publish(actuator_state_msg(self._state, self._params, max(now, self._last_ns),
                                             self._last_ns, self._count, self._status,
                                             self._message))


def main(args=None) -> int:
    return spin_node(PmaNode, args)
