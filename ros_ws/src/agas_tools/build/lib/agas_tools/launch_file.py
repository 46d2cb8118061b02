"""Read a ROS 2 YAML launch file (``*.launch.yaml``): the subset AGAS launch files use.

``ros2 launch`` runs these files on a real ROS 2 install; here ``agas launch`` runs the same
files with :func:`load_launch` and :class:`agas_tools.graph.NodeGraph`. Supported, with the
meaning launch / launch_ros give them:

* top level ``launch:``, a list of actions;
* ``arg`` (``name``, ``default``, ``description``), ``let`` (``name``, ``value``);
* ``node`` (``pkg``, ``exec``, ``name``, ``namespace``, ``param``, ``remap``, ``output``,
  ``on_exit: shutdown``, ``respawn``, ``respawn_delay``); a ``param`` entry is ``name`` /
  ``value`` or ``from`` (a parameters file), a ``remap`` entry ``from`` / ``to``;
* substitutions ``$(var NAME)``, ``$(find-pkg-share PKG)``, ``$(env NAME [DEFAULT])``.

Anything else is a :class:`LaunchFileError`, one line naming the file and the tag, attribute or
substitution. The module is pure (yaml only): the package share directory comes from a
resolver passed in.
"""
from __future__ import annotations

import os
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

ACTIONS = ('arg', 'let', 'node')
ATTRIBUTES = {
    'arg': ('name', 'default', 'description'),
    'let': ('name', 'value'),
    'node': ('pkg', 'exec', 'name', 'namespace', 'param', 'remap', 'output', 'on_exit',
             'respawn', 'respawn_delay'),
}
OUTPUTS = ('screen', 'log', 'both')
_SUBSTITUTION = re.compile(r'\$\(([^()]*)\)')


class LaunchFileError(ValueError):
    """A launch file or a launch argument is not valid; the message is one line."""


@dataclass(frozen=True)
class NodeAction:
    """One ``node`` of a launch file, substitutions applied."""

    package: str
    executable: str
    name: str | None = None
    namespace: str | None = None
    #: In order: a parameters file (Path) or a {name: value} mapping; later entries win.
    params: tuple[Path | dict, ...] = ()
    remaps: tuple[tuple[str, str], ...] = ()
    output: str = 'log'
    on_exit_shutdown: bool = False
    respawn: bool = False
    respawn_delay_s: float = 0.0

    @property
    def label(self) -> str:
        """The node's name for messages and log files (its executable if unnamed)."""
        return self.name or self.executable


@dataclass(frozen=True)
class LaunchDescription:
    path: Path
    arguments: dict[str, str]          # the launch arguments' final values
    nodes: tuple[NodeAction, ...]


def declared_arguments(path: Path) -> dict[str, tuple[str | None, str]]:
    """``{name: (default or None, description)}`` of the ``arg`` actions of ``path``."""
    out = {}
    for tag, body in _actions(Path(path)):
        if tag == 'arg':
            out[str(body['name'])] = (None if body.get('default') is None
                                      else str(body['default']), str(body.get('description', '')))
    return out


def load_launch(path: str | os.PathLike, arguments: Mapping[str, str] | None = None,
                share_dir: Callable[[str], str] | None = None,
                environ: Mapping[str, str] | None = None) -> LaunchDescription:
    """Read ``path`` with the launch ``arguments`` (``name -> value`` strings, like
    ``name:=value`` on the command line); ``share_dir(pkg)`` resolves ``$(find-pkg-share
    pkg)`` (default: the ament index)."""
    path = Path(path)
    given = dict(arguments or {})
    declared = declared_arguments(path)
    unknown = sorted(set(given) - set(declared))
    if unknown:
        raise LaunchFileError(f"{path.name}: unknown launch argument(s) {', '.join(unknown)}; "
                              f"declared: {', '.join(declared) or 'none'}")
    context = _Context(path, {}, share_dir or _ament_share_dir,
                       os.environ if environ is None else environ)
    nodes = []
    for tag, body in _actions(path):
        if tag == 'arg':
            name = str(body['name'])
            if name in given:
                context.variables[name] = given[name]
            elif body.get('default') is not None:
                context.variables[name] = context.substitute(str(body['default']))
            else:
                raise LaunchFileError(f"{path.name}: launch argument '{name}' is required "
                                      f"(give it as {name}:=VALUE)")
        elif tag == 'let':
            context.variables[str(body['name'])] = context.substitute(str(body['value']))
        else:
            nodes.append(_node(body, context))
    return LaunchDescription(path, dict(context.variables), tuple(nodes))


