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
- every message present, proved from the bag and the node's own step count: before
  stopping the node the benchmark pauses it and reads N, its "physics steps" (and
  "schedule resets"), from /diagnostics once they stand still. The bag's index is
  then read whole (every message's record time and file position, and the stamp
  in its serialised header; numpy, no message is deserialised) and, in the order
  written, the messages must form one group per step with an output, in order:
  step 0 (the initial state) and every step up to N at which any stream is due,
  each group holding exactly the streams due at its step (odom, tf, rotor_speeds
  every 10, imu every 5, /clock every 1000 / clock_rate steps), no stream twice,
  all with one stamp equal to the record time; so each stream has exactly
  N / period + 1 messages over the same span. With clock_wall_rate > 0 (e.g.
  --clock-wall-rate 10000, sim.launch's), faster than real time /clock is
  throttled to clock_wall_rate messages per wall second (docs/time.md): it is
  recorded at the steps it was published at, which its own rule proves instead of
  the period alone: step 0, then only steps the period has it due at (and step N,
  the /clock published at the pause), never further apart than the throttle allows
  (the first step due once 1 / clock_wall_rate of the schedule's wall time has
  passed: factor x physics_rate / clock_wall_rate steps, rounded up, + the period
  - 1), so a /clock lost in between shows as a gap; and no more of them than
  clock_wall_rate x the wall time between the unpause and the pause, + 3. Between consecutive groups the
  stamp must advance by exactly their steps x 1 ms (+-1 ns of rounding), except
  at a "jump". As /clock source the stamps are simulated time and no jump is
  allowed. On the wall clock (--wall) the stamps follow ROS time: each schedule
  reset moves their origin (docs/time.md), so at a reset the stamps jump. At a
  factor the node cannot reach it is late at every wake-up and resets at every
  step with an output, each of which is then stamped with the ROS time of its
  wake-up (the stamps of consecutive groups lie microseconds apart, not 5 ms):
  there the stamps say nothing about simulated time. The jumps are counted and
  must not outnumber the node's schedule resets; the group pattern and the count
  N hold across them. A check
  of each stream's stamps alone could not see a message lost at such a jump (nor
  one lost after the last one kept); the group order in the file and N can:
  --drop K removes the K-th message from what is read (e.g. the last one, or the
  first after a jump), to show that the check finds it.

With --offline, each run is followed by the offline tool on the same machine at the
same time (the default outputs, no /clock, 1000 simulated seconds) as a baseline: its
steps per second x the time step is the factor it reaches.

Usage: benchmark/own_recording.py [--factors 500 2000 100000] [--duration 5] [--runs 1]
       [--offline] [--no-clock] [--clock-rate HZ] [--clock-wall-rate HZ] [--wall] [--drop K] [--dir DIR]
