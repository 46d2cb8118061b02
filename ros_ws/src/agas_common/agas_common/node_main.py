"""The Jazzy ``main()`` idiom, once, for every AGAS node executable."""
from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

#: Exit code of a node that refused its configuration (same as the ``agas`` CLI's usage error).
EXIT_CONFIG_ERROR = 2

#: Longest wall time, s, between a SIGINT or SIGTERM and the executor noticing it.
STOP_POLL_S = 0.1

#: The signals that end a node cleanly (exit code 0).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

#: Command-line flag (before ``--ros-args``) that starts a lifecycle node unconfigured, for a
#: launcher to drive its transitions (:mod:`agas_common.lifecycle`).
MANAGED_FLAG = '--managed'


def spin_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node with ``factory``, spin it until shutdown, and return the exit code.

    Follows the Jazzy idiom (``try`` spin / ``except (KeyboardInterrupt,
    ExternalShutdownException)`` / ``finally`` destroy + ``try_shutdown``). A configuration
    error (``ValueError``, e.g. :class:`agas_common.params.ConfigError`) raised while the node
    is constructed is reported as one line on stderr with exit code 2, never a traceback.
    SIGINT and SIGTERM end the node with exit code 0, after it was destroyed (so a node's
    ``destroy_node`` can finish its work, e.g. the bag recorder closing its bag).
    Single-threaded executor: rclpy 7.1's multi-threaded executor is broken with sim time
    (ros2/rclpy#1452).

    Signals: rclpy's own handlers are not installed (``SignalHandlerOptions.NO``). Its SIGINT
    handler wakes executors from a deferred C++ thread that triggers their guard conditions
    without a lock, so it races with the executor destroying its guard condition right after
    the ``KeyboardInterrupt``: about one SIGINT in a hundred under load segfaulted in
    ``Node.destroy_node`` ("guard condition implementation is invalid"). Here a SIGINT or
    SIGTERM only sets a flag, which the spin loop reads at least every :data:`STOP_POLL_S`;
    no exception is ever raised inside a callback and no other thread touches the executor.

    With :data:`MANAGED_FLAG` among the arguments a lifecycle node (``factory`` takes
    ``autostart``) starts unconfigured and waits for its transitions.
    """
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in STOP_SIGNALS}
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    executor = SingleThreadedExecutor()
    argv = sys.argv if args is None else args
    managed = MANAGED_FLAG in argv[1:] if args is None else MANAGED_FLAG in argv
    try:
        try:
            node = factory(autostart=False) if managed else factory()
        except ValueError as exc:
            sys.stderr.write(f'error: {exc}\n')
            return EXIT_CONFIG_ERROR
        executor.add_node(node)
        # A node ends itself (exit 0) by setting ``exit_requested`` (dynamics_node at
        # touchdown with ``exit_at_touchdown``: a launch file's ``on_exit: shutdown``).
        while not stop.is_set() and rclpy.ok() and not getattr(node, 'exit_requested', False):
            executor.spin_once(timeout_sec=STOP_POLL_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0
