"""pma_node: the four pneumatic muscle actuators and the gas budget.

Thin shell over :mod:`agas_sim.core.pma`. Subscribes ``/pma/command`` (ActuatorCommand),
answers every new command with an ``/pma/state`` stamped with the command's stamp (the
lock-step answer the dynamics node waits for), and reports the state at ``publish_rate_hz``
(sim time). A vent that the remaining gas could not undo is refused with
``STATUS_REFUSED_NO_GAS``; a malformed command is ignored with ``STATUS_REFUSED_INVALID``; in
both cases the message says why. A repeated command (same stamp) is answered again without
being applied twice; an older one is ignored.
"""
from __future__ import annotations

import math

import numpy as np
from agas_interfaces.msg import ActuatorCommand, ActuatorState
from rclpy.node import Node

from agas_common.node_main import spin_node
from agas_common.params import Param, declare_parameters
from agas_common.qos import COMMAND, SIM_STREAM
from agas_sim.core import pma
from agas_sim.core.schema_tools import param_spec

from .message_arrays import actuator_state_msg, stamp_to_ns

PARAMS = (
    Param('vent_time_constant_s', 'double', **param_spec(pma.PmaParams,
                                                         'vent_time_constant_s')),
    Param('pressurise_time_constant_s', 'double', **param_spec(pma.PmaParams,
                                                               'pressurise_time_constant_s')),
    Param('gas_budget_inputs', 'integer', **param_spec(pma.PmaParams, 'gas_budget_inputs')),
    Param('enforce_budget', 'bool', **param_spec(pma.PmaParams, 'enforce_budget')),
    Param('publish_rate_hz', 'double', 'rate of the periodic /pma/state report, Hz (sim time)',
          0.1, 1000.0),
)


class PmaNode(Node):
    """Actuator model node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('pma_node', **kwargs)
        p = declare_parameters(self, 'agas_sim', PARAMS)
        self._params = pma.PmaParams.from_parameters(p)
        self._state = pma.initial_state(1, 0.0)
        self._count = 0
        self._last_ns = 0
        self._last_answer: ActuatorState | None = None
        self._status = pma.STATUS_OK
        self._message = ''
        self._pub = self.create_publisher(ActuatorState, '/pma/state', SIM_STREAM)
        self.create_subscription(ActuatorCommand, '/pma/command', self._on_command, COMMAND)
        self.create_timer(1.0 / p['publish_rate_hz'], self._report)
        self._report()

    def _on_command(self, msg: ActuatorCommand) -> None:
        ns = stamp_to_ns(msg.header.stamp)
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
