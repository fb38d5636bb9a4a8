#!/usr/bin/env python3
"""dynamic_reconfigure on the simulator and the controller: a valid change takes
effect (wind makes the vehicle drift, the real-time factor changes the /clock rate, a
gain changes the controller's command), an invalid one is rejected and the old value
stays (in the server's answer and in the behaviour)."""
import math
import sys
import threading
import time
import unittest

import dynamic_reconfigure.client
import rospy
import rosunit
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from quadcopter_sim.msg import RotorSpeeds

PACKAGE = "quadcopter_sim"
DEADLINE = 30.0  # [s] of wall time for any wait
# Table 1 (the defaults: the controller finds no vehicle parameters and assumes them).
GRAVITY = 9.81
MASS = 0.468
THRUST_COEFFICIENT = 2.980e-6
ROTOR_SPEED_TOLERANCE = 1e-6  # [rad/s]: the command is closed-form here
Z_ERROR = 0.2  # [m] setpoint above the vehicle: kp_z * e stays below max_vertical_acceleration


def wait_until(predicate, timeout=DEADLINE):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()


class SimulatorKnobs:
    """The node of reconfigure.test in /rs: hovering at 100 m, publishing /clock."""

    @classmethod
    def set_up_simulator(cls):
        cls.lock = threading.Lock()
        cls.odometry = []
        cls.clock = None
        rospy.Subscriber("/rs/odom", Odometry, cls._on_odom, queue_size=100)
        rospy.Subscriber("/clock", Clock, cls._on_clock, queue_size=100)
        cls.client = dynamic_reconfigure.client.Client("/rs/sim", timeout=DEADLINE)

    @classmethod
    def _on_odom(cls, message):
        with cls.lock:
            cls.odometry.append(message)

    @classmethod
    def _on_clock(cls, message):
        with cls.lock:
            cls.clock = message.clock.to_sec()

    def latest(self):
        with self.lock:
            return self.odometry[-1] if self.odometry else None

    def clock_now(self):
        with self.lock:
            return self.clock

    def simulated_seconds_per_wall_second(self, wall=2.0):
        self.assertTrue(wait_until(lambda: self.clock_now() is not None), "no /clock")
        start_sim, start_wall = self.clock_now(), time.monotonic()
        time.sleep(wall)
        return (self.clock_now() - start_sim) / (time.monotonic() - start_wall)

    def test_1_wind_makes_the_vehicle_drift(self):
        self.assertTrue(wait_until(lambda: self.latest() is not None), "no odometry")
        self.assertAlmostEqual(self.latest().twist.twist.linear.x, 0.0, delta=1e-9)  # hovering, no wind
        answer = self.client.update_configuration({"wind_x": 5.0})
        self.assertEqual(answer["wind_x"], 5.0)
        # The drag of eq. (21) pulls the vehicle towards the wind's velocity.
        self.assertTrue(wait_until(lambda: self.latest().twist.twist.linear.x > 1.0),
                        "no drift: v_x = %g" % self.latest().twist.twist.linear.x)
        self.assertEqual(rospy.get_param("/rs/sim/wind_x"), 5.0)

    def test_2_an_invalid_wind_keeps_the_old_one(self):
        self.client.update_configuration({"wind_x": 1.0})
        answer = self.client.update_configuration({"wind_x": 1000.0})  # above limits/max_wind
        self.assertEqual(answer["wind_x"], 1.0)
        self.assertEqual(self.client.get_configuration(timeout=DEADLINE)["wind_x"], 1.0)

    def test_3_the_factor_changes_the_clock_rate(self):
        answer = self.client.update_configuration({"real_time_factor": 0.25})
        self.assertEqual(answer["real_time_factor"], 0.25)
        slow = self.simulated_seconds_per_wall_second()
        answer = self.client.update_configuration({"real_time_factor": 1.0})
        self.assertEqual(answer["real_time_factor"], 1.0)
        fast = self.simulated_seconds_per_wall_second()
        # 4 times faster as set; a loaded machine may fall short of real time, never
        # by half (the physics is 84 ns a step).
        self.assertGreater(fast, 2.0 * slow, "factor 0.25: %.3f, factor 1: %.3f" % (slow, fast))

    def test_4_an_invalid_factor_keeps_the_old_one(self):
        self.client.update_configuration({"real_time_factor": 1.0})
        answer = self.client.update_configuration({"real_time_factor": -1.0})
        self.assertEqual(answer["real_time_factor"], 1.0)
        self.assertGreater(self.simulated_seconds_per_wall_second(1.0), 0.0)  # still running

    def test_5_pause_stops_the_clock(self):
        self.client.update_configuration({"paused": True})
        try:
            self.assertEqual(self.simulated_seconds_per_wall_second(1.0), 0.0)
        finally:
            self.client.update_configuration({"paused": False})
        self.assertTrue(wait_until(lambda: self.simulated_seconds_per_wall_second(0.5) > 0.0))


