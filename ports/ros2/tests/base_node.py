"""A rover base node written against Eclipse Cyclone DDS (PyPI `cyclonedds`), not against gotcha: the
interoperability side of ports/ros2/tests/cyclone.rs. It speaks ROS 2's conventions only: DDS topics
rt/<name>, message type names <package>::msg::dds_::<Type>_, the layouts of std_msgs/msg/String and
rosgraph_msgs/msg/Clock, and the QoS of domains/rover/ros2.txt's topics. A drive takes 3 s of the
controller's clock. Usage: base_node.py DOMAIN_ID SECONDS_TO_RUN"""
import re
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import int32, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
class String_(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


@dataclass
class Time_(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Clock_(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time_


DRIVE_SECONDS = 3


def main():
    domain, lifetime = int(sys.argv[1]), float(sys.argv[2])
    dp = DomainParticipant(domain)
    reliable = Policy.Reliability.Reliable(duration(milliseconds=100))
    states = DataWriter(
        dp,
        Topic(dp, "rt/gotcha/robot_base/state", String_),
        qos=Qos(reliable, Policy.Durability.TransientLocal, Policy.History.KeepLast(1)),
    )
    commands = DataReader(
        dp,
        Topic(dp, "rt/gotcha/robot_base/command", String_),
        qos=Qos(reliable, Policy.Durability.Volatile, Policy.History.KeepLast(8)),
    )
    clock = DataReader(
        dp,
        Topic(dp, "rt/clock", Clock_),
        qos=Qos(reliable, Policy.Durability.Volatile, Policy.History.KeepLast(1)),
    )
    now, at, target, until, reported = None, "w0-0", None, None, None

    def report(always=False):
        nonlocal reported
        state = f"GoingTo({target})" if target else f"At({at})"
        if always or state != reported:
            states.write(String_(data=state))
            reported = state

    started = time.monotonic()
    while time.monotonic() - started < lifetime:
        # Samples without data (a writer gone) carry no field: skipped.
        for sample in clock.take(N=16):
            t = getattr(sample, "clock", None)
            if t is not None and (now is None or t.sec + t.nanosec / 1e9 > now):
                now = t.sec + t.nanosec / 1e9
                if target and now >= until:
                    at, target = target, None
                report()
        if now is not None:
            for sample in commands.take(N=16):
                text = getattr(sample, "data", None)
                if text is None:
                    continue
                drive = re.fullmatch(r"GoingTo\((\S+)\)", text)
                if drive and not target:
                    target, until = drive.group(1), now + DRIVE_SECONDS
                elif text == "CLSTP":
                    target = None
                report(always=True)
        time.sleep(0.002)


if __name__ == "__main__":
    main()
