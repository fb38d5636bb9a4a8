#!/usr/bin/env python3
"""The node's own recording (record/path) holds every message at a high real-time factor.

The node runs as /clock source at ~real_time_factor (100 in own_recording.test) and
records odom, imu, tf, rotor_speeds and /clock with the package's bag writer. After
~duration simulated seconds the test stops the node (which closes the bag) and checks
every topic: stamps from 0 in steps of exactly one period, strictly increasing, and
count = T x rate + 1 where T is the last stamp of the run, so no message is missing.
Every wait has a wall-clock deadline.

The same for the swarm node (swarm_own_recording.test): ~namespaces lists its vehicles,
each with its own topics in the one bag, and every /tf message carries every vehicle
at one stamp. ~node is the node to stop, ~status the name of its /diagnostics status.
"""
import os
import sys
import time
import unittest

import rosbag
import rosnode
import rospy
import rosunit
from diagnostic_msgs.msg import DiagnosticArray

from flight_util import wait_until

# Every recorded output of a vehicle with its period in simulated time [ns]; and the shared ones.
VEHICLE_PERIODS = {"odom": 10000000, "imu": 5000000, "rotor_speeds": 10000000}
SHARED_PERIODS = {"/tf": 10000000, "/clock": 1000000}


class OwnRecording(unittest.TestCase):
    def test_every_message_is_in_the_bag(self):
        duration = rospy.get_param("~duration", 60.0)
        namespaces = rospy.get_param("~namespaces", ["/quadcopter"])
        node = rospy.get_param("~node", "/quadcopter/sim")
        status_name = rospy.get_param("~status", "simulator")
        path = rospy.get_param(node + "/record/path")
        periods = dict(SHARED_PERIODS)
        for ns in namespaces:
            periods.update({ns + "/" + name: period for name, period in VEHICLE_PERIODS.items()})
        simulated = [0.0]

        def on_diagnostics(message):
            for status in message.status:
                for kv in status.values:
                    if status_name in status.name and kv.key == "simulated time [s]":
                        simulated[0] = float(kv.value)

        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics)
        self.assertTrue(wait_until(lambda: simulated[0] >= duration, 150.0),
                        "the simulation did not reach %g s (at %g s)" % (duration, simulated[0]))
        rosnode.kill_nodes([node])

        # The bag is indexed (readable) only once the node has closed it.
        def closed():
            try:
                with rosbag.Bag(path):
                    return True
            except Exception:  # unindexed (still being written) or not there
                return False

        self.assertTrue(wait_until(closed, 60.0), "the node did not close its bag " + path)
        stamps = {topic: [] for topic in periods}
        frames = sorted(ns.strip("/") + "/base_link" for ns in namespaces) if len(namespaces) > 1 else None
        with rosbag.Bag(path) as bag:
            for topic, m, t in bag.read_messages(topics=list(periods)):
                if topic == "/clock":
                    stamps[topic].append(m.clock.to_nsec())
                elif topic == "/tf":
                    self.assertEqual(len(m.transforms), len(namespaces))
                    self.assertEqual(len({tf.header.stamp for tf in m.transforms}), 1, "/tf: several stamps in one")
                    if frames is not None:
                        self.assertEqual(sorted(tf.child_frame_id for tf in m.transforms), frames)
                    stamps[topic].append(m.transforms[0].header.stamp.to_nsec())
                else:
                    stamps[topic].append(m.header.stamp.to_nsec())
        end = max(s[-1] for s in stamps.values() if s)
        self.assertGreaterEqual(end, round(duration * 1e9))
        for topic, period in periods.items():
            s = stamps[topic]
            self.assertTrue(s, topic + ": nothing recorded")
            self.assertEqual(s[0], 0, topic + ": the initial state is missing")
            gaps = [(a, b) for a, b in zip(s, s[1:]) if b - a != period]
            self.assertEqual(gaps[:5], [], "%s: %d gaps or repeats in %d messages" % (topic, len(gaps), len(s)))
            self.assertEqual(len(s), end // period + 1, "%s: %d messages up to %d ns" % (topic, len(s), end))
        rospy.loginfo("own recording: %d messages, %g simulated seconds, every one there",
                      sum(len(s) for s in stamps.values()), end * 1e-9)
        os.remove(path)


if __name__ == "__main__":
    rospy.init_node("test_own_recording")
    rosunit.unitrun("quadcopter_sim", "own_recording", OwnRecording, sys.argv)
