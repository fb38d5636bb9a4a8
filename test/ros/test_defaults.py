#!/usr/bin/env python3
"""Absent parameters take their defaults: a node with only `mass` set, and one with
nothing set, start, say in one line which keys took defaults and the hover rotor
speed, and fly as Table 1 of the paper says (hover at sqrt(m g / (4 k)); a fall with
the linear drag of eq. (21))."""
import math
import os
import subprocess
import sys
import threading
import time
import unittest

import roslib.packages
import rospy
import rosunit
from nav_msgs.msg import Odometry

from quadcopter_sim.srv import SetState, SetStateRequest

PACKAGE = "quadcopter_sim"
DEADLINE = 30.0  # [s] of wall time for any wait
# Table 1 (the defaults of config/default.yaml).
GRAVITY = 9.81
MASS = 0.468
THRUST_COEFFICIENT = 2.980e-6
DRAG_Z = 0.25
# RK4 at 1 kHz against the closed-form solutions below: far below this.
POSITION_TOLERANCE = 1e-6  # [m]
VELOCITY_TOLERANCE = 1e-6  # [m/s]
FLIGHT_TIME = 1.0  # [s] of simulated time between the two samples compared


def node_binary():
    found = roslib.packages.find_node(PACKAGE, "quadcopter_sim_node")
    if not found:
        raise RuntimeError("quadcopter_sim_node is not built")
    return found[0]


def hover_speed(mass):
    return math.sqrt(mass * GRAVITY / (4.0 * THRUST_COEFFICIENT))  # eq. (7) with T = m g


class Node:
    """A simulator node in its own namespace, run as a subprocess; its output lines
    and its odometry are collected."""

    def __init__(self, namespace, params):
        self.namespace = namespace
        for key, value in params.items():
            rospy.set_param("/%s/sim/%s" % (namespace, key), value)
        self.lock = threading.Lock()
        self.lines = []
        self.odometry = []
        # Line-buffered: rosconsole's stdout to a pipe would otherwise hold the INFO lines back.
        environment = dict(os.environ, ROSCONSOLE_STDOUT_LINE_BUFFERED="1")
        self.process = subprocess.Popen([node_binary(), "__ns:=/" + namespace, "__name:=sim"], env=environment,
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()
        self.subscriber = rospy.Subscriber("/%s/odom" % namespace, Odometry, self._on_odom, queue_size=1000)

    def _read(self):
        for line in self.process.stdout:
            with self.lock:
                self.lines.append(line)

    def _on_odom(self, message):
        with self.lock:
            self.odometry.append(message)

    def output(self):
        with self.lock:
            return "".join(self.lines)

    def history(self):
        with self.lock:
            return list(self.odometry)

    def wait_for(self, predicate):
        deadline = time.monotonic() + DEADLINE
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if predicate():
                return True
            time.sleep(0.01)
        return predicate()

    def set_state(self, z, rotor_speed):
        name = "/%s/sim/set_state" % self.namespace
        rospy.wait_for_service(name, timeout=DEADLINE)
        request = SetStateRequest()
        request.pose.position.z = z
        request.pose.orientation.w = 1.0
        request.rotor_speeds = [rotor_speed] * 4
        response = rospy.ServiceProxy(name, SetState)(request)
        return response.success, response.message

    def samples_after(self, stamp, z_near):
        """Two odometry samples FLIGHT_TIME apart, the first after `stamp` and near
        z_near (so after the set_state took effect)."""
        def find():
            after = [m for m in self.history() if m.header.stamp > stamp]
            near = [m for m in after if abs(m.pose.pose.position.z - z_near) < 0.5]
            if not near:
                return None
            first = near[0]
            later = [m for m in after if (m.header.stamp - first.header.stamp).to_sec() >= FLIGHT_TIME - 1e-9]
            return (first, later[0]) if later else None
        self.wait_for(lambda: find() is not None)
        return find()

    def stop(self):
        self.subscriber.unregister()
        self.process.terminate()
        self.process.wait(timeout=DEADLINE)


class Defaults(unittest.TestCase):
    def test_only_mass_set_hovers_at_its_hover_speed(self):
        mass = 1.0
        node = Node("only_mass", {"mass": mass})
        try:
            self.assertTrue(node.wait_for(lambda: "took their defaults" in node.output()), node.output())
            line = [l for l in node.output().splitlines() if "took their defaults" in l][0]
            self.assertIn("hover rotor speed sqrt(m g / (4 k)) = %.1f rad/s" % hover_speed(mass), line)
            self.assertIn("gravity", line)
            self.assertIn("inertia/xx", line)
            self.assertNotIn(" mass,", line)
            self.assertEqual(node.output().count("took their defaults"), 1)
            self.assertTrue(node.wait_for(lambda: len(node.history()) > 0), "no odometry")
            before = node.history()[-1].header.stamp
            ok, message = node.set_state(5.0, hover_speed(mass))
            self.assertTrue(ok, message)
            samples = node.samples_after(before, 5.0)
            self.assertIsNotNone(samples, "no odometry after set_state")
            for sample in samples:
                self.assertAlmostEqual(sample.pose.pose.position.z, 5.0, delta=POSITION_TOLERANCE)
                self.assertAlmostEqual(sample.twist.twist.linear.z, 0.0, delta=VELOCITY_TOLERANCE)
        finally:
            node.stop()

    def test_nothing_set_falls_as_table_1_with_drag(self):
        node = Node("nothing", {})
        try:
            self.assertTrue(node.wait_for(lambda: "took its default" in node.output()), node.output())
            self.assertIn("every key", node.output())
            self.assertIn("hover rotor speed sqrt(m g / (4 k)) = 620.6 rad/s", node.output())
            self.assertTrue(node.wait_for(lambda: len(node.history()) > 0), "no odometry")
            before = node.history()[-1].header.stamp
            ok, message = node.set_state(10.0, 0.0)
            self.assertTrue(ok, message)
            samples = node.samples_after(before, 10.0)
            self.assertIsNotNone(samples, "no odometry after set_state")
            first, second = samples
            # z'' = -g - (A_z / m) z' (eqs. 10 and 21, rotors stopped), from the first sample.
            t = (second.header.stamp - first.header.stamp).to_sec()
            tau = MASS / DRAG_Z
            v_terminal = -GRAVITY * tau
            z0 = first.pose.pose.position.z
            v0 = first.twist.twist.linear.z
            decay = math.exp(-t / tau)
            z = z0 + v_terminal * t + (v0 - v_terminal) * tau * (1.0 - decay)
            v = v_terminal + (v0 - v_terminal) * decay
            self.assertAlmostEqual(second.pose.pose.position.z, z, delta=POSITION_TOLERANCE)
            self.assertAlmostEqual(second.twist.twist.linear.z, v, delta=VELOCITY_TOLERANCE)
            self.assertLess(second.pose.pose.position.z, z0 - 1.0)  # it did fall
        finally:
            node.stop()


if __name__ == "__main__":
    rospy.init_node("test_defaults", anonymous=True)
    rosunit.unitrun(PACKAGE, "defaults", Defaults, sys.argv)
