#!/usr/bin/env python3
"""scripts/plot_bag writes its PNGs from a bag that this test records (rosbag record)
while the controller flies the simulator to a setpoint, with every sensor of the suite
on (plot_bag.test): the figures of the flight and one per sensor; without the sensors'
topics their figures are skipped and said so."""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import rosbag
import rospkg
import rospy
import rosunit

from flight_util import Vehicle, load_plot_bag, wait_connected

PACKAGE = "quadcopter_sim"
RECORD_SECONDS = 6  # [s]
STARTUP_TIMEOUT = 30.0  # [s] of wall time
PLOT_TIMEOUT = 120.0  # [s] of wall time for the recording and for plot_bag each
FIGURES = ("position.png", "position_error.png", "attitude.png", "body_rates.png", "rotor_speeds.png", "imu.png")
SENSOR_FIGURES = ("gnss.png", "baro.png", "mag.png", "range.png")
SENSOR_TOPICS = ("gnss/fix", "gnss/vel", "baro/pressure", "mag", "range")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
MAG_NOISE = 5.0e-7  # [T], mag/noise of plot_bag.test
RANGE_NOISE = 0.02  # [m], range/noise of plot_bag.test


class ClosedForms:
    """plot_bag's conversions against published values (methods of PlotBag, one test run)."""

    def test_wgs84_ecef(self):
        ecef = load_plot_bag().ecef(np.array([[0.0, 90.0, 0.0], [90.0, 0.0, 0.0], [0.0, 0.0, 100.0]]))
        np.testing.assert_allclose(ecef[0], [0.0, 6378137.0, 0.0], atol=1e-6)
        np.testing.assert_allclose(ecef[1], [0.0, 0.0, 6356752.3142], atol=1e-4)  # the pole: b
        np.testing.assert_allclose(ecef[2], [6378237.0, 0.0, 0.0], atol=1e-6)

    def test_local_enu(self):
        origin = (47.397742, 8.545594, 488.0)
        enu = load_plot_bag().local_enu(np.array([origin, (47.397742, 8.545594, 498.0)]), origin)
        np.testing.assert_allclose(enu, [[0.0, 0.0, 0.0], [0.0, 0.0, 10.0]], atol=1e-6)
        # One degree of latitude at the equator is 110574.3 m (the meridian arc).
        north = load_plot_bag().local_enu(np.array([[0.5, 0.0, 0.0]]), (-0.5, 0.0, 0.0))[0]
        self.assertAlmostEqual(math.hypot(north[1], north[2]), 110574.3, delta=2.0)
        self.assertAlmostEqual(north[0], 0.0, delta=1e-6)

    def test_isa(self):
        # U.S. Standard Atmosphere 1976: 89874.6 Pa at 1 km, 54019.9 Pa at 5 km, 22632.1 Pa at 11 km.
        p = load_plot_bag().isa_pressure([0.0, 1000.0, 5000.0, 11000.0], (101325.0, 288.15))
        np.testing.assert_allclose(p, [101325.0, 89874.6, 54019.9, 22632.1], atol=0.5)

    def test_world_field_and_range(self):
        b = load_plot_bag().world_field(0.0, math.pi / 4, 1.0)
        np.testing.assert_allclose(b, [0.0, math.sqrt(0.5), -math.sqrt(0.5)], atol=1e-12)
        # A vehicle at 2 m rolled by 0.3 rad, the rangefinder looking down from the centre: h / cos(tilt).
        roll = 0.3
        R = np.array([[[1.0, 0.0, 0.0], [0.0, math.cos(roll), -math.sin(roll)], [0.0, math.sin(roll), math.cos(roll)]]])
        down = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # rpy [0, pi/2, 0]: +x down
        state = dict(position=np.array([[0.0, 0.0, 2.0]]), R=R)
        d = load_plot_bag().range_truth(state, np.zeros(3), down, 0.0)
        self.assertAlmostEqual(d[0], 2.0 / math.cos(roll), places=12)

    def test_fault_changes_and_their_lines(self):
        pb = load_plot_bag()
        rotor = ("rotor/1", "efficiency", (0.7,))
        gnss = ("gnss", "bias", (1.0, 0.0, 0.0))
        # The latched empty set at the start, a fault, a republication of the same set,
        # a second fault, then both cleared.
        changes = pb.fault_changes([(0.0, []), (5.0, [rotor]), (6.0, [rotor]), (7.5, [rotor, gnss]), (9.0, [])])
        self.assertEqual(changes, [(5.0, "rotor/1 efficiency 0.7"), (7.5, "gnss bias [1, 0, 0]"),
                                   (9.0, "ended: rotor/1 efficiency 0.7; ended: gnss bias [1, 0, 0]")])
        fig, axes = pb.figure("faults", 2)
        pb.mark_faults(fig, (changes, 1.0))
        for ax in axes:  # a vertical line at each change, in time from t0
            vertical = [line.get_xdata()[0] for line in ax.get_lines()]
            self.assertEqual(vertical, [4.0, 6.5, 8.0])
        self.assertEqual([text.get_text().strip() for text in axes[0].texts], [label for _, label in changes])
        self.assertEqual(len(axes[1].texts), 0)  # labels on the top axis only
        pb.mark_faults(fig, ([], 0.0))  # no faults: nothing drawn
        self.assertEqual(len(axes[0].get_lines()), 3)

    def test_setpoint_in_force(self):
        setpoint = dict(t=np.array([1.0, 2.0]), position=np.array([[0.0, 0.0, 1.0], [2.0, 0.0, 1.0]]))
        at = load_plot_bag().setpoint_at(setpoint, np.array([0.5, 1.0, 1.5, 2.0, 3.0]))
        self.assertTrue(np.all(np.isnan(at[0])))
        np.testing.assert_array_equal(at[1:], [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [2.0, 0.0, 1.0], [2.0, 0.0, 1.0]])


