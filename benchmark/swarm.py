#!/usr/bin/env python3
"""How many vehicles one swarm process (quadcopter_sim_swarm) keeps in real time.

For each count N: starts a master and one swarm of N vehicles on a 2 m grid, in real
time at physics 1 kHz, odom 100 Hz, imu 200 Hz, tf 100 Hz, every vehicle flying with
its in-process controller (each is sent a hover setpoint 1.5 m above its start, so
every controller runs). The window opens only once the swarm's /diagnostics count
every controller armed with its setpoint taken, and a count whose vehicles are not
all still armed at its end is an error, not a figure. After a warm-up it reads the swarm's /diagnostics twice,
`--duration` wall seconds apart, and the process's CPU time (/proc/<pid>/stat) over the
same window. A count keeps real time when the swarm (so every vehicle: they step
together) achieves at least 99 % of its physics rate with no schedule reset.
Nothing subscribes to the vehicles' topics (the figure is the simulator's own cost)
unless --subscribe is given.

Usage: benchmark/swarm.py [--counts 100 200 400 800 1000 1200] [--duration 15]
                          [--binary PATH] [--profile PREFIX] [--sensors] [--subscribe]
                          [--runs N] [--windows N]
(from a sourced workspace, with /usr/bin/python3). Prints one table and a summary.
--binary runs another build of quadcopter_sim_swarm (e.g. a baseline copied aside, with
LD_LIBRARY_PATH naming its libraries), to compare two builds on the same machine.
--profile records the measured window of each count with `perf record -g` into
PREFIX-<count>.data (read it with `perf report -i PREFIX-<count>.data --no-children`).
--sensors switches on the four sensors of the suite at their default rates and noise
(gnss/enabled, baro/enabled, mag/enabled, range/enabled: GNSS 10 Hz, the others 50 Hz).
--subscribe starts quadcopter_sim_swarm_subscriber (benchmark/swarm_subscriber.cpp, built
on request) once every vehicle flies: one roscpp process subscribed to /tf and to every
vehicle's odom; the window opens once it receives every vehicle's odom at 100 Hz, and the
table adds the rates it received over the window and its CPU.
--runs repeats the list of counts that many times (one master, a fresh swarm per count).
--windows measures that many consecutive windows on each swarm, one line each (a count keeps
real time when every window does); a swarm of thousands takes minutes to start.
"""
import argparse
import os
import random
import signal
import subprocess
import sys
import threading
import time

import rosgraph
import roslib.packages
import rosparam
import rospkg
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped

PHYSICS_RATE = 1000.0
SPACING = 2.0
BATCH = 4  # setpoint topics advertised at a time per process (below rospy's listen backlog of 5)
WORKERS = 8  # processes advertising the setpoints at once
TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime


class Diagnostics(object):
    def __init__(self):
        self.lock = threading.Lock()
        self.latest = None
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_message, queue_size=100)

    def on_message(self, message):
        now = time.monotonic()
        for status in message.status:
            if status.hardware_id == "quadcopter_sim_swarm":
                with self.lock:
                    self.latest = (now, {kv.key: kv.value for kv in status.values})

    def get(self):
        with self.lock:
            return self.latest


def load(namespace, count, sensors=False):
    root = rospkg.RosPack().get_path("quadcopter_sim")
    for path, ns in ((os.path.join(root, "config", "default.yaml"), namespace),
                     (os.path.join(root, "config", "controller.yaml"), namespace + "/controller"),
                     (os.path.join(root, "config", "swarm.yaml"), namespace)):
        for params, _ in rosparam.load_file(path, default_namespace=ns):
            rosparam.upload_params(ns, params)
    rosparam.set_param_raw(namespace + "/grid/count", count)
    rosparam.set_param_raw(namespace + "/grid/spacing", SPACING)
    rosparam.set_param_raw(namespace + "/controller/enabled", True)
    # The rates of the target (those of config/default.yaml, stated here so they stay).
    for key, value in (("physics_rate", PHYSICS_RATE), ("odom_rate", 100.0), ("imu_rate", 200.0), ("tf_rate", 100.0)):
        rosparam.set_param_raw(namespace + "/" + key, value)
    for sensor in ("gnss", "baro", "mag", "range"):  # their rates, noise and mounts: default.yaml's
        rosparam.set_param_raw(namespace + "/" + sensor + "/enabled", bool(sensors))


