"""Shared pieces of the input fuzz tests (tests/fuzz): hypothesis settings and strategies.

Like the bag fuzzing (tests/bags/test_recovery.py): derandomized, no example database, a
bounded number of examples in ``make test``; ``AGAS_FUZZ=N`` multiplies every surface's
examples by N for a longer run (``make fuzz`` = ``AGAS_FUZZ=20``).

The documents are fuzzed structurally: a committed, valid document (YAML loaded into Python)
gets a few mutations (a value anywhere replaced by NaN, inf, a huge or negative number, a
string, a list of another length, null, a mapping; a key removed; an unknown key added),
then is written back as YAML; or its text is damaged as bytes (cut, bytes flipped, not UTF-8).
"""
from __future__ import annotations

import copy
import os

import yaml
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

FUZZ_SCALE = int(os.environ.get('AGAS_FUZZ', '1'))

FUZZ = dict(deadline=None, derandomize=True, database=None,
            suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                   HealthCheck.filter_too_much, HealthCheck.data_too_large])


def fuzz_settings(examples: int):
    """``settings`` for ``examples`` cases in ``make test`` (times ``AGAS_FUZZ``)."""
    return settings(max_examples=examples * FUZZ_SCALE, **FUZZ)


#: Numbers that break naive code: non-finite, huge, tiny, negative, zero, integer-valued.
NASTY_NUMBERS = st.sampled_from([float('nan'), float('inf'), float('-inf'), 1e308, -1e308,
                                 5e-324, -0.0, 0, -1, 2**63, -2**63, 2**64, 10**30, 1e-9])
NUMBERS = NASTY_NUMBERS | st.floats(allow_nan=True, allow_infinity=True) | \
    st.integers(-2**70, 2**70)
SCALARS = NUMBERS | st.none() | st.booleans() | st.text(max_size=12) | \
    st.sampled_from(['', 'nan', '1e999', '-5', 'C-9', 'sa', '0x10', '\u00e9\u4e2d'])
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=5) | st.dictionaries(
    st.text(max_size=8), inner, max_size=3), max_leaves=6)


def _paths(doc, prefix=()):
    """Every (path, node) of a loaded YAML document."""
    yield prefix, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _paths(v, prefix + (i,))


def _set(doc, path, value):
    if not path:
        return value
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


def _delete(doc, path):
    if not path:
        return doc
    node = doc
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]
    return doc


@st.composite
def mutated(draw, doc):
    """``doc`` with 1-3 mutations; returns (document, list of what was done)."""
    doc = copy.deepcopy(doc)
    done = []
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        path, node = draw(st.sampled_from(paths))
        kind = draw(st.sampled_from(['value', 'value', 'value', 'delete', 'unknown', 'length']))
        if kind == 'delete' and path:
            doc = _delete(doc, path)
        elif kind == 'unknown' and isinstance(node, dict):
            node[draw(st.text(min_size=1, max_size=8))] = draw(SCALARS)
        elif kind == 'length' and isinstance(node, list):
            if node and draw(st.booleans()):
                node.pop(draw(st.integers(0, len(node) - 1)))
            else:
                node.append(draw(SCALARS))
        else:
            kind = 'value'
            doc = _set(doc, path, draw(VALUES))
        done.append((kind, path))
    return doc, done


@st.composite
def damaged_text(draw, text: str) -> bytes:
    """``text`` as bytes, cut at a random offset and/or with bytes flipped or made non-UTF-8."""
    data = bytearray(text.encode('utf-8'))
    if draw(st.booleans()):
        data = data[:draw(st.integers(0, len(data)))]
    for _ in range(draw(st.integers(0, 3))):
        if data:
            data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
    if draw(st.booleans()):
        data[draw(st.integers(0, len(data))):0] = draw(st.sampled_from(
            [b'\xff', b'\xfe\xff', b'\xc3(', b'\x00', b'\xe9t\xe9', b'\t', b': [', b'&a *a']))
    return bytes(data)


def as_yaml(doc) -> bytes:
    """``doc`` written as YAML (NaN and inf as .nan / .inf), as a user's editor might."""
    return yaml.safe_dump(doc, allow_unicode=True, sort_keys=False).encode('utf-8')


def one_line(message: str) -> None:
    """A user-facing error: one non-empty line, no traceback."""
    assert message and '\n' not in message and 'Traceback' not in message, message
