#!/usr/bin/env python3
"""The offline swarm's speed (quadcopter_sim_swarm_offline): vehicle-steps per second.

For each count N: a swarm of N vehicles on a 2 m grid (config/default.yaml,
config/swarm.yaml, grid/count N), every vehicle flying with its in-process controller
to a hover setpoint 1.5 m above its start (one PoseStamped per vehicle in the input
bag), physics 1 kHz, odom 100 Hz, imu 200 Hz, tf 100 Hz, all written to one bag.
Runs the tool `--runs` times for `--duration` simulated seconds and reports the
wall time from its summary line: steps per second, vehicle-steps per second and the
real-time factor (the median run and the range).

Usage: benchmark/swarm_offline.py [--counts 1 10 100 400] [--duration 20] [--runs 3]
(from a sourced workspace, with /usr/bin/python3). Prints one table. The bags go to a
temporary directory and are deleted.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

import rosbag
import roslib.packages
import rospkg
import rospy

from swarm import SPACING, hover_setpoint  # benchmark/swarm.py: the same grid and setpoints
SUMMARY = re.compile(r"(\d+) vehicles, (\d+) steps \(([\d.e+-]+) s simulated\) in ([\d.e+-]+) s wall")


def setpoints_bag(path, count):
    with rosbag.Bag(path, "w") as bag:
        for i in range(count):
            # unstamped: from the start
            bag.write("/uav%d/setpoint" % i, hover_setpoint(i, count), rospy.Time(0, 1))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[1, 10, 100, 400])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    tool = roslib.packages.find_node("quadcopter_sim", "quadcopter_sim_swarm_offline")
    if not tool:
        sys.exit("quadcopter_sim_swarm_offline not found: build the package and source its workspace")
    share = rospkg.RosPack().get_path("quadcopter_sim")
    directory = tempfile.mkdtemp(prefix="swarm_offline_benchmark_")
    try:
        print("| vehicles | steps/s | vehicle-steps/s | real-time factor | runs (vehicle-steps/s) |")
        print("|---:|---:|---:|---:|---|")
        for count in args.counts:
            config = os.path.join(directory, "swarm_%d.yaml" % count)
            with open(config, "w") as f:
                f.write("grid: {count: %d, spacing: %g}\ncontroller: {enabled: true}\n" % (count, SPACING))
            inputs = os.path.join(directory, "setpoints_%d.bag" % count)
            setpoints_bag(inputs, count)
            rates = []
            for _ in range(args.runs):
                output = os.path.join(directory, "out.bag")
                run = subprocess.run([tool[0], "-c", os.path.join(share, "config/default.yaml"),
                                      "-c", os.path.join(share, "config/swarm.yaml"), "-c", config,
                                      "--commands-bag", inputs, "--duration", str(args.duration), "-o", output],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
                match = SUMMARY.search(run.stdout)
                if run.returncode != 0 or not match:
                    sys.exit("the run failed:\n" + run.stdout)
                vehicles, steps, simulated, wall = (int(match.group(1)), int(match.group(2)),
                                                    float(match.group(3)), float(match.group(4)))
                rates.append((steps / wall, vehicles * steps / wall, simulated / wall))
                os.remove(output)
            median = sorted(rates, key=lambda r: r[1])[len(rates) // 2]
            print("| %d | %.0f | %.3g | %.1f | %s |" % (count, median[0], median[1], median[2],
                                                      ", ".join("%.3g" % r[1] for r in rates)))
            sys.stdout.flush()
    finally:
        shutil.rmtree(directory)


if __name__ == "__main__":
    main()
