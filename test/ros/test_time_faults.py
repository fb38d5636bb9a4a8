#!/usr/bin/env python3
"""Time going wrong, and fast runs losing nothing.

- lossless: the node as /clock source at real_time_factor 0 ("as fast as possible",
  the default lossless factor) while `rosbag record` records every data output topic for
  60 s of simulated time (~duration): the bag holds every message (duration x rate,
  +-1), in stamp order, with no duplicate and no gap.
- suspended: the node process is stopped for 1 s (SIGSTOP) and continued: it skips
  ahead instead of running a burst of steps, says so once, counts it, and its
  stamps track the wall clock again.
- suspended_fast: the same at real_time_factor 2 without /clock: the stamps, ahead of
  ROS time, are not tied back to it (they would jump back); they stay increasing.
- clock_jump: an external /clock jumps backwards: the node follows it, keeps
  running, counts the jump.
Selected with the private parameter ~case; each case is its own JUnit test case
(test_lossless, test_suspended, test_suspended_fast, test_clock_jump). Every wait has a wall-clock deadline.
"""
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import xmlrpc.client

import rosbag
import rosgraph
import rosnode
import rospy
import rosunit
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Empty

from flight_util import wait_connected, wait_idle, wait_until

NS = "/quadcopter"
# Every data output of the default configuration with its period in simulated time.
# Not /clock: at 1 kHz of simulated time it is 5,000 messages per wall second at the
# default fast factor, which rosbag record (that also subscribes to /clock for its own
# time) did not take losslessly in every run on a 2-core machine (docs/time.md);
# `rosbag play --clock` regenerates /clock from the record times anyway.
OUTPUTS = {NS + "/odom": 0.01, NS + "/imu": 0.005, NS + "/rotor_speeds": 0.01, "/tf": 0.01}


class Diagnostics:
    def __init__(self):
        self.values = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._on)

    def _on(self, message):
        for status in message.status:
            if "simulator" in status.name:
                self.values = {kv.key: kv.value for kv in status.values}

    def get(self, key):
        return float(self.values[key]) if key in self.values else None


def node_pid(name):
    api = rosnode.get_api_uri(rosgraph.Master("/test"), name)
    return xmlrpc.client.ServerProxy(api).getPid("/test")[2]