def parse_assignments(items: list[str]) -> dict[str, str]:
    """``['a:=1', 'b:=x']`` -> ``{'a': '1', 'b': 'x'}`` (launch arguments on a command line)."""
    out = {}
    for item in items:
        name, sep, value = item.partition(':=')
        if not sep or not name:
            raise LaunchFileError(f"launch argument '{item}' is not NAME:=VALUE")
        out[name] = value
    return out


def ros_arguments(node: NodeAction, params_dir: Path) -> list[str]:
    """The node's command-line arguments (``--ros-args ...``) as launch_ros builds them: name
    and namespace remaps, each parameter entry in order (a ``name``/``value`` group written to
    a parameters file in ``params_dir``, as launch_ros does), then the topic remaps."""
    args = ['--ros-args']
    if node.name:
        args += ['-r', f'__node:={node.name}']
    if node.namespace:
        args += ['-r', f'__ns:={node.namespace}']
    for i, entry in enumerate(node.params):
        if isinstance(entry, dict):
            file = Path(params_dir) / f'{node.label}.launch_params_{i}.yaml'
            file.write_text(yaml.safe_dump({'/**': {'ros__parameters': entry}}),
                            encoding='utf-8')
            entry = file
        args += ['--params-file', str(entry)]
    for src, dst in node.remaps:
        args += ['-r', f'{src}:={dst}']
    return args


# -- reading -----------------------------------------------------------------------------------

