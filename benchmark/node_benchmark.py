#!/usr/bin/env python3
"""Node figures: CPU, publication timing, memory, command-to-state latency, offline rate.

1. Real time, physics 1 kHz, the default output rates (odom 100 Hz, imu 200 Hz, tf and
   rotor_speeds 100 Hz), one subscriber per topic (this script, rospy): the CPU time of
   the node process over the run as a percentage of one core (utime + stime of
   /proc/<pid>/stat), its VmRSS at the end, and for every message received the delay
   "receive wall time - header stamp". The stamp is the ideal time of the state (ROS
   time at start + k * 1 ms, the node's absolute schedule), so the delay is the
   lateness against the ideal schedule plus publishing, TCP transport and rospy's
   deserialisation: an upper bound of the node's own jitter. The node's own figure,
   the target's: its diagnostics time every publish() call against the message's
   deadline on the monotonic clock (publication lateness p50 / p99 / max, since the
   start). Then the same run with no subscriber (CPU only): the cost of publishing.
2. Command-to-state latency, with the reference controller in a separate process and
   as nodelets in one manager: rotor_speeds published at 1 kHz (one per physics step),
   the controller answering every odom message with a command stamped with the odom's
   stamp S; the first rotor_speeds message carrying exactly that command has stamp S'.
   S' - S, in physics periods, is the time from the state to the first state computed
   with the command (odom transport + controller + command transport + the wait for
   the next step): 1 period when the loop closes within one step.
3. Offline: quadcopter_sim_offline on a constant command with the default outputs
   written to a bag; the steps/s it prints.

Usage: benchmark/node_benchmark.py [--duration 30] [--latency-duration 15] [--runs 3]
(from a sourced workspace, with /usr/bin/python3).
"""
import argparse
import json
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
import roslib.packages
import rospkg
import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from tf2_msgs.msg import TFMessage
from geometry_msgs.msg import PoseStamped
from diagnostic_msgs.msg import DiagnosticArray

from quadcopter_sim.msg import RotorSpeeds

NS = "quadcopter"
CLK_TCK = os.sysconf("SC_CLK_TCK")


def percentile(values, p):
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(round(p / 100.0 * (len(s) - 1))))]