class TimeFaults(unittest.TestCase):
    """One test per case; the launch file's ~case selects which one runs (__main__)."""

    def suspend_node(self, diagnostics, odom, run_on):
        """Stops the node for 1 s (SIGSTOP) and continues it; returns once it has published
        odom for `run_on` wall seconds since and counted the schedule reset. Returns the
        wall time of the continue."""
        resets = diagnostics.get("schedule resets")
        pid = node_pid(NS + "/sim")
        os.kill(pid, signal.SIGSTOP)
        time.sleep(1.0)  # the fault itself: 1 s suspended (not a wait for something)
        resumed = time.time()
        os.kill(pid, signal.SIGCONT)
        self.assertTrue(wait_until(lambda: odom and odom[-1][0] > resumed + run_on, 10.0))
        self.assertTrue(wait_until(lambda: diagnostics.get("schedule resets") > resets, 5.0),
                        "the schedule reset was not counted")
        return resumed

    def test_lossless(self):
        # rosbag record takes messages through a subscription queue of 100 per topic;
        # when other work starves it of CPU for longer than that queue lasts, it drops
        # messages whatever the publisher does. The claim is "lossless when the machine
        # can sustain it" (docs/time.md): the test command runs this test alone, after
        # the others.
        duration = rospy.get_param("~duration", 60.0)  # simulated seconds checked
        diagnostics = Diagnostics()  # progress from /diagnostics: no subscriber competes with rosbag
        bag = os.path.join(tempfile.mkdtemp(), "lossless.bag")
        record = subprocess.Popen(["rosbag", "record", "-O", bag] + list(OUTPUTS), stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            self.assertTrue(wait_connected("record", list(OUTPUTS), 30.0),
                            "rosbag record did not connect to every output")
            rospy.wait_for_service(NS + "/sim/unpause", timeout=20.0)
            rospy.ServiceProxy(NS + "/sim/unpause", Empty)()
            end = duration + 1.0
            self.assertTrue(wait_until(lambda: (diagnostics.get("simulated time [s]") or 0.0) >= end, 4.0 * end),
                            "the simulation did not run")
            rospy.ServiceProxy(NS + "/sim/pause", Empty)()
            factor = diagnostics.get("achieved real-time factor")
            # Let rosbag drain its queues: it has written everything when it stops working.
            self.assertTrue(wait_idle(record.pid, 1.0, 60.0), "rosbag record kept working for 60 s")
        finally:
            record.send_signal(signal.SIGINT)
            record.wait(timeout=30)
        # rosbag writes <bag>.active and renames it when it has written everything.
        self.assertTrue(wait_until(lambda: os.path.exists(bag) and not os.path.exists(bag + ".active"), 60.0),
                        "rosbag did not finish the bag")
        rospy.loginfo("lossless: %g simulated seconds recorded at a factor of about %s", duration, factor)
        with rosbag.Bag(bag) as b:
            for topic, period in OUTPUTS.items():
                stamps = []  # in the order rosbag recorded them
                for _, m, _ in b.read_messages(topics=[topic]):
                    if topic == "/clock":
                        stamps.append(m.clock.to_nsec())
                    elif topic == "/tf":
                        stamps.extend(t.header.stamp.to_nsec() for t in m.transforms)
                    else:
                        stamps.append(m.header.stamp.to_nsec())
                self.assertTrue(stamps, topic + ": nothing recorded")
                if topic not in ("/clock", "/tf"):  # latched: the initial state reaches a late rosbag
                    self.assertEqual(stamps[0], 0, topic + ": the initial state is missing")
                # In stamp order, no duplicate: strictly increasing as recorded.
                disorder = [(a, b) for a, b in zip(stamps, stamps[1:]) if b <= a]
                self.assertEqual(disorder[:5], [], "%s: %d stamps out of order or repeated" % (topic, len(disorder)))
                # Every message of (0, duration]: count = duration x rate (+-1), no gap.
                window = [t for t in stamps if 0 < t <= round(duration * 1e9)]
                self.assertLessEqual(abs(len(window) - round(duration / period)), 1,
                                     "%s: %d messages in %g s, expected %d" % (topic, len(window), duration,
                                                                               round(duration / period)))
                gaps = [(a, b) for a, b in zip(window, window[1:]) if b - a != round(period * 1e9)]
                self.assertEqual(gaps[:5], [], "%s: %d gaps in %d messages" % (topic, len(gaps), len(window)))

    def test_suspended(self):
        diagnostics = Diagnostics()
        odom = []
        rospy.Subscriber(NS + "/odom", Odometry, lambda m: odom.append((time.time(), m.header.stamp.to_sec())),
                         queue_size=10000)
        self.assertTrue(wait_until(lambda: len(odom) > 100 and diagnostics.get("schedule resets") is not None, 30.0))
        resumed = self.suspend_node(diagnostics, odom, 2.0)
        after = [o for o in odom if o[0] > resumed + 0.2]
        # No burst: at 100 Hz, 10 s of wall time never carries more than ~1 s of stamps.
        window = [o for o in odom if resumed <= o[0] <= resumed + 0.3]
        self.assertLess(len(window), 60, "a burst of %d odom messages after the resume" % len(window))
        # Stamps track the wall clock again (within 0.1 s), and stay monotonic.
        for wall, stamp in after:
            self.assertLess(abs(wall - stamp), 0.1)
        # (The first messages can include the latched one from before the connection.)
        stamps = [s for _, s in odom[20:]]
        self.assertEqual(stamps, sorted(stamps))

    def test_suspended_fast(self):
        """At real_time_factor 2 on the wall clock (no /clock) the stamps run ahead of ROS
        time; a schedule reset after a suspension must not tie them back to it (they
        would jump back by all they gained): they stay strictly increasing, on the odom
        period."""
        diagnostics = Diagnostics()
        odom = []
        rospy.Subscriber(NS + "/odom", Odometry, lambda m: odom.append((time.time(), m.header.stamp.to_sec())),
                         queue_size=10000)
        # 2 s of wall time at factor 2: the stamps are about 2 s ahead of ROS time.
        self.assertTrue(wait_until(lambda: len(odom) > 400 and diagnostics.get("schedule resets") is not None, 30.0))
        self.assertGreater(odom[-1][1] - odom[-1][0], 1.0, "the stamps do not run ahead at factor 2")
        resumed = self.suspend_node(diagnostics, odom, 1.0)
        # (The first messages can include the latched one from before the connection.)
        stamps = [s for _, s in odom[20:]]
        steps = [b - a for a, b in zip(stamps, stamps[1:])]
        self.assertGreater(min(steps), 0.0, "the stamps went back by %.3f s" % -min(steps))
        for step in steps:  # on the period; a message lost on the way would be a whole multiple
            self.assertAlmostEqual(step / 0.01, round(step / 0.01), delta=1e-3)

    def test_clock_jump(self):
        diagnostics = Diagnostics()
        odom = []
        rospy.Subscriber(NS + "/odom", Odometry, lambda m: odom.append(m.header.stamp.to_sec()), queue_size=10000)
        clock = rospy.Publisher("/clock", Clock, queue_size=100)
        self.assertTrue(wait_until(lambda: clock.get_num_connections() >= 2, 20.0))

        def run_clock(start, seconds):
            t = start
            while t < start + seconds - 1e-9:
                t += 0.001
                clock.publish(Clock(clock=rospy.Time.from_sec(t)))
                time.sleep(0.0005)
            return t

        end = run_clock(100.0, 1.0)
        self.assertTrue(wait_until(lambda: odom and odom[-1] >= end - 0.0101, 10.0))
        before = len(odom)
        end = run_clock(50.0, 1.0)  # back by 51 s
        self.assertTrue(wait_until(lambda: odom and end - 0.0101 <= odom[-1] <= end + 1e-6, 10.0),
                        "did not follow the clock")
        after = odom[before:]
        self.assertTrue(all(50.0 < s <= end + 1e-6 for s in after), after[:3])
        self.assertTrue(wait_until(lambda: diagnostics.get("clock jumps") == 1.0, 10.0), "the jump was not counted")


if __name__ == "__main__":
    rospy.init_node("test_time_faults")
    case = rospy.get_param("~case", "")
    if not hasattr(TimeFaults, "test_" + case):
        sys.exit("~case must be one of: %s (got %r)" % (
            ", ".join(n[len("test_"):] for n in dir(TimeFaults) if n.startswith("test_")), case))
    rosunit.unitrun("quadcopter_sim", "time_faults_" + case, "__main__.TimeFaults.test_" + case, sys.argv)
