#!/usr/bin/env python3
"""Highest real-time factor at which rosbag record receives every message.

For each factor: starts a master, the simulator as /clock source at that factor
with the default output rates, and `rosbag record` of all its outputs (odom, imu,
rotor_speeds, tf and /clock; --no-clock leaves the 1 kHz /clock out); lets it run for
a fixed simulated duration; then counts the messages in the bag whose stamps lie
in a window away from the start and the end, against duration x rate. /clock's rate
is 1 kHz of simulated time; with config/default.yaml's clock_wall_rate > 0, above
that many messages per wall second the node throttles /clock to one every
ceil(factor x 1000 / clock_wall_rate) steps (docs/time.md), the rate it is counted
against there.

Usage: benchmark/lossless_rtf.py [--factors 10 50 100 200] [--duration 10] [--runs 3] [--no-clock]
(run from a sourced workspace: `source <ws>/devel/setup.bash`).
"""
import argparse
import math
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

import rosbag
import roslib.packages
import rospkg
import yaml

RATES = {"odom": 100.0, "imu": 200.0, "rotor_speeds": 100.0, "tf": 100.0, "clock": 1000.0}
NS = "quadcopter"


def run(factor, duration, workdir, clock):
    port = random.randint(20000, 40000)
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port)
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    processes = [master]
    try:
        for _ in range(100):
            if subprocess.call(["rosparam", "list"], env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL) == 0:
                break
            time.sleep(0.1)
        default = os.path.join(rospkg.RosPack().get_path("quadcopter_sim"), "config", "default.yaml")
        subprocess.check_call(["rosparam", "set", "/use_sim_time", "true"], env=env)
        subprocess.check_call(["rosparam", "load", default, "/%s/sim" % NS], env=env)
        # Started paused and unpaused once rosbag is connected: at a high factor the
        # window below passes in a fraction of a second, less than the time the node's
        # publishers take to connect to rosbag.
        for key, value in (("publish_clock", "true"), ("real_time_factor", str(factor)), ("start_paused", "true")):
            subprocess.check_call(["rosparam", "set", "/%s/sim/%s" % (NS, key), value], env=env)
        bag = os.path.join(workdir, "rtf_%g.bag" % factor)
        topics = ["/%s/odom" % NS, "/%s/imu" % NS, "/%s/rotor_speeds" % NS, "/tf"] + (["/clock"] if clock else [])
        record = subprocess.Popen(["rosbag", "record", "-O", bag] + topics, env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        processes.append(record)
        time.sleep(2.0)  # let rosbag register its subscriptions first
        node = subprocess.Popen([roslib.packages.find_node("quadcopter_sim", "quadcopter_sim_node")[0], "__ns:=/" + NS, "__name:=sim"],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        processes.append(node)
        time.sleep(2.0)  # the node's publishers connect to rosbag while it is paused
        for _ in range(200):
            if subprocess.call(["rosservice", "call", "/%s/sim/unpause" % NS], env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL) == 0:
                break
            time.sleep(0.1)
        else:
            raise RuntimeError("the simulator did not come up")
        time.sleep((duration + 2.0) / factor + 1.5)
        node.send_signal(signal.SIGINT)
        node.wait(timeout=20)
        time.sleep(1.0)
        record.send_signal(signal.SIGINT)
        record.wait(timeout=20)
    finally:
        for p in processes:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
    # Count stamps in [0.5, 0.5 + duration - 1] of simulated time.
    start, end = 0.5, 0.5 + duration - 1.0
    rates = {k: v for k, v in RATES.items() if clock or k != "clock"}
    if clock:
        with open(default) as f:
            wall_rate = float(yaml.safe_load(f)["clock_wall_rate"])
        if factor > 1.0 and wall_rate > 0.0:
            # One /clock per gap of wall time at the factor, in whole steps of 1 ms.
            rates["clock"] = RATES["clock"] / max(1, math.ceil(factor * RATES["clock"] / wall_rate * (1.0 - 1e-9)))
    counts = dict.fromkeys(rates, 0)
    with rosbag.Bag(bag) as b:
        for topic, msg, _ in b.read_messages():
            name = topic.rsplit("/", 1)[-1]
            stamps = ([t.header.stamp for t in msg.transforms] if name == "tf" else
                      [msg.clock] if name == "clock" else [msg.header.stamp])
            for s in stamps:
                if start <= s.to_sec() < end:
                    counts[name] += 1
    os.unlink(bag)
    lost = {k: round((end - start) * rates[k]) - counts[k] for k in rates}
    return lost


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--factors", type=float, nargs="+", default=[10, 50, 100, 150, 200, 300, 500])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--no-clock", action="store_true", help="do not record /clock (1 kHz)")
    args = parser.parse_args()
    workdir = tempfile.mkdtemp(prefix="quadcopter_sim_rtf_")
    print("factor  run  lost messages per topic (negative = more than expected)")
    for factor in args.factors:
        for r in range(args.runs):
            lost = run(factor, args.duration, workdir, not args.no_clock)
            ok = all(abs(v) <= 1 for v in lost.values())  # duration x rate, +-1 per topic
            print("%6g  %3d  %s  %s" % (factor, r + 1, "LOSSLESS" if ok else "LOST    ",
                                         " ".join("%s=%d" % kv for kv in sorted(lost.items()))))
            sys.stdout.flush()


if __name__ == "__main__":
    main()
