#!/usr/bin/env python3
"""A bad parameter stops the node at start, with a message naming each bad key; an
absent one takes its default (test_defaults.py flies those).

Runs the node as a subprocess (under the rostest master) once per bad
configuration and checks its exit status and its output.
"""
import os
import subprocess
import sys
import tempfile
import unittest

import roslib.packages
import rospkg
import rosparam
import rosunit

PACKAGE = "quadcopter_sim"
DEADLINE = 30.0  # [s] for the node to give up


def node_binary():
    found = roslib.packages.find_node(PACKAGE, "quadcopter_sim_node")
    if not found:
        raise RuntimeError("quadcopter_sim_node is not built")
    return found[0]


def run_node(namespace, overrides, with_defaults=True):
    """Loads config/default.yaml (unless not `with_defaults`) and then `overrides`
    (YAML text) into /<namespace>/sim and runs the node there. Returns (exit status,
    output)."""
    default = os.path.join(rospkg.RosPack().get_path(PACKAGE), "config", "default.yaml")
    target = "/%s/sim" % namespace
    if with_defaults:
        for params, _ in rosparam.load_file(default, default_namespace=target):
            rosparam.upload_params(target, params)
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(overrides)
        path = f.name
    try:
        for params, _ in rosparam.load_file(path, default_namespace=target):
            rosparam.upload_params(target, params)
    finally:
        os.unlink(path)
    result = subprocess.run([node_binary(), "__ns:=/" + namespace, "__name:=sim"], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, timeout=DEADLINE, universal_newlines=True)
    return result.returncode, result.stdout


# (YAML on top of config/default.yaml, the one key that must be named.)
SINGLE_BAD_VALUES = [
    # A string, a map, a list or a boolean where a number is expected.
    ("mass: heavy\n", "mass"),
    ("gravity: {z: 9.81}\n", "gravity"),
    ("physics_rate: [1000]\n", "physics_rate"),
    ("arm_length: true\n", "arm_length"),
    ("inertia: {xx: '4.856e-3', yy: 4.856e-3, zz: 8.801e-3}\n", "inertia/xx"),
    # A map or a number where a string or a boolean is expected.
    ("model: {name: newton_euler}\n", "model"),
    ("world_frame: 3\n", "world_frame"),
    ("ground: {enabled: 'yes', height: 0.0}\n", "ground/enabled"),
    # Lists of the wrong length, or with a bad element, or a scalar instead.
    ("initial_position: [1.0, 2.0]\n", "initial_position"),
    ("initial_rpy: [0.0, 0.0, 0.0, 0.0]\n", "initial_rpy"),
    ("initial_rotor_speeds: [1.0, 2.0, 3.0, 4.0, 5.0]\n", "initial_rotor_speeds"),
    ("initial_position: 1.0\n", "initial_position"),
    ("initial_position: [0.0, 0.0, .nan]\n", "initial_position"),
    ("initial_rpy: [0.0, north, 0.0]\n", "initial_rpy"),
    # Negative or zero.
    ("mass: -1.0\n", "mass"),
    ("arm_length: 0\n", "arm_length"),
    ("thrust_coefficient: 0.0\n", "thrust_coefficient"),
    ("linear_drag: {x: -0.25, y: 0.25, z: 0.25}\n", "linear_drag/x"),
    ("physics_rate: 0\n", "physics_rate"),
    ("odom_rate: -100.0\n", "odom_rate"),
    ("command_timeout: -1.0\n", "command_timeout"),
    ("max_rotor_speed: 0.0\n", "max_rotor_speed"),
    # NaN and infinity in YAML.
    ("mass: .nan\n", "mass"),
    ("gravity: .inf\n", "gravity"),
    ("imu_rate: .nan\n", "imu_rate"),
    ("ground: {enabled: true, height: -.inf}\n", "ground/height"),
    # Whole numbers and plausibility limits.
    ("seed: 1.5\n", "seed"),
    ("output_queue_size: 0\n", "output_queue_size"),
    ("limits: {max_wind: -1.0}\n", "limits/max_wind"),
    ("wind: [300.0, 0.0, 0.0]\n", "wind"),
    # Unknown names.
    ("model: lagrange\n", "model"),
    ("integrator: rk45\n", "integrator"),
    # Output rates above the physics rate.
    ("odom_rate: 2000.0\n", "odom_rate"),
    ("imu_rate: 5000.0\n", "imu_rate"),
    ("tf_rate: 1001.0\n", "tf_rate"),
    ("clock_rate: 1e6\n", "clock_rate"),
    # Frames equal, empty or malformed.
    ("base_frame: world\n", "base_frame"),
    ("world_frame: base_link\n", "base_frame"),
    ("world_frame: ''\n", "world_frame"),
    ("base_frame: ''\n", "base_frame"),
    ("world_frame: /world\n", "world_frame"),
    # The sensor suite's keys, by the same rules.
    ("baro: {enabled: true, delay: 0.0005}\n", "baro/delay"),
    ("baro: {noise: -1.0}\n", "baro/noise"),
    ("baro: {rate: 2000.0}\n", "baro/rate"),
    ("noise_enabled: maybe\n", "noise_enabled"),
    ("geodetic_origin: [91.0, 8.5, 488.0]\n", "geodetic_origin"),
    ("gnss: {horizontal_noise: -0.5}\n", "gnss/horizontal_noise"),
    ("gnss: {enabled: true, delay: 0.1205}\n", "gnss/delay"),
    ("range: {min_range: 50.0, max_range: 40.0}\n", "range/min_range"),
    ("mag: {soft_iron: [1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0]}\n", "mag/soft_iron"),
    ("imu: {position: [0.1, 0.0, 0.0]}\n", "imu/frame"),
    # The fault schedule: each entry's field named (an unknown target, a value out of
    # range or NaN, a negative duration or time, a stream that is off, not a list).
    ("faults: [{at: 1.0, target: rotor/5, type: 'off'}]\n", "faults[0]/target"),
    ("faults: [{at: 1.0, target: rotor/1, type: 'off'}, {at: 2.0, target: rotor/2, type: efficiency, value: 1.5}]\n",
     "faults[1]/value"),
    ("faults: [{at: 1.0, target: rotor/2, type: efficiency, value: .nan}]\n", "faults[0]/value"),
    ("faults: [{at: 1.0, target: rotor/2, type: 'off', duration: -1.0}]\n", "faults[0]/duration"),
    ("faults: [{at: -1.0, target: rotor/2, type: 'off'}]\n", "faults[0]/at"),
    ("faults: [{at: 1.0, target: imu, type: efficiency, value: 0.5}]\n", "faults[0]/type"),
    ("faults: [{at: 1.0, target: gnss, type: 'off'}]\n", "faults[0]/target"),
    ("faults: [{at: 1.0, target: rotor/1, type: 'off', when: 2.0}]\n", "faults[0]/when"),
    ("faults: {at: 1.0}\n", "faults"),
]


