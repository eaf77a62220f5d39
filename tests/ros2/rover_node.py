"""The rover's functional layer as a ROS 2 node written against Eclipse Cyclone DDS (PyPI `cyclonedds`),
not against gotcha: the interoperability side of tests/ros2.rs. It speaks ROS 2's conventions only: DDS
topics rt/<name> (the names of domains/rover/ros2.txt), message type names <package>::msg::dds_::<Type>_,
the layouts of std_msgs/msg/String and rosgraph_msgs/msg/Clock, and the QoS ros2.txt documents. Its rover
is the seed's, on a grid without obstacles (gotcha's core::sim durations): a grid step takes 10 s and one
battery unit, the PTU slews 20 degrees a second (rounded up to whole seconds), a picture takes 2 s, a
transmission 5 s. It prints what it does, one line each: `picture FILE WAYPOINT HEADING`, `sent FILE`.
Usage: rover_node.py DOMAIN_ID ROS2_TXT SECONDS_TO_RUN"""
import math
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


STEP_SECONDS, STEP_ENERGY, PTU_DEGREES_PER_SECOND, PICTURE_SECONDS, COMM_SECONDS = 10, 1, 20, 2, 5


def cell(name, prefix):
    """`w4-5` -> (4, 5); headings may be negative: `h-10--5` -> (-10, -5)."""
    m = re.fullmatch(prefix + r"(-?\d+)-(-?\d+)", name)
    return (int(m.group(1)), int(m.group(2))) if m else None


def manhattan(a, b):
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def value(text):
    """`Communicating(f1)` -> ("Communicating", ["f1"])."""
    m = re.fullmatch(r"(\w+)(?:\((.*)\))?", text.strip())
    if not m:
        return None, []
    return m.group(1), [a.strip() for a in (m.group(2) or "").split(",") if a.strip()]


class Rover:
    """The devices' state: an activity per device, its end and what it leaves behind."""

    def __init__(self):
        self.at, self.ptu, self.battery = (0, 0), (0, 0), 100
        self.running = {}  # device -> [activity text, start, end, target, shown]

    def command(self, device, text, now):
        name, args = value(text)
        if device in self.running or not args:
            return  # busy, or not an activity: refused, answered by the unchanged state
        target = None
        if device == "RobotBase" and name == "GoingTo" and cell(args[0], "w"):
            target = cell(args[0], "w")
            steps = manhattan(self.at, target)
            if steps * STEP_ENERGY > self.battery:
                return
            self.battery -= steps * STEP_ENERGY
            seconds = steps * STEP_SECONDS
        elif device == "PTU" and name == "PointingTo" and cell(args[0], "h"):
            target = cell(args[0], "h")
            seconds = math.ceil(manhattan(self.ptu, target) / PTU_DEGREES_PER_SECOND)
        elif device == "Camera" and name == "TakingPicture":
            seconds = PICTURE_SECONDS
            print(f"picture {args[0]} w{self.at[0]}-{self.at[1]} h{self.ptu[0]}-{self.ptu[1]}", flush=True)
        elif device == "Communication" and name == "Communicating":
            seconds = COMM_SECONDS
            print(f"sent {args[0]}", flush=True)
        else:
            return
        self.running[device] = [text, now, now + seconds, target, False]

    def stop(self, device, now):
        activity = self.running.pop(device, None)
        if device == "RobotBase" and activity:
            _, start, end, target, _ = activity
            total = manhattan(self.at, target)
            done = min(total, int(total * (now - start) / max(end - start, 1e-9)))
            for _ in range(done):  # along the path, x first as core::sim goes
                dx = (target[0] > self.at[0]) - (target[0] < self.at[0])
                step = (dx, 0) if dx else (0, (target[1] > self.at[1]) - (target[1] < self.at[1]))
                self.at = (self.at[0] + step[0], self.at[1] + step[1])

    def state(self, device, now):
        if device == "Power":
            return f"Level({self.battery})"
        activity = self.running.get(device)
        if activity:
            text, _, end, target, shown = activity
            if now < end or not shown:
                activity[4] = True  # an activity that takes no time is still reported once
                return text
            del self.running[device]
            if device == "RobotBase":
                self.at = target
            elif device == "PTU":
                self.ptu = target
        if device == "RobotBase":
            return f"At(w{self.at[0]}-{self.at[1]})"
        if device == "PTU":
            return f"At(h{self.ptu[0]}-{self.ptu[1]})"
        return "Idle"


def main():
    domain, routes, lifetime = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
    dp = DomainParticipant(domain)
    reliable = Policy.Reliability.Reliable(duration(milliseconds=100))
    latched = Qos(reliable, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
    commands_qos = Qos(reliable, Policy.Durability.Volatile, Policy.History.KeepLast(8))
    devices = {}  # timeline -> (command reader, state writer, last report)
    for line in open(routes):
        fields = line.split("#")[0].split()
        if len(fields) == 3:
            timeline, command, state = fields
            devices[timeline] = [
                DataReader(dp, Topic(dp, "rt" + command, String_), qos=commands_qos),
                DataWriter(dp, Topic(dp, "rt" + state, String_), qos=latched),
                None,
            ]
    clock = DataReader(dp, Topic(dp, "rt/clock", Clock_), qos=latched)
    rover, now = Rover(), None

    def report(timeline, always=False):
        state = rover.state(timeline, now)
        if always or state != devices[timeline][2]:
            devices[timeline][1].write(String_(data=state))
            devices[timeline][2] = state

    started = time.monotonic()
    while time.monotonic() - started < lifetime:
        ticked = False
        # Samples without data (a writer gone) carry no field: skipped.
        for sample in clock.take(N=16):
            t = getattr(sample, "clock", None)
            if t is not None and t.sec + t.nanosec / 1e9 != now:
                now, ticked = t.sec + t.nanosec / 1e9, True
        if now is not None:
            for timeline, (commands, _, _) in devices.items():
                if ticked:
                    report(timeline)
                for sample in commands.take(N=16):
                    text = getattr(sample, "data", None)
                    if text is None:
                        continue
                    if text in ("CLSTP", "CINIT"):
                        rover.stop(timeline, now)
                    else:
                        rover.command(timeline, text, now)
                    report(timeline, always=True)
        time.sleep(0.002)


if __name__ == "__main__":
    main()
