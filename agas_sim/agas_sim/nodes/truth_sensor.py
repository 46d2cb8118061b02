"""Base of the event-driven sensor nodes (gps_node, compass_node): measure at the truth stamps
of the sensor's grid (epoch rules :func:`epochs_due`, :func:`truth_problem`; periods
:func:`agas_sim.core.plant.period_ns`)."""
from __future__ import annotations

import math

from nav_msgs.msg import Odometry

from agas_common.lifecycle import ManagedNode
from agas_common.qos import SIM_STREAM

from .message_arrays import stamp_to_ns

#: Most measurement epochs an event-driven sensor steps its error model through at once when
#: truth messages were missing (a larger jump of the truth stamp is rejected as bad input, so
#: that a corrupt stamp cannot stall the node).
MAX_EPOCH_GAP = 10_000


def epochs_due(ns: int, period_ns: int, last_ns: int | None) -> int | None:
    """How many error-model epochs a truth message of stamp ``ns`` completes.

    A sensor of period ``period_ns`` measures at every truth stamp that is a multiple of its
    period; its error model steps once per such epoch, in order, from the release (sim time
    0), so a sensor that starts late (a restarted node) steps through the epochs it did not
    see and measures what it would have measured.

    Parameters
    ----------
    ns : int
        Truth stamp, ns of sim time.
    period_ns : int
        Sensor period, ns (:func:`agas_sim.core.plant.period_ns`).
    last_ns : int or None
        Stamp of the last epoch measured, ns (None before the first).

    Returns
    -------
    int or None
        None: no measurement (off the sensor's grid, or older than ``last_ns``);
        0: ``last_ns`` again (a re-sent truth: re-publish, do not step);
        k >= 1: a new epoch, the k - 1 epochs since ``last_ns`` (before the first one seen:
        since the release) had no truth.
    """
    if ns % period_ns:
        return None
    if last_ns is None:
        return ns // period_ns + 1 if ns >= 0 else None
    if ns < last_ns:
        return None
    return (ns - last_ns) // period_ns


def truth_problem(msg: Odometry) -> str | None:
    """Why a ground-truth message cannot be measured (naming the field), or None if it can."""
    p = msg.pose.pose.position
    o = msg.pose.pose.orientation
    v = msg.twist.twist.linear
    for name, values in (('pose.pose.position', (p.x, p.y, p.z)),
                         ('pose.pose.orientation', (o.x, o.y, o.z, o.w)),
                         ('twist.twist.linear', (v.x, v.y, v.z))):
        if not all(math.isfinite(c) for c in values):
            return f'field {name} = {list(values)} is not finite; allowed: finite numbers'
    if o.x == o.y == o.z == o.w == 0.0:
        return 'field pose.pose.orientation is the zero quaternion; allowed: a rotation'
    return None


class TruthDrivenSensor(ManagedNode):
    """A sensor without a timer: it measures at every ``/sim/truth`` message whose stamp is a
    multiple of its period, and stamps its outputs with it.

    The error model steps exactly once per epoch, in order, from the release: a
    re-sent truth (the stamp of the last epoch) re-publishes that epoch's outputs without
    stepping; an older or off-grid stamp is ignored; epochs that had no usable truth are
    stepped through before the next measurement (at most ``MAX_EPOCH_GAP``); a malformed
    truth is logged (naming the field) and skipped. A lifecycle node: subclasses implement
    ``configure`` (calling :meth:`start_measuring` at its end), :meth:`measure` and
    :meth:`skip_epochs`.
    """

    def start_measuring(self, period_ns: int) -> None:
        self._period_ns = period_ns
        self._last_ns: int | None = None     # last epoch measured
        self._last_out: list = []            # (publisher, message) sent for it
        self.create_subscription(Odometry, '/sim/truth', self._on_truth, SIM_STREAM)

    def measure(self, ns: int, truth: Odometry) -> list:
        """Step the error model once; the (publisher, message) pairs of epoch ``ns``."""
        raise NotImplementedError

    def skip_epochs(self, count: int, truth: Odometry) -> None:
        """Step the error model through ``count`` epochs that had no truth."""
        raise NotImplementedError

    def _on_truth(self, msg: Odometry) -> None:
        ns = stamp_to_ns(msg.header.stamp)
        due = epochs_due(ns, self._period_ns, self._last_ns)
        if due is None:
            return
        problem = truth_problem(msg)
        if problem:
            self.get_logger().error(f'/sim/truth at t={ns * 1e-9:.3f} s skipped: {problem}',
                                    throttle_duration_sec=5.0)
            return
        if due == 0:                                # re-sent epoch: same outputs, no step
            self._publish(self._last_out)
            return
        if due > MAX_EPOCH_GAP:
            self.get_logger().error(
                f'/sim/truth at t={ns * 1e-9:.3f} s skipped: field header.stamp jumps '
                f'{due} epochs past the last one; allowed: at most {MAX_EPOCH_GAP}',
                throttle_duration_sec=5.0)
            return
        if due > 1:
            self.get_logger().warning(
                f'no truth for {due - 1} epoch(s) before t={ns * 1e-9:.3f} s; the error '
                'model stepped through them', throttle_duration_sec=5.0)
            self.skip_epochs(due - 1, msg)
        self._last_ns = ns
        self._last_out = self.measure(ns, msg)
        self._publish(self._last_out)

    @staticmethod
    def _publish(outputs: list) -> None:
        for pub, msg in outputs:
            pub.publish(msg)