def _actions(path: Path) -> list[tuple[str, dict]]:
    try:
        doc = yaml.safe_load(path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise LaunchFileError(f'{path}: cannot read ({exc.strerror})') from None
    except yaml.YAMLError as exc:
        raise LaunchFileError(f'{path.name}: not valid YAML ({str(exc).splitlines()[0]})') \
            from None
    if not isinstance(doc, dict) or set(doc) != {'launch'} or not isinstance(doc['launch'], list):
        raise LaunchFileError(f"{path.name}: a YAML launch file is one mapping 'launch:' "
                              'holding a list of actions')
    out = []
    for item in doc['launch']:
        if not isinstance(item, dict) or len(item) != 1:
            raise LaunchFileError(f'{path.name}: each action is a one-key mapping, got {item!r}')
        (tag, body), = item.items()
        if tag not in ACTIONS:
            raise LaunchFileError(f"{path.name}: unsupported tag '{tag}'; supported: "
                                  f"{', '.join(ACTIONS)}")
        if not isinstance(body, dict):
            raise LaunchFileError(f"{path.name}: '{tag}' needs a mapping of attributes")
        extra = sorted(set(body) - set(ATTRIBUTES[tag]))
        if extra:
            raise LaunchFileError(f"{path.name}: {tag} {body.get('name', body.get('exec', ''))}"
                                  f": unsupported attribute '{extra[0]}'; supported: "
                                  f"{', '.join(ATTRIBUTES[tag])}")
        required = {'arg': ('name',), 'let': ('name', 'value'), 'node': ('pkg', 'exec')}[tag]
        for key in required:
            if body.get(key) is None:
                raise LaunchFileError(f"{path.name}: {tag} needs the attribute '{key}'")
        out.append((tag, body))
    return out


@dataclass
class _Context:
    path: Path
    variables: dict[str, str]
    share_dir: Callable[[str], str]
    environ: Mapping[str, str]

    def substitute(self, text: str) -> str:
        def one(match: re.Match) -> str:
            kind, *args = match.group(1).split()
            if kind == 'var' and len(args) == 1:
                if args[0] not in self.variables:
                    raise LaunchFileError(f"{self.path.name}: $(var {args[0]}) is not defined "
                                          '(declare it with arg or let first)')
                return self.variables[args[0]]
            if kind == 'find-pkg-share' and len(args) == 1:
                return self.share_dir(args[0])
            if kind == 'env' and len(args) in (1, 2):
                if args[0] in self.environ:
                    return self.environ[args[0]]
                if len(args) == 2:
                    return args[1]
                raise LaunchFileError(f'{self.path.name}: $(env {args[0]}): the environment '
                                      'variable is not set and has no default')
            raise LaunchFileError(f"{self.path.name}: unsupported substitution "
                                  f"'$({match.group(1)})'; supported: var NAME, "
                                  'find-pkg-share PKG, env NAME [DEFAULT]')
        return _SUBSTITUTION.sub(one, text)

    def value(self, raw):
        """A parameter value: strings substituted and then read as YAML (as launch_ros does),
        lists element by element."""
        if isinstance(raw, list):
            return [self.value(v) for v in raw]
        if isinstance(raw, str):
            text = self.substitute(raw)
            try:
                return yaml.safe_load(text) if text.strip() else text
            except yaml.YAMLError:
                return text
        return raw


def _flag(context: _Context, body: dict, key: str, where: str) -> bool:
    raw = body.get(key, False)
    value = context.value(raw) if isinstance(raw, str) else raw
    if not isinstance(value, bool):
        raise LaunchFileError(f"{context.path.name}: {where}: {key} = {raw!r}; allowed: true, "
                              'false')
    return value


def _node(body: dict, context: _Context) -> NodeAction:
    sub = context.substitute
    pkg, exe = sub(str(body['pkg'])), sub(str(body['exec']))
    where = f"node {body.get('name', exe)}"
    params: list[Path | dict] = []
    for entry in body.get('param') or []:
        if isinstance(entry, dict) and set(entry) == {'from'}:
            params.append(Path(sub(str(entry['from']))))
        elif isinstance(entry, dict) and set(entry) == {'name', 'value'}:
            item = {sub(str(entry['name'])): context.value(entry['value'])}
            if params and isinstance(params[-1], dict):
                params[-1].update(item)          # consecutive values: one parameters file
            else:
                params.append(item)
        else:
            raise LaunchFileError(f'{context.path.name}: {where}: a param entry is name/value or '
                                  f'from, got {entry!r}')
    remaps = []
    for entry in body.get('remap') or []:
        if not (isinstance(entry, dict) and set(entry) == {'from', 'to'}):
            raise LaunchFileError(f'{context.path.name}: {where}: a remap entry is from/to, got '
                                  f'{entry!r}')
        remaps.append((sub(str(entry['from'])), sub(str(entry['to']))))
    output = sub(str(body.get('output', 'log')))
    if output not in OUTPUTS:
        raise LaunchFileError(f"{context.path.name}: {where}: output = '{output}'; allowed: "
                              f"{', '.join(OUTPUTS)}")
    on_exit = body.get('on_exit')
    if on_exit is not None and sub(str(on_exit)) != 'shutdown':
        raise LaunchFileError(f"{context.path.name}: {where}: on_exit = '{on_exit}'; allowed: "
                              'shutdown')
    delay = context.value(body.get('respawn_delay', 0.0))
    if isinstance(delay, bool) or not isinstance(delay, (int, float)) or delay < 0:
        raise LaunchFileError(f'{context.path.name}: {where}: respawn_delay = {delay!r}; '
                              'allowed: a number >= 0 (s)')
    name = body.get('name')
    namespace = body.get('namespace')
    return NodeAction(pkg, exe, sub(str(name)) if name is not None else None,
                      sub(str(namespace)) if namespace is not None else None,
                      tuple(params), tuple(remaps), output, on_exit is not None,
                      _flag(context, body, 'respawn', where), float(delay))


def _ament_share_dir(package: str) -> str:
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        return get_package_share_directory(package)
    except PackageNotFoundError:
        raise LaunchFileError(f"$(find-pkg-share {package}): package '{package}' not found in "
                              'the ament index (AMENT_PREFIX_PATH)') from None
