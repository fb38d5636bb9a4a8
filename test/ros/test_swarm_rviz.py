#!/usr/bin/env python3
"""scripts/swarm_rviz frames the launched swarm: every vehicle, at its start and flying
up to 2 m above it, lies inside the orbit camera's field of view, and the swarm fills a
good part of the view (the camera is not far beyond what is needed), for 1 to 400
vehicles on the grid and for named vehicles with per-vehicle start positions. Also read
through the master, as swarm.launch rviz:=true runs it."""
import importlib.machinery
import importlib.util
import math
import os
import subprocess
import sys
import tempfile
import unittest

import rospkg
import rospy
import rosunit
import yaml

PACKAGE = "quadcopter_sim"
HEIGHTS = (0.0, 2.0)  # [m] above the start: standing and flying


def load_script():
    path = os.path.join(rospkg.RosPack().get_path(PACKAGE), "scripts", "swarm_rviz")
    loader = importlib.machinery.SourceFileLoader("swarm_rviz", path)
    spec = importlib.util.spec_from_loader("swarm_rviz", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module, path


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = math.sqrt(dot(a, a))
    return [c / n for c in a]


def image_coordinates(view, point):
    """(x, y) of `point` on the image plane of rviz's orbit camera `view` at unit focal
    length (x right, y up), and its depth along the view direction [m]."""
    focal = [view["Focal Point"][k] for k in ("X", "Y", "Z")]
    pitch, yaw, distance = view["Pitch"], view["Yaw"], view["Distance"]
    eye = [focal[0] + distance * math.cos(yaw) * math.cos(pitch),
           focal[1] + distance * math.sin(yaw) * math.cos(pitch),
           focal[2] + distance * math.sin(pitch)]
    forward = unit(sub(focal, eye))
    right = unit(cross(forward, [0.0, 0.0, 1.0]))
    up = cross(right, forward)
    v = sub(point, eye)
    depth = dot(v, forward)
    return dot(v, right) / depth, dot(v, up) / depth, depth


class SwarmRviz(unittest.TestCase):
    def setUp(self):
        self.script, self.path = load_script()
        with open(os.path.join(rospkg.RosPack().get_path(PACKAGE), "rviz", "swarm.rviz")) as f:
            self.config_text = f.read()

    def framed_view(self, params):
        positions, spacing = self.script.grid_positions(params)
        centre, radius = self.script.framing(positions, spacing)
        config = self.script.framed_config(yaml.safe_load(self.config_text), centre, radius)
        return positions, config

    def assert_frames(self, params, count):
        positions, config = self.framed_view(params)
        self.assertEqual(len(positions), count)
        view = config["Visualization Manager"]["Views"]["Current"]
        half = math.tan(0.5 * view["Field of View"])  # vertical; the render panel is wider than tall
        extent = 0.0
        for p in positions:
            for h in HEIGHTS:
                x, y, depth = image_coordinates(view, (p[0], p[1], p[2] + h))
                self.assertGreater(depth, view["Near Clip Distance"], "vehicle at %s behind the camera" % (p,))
                self.assertLessEqual(abs(x), half, "vehicle at %s (+%g m) left or right of the view" % (p, h))
                self.assertLessEqual(abs(y), half, "vehicle at %s (+%g m) above or below the view" % (p, h))
                extent = max(extent, abs(x), abs(y))
        if count > 1:
            self.assertGreater(extent, 0.3 * half, "%d vehicles fill less than a third of the view" % count)
        # The tf display draws each vehicle's axes, not a line from the world origin to each.
        tf = [d for d in config["Visualization Manager"]["Displays"] if d.get("Class") == "rviz/TF"]
        self.assertEqual(len(tf), 1)
        self.assertFalse(tf[0]["Show Arrows"])
        # The ground grid lies under the vehicles and reaches beyond each of them.
        grid = [d for d in config["Visualization Manager"]["Displays"] if d.get("Class") == "rviz/Grid"][0]
        half_size = 0.5 * grid["Plane Cell Count"] * float(grid.get("Cell Size", 1.0))
        for p in positions:
            self.assertLessEqual(abs(p[0] - grid["Offset"]["X"]), half_size)
            self.assertLessEqual(abs(p[1] - grid["Offset"]["Y"]), half_size)

    def test_grids_of_1_to_400(self):
        for count in (1, 2, 4, 9, 16, 50, 100, 400):
            with self.subTest(count=count):
                self.assert_frames({"grid": {"count": count, "spacing": 2.0}}, count)

    def test_grid_with_origin_columns_and_an_override(self):
        params = {"grid": {"count": 12, "spacing": 3.0, "columns": 2, "origin": [-10.0, 5.0, 0.5]},
                  "overrides": {"uav11": {"initial_position": [20.0, -20.0, 0.0]}}}
        self.assert_frames(params, 12)

    def test_named_vehicles(self):
        params = {"vehicles": ["a", "b", "c"], "initial_position": [1.0, 1.0, 0.0],
                  "overrides": {"a": {"initial_position": [-6.0, 0.0, 0.0]}, "c": {"initial_position": [0.0, 8.0, 0.0]}}}
        self.assert_frames(params, 3)

    def test_reads_the_swarm_through_the_master(self):
        rospy.set_param("/framed_swarm", {"grid": {"count": 16, "spacing": 2.0}})
        with tempfile.TemporaryDirectory() as directory:
            output = os.path.join(directory, "view.rviz")
            run = subprocess.run([sys.executable, self.path, "--swarm", "/framed_swarm", "--print", "--output", output],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                                 timeout=60)
        self.assertEqual(run.returncode, 0, run.stdout)
        self.assertIn("16 vehicles, centre (3.00, 3.00, 0.00) m", run.stdout)
        missing = subprocess.run([sys.executable, self.path, "--swarm", "/no_such_swarm", "--print"],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                                 timeout=60)
        self.assertEqual(missing.returncode, 1, missing.stdout)
        self.assertIn("no swarm parameters under /no_such_swarm", missing.stdout)


if __name__ == "__main__":
    rospy.init_node("test_swarm_rviz", anonymous=True)
    rosunit.unitrun(PACKAGE, "swarm_rviz", SwarmRviz)