(run from a sourced workspace: `source <ws>/devel/setup.bash`). The bags go to a
temporary directory under --dir (default: the system's temporary directory) and are
removed after the check; at a factor of 1000 a second of wall time writes about 200 MB
(a few seconds of reading per GB).
"""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import mmap
import struct
import time

import numpy as np
import roslib.packages
import rosparam
import rospkg

NS = "/quadcopter"
TIME_STEP_NS = 1000000  # the default physics step [ns]
TIME_STEP = TIME_STEP_NS * 1e-9
# Every recorded output with its period in physics steps (the default rates), in the
# order the bag sink writes a step's messages.
PERIODS = {NS + "/odom": 10, NS + "/imu": 5, "/tf": 10, NS + "/rotor_speeds": 10, "/clock": 1}
# Where the stamp is in a serialised message: after the header's seq, or (TFMessage)
# after the array's length and the first transform's seq; /clock is a stamp.
STAMP_OFFSET = {"nav_msgs/Odometry": 4, "sensor_msgs/Imu": 4, "quadcopter_sim/RotorSpeeds": 4,
                "tf2_msgs/TFMessage": 8, "rosgraph_msgs/Clock": 0}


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


def record_fields(buf, pos, length):
    """The fields of a bag record's header: {name: value bytes}."""
    fields = {}
    end = pos + length
    while pos < end:
        (n,) = struct.unpack_from("<I", buf, pos)
        name, _, value = bytes(buf[pos + 4:pos + 4 + n]).partition(b"=")
        fields[name] = value
        pos += 4 + n
    return fields


def u32_at(data, positions):
    """The little-endian u32 at each of `positions` of a uint8 array, as int64."""
    return (data[positions].astype(np.int64) | (data[positions + 1].astype(np.int64) << 8)
            | (data[positions + 2].astype(np.int64) << 16) | (data[positions + 3].astype(np.int64) << 24))


def read_bag(path):
    """Every message of a closed (indexed) ROS bag 2.0 with uncompressed chunks, from its
    index records, in the order written (chunk by chunk, by position in the chunk).

    Returns (topics, conn, record_ns, stamp_ns): the topic of each connection id, and per
    message its connection id, record time and the stamp in its serialised message (-1
    for a type without one). Reads no message whole: the index gives each message's
    record time and place, and the stamp is read at its offset in the message."""
    with open(path, "rb") as f:
        buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    try:
        magic = b"#ROSBAG V2.0\n"
        if buf[:len(magic)] != magic:
            raise RuntimeError("%s: not a ROS bag 2.0" % path)
        data = np.frombuffer(buf, dtype=np.uint8)
        pos, chunk_data, index_pos = len(magic), None, None
        topics, types, parts = {}, {}, []
        while pos < len(buf):
            (header_len,) = struct.unpack_from("<I", buf, pos)
            fields = record_fields(buf, pos + 4, header_len)
            pos += 4 + header_len
            (data_len,) = struct.unpack_from("<I", buf, pos)
            pos += 4
            op = fields[b"op"][0]
            if op == 0x03:  # bag header
                (index_pos,) = struct.unpack("<Q", fields[b"index_pos"])
                if index_pos == 0:
                    raise RuntimeError("%s: not closed (unindexed)" % path)
            elif op == 0x05:  # chunk
                if fields[b"compression"] != b"none":
                    raise RuntimeError("%s: compressed chunks" % path)
                chunk_data = pos
            elif op == 0x04:  # index data of the last chunk: count x (sec, nsec, offset)
                (conn,) = struct.unpack("<I", fields[b"conn"])
                (count,) = struct.unpack("<I", fields[b"count"])
                entries = np.frombuffer(buf, dtype="<u4", count=3 * count, offset=pos).reshape(count, 3).copy()
                parts.append((np.full(count, conn, dtype=np.int64),
                              entries[:, 0].astype(np.int64) * 1000000000 + entries[:, 1],
                              chunk_data + entries[:, 2].astype(np.int64)))
            elif op == 0x07 and pos >= index_pos:  # connection (in the index section)
                (conn,) = struct.unpack("<I", fields[b"conn"])
                topics[conn] = fields[b"topic"].decode()
                types[conn] = record_fields(buf, pos, data_len)[b"type"].decode()
            pos += data_len
        if not parts:
            return topics, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64)
        conn, record_ns, place = (np.concatenate(x) for x in zip(*parts))
        order = np.argsort(place, kind="stable")
        conn, record_ns, place = conn[order], record_ns[order], place[order]
        # A message data record: u32 header length, header, u32 data length, data.
        message = place + 4 + u32_at(data, place) + 4
        stamp_ns = np.full(len(conn), -1, dtype=np.int64)
        for c, kind in types.items():
            if kind in STAMP_OFFSET:
                mine = np.nonzero(conn == c)[0]
                at = message[mine] + STAMP_OFFSET[kind]
                stamp_ns[mine] = u32_at(data, at) * 1000000000 + u32_at(data, at + 4)
        del data  # before the map is closed
        return topics, conn, record_ns, stamp_ns
    finally:
        buf.close()


def clock_steps_problems(clock_steps, period, steps, widest, most):
    """What is wrong with throttled /clock at `clock_steps` (in the order written): it
    must start at step 0, be increasing, fall on steps with /clock due every `period`
    steps or on `steps` (the /clock of the pause, which must be there), lie at most
    `widest` steps apart, and number at most `most`."""
    problems = []
    s = np.asarray(clock_steps, dtype=np.int64)
    if not len(s):
        return ["/clock: nothing recorded"]
    if s[0] != 0:
        problems.append("/clock: the one of step 0 is missing")
    gaps = np.diff(s)
    if np.any(gaps <= 0):
        problems.append("/clock: %d steps not increasing" % np.count_nonzero(gaps <= 0))
    if s[-1] != steps:
        problems.append("/clock: the last at step %d, the node stopped at %d" % (s[-1], steps))
    off = np.nonzero((s % period != 0) & (s != steps))[0]
    if len(off):
        problems.append("/clock: %d at steps it is not due at (first: step %d)" % (len(off), s[off[0]]))
    wide = np.nonzero(gaps > widest)[0]
    if len(wide):
        problems.append("/clock: %d gaps wider than %d steps (first: after step %d, %d steps): lost"
                        % (len(wide), widest, s[wide[0]], gaps[wide[0]]))
    if len(s) > most:
        problems.append("/clock: %d messages, the wall rate allows %d" % (len(s), most))
    return problems