class BadParameters(unittest.TestCase):
    def expect_rejected(self, namespace, overrides, keys):
        status, output = run_node(namespace, overrides)
        self.assertNotEqual(status, 0, output)
        for key in keys:
            self.assertIn("/%s/sim/%s:" % (namespace, key), output)
        self.assertNotIn("Segmentation", output)

    def test_wrong_types_and_values_are_all_named(self):
        self.expect_rejected(
            "bad1",
            "mass: heavy\n"
            "inertia: {xx: -1.0}\n"
            "initial_position: [1.0, 2.0]\n"
            "imu_rate: 5000.0\n"
            "base_frame: world\n"
            "model: lagrange\n",
            ["mass", "inertia/xx", "initial_position", "imu_rate", "base_frame", "model"])

    def test_a_map_where_a_number_belongs(self):
        self.expect_rejected("bad2", "gravity: {z: 9.81}\nground: {height: high}\n", ["gravity", "ground/height"])

    def test_nan_and_non_positive_values(self):
        self.expect_rejected("bad3", "mass: .nan\nphysics_rate: 0\nintegrator: rk45\n",
                             ["mass", "physics_rate", "integrator"])

    def test_each_bad_value_alone_gives_one_error_naming_its_key(self):
        # One bad key on top of the valid defaults: exactly one problem, naming that
        # key with its resolved name, a non-zero exit, no crash and no silent default.
        for i, (overrides, key) in enumerate(SINGLE_BAD_VALUES):
            with self.subTest(overrides=overrides):
                namespace = "one%d" % i
                status, output = run_node(namespace, overrides)
                self.assertNotEqual(status, 0, output)
                self.assertIn("/%s/sim/%s:" % (namespace, key), output)
                self.assertEqual(output.count("invalid parameters (1)"), 1, output)
                self.assertEqual(output.count("/%s/sim/" % namespace), 1, output)  # no second complaint
                for crash in ("Segmentation", "terminate called", "Aborted", "exception"):
                    self.assertNotIn(crash, output)

    def test_each_bad_value_alone_without_the_defaults_file(self):
        # The same bad keys with nothing else set (every other key at its default):
        # still exactly the one key named; an absent key is never a problem.
        for i, (overrides, key) in enumerate(SINGLE_BAD_VALUES):
            with self.subTest(overrides=overrides):
                namespace = "alone%d" % i
                status, output = run_node(namespace, overrides, with_defaults=False)
                self.assertNotEqual(status, 0, output)
                self.assertIn("/%s/sim/%s:" % (namespace, key), output)
                self.assertEqual(output.count("invalid parameters (1)"), 1, output)
                self.assertNotIn("missing", output)

    def test_bad_values_among_few_keys_are_all_named(self):
        # A user's own file with a few keys, some bad: every bad one named, nothing
        # said about the absent ones.
        status, output = run_node("few", "mass: -0.5\nimu_rate: fast\nodom_rate: 50.0\n", with_defaults=False)
        self.assertNotEqual(status, 0, output)
        self.assertIn("invalid parameters (2)", output)
        self.assertIn("/few/sim/mass:", output)
        self.assertIn("/few/sim/imu_rate:", output)
        self.assertNotIn("/few/sim/odom_rate:", output)

    def test_good_configuration_runs(self):
        # The same mechanism with a valid file: the node keeps running (control case).
        default = os.path.join(rospkg.RosPack().get_path(PACKAGE), "config", "default.yaml")
        subprocess.check_call(["rosparam", "load", default, "/good/sim"])
        process = subprocess.Popen([node_binary(), "__ns:=/good", "__name:=sim"], stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT)
        try:
            with self.assertRaises(subprocess.TimeoutExpired):
                process.wait(timeout=3.0)
        finally:
            process.terminate()
            process.wait(timeout=DEADLINE)


if __name__ == "__main__":
    rosunit.unitrun(PACKAGE, "bad_parameters", BadParameters, sys.argv)