def hover_setpoint(i, count):
    """The setpoint 1.5 m above vehicle i's start on the swarm's square grid of `count`
    (grid/columns left out: the smallest square that holds them), in the world frame."""
    columns = 1
    while columns * columns < count:
        columns += 1
    m = PoseStamped()
    m.header.frame_id = "world"
    m.pose.position.x = SPACING * (i % columns)
    m.pose.position.y = SPACING * (i // columns)
    m.pose.position.z = 1.5
    m.pose.orientation.w = 1.0
    return m


def flying(values):
    """Vehicles whose in-process controller took a setpoint and is armed, by the swarm's
    own diagnostics (armed controllers, bounded by the setpoints it accepted)."""
    return min(int(float(values["armed controllers"])), int(float(values["position inputs accepted"])))


class Subscriber(object):
    """quadcopter_sim_swarm_subscriber: its latest report (monotonic time, odom and tf totals)."""

    def __init__(self, count):
        binary = roslib.packages.find_node("quadcopter_sim", "quadcopter_sim_swarm_subscriber")
        if not binary:
            raise RuntimeError("quadcopter_sim_swarm_subscriber not built (make quadcopter_sim_swarm_subscriber)")
        self.process = subprocess.Popen([binary[0], str(count)], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                        universal_newlines=True)
        self.lock = threading.Lock()
        self.reports = []
        self.thread = threading.Thread(target=self.read, daemon=True)
        self.thread.start()

    def read(self):
        for line in self.process.stdout:
            fields = line.split()
            if len(fields) == 3:
                with self.lock:
                    self.reports.append((float(fields[0]), int(fields[1]), int(fields[2])))

    def latest(self, back=0):
        with self.lock:
            return self.reports[-1 - back] if len(self.reports) > back else None

    def odom_rate(self, seconds=2):
        """odom messages per second over the last `seconds` reports."""
        a, b = self.latest(seconds), self.latest()
        return (b[1] - a[1]) / (b[0] - a[0]) if a and b and b[0] > a[0] else 0.0

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def measure_window(count, duration, diagnostics, process, profile, subscriber, window):
    """One window: the swarm's physics rate, schedule resets, CPU and the load over it."""
    extra = None
    t0, d0 = diagnostics.get()
    if subscriber:
        s0, sc0 = subscriber.latest(), cpu_seconds(subscriber.process.pid)
    c0 = cpu_seconds(process.pid)
    load0 = os.getloadavg()[0]
    if profile:
        subprocess.call(["perf", "record", "-q", "-g", "-F", "499", "-p", str(process.pid), "-o",
                         "%s-%d%s.data" % (profile, count, "-%d" % window if window else ""), "--", "sleep", str(duration)],
                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    else:
        time.sleep(duration)
    t1, d1 = diagnostics.get()
    c1 = cpu_seconds(process.pid)
    if subscriber:
        time.sleep(1.1)  # its next report, after the window
        s1, sc1 = subscriber.latest(), cpu_seconds(subscriber.process.pid)
        span = s1[0] - s0[0]
        extra = ((s1[1] - s0[1]) / span, (s1[2] - s0[2]) / span, (sc1 - sc0) / span)
    load1 = os.getloadavg()[0]
    if flying(d1) < count:  # e.g. a controller that timed out and landed in the window
        raise RuntimeError("only %d of %d vehicles still flying at the end of the window" % (flying(d1), count))
    rate = (float(d1["physics steps"]) - float(d0["physics steps"])) / (t1 - t0)
    resets = float(d1["schedule resets"]) - float(d0["schedule resets"])
    cpu = (c1 - c0) / (t1 - t0)
    return rate, resets, cpu, (load0 + load1) / 2.0, extra


def measure(count, duration, diagnostics, binary=None, profile=None, sensors=False, subscribe=False, windows=1):
    """The figures of `windows` consecutive windows of `duration` wall seconds on one swarm of
    `count` vehicles: a list of (rate, resets, cpu, load, extra)."""
    load("/swarm", count, sensors)
    if not binary:
        binary = roslib.packages.find_node("quadcopter_sim", "quadcopter_sim_swarm")[0]
    process = subprocess.Popen([binary, "__name:=swarm"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    publishers = []
    subscriber = None
    results = []
    try:
        deadline = time.monotonic() + 60.0 + count / 10.0  # start-up: every topic and service advertised
        while diagnostics.get() is None and time.monotonic() < deadline:
            time.sleep(0.2)
        if diagnostics.get() is None:
            raise RuntimeError("the swarm of %d did not come up" % count)
        # The setpoints from WORKERS processes at once, each advertising its share in
        # batches, each batch connected before its next is advertised: rospy accepts
        # connections with a listen backlog of 5, so hundreds of subscriptions connecting
        # at once to one rospy node lose their SYNs and come back only after TCP's
        # retransmission back-off (minutes for the last of them). One process doing all
        # of them in turn took more than 11 minutes for 6000 vehicles.
        started = time.monotonic()
        workers = [subprocess.Popen([sys.executable, os.path.abspath(__file__), "--setpoints",
                                     str(w), str(WORKERS), str(count)],
                                    stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                    universal_newlines=True)
                   for w in range(WORKERS)]
        publishers.extend(workers)
        for w in workers:
            if w.stdout.readline().strip() != "ready":
                raise RuntimeError("a setpoint publisher did not start")
        sys.stderr.write("  %d vehicles: every setpoint connected after %.1f s\n" % (count, time.monotonic() - started))
        # Warm-up: every vehicle flying before the window opens: each controller has taken
        # its setpoint and armed (the swarm's diagnostics count both), then take-off begun.
        deadline = time.monotonic() + 60.0 + count / 20.0
        started = time.monotonic()
        while time.monotonic() < deadline and flying(diagnostics.get()[1]) < count:
            time.sleep(0.5)
        sys.stderr.write("  %d vehicles: %d flying after %.1f s of warm-up\n" %
                         (count, flying(diagnostics.get()[1]), time.monotonic() - started))
        if flying(diagnostics.get()[1]) < count:
            raise RuntimeError("only %d of %d vehicles took their setpoint and armed" %
                               (flying(diagnostics.get()[1]), count))
        if subscribe:
            subscriber = Subscriber(count)
            deadline = time.monotonic() + 60.0 + count / 20.0
            started = time.monotonic()
            while time.monotonic() < deadline and subscriber.odom_rate() < 0.99 * 100.0 * count:
                time.sleep(0.5)
            sys.stderr.write("  subscriber: %.0f odom/s after %.1f s\n" %
                             (subscriber.odom_rate(), time.monotonic() - started))
        time.sleep(3.0)
        for window in range(windows):
            results.append(measure_window(count, duration, diagnostics, process, profile, subscriber, window))
    finally:
        if subscriber:
            subscriber.stop()
        for w in publishers:  # the setpoint processes: their stdin closed, they end
            w.stdin.close()
            try:
                w.wait(timeout=30)
            except subprocess.TimeoutExpired:
                w.kill()
                w.wait()
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        rosparam.delete_param("/swarm")
    return results


def publish_setpoints(worker, workers, count):
    """One of the setpoint processes: vehicles worker, worker + workers, ... of `count`,
    latched, in batches each connected before the next; "ready" on stdout once all are,
    then held until stdin closes."""
    rospy.init_node("swarm_setpoints_%d" % worker, anonymous=True, disable_signals=True)
    mine = list(range(worker, count, workers))
    publishers = []
    for first in range(0, len(mine), BATCH):
        batch = []
        for i in mine[first:first + BATCH]:
            p = rospy.Publisher("/uav%d/setpoint" % i, PoseStamped, queue_size=1, latch=True)
            p.publish(hover_setpoint(i, count))
            batch.append(p)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and any(p.get_num_connections() == 0 for p in batch):
            time.sleep(0.01)
        publishers.extend(batch)
    print("ready")
    sys.stdout.flush()
    sys.stdin.read()
    rospy.signal_shutdown("done")


def main():
    if len(sys.argv) == 5 and sys.argv[1] == "--setpoints":
        publish_setpoints(int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]))
        return
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[100, 200, 400, 800, 1000, 1200, 1600])
    parser.add_argument("--duration", type=float, default=15.0, help="wall seconds measured per count")
    parser.add_argument("--binary", help="the quadcopter_sim_swarm executable to run (default: the workspace's)")
    parser.add_argument("--profile", metavar="PREFIX", help="perf record the measured window into PREFIX-<count>.data")
    parser.add_argument("--sensors", action="store_true", help="GNSS, barometer, magnetometer, rangefinder on")
    parser.add_argument("--subscribe", action="store_true", help="one process subscribed to /tf and every odom")
    parser.add_argument("--runs", type=int, default=1, help="repeat the counts this many times")
    parser.add_argument("--windows", type=int, default=1,
                        help="consecutive windows measured on each swarm (one line each)")
    args = parser.parse_args()
    port = random.randint(20000, 40000)
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 20.0
        while not rosgraph.is_master_online() and time.time() < deadline:
            time.sleep(0.1)
        rospy.init_node("swarm_benchmark", anonymous=True, disable_signals=True)
        diagnostics = Diagnostics()
        print("machine: %d CPUs, load %.1f at start; one swarm process, every vehicle with its in-process "
              "controller; physics %g Hz, odom 100 Hz, imu 200 Hz, tf 100 Hz; sensors %s; %s; %g s measured per count" %
              (os.cpu_count(), os.getloadavg()[0], PHYSICS_RATE,
               "on (gnss 10 Hz, baro, mag, range 50 Hz)" if args.sensors else "off",
               "/tf and every odom subscribed" if args.subscribe else "nothing subscribed", args.duration))
        print("vehicles  physics rate [Hz]  schedule resets  CPU [% of a core]  CPU per vehicle [us/s]  load  real time" +
              ("  odom received [/s, of expected]  tf received [/s]  subscriber CPU [%]" if args.subscribe else ""))
        kept, lost = [], []
        for count in [c for _ in range(args.runs) for c in args.counts]:
            diagnostics.latest = None
            try:
                results = measure(count, args.duration, diagnostics, args.binary, args.profile, args.sensors,
                                  args.subscribe, args.windows)
            except RuntimeError as error:  # not flying, or not up: no figure for this count
                lost.append(count)
                print("%8d  not measured: %s" % (count, error))
                sys.stdout.flush()
                time.sleep(2.0)
                continue
            for rate, resets, cpu, load_avg, extra in results:
                ok = rate >= 0.99 * PHYSICS_RATE and resets == 0
                (kept if ok else lost).append(count)
                line = "%8d  %17.1f  %15d  %17.1f  %22.1f  %4.1f  %s" % (
                    count, rate, resets, 100.0 * cpu, 1e6 * cpu / count, load_avg, "yes" if ok else "NO")
                if extra:
                    line += "  %9.0f (%.3f)  %8.1f  %6.1f" % (extra[0], extra[0] / (100.0 * count), extra[1],
                                                              100.0 * extra[2])
                print(line)
                sys.stdout.flush()
            time.sleep(2.0)
        below = [c for c in kept if not lost or c < min(lost)]
        print("SUMMARY: real time kept up to %s vehicles; lost at %s" %
              (max(below) if below else 0, min(lost) if lost else "none of the counts tried"))
    finally:
        rospy.signal_shutdown("done")
        master.send_signal(signal.SIGINT)
        try:
            master.wait(timeout=20)
        except subprocess.TimeoutExpired:  # a loaded machine: do not leave it running
            master.kill()
            master.wait()


if __name__ == "__main__":
    main()
