"""Fuzzing the live nodes: parameters set at run time, and /sas/design and /sas/evaluate
requests (NaN, inf, huge, negative, wrong lengths).

Parameters go through each node's parameter service (``/<node>/set_parameters``, what
``ros2 param set`` calls): random names (declared or not), types and values. Property: every
update is answered, a refused one with a reason; the node keeps every parameter inside its
declared range and keeps serving. Requests: the pure validation (``service.parse_request``)
returns a request or raises the one-line ``<field> = <value>: <rule>``; a validated
evaluation runs to a result (``success`` true or false), never an exception; and a live
``sas_design_node`` answers every fuzzed request message and then still serves."""
from __future__ import annotations

import importlib
import math

import pytest
from fuzz_inputs import NASTY_NUMBERS, NUMBERS, VALUES, fuzz_settings, one_line
from hypothesis import event, given
from hypothesis import strategies as st

pytestmark = pytest.mark.ros

#: (module, class) of every node that declares a parameter table
NODES = [
    ('agas_sim.nodes.dynamics_node', 'DynamicsNode'),
    ('agas_sim.nodes.gps_node', 'GpsNode'),
    ('agas_sim.nodes.compass_node', 'CompassNode'),
    ('agas_sim.nodes.pma_node', 'PmaNode'),
    ('agas_guidance.nodes.guidance_node', 'GuidanceNode'),
    ('sas_optimizer.nodes.sas_design_node', 'SasDesignNode'),
    ('agas_tools.bag_recorder', 'BagRecorder'),
]


def _parameter_value(draw, kind):
    from rcl_interfaces.msg import ParameterType, ParameterValue
    v = ParameterValue(type=kind)
    if kind == ParameterType.PARAMETER_BOOL:
        v.bool_value = draw(st.booleans())
    elif kind == ParameterType.PARAMETER_INTEGER:
        v.integer_value = draw(st.integers(-2**63, 2**63 - 1) | st.sampled_from([0, -1, 1, 3]))
    elif kind == ParameterType.PARAMETER_DOUBLE:
        v.double_value = draw(st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
            [float('nan'), float('inf'), -1.0, 0.0, 1e-9, 1e308, 0.5, 2.0, 50.0]))
    elif kind == ParameterType.PARAMETER_STRING:
        v.string_value = draw(st.text(max_size=12) | st.sampled_from(['', 'calm', 'sa', 'C-9']))
    elif kind == ParameterType.PARAMETER_DOUBLE_ARRAY:
        v.double_array_value = draw(st.lists(st.floats(allow_nan=True, allow_infinity=True),
                                             max_size=5))
    elif kind == ParameterType.PARAMETER_STRING_ARRAY:
        v.string_array_value = draw(st.lists(st.text(max_size=4), max_size=3))
    return v


@pytest.fixture
def live_node(ros_context, executor, spin_until, tmp_path, request):
    """The node of ``request.param`` with its default parameters, and a client of its
    parameter services."""
    from rcl_interfaces.srv import GetParameters, SetParameters
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    module_name, cls_name = request.param
    module = importlib.import_module(module_name)
    overrides = [Parameter('output', value=str(tmp_path / 'bag'))] \
        if cls_name == 'BagRecorder' else []
    node = getattr(module, cls_name)(context=ros_context, parameter_overrides=overrides)
    probe = Node('param_fuzzer', context=ros_context)
    executor.add_node(node)
    executor.add_node(probe)
    name = node.get_fully_qualified_name()
    setter = probe.create_client(SetParameters, f'{name}/set_parameters')
    getter = probe.create_client(GetParameters, f'{name}/get_parameters')
    assert spin_until(lambda: setter.service_is_ready() and getter.service_is_ready(), 10.0)
    return node, module.PARAMS, setter, getter


