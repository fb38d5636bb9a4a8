#!/usr/bin/env python3
"""The fault demo (launch/demo_fault.launch, scripts/demo --fault): the demo mission with
rotor 1 at efficiency 0.7 from the start of the forward leg completes; the bag this
test records has the fault's change on the `faults` topic at the injection; in the
steady hold after the turn the applied rotor speeds are the closed form of a level
hover with eta_1 = 0.7 (eqs. (6)-(8): no torque and the weight carried need
w2 = w3 = w4 = w_h and w1 = w_h / sqrt(0.7), w_h = sqrt(m g / (4 k))); and plot_bag
writes the figures from that bag with the fault's instant."""
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np
import rosbag
import rospkg
import rospy
import rosunit

from flight_util import load_plot_bag, wait_connected, wait_until

PACKAGE = "quadcopter_sim"
NS = "/quadcopter"
MISSION_TIMEOUT = 150.0  # [s] of wall time; the mission takes about 25 s
STARTUP_TIMEOUT = 30.0  # [s] of wall time
PLOT_TIMEOUT = 120.0  # [s] of wall time
BAG_CLOSE_TIMEOUT = 60.0  # [s] of wall time for rosbag record to close the bag after SIGINT
EFFICIENCY = 0.7  # demo_fault.launch's fault: rotor/1 efficiency 0.7
STEADY_WINDOW = 1.0  # [s] of simulated time: the end of the hold after the turn
STEADY_TOLERANCE = 0.01  # relative, of the rotor speeds in that window
FIGURES = ("position.png", "position_error.png", "attitude.png", "body_rates.png", "rotor_speeds.png", "imu.png")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class FaultMission(unittest.TestCase):
    def setUp(self):
        self.directory = tempfile.mkdtemp(prefix="fault_mission_test_")

    def tearDown(self):
        shutil.rmtree(self.directory, ignore_errors=True)

    def test_fault_mission_completes_and_is_plotted(self):
        bag = os.path.join(self.directory, "fault_mission.bag")
        topics = [NS + "/" + name for name in ("odom", "imu", "rotor_speeds", "command/rotor_speeds", "setpoint",
                                               "faults")]
        recorder = subprocess.Popen(["rosbag", "record", "-O", bag] + topics + ["__name:=fault_mission_record"],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        try:
            self.assertTrue(wait_connected("fault_mission_record", topics, STARTUP_TIMEOUT),
                            "rosbag record did not connect to every publisher of %s" % topics)
            result = NS + "/mission/result"
            self.assertTrue(wait_until(lambda: rospy.has_param(result), MISSION_TIMEOUT), "the mission did not end")
            self.assertEqual(rospy.get_param(result), "success")
            fault_time = rospy.get_param(NS + "/mission/fault_time")
        finally:
            recorder.send_signal(signal.SIGINT)  # rosbag record closes the bag
            try:
                recorder.wait(timeout=30)
            except subprocess.TimeoutExpired:
                recorder.kill()
        # The `rosbag` wrapper forwards SIGINT to its `record` and may end before it: the
        # bag is complete once `record` has renamed fault_mission.bag.active.
        deadline = time.monotonic() + BAG_CLOSE_TIMEOUT
        while time.monotonic() < deadline and not (os.path.isfile(bag) and not os.path.exists(bag + ".active")):
            time.sleep(0.1)
        self.assertTrue(os.path.isfile(bag), "rosbag wrote no bag")

        pb = load_plot_bag()
        with rosbag.Bag(bag) as b:
            names, _ = pb.topic_names(pb.parse_arguments([bag]), b)
            data = pb.read(b, names)
        # One change of the active set: the fault, from the step after the injection (the
        # mission took the latest odometry stamp when the service answered).
        self.assertEqual([label for _, label in data.get("faults", [])], ["rotor/1 efficiency 0.7"])
        t_fault = data["faults"][0][0]
        self.assertGreaterEqual(t_fault, fault_time)
        self.assertLess(t_fault - fault_time, 0.05)

        # The steady hold after the turn: the end of the last setpoint before the landing one.
        setpoint = data["setpoint"]
        z_air = setpoint["position"][:, 2].max()
        landing_start = setpoint["t"][np.argmax((setpoint["t"] > t_fault) & (setpoint["position"][:, 2] < z_air - 0.5))]
        applied = data["rotor_speeds"]
        window = (applied["t"] > landing_start - STEADY_WINDOW) & (applied["t"] < landing_start)
        self.assertGreater(window.sum(), 10)
        speeds = applied["speeds"][window]
        params = rospy.get_param(NS + "/sim")
        hover = math.sqrt(params["mass"] * params["gravity"] / (4.0 * params["thrust_coefficient"]))
        expected = np.array([hover / math.sqrt(EFFICIENCY), hover, hover, hover])
        print("fault mission: steady rotor speeds %s rad/s, closed form %s" % (speeds.mean(axis=0), expected))
        for i in range(4):
            np.testing.assert_allclose(speeds[:, i], expected[i], rtol=STEADY_TOLERANCE, err_msg="rotor %d" % (i + 1))
        # Before the fault (the end of the take-off hold) the four are equal.
        before = (applied["t"] > t_fault - STEADY_WINDOW) & (applied["t"] < t_fault)
        self.assertGreater(before.sum(), 10)
        np.testing.assert_allclose(applied["speeds"][before], hover, rtol=STEADY_TOLERANCE)

        out = os.path.join(self.directory, "plots")
        script = os.path.join(rospkg.RosPack().get_path(PACKAGE), "scripts", "plot_bag")
        run = subprocess.run([sys.executable, script, bag, "-o", out], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, universal_newlines=True, timeout=PLOT_TIMEOUT)
        self.assertEqual(run.returncode, 0, run.stdout)
        for name in FIGURES:
            path = os.path.join(out, name)
            self.assertIn(path, run.stdout)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC, name)
            self.assertGreater(os.path.getsize(path), 20000, name)  # a drawn figure, not an empty canvas


if __name__ == "__main__":
    rospy.init_node("test_fault_mission")
    rosunit.unitrun(PACKAGE, "demo_fault_mission", FaultMission, sys.argv)
