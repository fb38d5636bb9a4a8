#!/usr/bin/env python3
"""Achieved real-time factor of the node's own recording, with every message in the bag.

The node records its own outputs with the package's bag writer (record/path); its bag
sink blocks the physics thread rather than drop when the writer lags, so the
recording is lossless at any requested factor and the node runs only as fast as it
can write. For each requested factor this starts the node as /clock source
(publish_clock, real_time_factor F, start_paused), recording odom, imu, tf,
rotor_speeds and /clock as own_recording.test does, unpauses it, lets it run for
--duration seconds of wall time and stops it (which closes the bag). Then:

- achieved factor: simulated time / wall time between the first and the last
  /diagnostics message of the run (the node publishes them every 0.5 s of wall time;
  each is timed at its arrival here);
- every message present: for each topic, the count in the bag's index equals
  T / period + 1, where T is the last stamp of the bag (the record time of a message
  is its stamp), as own_recording.test checks (it also checks every gap; reading tens
  of millions of messages back in Python would take longer than the run).

With --offline, each run is followed by the offline tool on the same machine at the
same time (the default outputs, no /clock, 100 simulated seconds) as a baseline: its
steps per second x the time step is the factor it reaches.

Usage: benchmark/own_recording.py [--factors 500 2000 100000] [--duration 5] [--runs 1]
       [--offline] [--no-clock] [--dir DIR]
(run from a sourced workspace: `source <ws>/devel/setup.bash`). The bags go to a
temporary directory under --dir (default: the system's temporary directory) and are
removed after counting; at a factor of 1000 a second of wall time writes about 200 MB.
"""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import rosbag
import roslib.packages
import rosparam
import rospkg

NS = "/quadcopter"
TIME_STEP = 0.001  # the default physics step [s]
# Every recorded output with its period in simulated time [ns] (the default rates).
PERIODS = {NS + "/odom": 10000000, NS + "/imu": 5000000, NS + "/rotor_speeds": 10000000, "/tf": 10000000,
           "/clock": 1000000}


def executable(name):
    return roslib.packages.find_node("quadcopter_sim", name)[0]


def default_config():
    return os.path.join(rospkg.RosPack().get_path("quadcopter_sim"), "config", "default.yaml")