@pytest.mark.parametrize('live_node', NODES, indirect=True, ids=[c for _, c in NODES])
@fuzz_settings(40)
@given(data=st.data())
def test_parameters_set_at_run_time_are_checked_and_the_node_keeps_running(
        live_node, spin_until, data):
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import GetParameters, SetParameters
    from agas_common.params import _TYPES
    node, table, setter, getter = live_node
    types = {p.name: _TYPES[p.type][0] for p in table}
    types['use_sim_time'] = ParameterType.PARAMETER_BOOL
    writable = [p.name for p in table if not p.read_only] + ['use_sim_time']
    updates = []
    for _ in range(data.draw(st.integers(1, 3))):
        # mostly the parameters that can change at run time, with their own type
        name = data.draw(st.sampled_from(writable) | st.sampled_from(list(types))
                         | st.text(min_size=1, max_size=8))
        kind = data.draw(st.sampled_from([types.get(name, 1)] * 3 + [1, 2, 3, 4, 8, 9]))
        updates.append(ParameterMsg(name=name, value=_parameter_value(data.draw, kind)))
    future = setter.call_async(SetParameters.Request(parameters=updates))
    assert spin_until(future.done, 10.0), 'set_parameters not answered'
    for result in future.result().results:
        assert result.successful or result.reason, updates
        event('accepted' if result.successful else 'refused')
    # every declared parameter still inside its declared range, and the node answers
    got = getter.call_async(GetParameters.Request(names=[p.name for p in table]))
    assert spin_until(got.done, 10.0), 'node stopped answering'
    for p, value in zip(table, got.result().values, strict=True):
        assert value.type != ParameterType.PARAMETER_NOT_SET, p.name
        current = node.get_parameter(p.name).value
        assert p.check(current) is None, (p.name, current)


# --- /sas/design and /sas/evaluate requests -------------------------------------------

def _request_fields():
    from sas_optimizer.service import DesignSasRequest
    return list(DesignSasRequest.model_fields)


PAIRS = st.lists(NUMBERS, min_size=0, max_size=4)   # 2 is the right length


@st.composite
def request_mappings(draw):
    """A request mapping: a few fields with nasty values (any type, any length)."""
    fields = _request_fields()
    out = {'fc': draw(st.sampled_from([1, 5, 9, 0, 16, 17, -1, 2**31, '1', 'custom', 1.5]))}
    for name in draw(st.lists(st.sampled_from(fields), max_size=4, unique=True)):
        if name.endswith(('bounds', 'bounds_s')):
            out[name] = draw(PAIRS | VALUES)
        elif name == 'hold':
            out[name] = draw(st.lists(st.sampled_from(['Kq', 'Kn', 'Kdelta', 'K', '']),
                                      max_size=4) | VALUES)
        else:
            out[name] = draw(NASTY_NUMBERS | NUMBERS | VALUES)
    return out


@fuzz_settings(400)
@given(fields=request_mappings(), evaluate=st.sampled_from([None, True]))
def test_request_validation_gives_a_request_or_a_one_line_error(fields, evaluate):
    from sas_optimizer import service
    try:
        req = service.parse_request(fields, evaluate=evaluate)
    except service.RequestError as exc:
        one_line(str(exc))
        assert str(exc).startswith((f'{exc.field} = ', f'{exc.field}: ')), str(exc)
        event('refused')
        return
    assert isinstance(req, service.DesignRequest)
    assert all(math.isfinite(g) for g in req.gains)
    event('accepted')


WIDE = st.floats(-1e6, 1e6) | st.sampled_from([0.0, 1e-12, -1e-12, 1e6, -1e6])


@st.composite
def evaluations(draw):
    """Mostly valid evaluations: any gains, table or custom conditions with wide values."""
    out = {'kq': draw(WIDE), 'kn': draw(WIDE), 'kdelta': draw(WIDE),
           'order': draw(st.sampled_from([9, 13, 14]))}
    if draw(st.booleans()):
        out['fc'] = draw(st.sampled_from([1, 2, 5, 9, 13, 16]))
    else:
        out.update(fc=0, u0_ft_s=draw(st.floats(1.0, 1e4)), qbar_psf=draw(st.floats(0, 1e4)),
                   mach=draw(st.floats(0, 10)), altitude_ft=draw(st.floats(-1e3, 1e5)),
                   z_alpha=draw(WIDE), m_alpha=draw(WIDE), m_q=draw(WIDE), z_delta=draw(WIDE),
                   m_delta=draw(WIDE.filter(lambda v: v != 0)))
    for name in draw(st.lists(st.sampled_from(['rate_limit_rad_s', 'rating_w_q',
                                               'rating_w_nz', 'prefilter_omega_rad_s']),
                              max_size=2, unique=True)):
        out[name] = draw(st.floats(1e-9, 1e6))
    return out


