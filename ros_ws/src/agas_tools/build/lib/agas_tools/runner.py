"""``agas run PKG EXE [args]``: the stand-in for ``ros2 run`` on machines without the ROS 2 CLI.

It resolves the executable exactly as ``ros2 run`` does (ros2cli ``ros2run/api``): the
package prefix from the ament index, then ``<prefix>/lib/<pkg>/<exe>``, and replaces this
process with it, so signals and the exit code are the node's own.
"""
from __future__ import annotations

import os

from ament_index_python.packages import PackageNotFoundError, get_package_prefix


class RunError(Exception):
    """Package or executable not found; the message says which and what exists."""


def resolve_executable(package: str, executable: str) -> str:
    """Return the path of ``executable`` of ``package`` (``<prefix>/lib/<package>/<exe>``)."""
    try:
        prefix = get_package_prefix(package)
    except PackageNotFoundError:
        raise RunError(f"package '{package}' not found in the ament index "
                       f"(AMENT_PREFIX_PATH); is the workspace built and sourced?") from None
    libdir = os.path.join(prefix, 'lib', package)
    path = os.path.join(libdir, executable)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        entries = os.listdir(libdir) if os.path.isdir(libdir) else []
        found = sorted(f for f in entries if os.access(os.path.join(libdir, f), os.X_OK))
        raise RunError(f"no executable '{executable}' in package '{package}'; "
                       f"available: {', '.join(found) or 'none'}")
    return path


def exec_node(package: str, executable: str, args: list[str]) -> None:
    """Replace the current process with the node executable (never returns on success)."""
    path = resolve_executable(package, executable)
    os.execv(path, [path, *args])
