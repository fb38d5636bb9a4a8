#!/usr/bin/env python3
"""The swarm demo (swarm_demo.test: launch/swarm_demo.launch on ~count vehicles)
reaches its formation and brings every vehicle back: the mission reports success,
the formation points lie on one ring at the demo's altitude, every vehicle was within
the arrival tolerance of its point while holding, and landed back at its start. Then
the test stops the swarm (which closes its own recording), checks that the bag has
every vehicle's odometry, and has scripts/plot_swarm draw the top view from it: a PNG
is written, and the minimum separation it finds in the bag agrees with the swarm's
count of no contact. Every wait has a wall-clock deadline."""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import rosbag
import rosnode
import rospkg
import rospy
import rosunit

from flight_util import wait_until

PACKAGE = "quadcopter_sim"
MISSION_TIMEOUT = 180.0  # [s] of wall time; the mission takes about 30 s of simulated time
CLOSE_TIMEOUT = 60.0  # [s] of wall time for the swarm to close its bag
PLOT_TIMEOUT = 120.0  # [s] of wall time for plot_swarm
# The mission's arrival tolerance (its ~position_tolerance default) and the ring's altitude (swarm_demo.launch).
POSITION_TOLERANCE = 0.1  # [m]
ALTITUDE = 2.5  # [m]
GEOMETRY_TOLERANCE = 1e-9  # [m], rounding of the ring's construction
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
# Two vehicles touch closer than 2 x contacts/radius (config/swarm.yaml: 0.3 m).
CONTACT_DISTANCE = 0.6  # [m]


class SwarmDemo(unittest.TestCase):
    def setUp(self):
        self.directory = tempfile.mkdtemp(prefix="swarm_demo_test_")

    def tearDown(self):
        shutil.rmtree(self.directory, ignore_errors=True)

    def test_formation_reached_and_top_view_written(self):
        count = rospy.get_param("~count")
        bag_path = rospy.get_param("~bag")
        results_path = rospy.get_param("~results")
        result = "/swarm_demo/result"
        self.assertTrue(wait_until(lambda: rospy.has_param(result), MISSION_TIMEOUT), "the mission did not end")
        # The demo writes its results file whole before it sets the result parameter.
        self.assertTrue(os.path.isfile(results_path), "no results file " + results_path)
        with open(results_path) as f:
            results = json.load(f)
        self.assertEqual(rospy.get_param(result), "success", json.dumps(results))

        # The formation: one point per vehicle on the ring, at the altitude, distinct slots.
        vehicles = results["vehicles"]
        self.assertEqual(sorted(v["name"] for v in vehicles), sorted("uav%d" % i for i in range(count)))
        centre, radius = results["ring"]["centre"], results["ring"]["radius"]
        self.assertGreater(radius, 0.0)
        for v in vehicles:
            fx, fy, fz = v["formation"]
            self.assertAlmostEqual(math.hypot(fx - centre[0], fy - centre[1]), radius, delta=GEOMETRY_TOLERANCE)
            self.assertAlmostEqual(fz, v["start"][2] + ALTITUDE, delta=GEOMETRY_TOLERANCE)
        slots = [v["formation"] for v in vehicles]
        gaps = [math.dist(a, b) for i, a in enumerate(slots) for b in slots[i + 1:]]
        self.assertGreater(min(gaps), 2.0 * POSITION_TOLERANCE)

        # Reached and held: every vehicle within the tolerance of its point over the hold.
        errors = results["formation_errors"]
        self.assertEqual(len(errors), count)
        self.assertGreater(results["time_to_formation"], 0.0)
        self.assertLess(max(errors), POSITION_TOLERANCE)
        self.assertAlmostEqual(rospy.get_param("/swarm_demo/formation_error_max"), max(errors))
        # Back: every vehicle landed near its start.
        self.assertEqual(results["returned"], count)
        self.assertLess(max(results["return_errors"]), POSITION_TOLERANCE)
        # The swarm counts contacts (published), and on the ring the vehicles kept apart.
        self.assertIsNotNone(results["contacts"])
        self.assertGreater(results["min_separation"], CONTACT_DISTANCE)
        self.assertEqual(results["contacts"], 0)
        print("swarm demo: %d vehicles, formation after %.2f s, max error %.1f mm, min separation %.2f m" %
              (count, results["time_to_formation"], 1e3 * max(errors), results["min_separation"]))

        # The swarm's own recording, complete once the swarm has stopped.
        rosnode.kill_nodes(["/swarm"])

        def closed():
            try:
                with rosbag.Bag(bag_path):
                    return True
            except Exception:  # unindexed (still being written) or not there
                return False

        self.assertTrue(wait_until(closed, CLOSE_TIMEOUT), "the swarm did not close its bag " + bag_path)
        with rosbag.Bag(bag_path) as bag:
            topics = bag.get_type_and_topic_info().topics
        for i in range(count):
            odom = "/uav%d/odom" % i
            self.assertIn(odom, topics)
            self.assertEqual(topics[odom].msg_type, "nav_msgs/Odometry")
            self.assertGreater(topics[odom].message_count, 100)

        # The top view.
        png = os.path.join(self.directory, "top_view.png")
        script = os.path.join(rospkg.RosPack().get_path(PACKAGE), "scripts", "plot_swarm")
        plot = subprocess.run([sys.executable, script, bag_path, "--mission", results_path, "-o", png],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                              timeout=PLOT_TIMEOUT)
        self.assertEqual(plot.returncode, 0, plot.stdout)
        self.assertIn(png, plot.stdout)
        self.assertIn("%d vehicles" % count, plot.stdout)
        # Its minimum separation, over every odometry stamp of the bag, agrees with no contact.
        separation = re.search(r"minimum separation ([0-9.]+) m", plot.stdout)
        self.assertIsNotNone(separation, plot.stdout)
        self.assertGreater(float(separation.group(1)), CONTACT_DISTANCE)
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)
        self.assertGreater(os.path.getsize(png), 20000)  # a drawn figure, not an empty canvas
        os.remove(bag_path)
        os.remove(results_path)


if __name__ == "__main__":
    rospy.init_node("test_swarm_demo")
    rosunit.unitrun(PACKAGE, "swarm_demo", SwarmDemo, sys.argv)