class ControllerGain:
    """The controller of reconfigure.test in /rc, fed a fixed odometry (at rest at the
    origin) and a setpoint Z_ERROR above it: its command is the closed form
    w_i^2 = m (g + kp_z e) / (4 k) (all four equal: no attitude error)."""

    @classmethod
    def set_up_controller(cls):
        cls.c_lock = threading.Lock()
        cls.commands = []
        cls.stamp = rospy.Time(1, 0)
        rospy.Subscriber("/rc/command/rotor_speeds", RotorSpeeds, cls._on_command, queue_size=100)
        cls.odom_pub = rospy.Publisher("/rc/odom", Odometry, queue_size=10)
        cls.setpoint_pub = rospy.Publisher("/rc/setpoint", PoseStamped, queue_size=10)
        cls.timer = rospy.Timer(rospy.Duration(0.02), cls._publish)
        cls.c_client = dynamic_reconfigure.client.Client("/rc/controller", timeout=DEADLINE)

    @classmethod
    def _on_command(cls, message):
        with cls.c_lock:
            cls.commands.append(message)

    @classmethod
    def _publish(cls, _event):
        setpoint = PoseStamped()
        setpoint.header.frame_id = "world"
        setpoint.pose.position.z = Z_ERROR
        setpoint.pose.orientation.w = 1.0
        odom = Odometry()
        with cls.c_lock:
            cls.stamp += rospy.Duration(0, 10000000)
            odom.header.stamp = cls.stamp
        odom.header.frame_id = "world"
        odom.child_frame_id = "base_link"
        odom.pose.pose.orientation.w = 1.0
        try:
            cls.setpoint_pub.publish(setpoint)
            cls.odom_pub.publish(odom)
        except rospy.ROSException:
            pass  # shutting down

    def command_after(self, stamp):
        """The first command computed from odometry stamped after `stamp`."""
        def find():
            with self.c_lock:
                later = [c for c in self.commands if c.header.stamp > stamp]
            return later[0] if later else None
        self.assertTrue(wait_until(lambda: find() is not None), "no command")
        return find()

    def now(self):
        with self.c_lock:
            return self.stamp

    def expect_command_for(self, kp_z):
        command = self.command_after(self.now())
        expected = math.sqrt(MASS * (GRAVITY + kp_z * Z_ERROR) / (4.0 * THRUST_COEFFICIENT))
        for w in command.angular_velocities:
            self.assertAlmostEqual(w, expected, delta=ROTOR_SPEED_TOLERANCE)

    def test_a_gain_change_changes_the_command_and_an_invalid_one_does_not(self):
        default_kp_z = self.c_client.get_configuration(timeout=DEADLINE)["position_kp_z"]
        self.assertEqual(default_kp_z, 6.25)  # config/controller.yaml
        self.expect_command_for(default_kp_z)
        answer = self.c_client.update_configuration({"position_kp_z": 12.5})
        self.assertEqual(answer["position_kp_z"], 12.5)
        self.expect_command_for(12.5)
        answer = self.c_client.update_configuration({"position_kp_z": -1.0})
        self.assertEqual(answer["position_kp_z"], 12.5)  # rejected: the old value stays
        self.expect_command_for(12.5)
        answer = self.c_client.update_configuration({"limits_max_vertical_acceleration": 20.0})  # above g
        self.assertEqual(answer["limits_max_vertical_acceleration"], 5.0)


class Reconfigure(unittest.TestCase, SimulatorKnobs, ControllerGain):
    @classmethod
    def setUpClass(cls):
        cls.set_up_simulator()
        cls.set_up_controller()


if __name__ == "__main__":
    rospy.init_node("test_reconfigure", anonymous=True)
    rosunit.unitrun(PACKAGE, "reconfigure", Reconfigure, sys.argv)
