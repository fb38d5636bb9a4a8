#!/usr/bin/env python3
"""The demo mission (launch/demo.launch) completes: take off, hold, move 2 m
forward, turn 90 degrees, land; the mission reports success and a small final error,
and it ends disarmed with the rotors stopped."""
import sys
import unittest

import rospy
import rosunit

from flight_util import wait_until
from quadcopter_sim.msg import RotorSpeeds

PACKAGE = "quadcopter_sim"
MISSION_TIMEOUT = 120.0  # [s] of wall time; the mission takes about 20 s
FINAL_TOLERANCE = 0.02  # [m] from the landing point


class DemoMission(unittest.TestCase):
    def test_mission_completes(self):
        speeds = []
        rospy.Subscriber("/quadcopter/rotor_speeds", RotorSpeeds, speeds.append, queue_size=100)
        result = "/quadcopter/mission/result"
        self.assertTrue(wait_until(lambda: rospy.has_param(result), MISSION_TIMEOUT), "the mission did not end")
        self.assertEqual(rospy.get_param(result), "success")
        final_error = rospy.get_param("/quadcopter/mission/final_error")
        print("demo mission: final position error %.2f mm" % (1e3 * final_error))
        self.assertGreaterEqual(final_error, 0.0)
        self.assertLess(final_error, FINAL_TOLERANCE)
        # Disarmed: the simulator reports the rotors stopped, and they stay stopped.
        count = len(speeds)
        self.assertTrue(wait_until(lambda: len(speeds) > count + 10, 10.0), "no rotor_speeds after the mission")
        for message in speeds[count:]:
            self.assertEqual(list(message.angular_velocities), [0.0, 0.0, 0.0, 0.0])


if __name__ == "__main__":
    rospy.init_node("test_mission")
    rosunit.unitrun(PACKAGE, "demo_mission", DemoMission, sys.argv)