def wait_until(condition, timeout, period=0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(period)
    return condition()


def node_run(rospy, factor, duration, bag_path, clock, clock_rate, source):
    from diagnostic_msgs.msg import DiagnosticArray
    from std_srvs.srv import Empty

    try:
        rospy.delete_param(NS)
    except KeyError:
        pass
    for params, ns in rosparam.load_file(default_config(), default_namespace=NS + "/sim"):
        rosparam.upload_params(ns, params)
    topics = ["odom", "imu", "tf", "rotor_speeds"] + (["clock"] if clock else [])
    rospy.set_param("/use_sim_time", source)
    for key, value in (("publish_clock", source), ("real_time_factor", float(factor)), ("start_paused", True),
                       ("record/path", bag_path), ("record/topics", topics)):
        rospy.set_param(NS + "/sim/" + key, value)
    if clock_rate:
        rospy.set_param(NS + "/sim/clock_rate", float(clock_rate))

    samples = []  # (arrival [s, monotonic], simulated time [s], schedule resets)

    def on_diagnostics(message):
        arrival = time.monotonic()
        for status in message.status:
            if "simulator" not in status.name:
                continue
            values = {kv.key: kv.value for kv in status.values}
            if "simulated time [s]" in values:
                samples.append((arrival, float(values["simulated time [s]"]), float(values["schedule resets"])))

    sub = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics, queue_size=100)
    node = subprocess.Popen([executable("quadcopter_sim_node"), "__ns:=" + NS, "__name:=sim"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        rospy.wait_for_service(NS + "/sim/unpause", timeout=60.0)
        rospy.ServiceProxy(NS + "/sim/unpause", Empty)()
        start = time.monotonic()
        time.sleep(duration)
        node.send_signal(signal.SIGINT)  # stops the physics thread and closes the bag
        node.wait(timeout=120)
    finally:
        if node.poll() is None:
            node.kill()
        sub.unregister()
    run = [s for s in samples if s[0] > start + 0.25 and s[1] > 0.0]
    if len(run) < 2:
        raise RuntimeError("fewer than two /diagnostics messages in the run")
    achieved = (run[-1][1] - run[0][1]) / (run[-1][0] - run[0][0])
    resets = run[-1][2] - run[0][2]

    with rosbag.Bag(bag_path) as bag:
        info = bag.get_type_and_topic_info().topics
        # The stamps: simulated time (the /clock source; the initial state's record time
        # is 1 ns, a bag cannot hold 0), or the ROS time at start + simulated time.
        start_ns = 0 if source else int(round(bag.get_start_time() * 1e9))
        end_ns = int(round(bag.get_end_time() * 1e9)) - start_ns
        size = os.path.getsize(bag_path)
    os.unlink(bag_path)
    periods = dict(PERIODS)
    if clock_rate:
        periods["/clock"] = int(round(1e9 / clock_rate))
    expected = {t: end_ns // p + 1 for t, p in periods.items() if clock or t != "/clock"}
    counts = {t: (info[t].message_count if t in info else 0) for t in expected}
    # On the wall clock a schedule reset moves the stamps' origin to keep them on ROS
    # time (docs/time.md), so the stamps cannot be counted against the periods there.
    missing = {t.rsplit("/", 1)[-1]: expected[t] - counts[t] for t in expected} if source else None
    return {"achieved": achieved, "simulated": end_ns * 1e-9 if source else run[-1][1], "resets": resets,
            "size": size, "messages": sum(counts.values()), "missing": missing}


def offline_rate(workdir, duration=100.0):
    csv = os.path.join(workdir, "hover.csv")
    with open(csv, "w") as f:
        f.write("0, 620, 621, 620, 621\n")
    out = subprocess.check_output([executable("quadcopter_sim_offline"), "-c", default_config(), "--commands-csv",
                                   csv, "-o", os.path.join(workdir, "offline.bag"), "-d", str(duration)],
                                  universal_newlines=True)
    os.unlink(os.path.join(workdir, "offline.bag"))
    return float(out.split("(")[2].split(" steps/s")[0])  # "... in W s wall (R steps/s); ..."


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--factors", type=float, nargs="+", default=[500, 2000, 100000],
                        help="requested real-time factors (a very high one: as fast as the recording goes)")
    parser.add_argument("--duration", type=float, default=5.0, help="wall seconds per run")
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--offline", action="store_true", help="the offline tool's rate after each run")
    parser.add_argument("--no-clock", action="store_true", help="do not record /clock (1 kHz of simulated time)")
    parser.add_argument("--clock-rate", type=float, default=None, help="the node's clock_rate [Hz] (default: every step)")
    parser.add_argument("--wall", action="store_true",
                        help="the node on the wall clock (no /clock source, /use_sim_time false; no /clock recorded; "
                             "the stamps follow ROS time, so the messages are not counted)")
    parser.add_argument("--dir", default=None, help="where the bags are written")
    args = parser.parse_args()

    port = random.randint(20000, 40000)
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    workdir = tempfile.mkdtemp(prefix="quadcopter_sim_own_recording_", dir=args.dir)
    try:
        import rosgraph
        if not wait_until(lambda: rosgraph.Master("/own_recording").is_online(), 20.0):
            raise RuntimeError("the ROS master did not come up")
        import rospy
        # Before /use_sim_time is set: this process stays on the wall clock (and does not
        # subscribe to the node's /clock).
        rospy.init_node("own_recording_benchmark", disable_signals=True)
        print("requested  run  achieved factor  simulated [s]  messages  bag [MB]  resets  every message%s"
              % ("  offline factor" if args.offline else ""))
        for factor in args.factors:
            for r in range(args.runs):
                result = node_run(rospy, factor, args.duration, os.path.join(workdir, "own.bag"),
                                  not (args.no_clock or args.wall), args.clock_rate, not args.wall)
                missing = result["missing"]
                verdict = ("n/a (wall clock)" if missing is None else "yes" if all(v == 0 for v in missing.values())
                           else "NO: missing " + " ".join("%s=%d" % kv for kv in sorted(missing.items())))
                line = "%9g  %3d  %15.0f  %13.1f  %8d  %8.0f  %6d  %s" % (
                    factor, r + 1, result["achieved"], result["simulated"], result["messages"], result["size"] / 1e6,
                    result["resets"], verdict)
                if args.offline:
                    line += "  %14.0f" % (offline_rate(workdir) * TIME_STEP)
                print(line)
                sys.stdout.flush()
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
        master.send_signal(signal.SIGINT)
        try:
            master.wait(timeout=10)
        except subprocess.TimeoutExpired:
            master.kill()


if __name__ == "__main__":
    main()