def check_bag(topics, conn, record_ns, stamp_ns, periods, steps, jumps_allowed, clock_rule=None):
    """Whether the messages (as read_bag gives them, in the order written) are exactly
    the outputs of steps 0..`steps` at `periods` ({topic: period in steps}): one group
    of messages per step with anything due, each with exactly the streams due then,
    one stamp, equal to the record time, advancing by the steps between groups except
    at jumps (at most `jumps_allowed`). With `clock_rule` ({"widest": steps, "most":
    messages}) /clock is throttled: its steps are those recorded, checked by
    clock_steps_problems(), and the groups must hold it exactly there. Returns
    (problems, figures)."""
    problems = []
    by_topic = {t: c for c, t in topics.items()}
    streams = list(periods)
    unknown = sorted(set(topics.values()) - set(streams))
    if unknown:
        problems.append("unexpected topics " + " ".join(unknown))
    bit = np.zeros(max(list(topics) + [0]) + 1, dtype=np.int64)
    for i, topic in enumerate(streams):
        if topic in by_topic:
            bit[by_topic[topic]] = 1 << i
    counts = {t: int(np.count_nonzero(conn == by_topic[t])) if t in by_topic else 0 for t in streams}
    expected_counts = {t: steps // p + 1 for t, p in periods.items()}
    clock_steps = None
    if clock_rule is not None and "/clock" in periods:
        # The stamps of /clock are its steps (stamps = simulated time as /clock source).
        clock_conn = by_topic.get("/clock", -1)
        clock_steps = (stamp_ns[conn == clock_conn] + TIME_STEP_NS // 2) // TIME_STEP_NS
        problems += clock_steps_problems(clock_steps, periods["/clock"], steps, clock_rule["widest"],
                                         clock_rule["most"])
        expected_counts["/clock"] = len(clock_steps)
    figures = {"messages": len(conn), "counts": counts, "expected counts": expected_counts, "jumps": 0,
               "backward jumps": 0}
    for t in streams:
        if counts[t] != expected_counts[t]:
            problems.append("%s: %d messages, %d steps say %d" % (t, counts[t], steps, expected_counts[t]))
    # The record time is the stamp (the first record time is 1 ns when the stamp is 0:
    # a bag cannot hold a time of 0).
    off = np.nonzero((stamp_ns != record_ns) & ~((stamp_ns == 0) & (record_ns == 1)))[0]
    if len(off):
        problems.append("%d messages stamped unlike their record time (first: #%d)" % (len(off), off[0]))
    if not len(conn):
        return problems + ["no messages"], figures
    # Groups: consecutive messages (in the order written) with one record time.
    starts = np.nonzero(np.r_[True, record_ns[1:] != record_ns[:-1]])[0]
    mask = np.bitwise_or.reduceat(bit[conn], starts)
    sizes = np.diff(np.r_[starts, len(conn)])
    popcount = np.zeros(len(mask), dtype=np.int64)
    for i in range(len(streams)):
        popcount += (mask >> i) & 1
    twice = np.nonzero(popcount != sizes)[0]
    if len(twice):
        problems.append("%d steps with a stream twice (first: group %d)" % (len(twice), twice[0]))
    # The steps with outputs due and what is due at each.
    step = np.arange(steps + 1, dtype=np.int64)
    due_mask = np.zeros(steps + 1, dtype=np.int64)
    for i, (t, p) in enumerate(periods.items()):
        if t == "/clock" and clock_steps is not None:
            due_mask[clock_steps[(clock_steps >= 0) & (clock_steps <= steps)]] |= 1 << i
        else:
            due_mask[step % p == 0] |= 1 << i
    due = np.nonzero(due_mask)[0]
    figures["groups"], figures["due steps"] = len(starts), len(due)
    n = min(len(due), len(starts))
    if len(due) != len(starts):
        problems.append("%d steps with outputs in the bag, %d due in %d steps" % (len(starts), len(due), steps))
    wrong = np.nonzero(mask[:n] != due_mask[due[:n]])[0]
    if len(wrong):
        k = wrong[0]
        problems.append("%d steps whose streams are not the ones due (first: group %d, step %d, streams %s, due %s)"
                        % (len(wrong), k, due[k], bin(mask[k]), bin(due_mask[due[k]])))
    # Between groups the stamp advances by their steps (+-1 ns), except at a jump.
    advance = np.diff(record_ns[starts[:n]])
    jump = np.abs(advance - np.diff(due[:n]) * TIME_STEP_NS) > 1
    figures["jumps"] = int(np.count_nonzero(jump))
    figures["backward jumps"] = int(np.count_nonzero(advance < 0))
    if figures["jumps"] > jumps_allowed:
        problems.append("%d jumps of the stamps, %d allowed (first: after group %d)"
                        % (figures["jumps"], jumps_allowed, np.nonzero(jump)[0][0]))
    return problems, figures


def thread_cpu(pid):
    """CPU time [s] of each thread of process `pid` so far: {thread id: seconds}."""
    tick = os.sysconf("SC_CLK_TCK")
    cpu = {}
    for tid in os.listdir("/proc/%d/task" % pid):
        try:
            with open("/proc/%d/task/%s/stat" % (pid, tid)) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        cpu[int(tid)] = (int(fields[11]) + int(fields[12])) / tick  # utime + stime
    return cpu


def node_run(rospy, factor, duration, bag_path, clock, clock_rate, source, clock_wall_rate=None, drop=None):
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
    if clock_wall_rate is not None:
        rospy.set_param(NS + "/sim/clock_wall_rate", float(clock_wall_rate))
    wall_rate = rospy.get_param(NS + "/sim/clock_wall_rate")
    effective_factor = factor if factor > 0 else rospy.get_param(NS + "/sim/lossless_real_time_factor")

    samples = []  # (arrival [s, monotonic], simulated time [s], schedule resets, physics steps, paused)

    def on_diagnostics(message):
        arrival = time.monotonic()
        for status in message.status:
            if "simulator" not in status.name:
                continue
            values = {kv.key: kv.value for kv in status.values}
            if "simulated time [s]" in values:
                samples.append((arrival, float(values["simulated time [s]"]), int(values["schedule resets"]),
                                int(values["physics steps"]), values["paused"] in ("True", "true", "1")))

    sub = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics, queue_size=100)
    node = subprocess.Popen([executable("quadcopter_sim_node"), "__ns:=" + NS, "__name:=sim"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        rospy.wait_for_service(NS + "/sim/unpause", timeout=60.0)
        cpu_start = thread_cpu(node.pid)
        steps_start = samples[-1][3] if samples else 0
        unpausing = time.monotonic()
        rospy.ServiceProxy(NS + "/sim/unpause", Empty)()
        start = time.monotonic()
        time.sleep(duration)
        # Paused, the node's step count stands still: the bag must hold the outputs of
        # exactly those steps.
        paused_at = time.monotonic()
        rospy.ServiceProxy(NS + "/sim/pause", Empty)()
        running_wall = time.monotonic() - unpausing  # holds every deadline of the run
        settled = lambda: [s for s in samples if s[0] > paused_at and s[4]]
        if not wait_until(lambda: len(settled()) >= 2, 30.0):
            raise RuntimeError("no /diagnostics of the paused node")
        final = settled()[-1]
        if settled()[-2][3] != final[3]:
            raise RuntimeError("the step count moves while paused")
        cpu = thread_cpu(node.pid)
        cpu = {t: c - cpu_start.get(t, 0.0) for t, c in cpu.items()}  # of the run
        node.send_signal(signal.SIGINT)  # stops the physics thread and closes the bag
        node.wait(timeout=120)
    finally:
        if node.poll() is None:
            node.kill()
        sub.unregister()
    run = [s for s in samples if start + 0.25 < s[0] < paused_at and s[1] > 0.0]
    if len(run) < 2:
        raise RuntimeError("fewer than two /diagnostics messages in the run")
    achieved = (run[-1][1] - run[0][1]) / (run[-1][0] - run[0][0])
    steps, resets = final[3], final[2]

    read_start = time.monotonic()
    topics, conn, record_ns, stamp_ns = read_bag(bag_path)
    if drop is not None and len(conn):
        if drop == "jump":  # the first message after the first backward jump of the stamps
            back = np.nonzero(np.diff(record_ns) < 0)[0]
            drop = int(back[0]) + 1 if len(back) else 0
        keep = np.arange(len(conn)) != int(drop) % len(conn)
        conn, record_ns, stamp_ns = conn[keep], record_ns[keep], stamp_ns[keep]
    size = os.path.getsize(bag_path)
    os.unlink(bag_path)
    periods = {t: p for t, p in PERIODS.items() if clock or t != "/clock"}
    if clock_rate:
        periods["/clock"] = int(round(1.0 / (clock_rate * TIME_STEP)))
    clock_rule = None
    if clock and effective_factor > 1.0 and wall_rate > 0.0:
        # Throttled: the steps of one gap of wall time at the set factor, rounded up.
        gap_steps = max(1, int(np.ceil(effective_factor / (wall_rate * TIME_STEP) * (1.0 - 1e-9))))
        # At most one per gap from the unpause to the pause, with the first one's at the
        # unpause, + the one of step 0 and the one at the pause.
        clock_rule = {"widest": gap_steps + periods["/clock"] - 1, "most": int(running_wall * wall_rate) + 3}
    # As /clock source the stamps are simulated time: no jump at all.
    problems, figures = check_bag(topics, conn, record_ns, stamp_ns, periods, steps, 0 if source else resets,
                                  clock_rule)
    return {"achieved": achieved, "simulated": steps * TIME_STEP, "resets": resets, "size": size,
            "messages": figures["messages"], "problems": problems, "figures": figures,
            "read": time.monotonic() - read_start, "run steps": steps - steps_start, "cpu": sum(cpu.values()), "busiest": max(cpu.values())}


def offline_rate(workdir, duration=1000.0):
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
    parser.add_argument("--clock-wall-rate", type=float, default=None,
                        help="the node's clock_wall_rate [Hz] (default: config/default.yaml's; 0 = /clock not throttled)")
    parser.add_argument("--wall", action="store_true",
                        help="the node on the wall clock (no /clock source, /use_sim_time false; no /clock recorded; "
                             "the stamps follow ROS time and jump at each schedule reset)")
    parser.add_argument("--drop", default=None, metavar="K",
                        help="leave out the K-th message (in the order written; negative: from the end; 'jump': the "
                             "first after the first backward jump of the stamps) of what is read from each bag, to "
                             "show that the check finds a lost message")
    parser.add_argument("--dir", default=None, help="where the bags are written")
    args = parser.parse_args()

    import rosgraph
    master = None
    for attempt in range(3):  # a random port may be taken: another one then
        port = random.randint(20000, 40000)
        os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
        master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        if wait_until(lambda: rosgraph.Master("/own_recording").is_online() or master.poll() is not None, 20.0) \
                and master.poll() is None:
            break
        master.kill()
        master.wait()
    else:
        raise RuntimeError("the ROS master did not come up")
    workdir = tempfile.mkdtemp(prefix="quadcopter_sim_own_recording_", dir=args.dir)
    try:
        import rospy
        # Before /use_sim_time is set: this process stays on the wall clock (and does not
        # subscribe to the node's /clock).
        rospy.init_node("own_recording_benchmark", disable_signals=True)
        print("requested  run  achieved factor  simulated [s]  messages  bag [MB]  resets  jumps  every message%s"
              % ("  offline factor" if args.offline else ""))
        for factor in args.factors:
            for r in range(args.runs):
                result = node_run(rospy, factor, args.duration, os.path.join(workdir, "own.bag"),
                                  not (args.no_clock or args.wall), args.clock_rate, not args.wall,
                                  args.clock_wall_rate, args.drop)
                problems = result["problems"]
                verdict = "yes" if not problems else "NO: " + "; ".join(problems)
                line = "%9g  %3d  %15.0f  %13.3f  %8d  %8.0f  %6d  %5d  %s" % (
                    factor, r + 1, result["achieved"], result["simulated"], result["messages"], result["size"] / 1e6,
                    result["resets"], result["figures"]["jumps"], verdict)
                if args.offline:
                    line += "  %14.0f" % (offline_rate(workdir) * TIME_STEP)
                print(line)
                print("           (%d steps with outputs; %d jumps backwards; node CPU %.2f s, busiest thread %.2f s: "
                      "%.1f us per step; bag read and checked in %.1f s)"
                      % (result["figures"].get("groups", 0), result["figures"]["backward jumps"], result["cpu"],
                         result["busiest"], 1e6 * result["cpu"] / max(1, result["run steps"]),
                         result["read"]))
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
