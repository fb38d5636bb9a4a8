#!/usr/bin/env python3
"""The swarm offline equals the swarm node in lockstep (swarm_lockstep_offline.test).

The test flies every vehicle of a swarm node in lockstep with its own random rotor
commands, one per lockstep period, and records each command to one bag, stamped with
the start of the period it flies (the state it answers). It then runs
quadcopter_sim_swarm_offline on that bag with the node's own parameters
(--param-namespace) and compares every message of every vehicle's odom, imu,
rotor_speeds and odometry_sensor/odom, and every /tf message, byte for byte: the
serialised message the node published against the one the offline tool wrote (all but
the header's seq, which roscpp's publisher numbers and a bag leaves 0).
"""
import os
import random
import subprocess
import tempfile
import threading
import unittest

import rosbag
import roslib.packages
import rospy
import rosunit

from flight_util import wait_until

PACKAGE = "quadcopter_sim"
STARTUP_TIMEOUT = 60.0  # [s] of wall time for the node to come up
PERIOD_TIMEOUT = 20.0  # [s] of wall time for one lockstep period
PERIOD = 0.01  # lockstep_period of the launch file [s]
STEPS_PER_PERIOD = 10  # at physics_rate 1000 Hz
PERIODS = 40
SEED = 20261217
STREAMS = ["odom", "imu", "rotor_speeds", "odometry_sensor/odom"]


class RawRecorder:
    """Every message of one topic as the bytes that arrived, in arrival order."""

    def __init__(self, topic):
        self.lock = threading.Lock()
        self.messages = []
        self.subscriber = rospy.Subscriber(topic, rospy.AnyMsg, self._on, queue_size=100000, tcp_nodelay=True)

    def _on(self, message):
        with self.lock:
            self.messages.append(bytes(message._buff))

    def all(self):
        with self.lock:
            return list(self.messages)


def stamp_of(raw):
    """The header stamp (secs, nsecs) of a serialised stamped message: after the seq."""
    import struct

    return struct.unpack_from("<II", raw, 4)


class SwarmOfflineTest(unittest.TestCase):
    def test_offline_equals_lockstep(self):
        from quadcopter_sim.msg import RotorSpeeds

        count = rospy.get_param("~count")
        names = ["v%d" % i for i in range(count)]
        recorders = {(n, s): RawRecorder("/%s/%s" % (n, s)) for n in names for s in STREAMS}
        tf = RawRecorder("/tf")
        # The vehicles' outputs are latched (the initial state arrives late too); /tf is
        # not: it is compared from the first message after the subscription.
        self.assertTrue(wait_until(lambda: all(r.all() for r in recorders.values())
                                   and tf.subscriber.get_num_connections() > 0, STARTUP_TIMEOUT),
                        "no initial outputs")
        publishers = [rospy.Publisher("/%s/command/rotor_speeds" % n, RotorSpeeds, queue_size=100) for n in names]
        self.assertTrue(wait_until(lambda: all(p.get_num_connections() > 0 for p in publishers), STARTUP_TIMEOUT))

        rng = random.Random(SEED)
        directory = tempfile.mkdtemp(prefix="swarm_offline_")
        commands_path = os.path.join(directory, "commands.bag")
        output_path = os.path.join(directory, "offline.bag")
        with rosbag.Bag(commands_path, "w") as bag:
            for k in range(PERIODS):
                stamp = rospy.Time(0, k * STEPS_PER_PERIOD * 1000000)  # the start of period k
                for i, n in enumerate(names):
                    message = RotorSpeeds()
                    message.header.stamp = stamp
                    message.angular_velocities = [rng.uniform(640.0, 680.0) + 5.0 * i for _ in range(4)]
                    publishers[i].publish(message)
                    # A bag holds nothing before TIME_MIN: an unstamped message's record time.
                    bag.write("/%s/command/rotor_speeds" % n, message, stamp if k > 0 else rospy.Time(0, 1))
                wanted = (0, (k + 1) * STEPS_PER_PERIOD * 1000000)
                self.assertTrue(wait_until(lambda: all(stamp_of(recorders[(n, "odom")].all()[-1]) == wanted
                                                       for n in names), PERIOD_TIMEOUT),
                                "the swarm did not advance period %d" % k)
        # The last period's other outputs come with its odometry; give them a moment.
        expected = {"odom": PERIODS + 1, "imu": 2 * PERIODS + 1, "rotor_speeds": PERIODS + 1,
                    "odometry_sensor/odom": PERIODS + 1}
        self.assertTrue(wait_until(lambda: all(len(recorders[(n, s)].all()) == expected[s]
                                               for n in names for s in STREAMS), PERIOD_TIMEOUT),
                        {(n, s): len(r.all()) for (n, s), r in recorders.items()})
        self.assertTrue(wait_until(lambda: len(tf.all()) >= PERIODS, PERIOD_TIMEOUT))

        tool = roslib.packages.find_node(PACKAGE, "quadcopter_sim_swarm_offline")
        self.assertTrue(tool, "quadcopter_sim_swarm_offline not found")
        command = [tool[0], "--param-namespace", "/swarm", "--commands-bag", commands_path, "--output", output_path,
                   "--duration", str(PERIODS * PERIOD), "--origin", "0"]
        run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                             timeout=120)
        self.assertEqual(run.returncode, 0, run.stdout)
        self.assertIn("%d vehicles" % count, run.stdout)
        self.assertNotIn("\r", run.stdout)  # no progress line: the output is not a terminal

        offline = {}
        with rosbag.Bag(output_path) as bag:
            for topic, raw, _ in bag.read_messages(raw=True):
                offline.setdefault(topic, []).append(bytes(raw[1]))
        compared = 0
        for n in names:
            for s in STREAMS:
                topic = "/%s/%s" % (n, s)
                online = recorders[(n, s)].all()
                self.assertEqual(len(offline.get(topic, [])), len(online), topic)
                for k, (a, b) in enumerate(zip(online, offline[topic])):
                    # Every byte after the header's seq, which roscpp's publisher sets
                    # (the bag's messages keep 0, as the node's own recording does).
                    self.assertEqual(a[4:], b[4:], "%s #%d differs (stamp %s online, %s offline)"
                                     % (topic, k, stamp_of(a), stamp_of(b)))
                    compared += 1
        live_tf = tf.all()
        self.assertEqual(len(offline.get("/tf", [])), PERIODS + 1)
        self.assertEqual(offline["/tf"][-len(live_tf):], live_tf, "/tf differs")
        self.assertEqual(compared, count * (4 * (PERIODS + 1) + PERIODS))
        # It flew, each vehicle its own way: the comparison is not of vehicles at rest.
        last = [recorders[(n, "odom")].all()[-1] for n in names]
        self.assertEqual(len(set(last)), count)


if __name__ == "__main__":
    rospy.init_node("test_swarm_offline")
    rosunit.unitrun(PACKAGE, "swarm_lockstep_offline", SwarmOfflineTest)
