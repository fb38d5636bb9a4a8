#!/usr/bin/env python3
"""The sensor suite over the node's topics, noise-free (test/ros/config/sensors.yaml):
each message equals its closed form at the state that odom reports for the same stamp
(so a delayed stream carries the stamp of the step it measured), and the mounts are on
/tf_static. The closed forms are written out here, independently of the C++ code:
- GNSS: the fix converted back to ECEF (the WGS-84 ellipsoid in closed form) and into
  the local ENU frame at the origin equals the antenna's xi + R r; the velocity equals
  xi_dot + R (nu x r);
- barometer: the International Standard Atmosphere at the ellipsoidal altitude;
- magnetometer: R_s^T R^T B with B from declination, inclination and intensity;
- rangefinder: h / cos(tilt) for the down-looking sensor at the centre of mass.
The delay in exact steps is held in test_sensor_suite (core) and the offline test."""
import math
import threading
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, MagneticField, NavSatFix, NavSatStatus, Range
from tf2_msgs.msg import TFMessage

PACKAGE = "quadcopter_sim"
DEADLINE = 30.0  # [s] of wall time for any wait
SAMPLES = 30  # messages of each sensor compared

# International Standard Atmosphere (ISO 2533; U.S. Standard Atmosphere 1976).
G0, MOLAR_MASS, GAS_CONSTANT, LAPSE = 9.80665, 0.0289644, 8.31432, 0.0065
# WGS-84.
A = 6378137.0
F = 1.0 / 298.257223563
E2 = F * (2.0 - F)


def isa_pressure(altitude, p0=101325.0, t0=288.15):
    return p0 * (1.0 - LAPSE * altitude / t0) ** (G0 * MOLAR_MASS / (GAS_CONSTANT * LAPSE))


def ecef(lat_deg, lon_deg, h):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return np.array([(n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
                     (n * (1.0 - E2) + h) * math.sin(lat)])


def enu_of(lat_deg, lon_deg, h, origin):
    """The local ENU coordinates at `origin` of a geodetic point."""
    lat0, lon0 = math.radians(origin[0]), math.radians(origin[1])
    d = ecef(lat_deg, lon_deg, h) - ecef(*origin)
    east = np.array([-math.sin(lon0), math.cos(lon0), 0.0])
    north = np.array([-math.sin(lat0) * math.cos(lon0), -math.sin(lat0) * math.sin(lon0), math.cos(lat0)])
    up = np.array([math.cos(lat0) * math.cos(lon0), math.cos(lat0) * math.sin(lon0), math.sin(lat0)])
    return np.array([east.dot(d), north.dot(d), up.dot(d)])


def rotation(q):
    """Rotation matrix of a geometry_msgs quaternion (body -> world)."""
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rpy_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll), eq. (3)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw),
                              math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def vec(v):
    return np.array([v.x, v.y, v.z])


class Recorder:
    """Odometry by stamp and every message of each sensor topic."""

    def __init__(self):
        self.lock = threading.Lock()
        self.odom = {}
        self.messages = {}
        rospy.Subscriber("odom", Odometry, self._odom, queue_size=10000)

    def _odom(self, message):
        with self.lock:
            self.odom[message.header.stamp.to_nsec()] = message

    def listen(self, topic, kind):
        self.messages[topic] = []

        def keep(message):
            with self.lock:
                self.messages[topic].append(message)

        rospy.Subscriber(topic, kind, keep, queue_size=10000)

    def wait(self, topic, count):
        deadline = rospy.get_time() + DEADLINE
        while not rospy.is_shutdown():
            with self.lock:
                if len(self.messages[topic]) >= count:
                    return list(self.messages[topic][:count])
            if rospy.get_time() > deadline:
                raise AssertionError("fewer than %d messages on %s" % (count, topic))
            rospy.sleep(0.05)
        raise AssertionError("shut down")

    def odom_at(self, stamp):
        """The odom of `stamp`; None for a stamp before the first odom received (the
        sample latched when the test subscribed may be older)."""
        deadline = rospy.get_time() + DEADLINE
        while rospy.get_time() < deadline:
            with self.lock:
                if stamp.to_nsec() in self.odom:
                    return self.odom[stamp.to_nsec()]
                if self.odom and stamp.to_nsec() < min(self.odom):
                    return None
            rospy.sleep(0.05)
        raise AssertionError("no odom stamped %s" % stamp)


class SensorsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sensors")
        cls.recorder = Recorder()
        for topic, kind in (("gnss/fix", NavSatFix), ("gnss/vel", TwistWithCovarianceStamped),
                            ("baro/pressure", FluidPressure), ("mag", MagneticField), ("range", Range),
                            ("/tf_static", TFMessage)):
            cls.recorder.listen(topic, kind)

    def param(self, key, default=None):
        return rospy.get_param("sim/" + key) if default is None else rospy.get_param("sim/" + key, default)

    def test_gnss_fix_is_the_antenna_on_the_ellipsoid(self):
        origin = self.param("geodetic_origin")
        r = np.array(self.param("gnss/position"))
        fixes = self.recorder.wait("gnss/fix", SAMPLES)
        velocities = self.recorder.wait("gnss/vel", SAMPLES)
        # Fix and velocity go out together with one stamp. Paired by stamp: the two
        # subscriptions connect at different times (each first receives the latched
        # message of its moment), so the lists may start one period apart.
        vel_at = {vel.header.stamp.to_nsec(): vel for vel in velocities}
        pairs = [(fix, vel_at[fix.header.stamp.to_nsec()]) for fix in fixes if fix.header.stamp.to_nsec() in vel_at]
        self.assertGreaterEqual(len(pairs), SAMPLES // 2, "fixes without the velocity of their stamp")
        moved = []
        for fix, vel in pairs:
            odom = self.recorder.odom_at(fix.header.stamp)
            if odom is None:
                continue
            R = rotation(odom.pose.pose.orientation)
            antenna = vec(odom.pose.pose.position) + R.dot(r)
            measured = enu_of(fix.latitude, fix.longitude, fix.altitude, origin)
            np.testing.assert_allclose(measured, antenna, rtol=0, atol=1e-6)
            # xi_dot = R V_B; the antenna moves at xi_dot + R (nu x r).
            v_body = vec(odom.twist.twist.linear)
            nu = vec(odom.twist.twist.angular)
            np.testing.assert_allclose(vec(vel.twist.twist.linear), R.dot(v_body + np.cross(nu, r)), rtol=0,
                                       atol=1e-9)
            self.assertEqual(fix.status.status, NavSatStatus.STATUS_FIX)
            self.assertEqual(fix.status.service, NavSatStatus.SERVICE_GPS)
            self.assertEqual(fix.position_covariance_type, NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN)
            self.assertEqual(list(fix.position_covariance), [0.0] * 9)
            self.assertEqual(fix.header.frame_id, "gnss_antenna")
            self.assertEqual(vel.header.frame_id, "world")
            moved.append(antenna)
        self.assertGreater(np.linalg.norm(moved[-1] - moved[0]), 1e-3, "the vehicle moves")
        stamps = [m.header.stamp.to_nsec() for m in fixes]
        self.assertEqual({b - a for a, b in zip(stamps, stamps[1:])}, {100000000})  # 10 Hz exactly

    def test_baro_is_the_standard_atmosphere_at_its_altitude(self):
        origin = self.param("geodetic_origin")
        messages = self.recorder.wait("baro/pressure", SAMPLES)
        heights = []
        for m in messages:
            odom = self.recorder.odom_at(m.header.stamp)
            if odom is None:
                continue
            p = odom.pose.pose.position
            # The ellipsoidal altitude of the point: within 1e-6 m of the origin's plus z
            # this close to the origin (the earth's curvature over 2 m: 3e-7 m).
            z = p.z
            heights.append(z)
            expected = isa_pressure(origin[2] + z)
            self.assertAlmostEqual(m.fluid_pressure, expected, delta=2e-5)
            self.assertEqual(m.variance, 0.0)
            self.assertEqual(m.header.frame_id, "base_link")
        # The stamp is the measurement's, 20 steps before its publication: a stamp of
        # the publication step would miss the altitude by ~4 mm of climb (0.05 Pa).
        self.assertGreater(max(heights) - min(heights), 1e-3, "the vehicle climbs: the pressure is not constant")
        stamps = [m.header.stamp.to_nsec() for m in messages]
        self.assertEqual({b - a for a, b in zip(stamps, stamps[1:])}, {20000000})  # 50 Hz exactly

    def test_mag_is_the_world_field_in_the_sensor_frame(self):
        d, i, f = self.param("mag/declination"), self.param("mag/inclination"), self.param("mag/intensity")
        field = f * np.array([math.cos(i) * math.sin(d), math.cos(i) * math.cos(d), -math.sin(i)])  # ENU
        mount = rpy_matrix(*self.param("mag/rpy"))
        for m in self.recorder.wait("mag", SAMPLES):
            odom = self.recorder.odom_at(m.header.stamp)
            if odom is None:
                continue
            R = rotation(odom.pose.pose.orientation)
            np.testing.assert_allclose(vec(m.magnetic_field), mount.T.dot(R.T.dot(field)), rtol=0, atol=1e-15)
            self.assertEqual(list(m.magnetic_field_covariance), [0.0] * 9)
            self.assertEqual(m.header.frame_id, "mag_link")

    def test_range_is_height_over_cos_tilt(self):
        for m in self.recorder.wait("range", SAMPLES):
            odom = self.recorder.odom_at(m.header.stamp)
            if odom is None:
                continue
            R = rotation(odom.pose.pose.orientation)
            cos_tilt = R[2, 2]  # (R e_z) . e_z
            expected = odom.pose.pose.position.z / cos_tilt
            self.assertAlmostEqual(m.range, expected, delta=4e-7 * expected)  # float32
            self.assertLess(cos_tilt, 0.999, "the vehicle is tilted")
            self.assertEqual(m.header.frame_id, "range_link")
            self.assertEqual(m.radiation_type, Range.INFRARED)
            self.assertTrue(m.min_range < m.range < m.max_range)

    def test_mounts_are_on_tf_static(self):
        static = self.recorder.wait("/tf_static", 1)[0]
        by_child = {t.child_frame_id: t for t in static.transforms}
        self.assertEqual(set(by_child), {"gnss_antenna", "mag_link", "range_link"})
        for child, key in (("gnss_antenna", "gnss"), ("mag_link", "mag"), ("range_link", "range")):
            t = by_child[child]
            self.assertEqual(t.header.frame_id, "base_link")
            np.testing.assert_allclose(vec(t.transform.translation), self.param(key + "/position", [0.0] * 3),
                                       atol=1e-12)
            R = rotation(t.transform.rotation)
            np.testing.assert_allclose(R, rpy_matrix(*self.param(key + "/rpy", [0.0] * 3)), atol=1e-12)


if __name__ == "__main__":
    rostest.rosrun(PACKAGE, "sensors", SensorsTest)