class PlotBag(ClosedForms, unittest.TestCase):
    def setUp(self):
        self.directory = tempfile.mkdtemp(prefix="plot_bag_test_")
        self.script = os.path.join(rospkg.RosPack().get_path(PACKAGE), "scripts", "plot_bag")

    def tearDown(self):
        shutil.rmtree(self.directory, ignore_errors=True)

    def plot(self, *arguments):
        return subprocess.run([sys.executable, self.script] + list(arguments), stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, universal_newlines=True, timeout=PLOT_TIMEOUT)

    def test_plots_a_recorded_flight(self):
        vehicle = Vehicle("/quadcopter")
        self.assertTrue(vehicle.wait_ready(STARTUP_TIMEOUT), "the simulator and the controller did not come up")
        bag = os.path.join(self.directory, "flight.bag")
        flight = ["/quadcopter/" + name for name in ("odom", "imu", "rotor_speeds", "command/rotor_speeds", "setpoint")]
        topics = flight + ["/quadcopter/" + name for name in SENSOR_TOPICS] + ["/tf_static"]
        recorder = subprocess.Popen(["rosbag", "record", "--duration=%d" % RECORD_SECONDS, "-O", bag] + topics,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        try:
            self.assertTrue(wait_connected("record", topics, STARTUP_TIMEOUT),
                            "rosbag record did not connect to every publisher of %s" % topics)
            vehicle.fly_to(0.5, 0.0, 1.0, 0.3)
            recorder.wait(timeout=PLOT_TIMEOUT)
        finally:
            if recorder.poll() is None:
                recorder.terminate()
                recorder.wait(timeout=10)
        self.assertTrue(os.path.isfile(bag), "rosbag wrote no bag")

        out = os.path.join(self.directory, "plots")
        result = self.plot(bag, "-o", out)
        self.assertEqual(result.returncode, 0, result.stdout)
        for name in FIGURES + SENSOR_FIGURES:
            path = os.path.join(out, name)
            self.assertIn(path, result.stdout)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC, name)
            self.assertGreater(os.path.getsize(path), 20000, name)  # a drawn figure, not an empty canvas

        self.assertNotIn("skipped", result.stdout)

        # A bag of the flight's topics only: the sensors' figures are skipped, each said so.
        flight_only = os.path.join(self.directory, "flight_only.bag")
        subprocess.run(["rosbag", "filter", bag, flight_only, "topic in %r" % flight], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, timeout=PLOT_TIMEOUT)
        out_flight = os.path.join(self.directory, "flight_only_plots")
        result = self.plot(flight_only, "-o", out_flight)
        self.assertEqual(result.returncode, 0, result.stdout)
        for name in FIGURES:
            self.assertTrue(os.path.isfile(os.path.join(out_flight, name)), name)
        for name in SENSOR_FIGURES:
            self.assertFalse(os.path.exists(os.path.join(out_flight, name)), name)
            self.assertIn("skipped %s" % name, result.stdout)

        # The truths the figures draw: the noisy samples scatter about them by the
        # configured sigma (a transposed rotation or a missed mount would be far off).
        pb = load_plot_bag()
        arguments = pb.parse_arguments([bag])
        with rosbag.Bag(bag) as b:
            topics, _ = pb.topic_names(arguments, b)
            data = pb.read(b, topics)
            mounts = pb.read_mounts(b)
        odom = data["odom"]
        self.assertIn("mag_link", mounts)
        mag = data["mag"]
        _, mount, note = pb.mount_of(mag, odom, mounts)
        self.assertIn("from /tf_static", note)
        state = pb.odometry_at(odom, mag["t"])
        truth = pb.mag_truth(state, mount, pb.world_field(*arguments.mag_field))
        residual = mag["values"] - truth
        residual = residual[np.all(np.isfinite(residual), axis=1)]
        self.assertGreater(len(residual), 100)
        for axis in range(3):
            self.assertAlmostEqual(np.std(residual[:, axis]) / MAG_NOISE, 1.0, delta=0.3)
            self.assertLess(abs(np.mean(residual[:, axis])), 0.3 * MAG_NOISE)
        ranges = data["range"]
        r, mount, _ = pb.mount_of(ranges, odom, mounts)
        truth = pb.range_truth(pb.odometry_at(odom, ranges["t"]), r, mount, arguments.ground_height)
        value = ranges["values"][:, 0]
        inside = np.isfinite(value) & np.isfinite(truth) & (truth > 0.3)
        self.assertGreater(inside.sum(), 50)
        self.assertAlmostEqual(np.std(value[inside] - truth[inside]) / RANGE_NOISE, 1.0, delta=0.3)
        # On the ground (before the take-off) the sensor is too close: -Inf, REP 117 (a
        # sample before the first odometry message has no truth).
        close = np.isneginf(value) & np.isfinite(truth)
        self.assertTrue(np.all(truth[close] < ranges["values"][close, 1] + 0.1),
                        "-Inf where the truth is %s" % truth[close][truth[close] >= ranges["values"][close, 1] + 0.1])

        # The namespace given explicitly works too, with the default output directory.
        result = self.plot(bag, "-n", "quadcopter")
        self.assertEqual(result.returncode, 0, result.stdout)
        self.assertTrue(os.path.isfile(os.path.join(self.directory, "flight_plots", "position.png")))
        # A namespace that is not in the bag is an error that says so.
        result = self.plot(bag, "-n", "nobody", "-o", os.path.join(self.directory, "none"))
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("/nobody/odom", result.stdout)


if __name__ == "__main__":
    rospy.init_node("test_plot_bag")
    rosunit.unitrun(PACKAGE, "plot_bag", PlotBag, sys.argv)
