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

4. With --floor, only this: the node against its ROS floor in the same run. The floor
   (benchmark/ros_floor.cpp, target quadcopter_sim_ros_floor) is a minimal roscpp node
   that wakes at the same steps and publishes the same messages at the same rates with
   no physics. Both run at once on the same master, under the same load, the node in
   /quadcopter and the floor in /floor (its /tf and /clock remapped into /floor), with
   the default configuration (and publish_clock with --clock); every output topic of
   both is read by a C++ subscriber (topic_tools relay, one process per topic). For
   each run: the CPU of each over the same window, the ratio node / floor, and the
   publication lateness p50 / p99 of each (their diagnostics, the same histogram since
   the start). Then a table of the medians against the target (ratio <= 1.1).

Usage: benchmark/node_benchmark.py [--duration 30] [--latency-duration 15] [--runs 3]
       benchmark/node_benchmark.py --floor [--clock] [--duration 30] [--runs 5]
(from a sourced workspace, with /usr/bin/python3; --floor needs the target
quadcopter_sim_ros_floor built: catkin_make quadcopter_sim_ros_floor).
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


def cpu_seconds_precise(pid):
    """CPU time of every thread of `pid` [s], in nanoseconds from the scheduler
    (/proc/<pid>/task/*/schedstat) rather than clock ticks: at ~5 % of a core, ticks
    of 10 ms leave a 30 s run with about 1 % of error."""
    total = 0
    for task in os.listdir("/proc/%d/task" % pid):
        try:
            with open("/proc/%d/task/%s/schedstat" % (pid, task)) as f:
                total += int(f.read().split()[0])
        except (OSError, ValueError, IndexError):
            pass  # a thread that ended meanwhile
    return total * 1e-9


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


FLOOR_NS = "floor"
FLOOR_HARDWARE_ID = "quadcopter_sim_ros_floor"


