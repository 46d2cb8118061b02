"""The drop's nodes as lifecycle (managed) nodes, through one small base class.

:class:`ManagedNode` is an ``rclpy.lifecycle.LifecycleNode`` whose subclass implements
:meth:`~ManagedNode.configure` (declare and check the parameters, build the core, create the
publishers with ``create_lifecycle_publisher``, the subscriptions and timers) and, optionally,
:meth:`~ManagedNode.activated` (what starts when the node goes active). The transitions:

* **configure** runs ``configure()``; a ``ValueError`` (e.g. a parameter out of range) fails
  the transition with the one-line reason logged, and the node stays unconfigured;
* **activate** enables the lifecycle publishers (an inactive node publishes nothing) and
  calls ``activated()``; **deactivate** disables them again.

Started by ``agas drop`` (``--managed`` on the command line, :func:`agas_common.node_main.
spin_node`) a node waits unconfigured for the launcher to drive it, as nav2's lifecycle
manager does; created any other way (``ros2 run``, ``agas run``, tests) it configures and
activates itself in its constructor (``autostart``), and a configuration error is raised
from there as before.
"""
from __future__ import annotations

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from .params import ConfigError


class ManagedNode(LifecycleNode):
    """A lifecycle node configured by :meth:`configure` (module docstring)."""

    def __init__(self, node_name: str, *, autostart: bool = True, **kwargs):
        super().__init__(node_name, **kwargs)
        self._autostart = autostart
        self.config_error: str | None = None
        if autostart:
            self.trigger_configure()
            if self.config_error is not None:
                # Free its DDS entities now: left to the garbage collector, the participant
                # is destroyed whenever that runs (inside another node's constructor, once),
                # which Fast DDS 2.14 can deadlock on (eProsima/Fast-DDS#6502).
                self.destroy_node()
                raise ConfigError(self.config_error)
            self.trigger_activate()

    def configure(self) -> None:
        """Declare and check the parameters, build the core, create pubs, subs and timers."""
        raise NotImplementedError

    def activated(self) -> None:
        """Called once the node is active (its publishers enabled)."""

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.config_error = None
        try:
            self.configure()
        except ValueError as exc:
            self.config_error = str(exc)
            if not self._autostart:             # autostart: the constructor raises it
                self.get_logger().error(f'error: {exc}')
            return TransitionCallbackReturn.FAILURE
        return super().on_configure(state)

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        result = super().on_activate(state)
        if result == TransitionCallbackReturn.SUCCESS:
            self.activated()
        return result