@fuzz_settings(60)
@given(fields=evaluations() | request_mappings())
def test_validated_evaluations_run_to_a_result(fields):
    """What the worker runs: success or a failed result with a message, never an exception."""
    from sas_optimizer import service
    try:
        req = service.parse_request(fields, evaluate=True)
    except service.RequestError:
        event('refused')
        return
    out = service.run_request(req)
    assert isinstance(out['success'], bool) and isinstance(out['message'], str)
    if out['success']:
        assert math.isfinite(out['rating']) and out['rating'] > 0
    else:
        one_line(out['message'])
    event(f"ran: success {out['success']}")


@st.composite
def request_messages(draw):
    from agas_interfaces.srv import DesignSas
    floats = NASTY_NUMBERS.map(float) | st.floats(allow_nan=True, allow_infinity=True)
    msg = DesignSas.Request(fc=draw(st.sampled_from([1, 5, 0, 17, -5, 2**31 - 1])),
                            order=draw(st.sampled_from([0, 9, 11, 13, 255])))
    for name in draw(st.lists(st.sampled_from(
            ['u0_ft_s', 'qbar_psf', 'z_alpha', 'm_delta', 'kq', 'kn', 'kdelta',
             'rate_limit_rad_s', 'prefilter_omega_rad_s', 'rating_w_q', 'rating_w_nz']),
            max_size=3, unique=True)):
        setattr(msg, name, draw(floats))
    for name in draw(st.lists(st.sampled_from(['kp_bounds', 'tl_bounds_s', 'ti_bounds_s']),
                              max_size=2, unique=True)):
        setattr(msg, name, [draw(floats), draw(floats)])
    msg.hold = draw(st.lists(st.sampled_from(['Kq', 'Kn', 'Kdelta', 'x', '']), max_size=4))
    msg.n_starts = draw(st.sampled_from([0, 1, 65535]))
    msg.max_evals = draw(st.sampled_from([0, 1, 2**32 - 1]))
    msg.evaluate = draw(st.booleans())
    msg.optimize_ti = draw(st.booleans())
    return msg


@pytest.fixture
def sas_node(ros_context, executor, spin_until):
    from agas_interfaces.srv import DesignSas
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from sas_optimizer.nodes.sas_design_node import SasDesignNode
    node = SasDesignNode(context=ros_context, parameter_overrides=[
        Parameter('workers', value=1), Parameter('time_limit_s', value=3.0)])
    probe = Node('request_fuzzer', context=ros_context)
    clients = {s: probe.create_client(DesignSas, f'/sas/{s}') for s in ('design', 'evaluate')}
    executor.add_node(node)
    executor.add_node(probe)
    assert spin_until(lambda: all(c.service_is_ready() for c in clients.values()), 10.0)
    return clients


@fuzz_settings(30)
@given(msg=request_messages(), service_name=st.sampled_from(['design', 'evaluate']))
def test_the_live_node_answers_every_fuzzed_request(sas_node, spin_until, msg, service_name):
    future = sas_node[service_name].call_async(msg)
    assert spin_until(future.done, 30.0), 'request not answered'
    r = future.result()
    assert r.success or r.message
    one_line(r.message or 'ok')
    event('served' if r.success else r.message.split(' ')[0])


def test_the_live_node_serves_after_the_fuzzing(sas_node, spin_until):
    from agas_interfaces.srv import DesignSas
    bad = sas_node['evaluate'].call_async(DesignSas.Request(fc=1, kq=math.nan))
    good = sas_node['evaluate'].call_async(DesignSas.Request(fc=1, kq=-0.24, kdelta=-0.63))
    assert spin_until(lambda: bad.done() and good.done(), 30.0)
    assert not bad.result().success and bad.result().message.startswith('kq = nan: ')
    assert good.result().success