def floor_run(duration, clock):
    """The node and its ROS floor at once, every output topic relayed by topic_tools:
    CPU % of each over the same window and their publication lateness (diagnostics)."""
    extra = {"publish_clock": "true"} if clock else {}
    with Master():
        default = os.path.join(rospkg.RosPack().get_path("quadcopter_sim"), "config", "default.yaml")
        for ns in (NS, FLOOR_NS):
            subprocess.check_call(["rosparam", "load", default, "/%s/sim" % ns])
            for key, value in extra.items():
                subprocess.check_call(["rosparam", "set", "/%s/sim/%s" % (ns, key), value])
        processes = {
            "node": subprocess.Popen([executable("quadcopter_sim_node"), "__ns:=/" + NS, "__name:=sim"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL),
            "floor": subprocess.Popen([executable("quadcopter_sim_ros_floor"), "__ns:=/" + FLOOR_NS, "__name:=sim",
                                       "/tf:=/%s/tf" % FLOOR_NS, "/clock:=/%s/clock" % FLOOR_NS],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL),
        }
        topics = {
            "node": ["/%s/%s" % (NS, t) for t in ("odom", "imu", "rotor_speeds")] + ["/tf"] + (["/clock"] if clock else []),
            "floor": ["/%s/%s" % (FLOOR_NS, t) for t in ("odom", "imu", "rotor_speeds", "tf")] +
                     (["/%s/clock" % FLOOR_NS] if clock else []),
        }
        relays = []
        lateness = {"node": {}, "floor": {}}
        try:
            for who, names in topics.items():
                for i, topic in enumerate(names):
                    relays.append(subprocess.Popen(
                        [roslib.packages.find_node("topic_tools", "relay")[0], topic, "/relayed" + topic,
                         "__name:=relay_%s_%d" % (who, i)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            rospy.init_node("floor_benchmark", anonymous=True, disable_signals=True)

            def on_diagnostics(msg):
                for status in msg.status:
                    who = {"quadcopter_sim": "node", FLOOR_HARDWARE_ID: "floor"}.get(status.hardware_id)
                    if who:
                        lateness[who].update({v.key: float(v.value) for v in status.values
                                              if v.key.startswith("publication") or v.key == "schedule resets"})
            diagnostics = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics)
            time.sleep(3.0)  # start-up and connections
            for who, p in processes.items():
                if p.poll() is not None:
                    raise RuntimeError("%s exited at start (status %s)" % (who, p.returncode))
            c0 = {who: cpu_seconds_precise(p.pid) for who, p in processes.items()}
            t0 = time.time()
            time.sleep(duration)
            c1 = {who: cpu_seconds_precise(p.pid) for who, p in processes.items()}
            t1 = time.time()
            time.sleep(1.0)  # one more diagnostics update
            diagnostics.unregister()
        finally:
            for p in relays:
                stop(p)
            for p in processes.values():
                stop(p)
    cpu = {who: 100.0 * (c1[who] - c0[who]) / (t1 - t0) for who in processes}
    return {"cpu": cpu, "lateness": lateness}


def floor_main(args):
    med = statistics.median
    rates = "physics 1 kHz, odom 100 Hz, imu 200 Hz, tf 100 Hz, rotor_speeds 100 Hz%s" % (
        ", /clock 1 kHz" if args.clock else "")
    print("node against its ROS floor: real time, %s; every topic read by topic_tools relay; "
          "both at once, %d runs of %g s" % (rates, args.runs, args.duration))
    print("machine: %d CPUs; load average at start: %s" % (os.cpu_count(), open("/proc/loadavg").read().strip()))
    header = "%-6s %10s %10s %7s %18s %18s %14s" % ("run", "node CPU", "floor CPU", "ratio", "node late p50/p99",
                                                    "floor late p50/p99", "resets n/f")
    print(header)
    print("-" * len(header))
    rows = []
    for r in range(args.runs):
        out = subprocess.check_output([sys.executable, os.path.abspath(__file__), "--duration", str(args.duration),
                                       "--child", "floor", "clock" if args.clock else "noclock"],
                                      universal_newlines=True)
        result = json.loads(out.strip().splitlines()[-1])
        cpu, late = result["cpu"], result["lateness"]
        row = {
            "node": cpu["node"], "floor": cpu["floor"],
            "ratio": cpu["node"] / cpu["floor"] if cpu["floor"] > 0 else float("nan"),
            "node50": late["node"].get("publication lateness p50 [us]", float("nan")),
            "node99": late["node"].get("publication lateness p99 [us]", float("nan")),
            "floor50": late["floor"].get("publication lateness p50 [us]", float("nan")),
            "floor99": late["floor"].get("publication lateness p99 [us]", float("nan")),
            "node_count": late["node"].get("publications timed", 0),
            "floor_count": late["floor"].get("publications timed", 0),
            "resets": "%d/%d" % (late["node"].get("schedule resets", -1), late["floor"].get("schedule resets", -1)),
        }
        rows.append(row)
        print("%-6d %8.2f %% %8.2f %% %7.3f %8.0f/%-6.0f us %8.0f/%-6.0f us %14s" %
              (r + 1, row["node"], row["floor"], row["ratio"], row["node50"], row["node99"], row["floor50"],
               row["floor99"], row["resets"]))
        sys.stdout.flush()
    m = {k: med([row[k] for row in rows]) for k in ("node", "floor", "ratio", "node50", "node99", "floor50", "floor99")}
    print("-" * len(header))
    print("%-6s %8.2f %% %8.2f %% %7.3f %8.0f/%-6.0f us %8.0f/%-6.0f us" %
          ("median", m["node"], m["floor"], m["ratio"], m["node50"], m["node99"], m["floor50"], m["floor99"]))
    pooled = sum(row["node"] for row in rows) / sum(row["floor"] for row in rows)
    print("%-6s %20s %7.3f   (CPU of every run summed, node / floor)" % ("pooled", "", pooled))
    print("publications timed in the last run (node / floor): %d / %d" % (rows[-1]["node_count"],
                                                                          rows[-1]["floor_count"]))
    print("load average at the end: %s" % open("/proc/loadavg").read().strip())
    print("\nSUMMARY")
    print("  CPU node / ROS floor (median ratio)   %.3f   target <= 1.10   %s   (pooled %.3f; node %.2f %%, "
          "floor %.2f %% of one core)" % (m["ratio"], "MET" if m["ratio"] <= 1.10 else "MISS", pooled, m["node"],
                                         m["floor"]))
    print("  publication lateness p50 / p99        node %.0f / %.0f us, floor %.0f / %.0f us" %
          (m["node50"], m["node99"], m["floor50"], m["floor99"]))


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
    if kind == "floor":
        result = floor_run(args.duration, args.child[1] == "clock")
    elif kind == "realtime":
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
    parser.add_argument("--floor", action="store_true",
                        help="only the node against its ROS floor (benchmark/ros_floor.cpp), both at once")
    parser.add_argument("--clock", action="store_true", help="with --floor: both publish /clock (publish_clock)")
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        run_child(args)
        return
    if args.floor:
        floor_main(args)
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
