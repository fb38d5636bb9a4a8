#!/usr/bin/env python3
"""How many vehicles run in real time on this machine.

For each count N: starts a master and N vehicles, each in its namespace quadK with
its simulator and its reference controller (launch/vehicle.launch, prefixed frames,
one tf tree), in real time at the default rates (physics 1 kHz). After a warm-up it
reads every simulator's /diagnostics twice, `--duration` wall seconds apart, and
reports per vehicle the achieved physics rate (physics steps / wall time between the
two readings), the schedule resets in between (each one is a fall of more than
20 ms behind schedule, skipped rather than caught up) and the node's publication
lateness p99. A count keeps real time when every vehicle achieves at least 99 % of
its physics rate with no schedule reset.

Usage: benchmark/multi_vehicle.py [--counts 1 5 10 15 20] [--duration 20] [--no-controllers]
(from a sourced workspace, with /usr/bin/python3).
"""
import argparse
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import rosgraph
import rospy
from diagnostic_msgs.msg import DiagnosticArray

from node_benchmark import stop

PHYSICS_RATE = 1000.0


def launch_file(count, controllers, path):
    lines = ['<launch>']
    for k in range(1, count + 1):
        ns = "quad%d" % k
        position = "[%.1f, %.1f, 0.0]" % (2.0 * ((k - 1) % 10), 2.0 * ((k - 1) // 10))
        if controllers:
            lines.append('  <include file="$(find quadcopter_sim)/launch/vehicle.launch">')
        else:
            lines.append('  <include file="$(find quadcopter_sim)/launch/sim.launch">')
        lines.append('    <arg name="namespace" value="%s"/>' % ns)
        lines.append('    <arg name="base_frame" value="%s/base_link"/>' % ns)
        if controllers:
            lines.append('    <arg name="initial_position" value="%s"/>' % position)
        lines.append('  </include>')
    lines.append('</launch>')
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


class Readings(object):
    """The latest diagnostics of every simulator, with the wall time of arrival."""

    def __init__(self):
        self.lock = threading.Lock()
        self.latest = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_message, queue_size=1000)

    def on_message(self, message):
        now = time.monotonic()
        with self.lock:
            for status in message.status:
                if status.hardware_id == "quadcopter_sim" and "simulator" in status.name:
                    vehicle = status.name.split(":")[0].strip("/").split("/")[0]
                    self.latest[vehicle] = (now, {kv.key: kv.value for kv in status.values})

    def clear(self):
        with self.lock:
            self.latest = {}

    def snapshot(self):
        with self.lock:
            return dict(self.latest)


def measure(count, duration, controllers, readings, workdir):
    path = os.path.join(workdir, "vehicles_%d.launch" % count)
    launch_file(count, controllers, path)
    launch = subprocess.Popen(["roslaunch", path], stdout=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60.0 + count
        while len(readings.snapshot()) < count and time.monotonic() < deadline:
            time.sleep(0.2)
        if len(readings.snapshot()) < count:
            raise RuntimeError("only %d of %d simulators came up" % (len(readings.snapshot()), count))
        time.sleep(5.0)  # warm-up: controllers connected, take-off begun
        load0 = os.getloadavg()[0]
        first = readings.snapshot()
        time.sleep(duration)
        last = readings.snapshot()
        load1 = os.getloadavg()[0]
    finally:
        stop(launch, timeout=60)
    results = {}
    for vehicle, (t1, v1) in sorted(last.items()):
        t0, v0 = first[vehicle]
        if t1 <= t0:
            continue
        rate = (float(v1["physics steps"]) - float(v0["physics steps"])) / (t1 - t0)
        resets = float(v1["schedule resets"]) - float(v0["schedule resets"])
        results[vehicle] = (rate, resets, float(v1.get("publication lateness p99 [us]", "nan")))
    return results, (load0 + load1) / 2.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[1, 5, 10, 15, 20, 25, 30])
    parser.add_argument("--duration", type=float, default=20.0, help="wall seconds measured per count")
    parser.add_argument("--no-controllers", action="store_true", help="simulators only")
    args = parser.parse_args()
    workdir = tempfile.mkdtemp(prefix="quadcopter_sim_multi_")
    port = random.randint(20000, 40000)
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 20.0
        while not rosgraph.is_master_online() and time.time() < deadline:
            time.sleep(0.1)
        rospy.init_node("multi_vehicle_benchmark", anonymous=True, disable_signals=True)
        print("machine: %d CPUs; vehicles with%s controllers; physics %g Hz; %g s measured per count" %
              (os.cpu_count(), "out" if args.no_controllers else "", PHYSICS_RATE, args.duration))
        print("vehicles  min / median physics rate [Hz]  vehicles with schedule resets  median lateness p99 [us]"
              "  load  real time")
        kept = []
        readings = Readings()
        for count in args.counts:
            readings.clear()
            results, load = measure(count, args.duration, not args.no_controllers, readings, workdir)
            rates = [r for r, _, _ in results.values()]
            lagging = sum(1 for _, resets, _ in results.values() if resets > 0)
            ok = len(results) == count and min(rates) >= 0.99 * PHYSICS_RATE and lagging == 0
            if ok:
                kept.append(count)
            print("%8d  %12.1f / %-12.1f  %29d  %24.0f  %4.1f  %s" %
                  (count, min(rates), statistics.median(rates), lagging,
                   statistics.median(p for _, _, p in results.values()), load, "yes" if ok else "NO"))
            sys.stdout.flush()
            time.sleep(3.0)  # the previous count's processes are gone
        lost = [c for c in args.counts if c not in kept]
        below = [c for c in kept if not lost or c < min(lost)]
        print("SUMMARY: real time kept up to %s vehicles; lost at %s" %
              (max(below) if below else 0, min(lost) if lost else "none of the counts tried"))
    finally:
        rospy.signal_shutdown("done")
        master.send_signal(signal.SIGINT)
        master.wait(timeout=20)


if __name__ == "__main__":
    main()
