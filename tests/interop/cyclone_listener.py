"""A plain Cyclone DDS participant (cyclonedds, no ROS code): read the ROS 2 topic /gps/fix
(DDS topic ``rt/gps/fix``, type ``sensor_msgs::msg::dds_::NavSatFix_``, declared here in
IDL form) for a few seconds on a domain and print what it decoded as JSON.

Usage: cyclone_listener.py DOMAIN SECONDS; the Cyclone configuration comes from
CYCLONEDDS_URI as usual. (Cyclone's built-in topic readers, DCPSParticipant and
DCPSPublication, crash cyclonedds 11.0.1's Python binding once a Fast DDS participant is
discovered, so this probe reads the data topic only.)
"""
import json
import sys
import time
from dataclasses import dataclass, field

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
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


def main() -> None:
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
