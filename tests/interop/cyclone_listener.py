"""A plain Cyclone DDS participant (cyclonedds, no ROS code): read the ROS 2 topic /gps/fix
(DDS topic ``rt/gps/fix``, type ``sensor_msgs::msg::dds_::NavSatFix_``, declared here in
IDL form) for a few seconds on a domain and print what it decoded as JSON.

Usage: cyclone_listener.py DOMAIN SECONDS; the Cyclone configuration comes from
CYCLONEDDS_URI as usual. ``cyclone_listener.py DOMAIN SECONDS TYPES.json`` reads every topic
TYPES.json names instead: ``{"topics": {ros_topic: [ros_type, latched]}, "types": {ros_type:
[[field, spec], ...]}}``, the field specs of each message type (as rosbags parses .msg files:
``["base", name]``, ``["name", type]``, ``["array", spec, n]``, ``["sequence", spec]``), from
which the IDL types are built here; it prints the count and the first sample of each topic.

Cyclone's built-in topic readers (DCPSParticipant, DCPSPublication) crash cyclonedds 11.0.1's
Python binding once a Fast DDS participant is discovered, so the probe reads the data topics
it is told about instead of listing what it discovered.
"""
import dataclasses
import json
import sys
import time
import types
from dataclasses import dataclass, field

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as idl
from cyclonedds.idl.types import array, float64, int8, int32, uint8, uint16, uint32
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic


@dataclass
class Time(IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename='std_msgs::msg::dds_::Header_'):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ''


@dataclass
class NavSatStatus(IdlStruct, typename='sensor_msgs::msg::dds_::NavSatStatus_'):
    status: int8 = 0
    service: uint16 = 0


@dataclass
class NavSatFix(IdlStruct, typename='sensor_msgs::msg::dds_::NavSatFix_'):
    header: Header = field(default_factory=Header)
    status: NavSatStatus = field(default_factory=NavSatStatus)
    latitude: float64 = 0.0
    longitude: float64 = 0.0
    altitude: float64 = 0.0
    position_covariance: array[float64, 9] = field(default_factory=lambda: [0.0] * 9)
    position_covariance_type: uint8 = 0


BASE = {'bool': bool, 'byte': idl.uint8, 'char': idl.uint8, 'int8': idl.int8,
        'uint8': idl.uint8, 'int16': idl.int16, 'uint16': idl.uint16, 'int32': idl.int32,
        'uint32': idl.uint32, 'int64': idl.int64, 'uint64': idl.uint64,
        'float32': idl.float32, 'float64': idl.float64, 'string': str}


def idl_type(ros_type: str, specs: dict, made: dict):
    """The IdlStruct of a ROS message type (``pkg/msg/Name`` -> ``pkg::msg::dds_::Name_``)."""
    if ros_type in made:
        return made[ros_type]

    def annotation(spec):
        kind = spec[0]
        if kind == 'base':
            return BASE[spec[1]]
        if kind == 'name':
            return idl_type(spec[1], specs, made)
        if kind == 'array':
            return idl.array[annotation(spec[1]), spec[2]]
        return idl.sequence[annotation(spec[1])]

    pkg, _, name = ros_type.split('/')
    fields = [(f, annotation(spec)) for f, spec in specs[ros_type]]
    cls = types.new_class(name + '_', (IdlStruct,), {'typename': f'{pkg}::msg::dds_::{name}_'},
                          lambda ns: ns.update({'__annotations__': dict(fields)}))
    made[ros_type] = dataclasses.dataclass(cls)
    return made[ros_type]


def summary(sample, depth: int = 2):
    """A JSON-able view of a decoded sample (nested structs to ``depth``, long lists cut)."""
    if dataclasses.is_dataclass(sample):
        if depth == 0:
            return type(sample).__name__
        return {f.name: summary(getattr(sample, f.name), depth - 1)
                for f in dataclasses.fields(sample)}
    if isinstance(sample, (list, tuple)):
        return [summary(v, depth) for v in sample[:3]] + (['...'] if len(sample) > 3 else [])
    return sample


def read_every_topic(domain: int, seconds: float, path: str) -> None:
    doc = json.loads(open(path, encoding='utf-8').read())
    participant = DomainParticipant(domain)
    made: dict = {}
    readers = {}
    for topic, (ros_type, latched) in doc['topics'].items():
        qos = [Policy.Reliability.Reliable(0), Policy.History.KeepLast(100)]
        if latched:
            qos.append(Policy.Durability.TransientLocal)
        dds_topic = Topic(participant, 'rt' + topic, idl_type(ros_type, doc['types'], made))
        readers[topic] = DataReader(participant, dds_topic, qos=Qos(*qos))
    counts = {t: 0 for t in readers}
    first = {}
    sys.stdout.write('listening\n')
    sys.stdout.flush()
    end = time.monotonic() + seconds
    while time.monotonic() < end and not ('/sim/touchdown' in first and all(counts.values())):
        for topic, reader in readers.items():
            got = reader.take(N=100)
            counts[topic] += len(got)
            if got and topic not in first:
                first[topic] = summary(got[0])
        time.sleep(0.05)
    sys.stdout.write(json.dumps({'counts': counts, 'first': first}) + '\n')


def main() -> None:
    if len(sys.argv) > 3:
        read_every_topic(int(sys.argv[1]), float(sys.argv[2]), sys.argv[3])
        return
    domain, seconds = int(sys.argv[1]), float(sys.argv[2])
    participant = DomainParticipant(domain)
    reader = DataReader(participant, Topic(participant, 'rt/gps/fix', NavSatFix),
                        qos=Qos(Policy.Reliability.Reliable(0)))
    got = []
    end = time.monotonic() + seconds
    while time.monotonic() < end and len(got) < 20:
        got += reader.take(N=50)
        time.sleep(0.05)
    sys.stdout.write(json.dumps({'received': len(got), 'first': None if not got else {
        'latitude': got[0].latitude, 'longitude': got[0].longitude,
        'frame_id': got[0].header.frame_id,
        'covariance0': got[0].position_covariance[0]}}) + '\n')


if __name__ == '__main__':
    main()
