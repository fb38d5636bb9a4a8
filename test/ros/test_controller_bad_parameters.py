#!/usr/bin/env python3
"""Bad controller parameters stop quadcopter_sim_controller at start, with one error
that names each bad key by its resolved name, and a non-zero exit status; absent ones
take their defaults (the gains of config/controller.yaml, the vehicle of Table 1)."""
import os
import subprocess
import sys
import tempfile
import unittest

import roslib.packages
import rospkg
import rosunit

PACKAGE = "quadcopter_sim"
DEADLINE = 30.0  # [s] for the node to give up


def share(*parts):
    return os.path.join(rospkg.RosPack().get_path(PACKAGE), *parts)


def controller_binary():
    found = roslib.packages.find_node(PACKAGE, "quadcopter_sim_controller")
    if not found:
        raise RuntimeError("quadcopter_sim_controller is not built")
    return found[0]


def load(target, path=None, text=None):
    if text is not None:
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
            f.write(text)
            path = f.name
    try:
        subprocess.check_call(["rosparam", "load", path, target])
    finally:
        if text is not None:
            os.unlink(path)


def run(namespace, timeout=DEADLINE):
    return subprocess.run([controller_binary(), "__ns:=/" + namespace, "__name:=controller"], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, timeout=timeout, universal_newlines=True)


class ControllerBadParameters(unittest.TestCase):
    def setup_vehicle(self, namespace, controller_overrides=None, vehicle_overrides=None):
        load("/%s/sim" % namespace, share("config", "default.yaml"))
        load("/%s/controller" % namespace, share("config", "controller.yaml"))
        if controller_overrides:
            load("/%s/controller" % namespace, text=controller_overrides)
        if vehicle_overrides:
            load("/%s/sim" % namespace, text=vehicle_overrides)

    def expect_rejected(self, namespace, keys):
        result = run(namespace)
        self.assertNotEqual(result.returncode, 0, result.stdout)
        self.assertEqual(result.stdout.count("invalid parameters"), 1, result.stdout)
        for key in keys:
            self.assertIn(key + ":", result.stdout)
        self.assertNotIn("Segmentation", result.stdout)

    def test_bad_gains_and_vehicle_values_are_all_named(self):
        self.setup_vehicle("c1", "position: {kp_xy: fast, kd_z: -1.0}\nlimits: {max_tilt: 3.0}\n",
                           "mass: 0.0\nmax_rotor_speed: .nan\n")
        self.expect_rejected("c1", ["/c1/controller/position/kp_xy", "/c1/controller/position/kd_z",
                                    "/c1/controller/limits/max_tilt", "/c1/sim/mass", "/c1/sim/max_rotor_speed"])

    def expect_running(self, namespace):
        """The controller keeps running; returns what it logged in its first seconds."""
        # Line-buffered: rosconsole's stdout to a pipe would otherwise hold the INFO lines back.
        process = subprocess.Popen([controller_binary(), "__ns:=/" + namespace, "__name:=controller"],
                                   env=dict(os.environ, ROSCONSOLE_STDOUT_LINE_BUFFERED="1"), stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, universal_newlines=True)
        try:
            with self.assertRaises(subprocess.TimeoutExpired):
                process.wait(timeout=3.0)
        finally:
            process.terminate()
            output, _ = process.communicate(timeout=DEADLINE)
        return output

    def test_missing_vehicle_namespace_is_table_1(self):
        # The gains but no vehicle: the controller assumes Table 1 and says so.
        load("/c2/controller", share("config", "controller.yaml"))
        output = self.expect_running("c2")
        self.assertIn("no vehicle parameters under /c2/sim", output)
        self.assertIn("620.6 rad/s", output)

    def test_only_some_keys_bad(self):
        # Two keys set, one bad: only that one named.
        load("/c5/controller", text="position: {kp_xy: -4.0, kd_xy: 4.0}\n")
        self.expect_rejected("c5", ["/c5/controller/position/kp_xy"])

    def test_private_vehicle_parameters(self):
        # vehicle_parameters: ~vehicle reads the vehicle from the controller's namespace.
        load("/c3/controller", share("config", "controller.yaml"))
        load("/c3/controller/vehicle", share("config", "default.yaml"))
        load("/c3/controller", text="vehicle_parameters: ~vehicle\n")
        with self.assertRaises(subprocess.TimeoutExpired):
            run("c3", timeout=3.0)  # valid: it keeps running

    def test_nothing_set(self):
        # No parameter at all: default gains, Table 1, and one line saying so.
        output = self.expect_running("c4")
        self.assertRegex(output, r"parameters: every key \(\d+\) took its default; vehicle from /c4/sim: every key")
        self.assertIn("620.6 rad/s", output)


if __name__ == "__main__":
    rosunit.unitrun(PACKAGE, "controller_bad_parameters", ControllerBadParameters, sys.argv)
