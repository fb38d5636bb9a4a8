#!/usr/bin/env python3
"""scripts/plot_bag writes its PNGs from a bag that this test records (rosbag record)
while the controller flies the simulator to a setpoint."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import rospkg
import rospy
import rosunit

from flight_util import Vehicle, wait_connected

PACKAGE = "quadcopter_sim"
RECORD_SECONDS = 6  # [s]
STARTUP_TIMEOUT = 30.0  # [s] of wall time
PLOT_TIMEOUT = 120.0  # [s] of wall time for the recording and for plot_bag each
FIGURES = ("position.png", "attitude.png", "body_rates.png", "rotor_speeds.png", "imu.png")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class PlotBag(unittest.TestCase):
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
        topics = ["/quadcopter/" + name for name in ("odom", "imu", "rotor_speeds", "command/rotor_speeds", "setpoint")]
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
        for name in FIGURES:
            path = os.path.join(out, name)
            self.assertIn(path, result.stdout)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC, name)
            self.assertGreater(os.path.getsize(path), 20000, name)  # a drawn figure, not an empty canvas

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