def cpu_seconds(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / float(CLK_TCK)  # utime, stime


def vm_rss_mb(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


class Master(object):
    """A private rosmaster on a random port; os.environ points at it."""

    def __enter__(self):
        self.port = random.randint(20000, 40000)
        os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % self.port
        self.process = subprocess.Popen(["rosmaster", "--core", "-p", str(self.port)], stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)
        deadline = time.time() + 20.0
        while not rosgraph.is_master_online() and time.time() < deadline:
            time.sleep(0.1)
        return self

    def __exit__(self, *args):
        stop(self.process)


def stop(process, timeout=15):
    """SIGINT (as Ctrl-C: roslaunch and the nodes shut down cleanly), then SIGKILL."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def executable(name):
    """The package's executable in the sourced workspace (rosrun would also search the
    source directory, and ask which one when a second build lies inside it)."""
    return roslib.packages.find_node("quadcopter_sim", name)[0]


def load_defaults(extra):
    default = os.path.join(rospkg.RosPack().get_path("quadcopter_sim"), "config", "default.yaml")
    subprocess.check_call(["rosparam", "load", default, "/%s/sim" % NS])
    for key, value in extra.items():
        subprocess.check_call(["rosparam", "set", "/%s/sim/%s" % (NS, key), str(value)])


def real_time_run(duration, subscribe, relays=False):
    """CPU %, VmRSS and per-topic delays of one real-time run; with `relays`, the
    subscribers are C++ ones (topic_tools relay, one per topic) instead of this script."""
    with Master():
        load_defaults({})
        node = subprocess.Popen([executable("quadcopter_sim_node"), "__ns:=/" + NS, "__name:=sim"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        relay_processes = []
        if relays:
            for topic in ("/%s/odom" % NS, "/%s/imu" % NS, "/tf", "/%s/rotor_speeds" % NS):
                relay_processes.append(subprocess.Popen(
                    [roslib.packages.find_node("topic_tools", "relay")[0], topic, "/relayed" + topic,
                     "__name:=relay_%s" % topic.rsplit("/", 1)[-1]], stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL))
        delays = {"odom": [], "imu": [], "tf": [], "rotor_speeds": []}
        lateness = {}
        subs = []
        try:
            rospy.init_node("node_benchmark", anonymous=True, disable_signals=True)

            def on_diagnostics(msg):
                for status in msg.status:
                    if status.hardware_id == "quadcopter_sim":
                        lateness.update({v.key: float(v.value) for v in status.values
                                         if v.key.startswith("publication")})
            diagnostics = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics)
            if subscribe:
                def recorder(name, stamp_of):
                    def callback(msg):
                        delays[name].append(time.time() - stamp_of(msg).to_sec())
                    return callback
                subs = [
                    rospy.Subscriber("/%s/odom" % NS, Odometry, recorder("odom", lambda m: m.header.stamp),
                                     queue_size=1000, tcp_nodelay=True),
                    rospy.Subscriber("/%s/imu" % NS, Imu, recorder("imu", lambda m: m.header.stamp), queue_size=1000,
                                     tcp_nodelay=True),
                    rospy.Subscriber("/tf", TFMessage, recorder("tf", lambda m: m.transforms[0].header.stamp),
                                     queue_size=1000, tcp_nodelay=True),
                    rospy.Subscriber("/%s/rotor_speeds" % NS, RotorSpeeds,
                                     recorder("rotor_speeds", lambda m: m.header.stamp), queue_size=1000,
                                     tcp_nodelay=True),
                ]
            time.sleep(3.0)  # start-up and connections
            for d in delays.values():
                del d[:]
            c0, t0 = cpu_seconds(node.pid), time.time()
            time.sleep(duration)
            c1, t1 = cpu_seconds(node.pid), time.time()
            rss = vm_rss_mb(node.pid)
            for s in subs:
                s.unregister()
            time.sleep(1.0)  # one more diagnostics update
            diagnostics.unregister()
        finally:
            for p in relay_processes:
                stop(p)
            stop(node)
    return 100.0 * (c1 - c0) / (t1 - t0), rss, {k: list(v) for k, v in delays.items()}, dict(lateness)


def latency_run(duration, nodelets, workdir):
    """S' - S in physics periods for every command of the controller (see the docstring)."""
    config = os.path.join(workdir, "latency.yaml")
    with open(config, "w") as f:
        f.write("rotor_speeds_rate: 1000.0\n")
    port = random.randint(20000, 40000)
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    launch = "nodelets.launch" if nodelets else "vehicle.launch"
    roslaunch = subprocess.Popen(["roslaunch", "-p", str(port), "quadcopter_sim", launch, "config:=" + config,
                                  "output:=log"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    commands = {}
    latencies = []
    lock = threading.Lock()
    try:
        deadline = time.time() + 30.0
        while not rosgraph.is_master_online() and time.time() < deadline:
            time.sleep(0.1)
        rospy.init_node("latency_benchmark", anonymous=True, disable_signals=True)

        def on_command(msg):
            with lock:
                commands[tuple(msg.angular_velocities)] = msg.header.stamp

        def on_rotor_speeds(msg):
            key = tuple(msg.angular_velocities)
            with lock:
                stamp = commands.pop(key, None)
            if stamp is not None:
                latencies.append((msg.header.stamp - stamp).to_sec())

        rospy.Subscriber("/%s/command/rotor_speeds" % NS, RotorSpeeds, on_command, queue_size=1000,
                         tcp_nodelay=True)
        rospy.Subscriber("/%s/rotor_speeds" % NS, RotorSpeeds, on_rotor_speeds, queue_size=5000, tcp_nodelay=True)
        setpoint = rospy.Publisher("/%s/setpoint" % NS, PoseStamped, queue_size=1, latch=True)
        time.sleep(4.0)
        msg = PoseStamped()
        msg.pose.position.z = 1.0
        msg.pose.orientation.w = 1.0
        setpoint.publish(msg)
        time.sleep(2.0)
        del latencies[:]
        time.sleep(duration)
        result = list(latencies)
    finally:
        stop(roslaunch)
    return [round(v / 1e-3) for v in result]  # physics periods of 1 ms


def offline_run(workdir, duration=100.0):
    csv = os.path.join(workdir, "hover.csv")
    with open(csv, "w") as f:
        f.write("0, 620, 621, 620, 621\n")
    default = os.path.join(rospkg.RosPack().get_path("quadcopter_sim"), "config", "default.yaml")
    out = subprocess.check_output([executable("quadcopter_sim_offline"), "-c", default,
                                   "--commands-csv", csv, "-o", os.path.join(workdir, "offline.bag"), "-d",
                                   str(duration)], universal_newlines=True)
    # "... in W s wall (R steps/s); ..."
    return float(out.split("(")[2].split(" steps/s")[0])


def child(args, *extra):
    """One measurement in a fresh process: rospy initialises a node once per process."""
    out = subprocess.check_output([sys.executable, os.path.abspath(__file__), "--duration", str(args.duration),
                                   "--latency-duration", str(args.latency_duration), "--child"] + list(extra),
                                  universal_newlines=True)
    return json.loads(out.strip().splitlines()[-1])


def run_child(args):
    kind = args.child[0]
    if kind == "realtime":
        result = real_time_run(args.duration, args.child[1] in ("subscribed", "relays"), args.child[1] == "relays")
    else:
        result = latency_run(args.latency_duration, args.child[1] == "nodelets", tempfile.mkdtemp())
    print(json.dumps(result))
    rospy.signal_shutdown("done")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=30.0, help="wall seconds of each real-time run")
    parser.add_argument("--latency-duration", type=float, default=15.0)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        run_child(args)
        return
    workdir = tempfile.mkdtemp(prefix="quadcopter_sim_bench_")
    print("load average at start: %s" % open("/proc/loadavg").read().strip())

    cpu, cpu_quiet, rss, p50, p99, pmax = [], [], [], [], [], []
    late50, late99, latemax = [], [], []
    cpu_relays, relay99 = [], []
    for r in range(args.runs):
        c, m, delays, lateness = child(args, "realtime", "subscribed")
        late50.append(lateness.get("publication lateness p50 [us]", float("nan")))
        late99.append(lateness.get("publication lateness p99 [us]", float("nan")))
        latemax.append(lateness.get("publication lateness max [us]", float("nan")))
        print("real time, subscribed, run %d: publication lateness (the node's diagnostics, %d publications): "
              "p50 %.0f us p99 %.0f us max %.0f us" % (r + 1, lateness.get("publications timed", 0), late50[-1],
                                                      late99[-1], latemax[-1]))
        everything = [d for v in delays.values() for d in v]
        cpu.append(c)
        rss.append(m)
        p50.append(percentile(everything, 50))
        p99.append(percentile(everything, 99))
        pmax.append(max(everything) if everything else float("nan"))
        print("real time, subscribed, run %d: CPU %.2f %% of one core, VmRSS %.1f MB, delay receive - stamp "
              "p50 %.0f us p99 %.0f us max %.0f us (%s)" %
              (r + 1, c, m, 1e6 * p50[-1], 1e6 * p99[-1], 1e6 * pmax[-1],
               ", ".join("%s %d msgs p99 %.0f us" % (k, len(v), 1e6 * percentile(v, 99))
                         for k, v in sorted(delays.items()))))
        c, m, _, _ = child(args, "realtime", "quiet")
        cpu_quiet.append(c)
        print("real time, no subscriber, run %d: CPU %.2f %% of one core" % (r + 1, c))
        c, m, _, lateness = child(args, "realtime", "relays")
        cpu_relays.append(c)
        relay99.append(lateness.get("publication lateness p99 [us]", float("nan")))
        print("real time, C++ subscribers (topic_tools relay), run %d: CPU %.2f %% of one core, publication "
              "lateness p50 %.0f us p99 %.0f us max %.0f us" %
              (r + 1, c, lateness.get("publication lateness p50 [us]", float("nan")), relay99[-1],
               lateness.get("publication lateness max [us]", float("nan"))))
        sys.stdout.flush()

    latency = {}
    for nodelets in (False, True):
        name = "nodelets" if nodelets else "separate processes"
        all_runs = []
        for r in range(args.runs):
            periods = child(args, "latency", "nodelets" if nodelets else "processes")
            all_runs.extend(periods)
            hist = {k: periods.count(k) for k in sorted(set(periods))}
            print("command-to-state, %s, run %d: %d commands, physics periods: %s" %
                  (name, r + 1, len(periods), " ".join("%d:%d" % kv for kv in hist.items())))
            sys.stdout.flush()
        latency[name] = all_runs

    offline = [offline_run(workdir) for _ in range(args.runs)]
    print("offline: %s steps/s" % " ".join("%.0f" % v for v in offline))

    med = statistics.median
    print("\nSUMMARY (medians of %d runs; load average now %s)" % (args.runs, open("/proc/loadavg").read().strip()))
    print("  CPU, real time, 1 kHz, one subscriber per topic   %6.2f %% of one core   target <= 3 %%   %s" %
          (med(cpu), "MET" if med(cpu) <= 3.0 else "MISS"))
    print("  CPU, real time, no subscriber                     %6.2f %% of one core   (cost of publishing: %.2f)" %
          (med(cpu_quiet), med(cpu) - med(cpu_quiet)))
    print("  CPU, real time, C++ subscribers (relay)           %6.2f %% of one core   target <= 3 %%   %s" %
          (med(cpu_relays), "MET" if med(cpu_relays) <= 3.0 else "MISS"))
    print("  publication lateness p99, C++ subscribers         %6.0f us   target <= 100 us   %s" %
          (med(relay99), "MET" if med(relay99) <= 100 else "MISS"))
    print("  publication lateness, p50 / p99 / max             %.0f / %.0f / %.0f us   target p99 <= 100 us   %s" %
          (med(late50), med(late99), med(latemax), "MET" if med(late99) <= 100 else "MISS"))
    print("  delay receive - stamp (rospy), p50 / p99 / max    %.0f / %.0f / %.0f us   (lateness + transport + rospy)" %
          (1e6 * med(p50), 1e6 * med(p99), 1e6 * med(pmax)))
    print("  VmRSS                                             %6.1f MB   target <= 20 MB   %s" %
          (med(rss), "MET" if med(rss) <= 20.0 else "MISS"))
    for name, periods in latency.items():
        if periods:
            within = sum(1 for p in periods if p <= 1) / float(len(periods))
            print("  command-to-state, %-20s median %d period(s), %.1f %% within one period, max %d   "
                  "target <= 1 period" % (name, med(periods), 100.0 * within, max(periods)))
    print("  offline, default outputs to a bag                 %.0f steps/s   target >= 1000000   %s" %
          (med(offline), "MET" if med(offline) >= 1e6 else "MISS"))


if __name__ == "__main__":
    main()
