#!/usr/bin/env python3
"""Faults over the front ends' interfaces (faults.test, docs/faults.md):
- the single node's schedule (test/ros/config/faults.yaml: rotor/2 efficiency 0.5 from
  0.5 s for 0.5 s) appears on the latched `faults` topic with its time and duration,
  stamped with the first state it acted on, and ends after its duration;
- ~inject_fault refuses an unknown target, a value out of range, NaN and a negative
  duration, each with its reason, changing nothing (topic, counters); it accepts a
  fault, which the topic and /diagnostics (WARN, the fault named) then show;
  ~clear_faults ends it (the topic empty, /diagnostics OK again);
- the swarm: uav1's own schedule (overrides/uav1/faults) on /uav1/faults,
  /uav0/sim/inject_fault and clear_faults, and the swarm's /diagnostics counting the
  vehicles with faults."""
import math
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from quadcopter_sim.msg import FaultState
from quadcopter_sim.srv import InjectFault
from std_srvs.srv import Empty, Trigger

PACKAGE = "quadcopter_sim"
DEADLINE = 30.0  # [s] of wall time for any wait
TIME_STEP = 1e-3  # [s] physics step of the configurations


class Latest:
    """Every message of a topic and the latest /diagnostics status of each name."""

    def __init__(self):
        self.condition = threading.Condition()
        self.faults = {}  # topic -> [FaultState, ...]
        self.status = {}  # status name -> (serial, DiagnosticStatus)
        self.serial = 0
        self.subscribers = [rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diagnostics, queue_size=100)]
        for topic in ("/quadcopter/faults", "/uav0/faults", "/uav1/faults"):
            self.faults[topic] = []
            self.subscribers.append(
                rospy.Subscriber(topic, FaultState, self._on_faults, callback_args=topic, queue_size=100))

    def _on_faults(self, message, topic):
        with self.condition:
            self.faults[topic].append(message)
            self.condition.notify_all()

    def _on_diagnostics(self, message):
        with self.condition:
            self.serial += 1
            for status in message.status:
                self.status[status.name] = (self.serial, status)
            self.condition.notify_all()

    def wait(self, predicate, what):
        deadline = time.monotonic() + DEADLINE
        with self.condition:
            while not rospy.is_shutdown():
                found = predicate()
                if found:
                    return found
                left = deadline - time.monotonic()
                if left <= 0.0:
                    raise AssertionError("timed out waiting for " + what)
                self.condition.wait(min(left, 0.1))
        raise AssertionError("shut down waiting for " + what)

    def fault_message(self, topic, predicate, what):
        return self.wait(lambda: next((m for m in self.faults[topic] if predicate(m)), None), what)

    def fresh_status(self, prefix, predicate, what):
        """The first status named "<prefix>: ..." published after this call for which
        `predicate` holds."""
        with self.condition:
            after = self.serial

        def found():
            for name, (serial, status) in self.status.items():
                if serial > after and name.startswith(prefix + ":") and predicate(status):
                    return status
            return None

        return self.wait(found, what)


def values(status):
    return {v.key: v.value for v in status.values}


def names(message):
    return [(f.target, f.type) for f in message.active]


class Faults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_faults")
        cls.latest = Latest()
        for service in ("/quadcopter/sim/inject_fault", "/quadcopter/sim/clear_faults", "/uav0/sim/inject_fault",
                        "/uav0/sim/clear_faults"):
            rospy.wait_for_service(service, timeout=DEADLINE)
        cls.inject = rospy.ServiceProxy("/quadcopter/sim/inject_fault", InjectFault)
        cls.clear = rospy.ServiceProxy("/quadcopter/sim/clear_faults", Trigger)
        # The node starts paused (faults.yaml), so that the schedule's changes are seen
        # as they happen (a latched topic keeps only the last): on once the start's
        # empty set has arrived.
        cls.latest.fault_message("/quadcopter/faults", lambda m: True, "the faults at the start")
        rospy.wait_for_service("/quadcopter/sim/unpause", timeout=DEADLINE)
        rospy.ServiceProxy("/quadcopter/sim/unpause", Empty)()

    def test_1_schedule_starts_and_ends_at_its_steps(self):
        started = self.latest.fault_message("/quadcopter/faults", lambda m: names(m) == [("rotor/2", "efficiency")],
                                            "the scheduled rotor/2 efficiency fault")
        fault = started.active[0]
        self.assertEqual(list(fault.value), [0.5])
        self.assertAlmostEqual(fault.since, 0.5, delta=1e-9)
        self.assertEqual(fault.duration, 0.5)
        # Stamped with the first state it acted on: the step after the one of `at`.
        self.assertAlmostEqual(started.header.stamp.to_sec(), 0.5 + TIME_STEP, delta=1e-6)
        self.assertEqual(started.header.frame_id, "base_link")
        ended = self.latest.fault_message("/quadcopter/faults",
                                          lambda m: not m.active and m.header.stamp.to_sec() > 0.9,
                                          "the end of the scheduled fault")
        self.assertAlmostEqual(ended.header.stamp.to_sec(), 1.0 + TIME_STEP, delta=1e-6)
        # The first message, at the start, was the empty set.
        first = self.latest.faults["/quadcopter/faults"][0]
        self.assertEqual(first.active, [])
        self.assertLess(first.header.stamp.to_sec(), 0.5)

    def test_2_rejected_requests_change_nothing(self):
        # After the schedule's fault has ended (test 1 waits for it).
        self.latest.fault_message("/quadcopter/faults", lambda m: not m.active and m.header.stamp.to_sec() > 0.9,
                                  "the end of the scheduled fault")
        before = self.latest.fresh_status("quadcopter/sim", lambda s: True, "a status of the node")
        with self.latest.condition:
            messages = len(self.latest.faults["/quadcopter/faults"])
        cases = [
            (("rotor/5", "off", [], 0.0), "unknown fault target \"rotor/5\""),
            (("rotor/2", "efficiency", [1.5], 0.0), "efficiency of rotor/2 must be in [0, 1] (got 1.5)"),
            (("rotor/2", "efficiency", [float("nan")], 0.0), "must be finite"),
            (("rotor/2", "off", [], -1.0), "duration must be finite and >= 0"),
            (("baro", "off", [], 0.0), "baro is not enabled"),
            (("imu", "efficiency", [0.5], 0.0), "efficiency does not apply to imu"),
        ]
        for (target, kind, value, duration), reason in cases:
            with self.subTest(target=target, type=kind, value=value, duration=duration):
                answer = self.inject(target, kind, value, duration)
                self.assertFalse(answer.accepted, answer.message)
                self.assertTrue(answer.message.startswith("rejected: "), answer.message)
                self.assertIn(reason, answer.message)
        after = self.latest.fresh_status("quadcopter/sim", lambda s: True, "a status of the node")
        self.assertEqual(values(after)["injected faults"], values(before)["injected faults"])
        self.assertEqual(values(after)["rejected faults"], values(before)["rejected faults"])
        self.assertEqual(values(after)["active faults"], "none")
        self.assertNotEqual(after.level, DiagnosticStatus.WARN, after.message)
        with self.latest.condition:
            self.assertEqual(len(self.latest.faults["/quadcopter/faults"]), messages)

    def test_3_injected_fault_is_shown_and_cleared(self):
        self.latest.fault_message("/quadcopter/faults", lambda m: not m.active and m.header.stamp.to_sec() > 0.9,
                                  "the end of the scheduled fault")
        answer = self.inject("gnss", "bias", [1.0, 2.0, 3.0], 0.0)
        self.assertTrue(answer.accepted, answer.message)
        self.assertIn("gnss bias [1, 2, 3] from simulated time", answer.message)
        shown = self.latest.fault_message("/quadcopter/faults", lambda m: names(m) == [("gnss", "bias")],
                                          "the injected gnss bias")
        self.assertEqual(list(shown.active[0].value), [1.0, 2.0, 3.0])
        self.assertEqual(shown.active[0].duration, 0.0)
        # The first state it acted on: one step after the one it was applied at.
        self.assertAlmostEqual(shown.header.stamp.to_sec(), shown.active[0].since + TIME_STEP, delta=1e-6)
        status = self.latest.fresh_status("quadcopter/sim", lambda s: s.level == DiagnosticStatus.WARN, "a WARN status")
        self.assertIn("faults active: gnss bias [1, 2, 3] since", status.message)
        self.assertIn("gnss bias", values(status)["active faults"])
        cleared = self.clear()
        self.assertTrue(cleared.success, cleared.message)
        self.assertIn("1 faults cleared at simulated time", cleared.message)
        self.latest.fault_message("/quadcopter/faults",
                                  lambda m: not m.active and m.header.stamp.to_sec() > shown.header.stamp.to_sec(),
                                  "the empty set after clear_faults")
        status = self.latest.fresh_status("quadcopter/sim", lambda s: True, "a status after clear_faults")
        self.assertEqual(values(status)["active faults"], "none")
        self.assertNotEqual(status.level, DiagnosticStatus.WARN, status.message)

    def test_4_swarm_vehicle(self):
        # uav1's own schedule, uav0 none.
        own = self.latest.fault_message("/uav1/faults", lambda m: names(m) == [("rotor/3", "off")],
                                        "uav1's scheduled rotor/3 off")
        self.assertAlmostEqual(own.active[0].since, 0.2, delta=1e-9)
        self.assertEqual(own.header.frame_id, "uav1/base_link")
        first = self.latest.fault_message("/uav0/faults", lambda m: True, "uav0's faults")
        self.assertEqual(first.active, [])
        inject = rospy.ServiceProxy("/uav0/sim/inject_fault", InjectFault)
        refused = inject("rotor/1", "stuck", [1e9], 0.0)
        self.assertFalse(refused.accepted)
        self.assertIn("stuck of rotor/1 must be in [0, max_rotor_speed", refused.message)
        answer = inject("rotor/1", "efficiency", [0.7], 2.0)
        self.assertTrue(answer.accepted, answer.message)
        shown = self.latest.fault_message("/uav0/faults", lambda m: names(m) == [("rotor/1", "efficiency")],
                                          "uav0's injected fault")
        self.assertEqual(shown.active[0].duration, 2.0)
        status = self.latest.fresh_status("swarm", lambda s: s.level == DiagnosticStatus.WARN and
                                          "2 vehicles have faults" in s.message, "the swarm's WARN")
        self.assertIn("uav0: rotor/1 efficiency 0.7 for 2 s since", status.message)
        self.assertIn("uav1: rotor/3 off since 0.2 s", status.message)
        self.assertEqual(values(status)["vehicles with faults"], "2")
        cleared = rospy.ServiceProxy("/uav0/sim/clear_faults", Trigger)()
        self.assertTrue(cleared.success, cleared.message)
        self.latest.fault_message("/uav0/faults", lambda m: not m.active and m.header.stamp > shown.header.stamp,
                                  "uav0's empty set after clear_faults")
        # uav1 keeps its fault.
        with self.latest.condition:
            self.assertEqual(names(self.latest.faults["/uav1/faults"][-1]), [("rotor/3", "off")])

    def test_5_paused_node_shows_a_change_at_once(self):
        # After test 3's clear: the node paused, a fault injected and cleared; the
        # latched topic shows each change while the node stays paused (the simulated
        # time in both answers is the same).
        self.latest.fault_message("/quadcopter/faults", lambda m: not m.active and m.header.stamp.to_sec() > 0.9,
                                  "the end of the scheduled fault")
        rospy.ServiceProxy("/quadcopter/sim/pause", Empty)()
        try:
            answer = self.inject("gnss", "bias", [4.0, 5.0, 6.0], 0.0)
            self.assertTrue(answer.accepted, answer.message)
            shown = self.latest.fault_message(
                "/quadcopter/faults", lambda m: names(m) == [("gnss", "bias")] and m.active[0].value[0] == 4.0,
                "the fault injected while paused")
            # Stamped as while running: the first state it will act on.
            self.assertAlmostEqual(shown.header.stamp.to_sec(), shown.active[0].since + TIME_STEP, delta=1e-6)
            cleared = self.clear()
            self.assertTrue(cleared.success, cleared.message)
            self.latest.fault_message("/quadcopter/faults",
                                      lambda m: not m.active and m.header.stamp >= shown.header.stamp,
                                      "the empty set after clear_faults while paused")
            injected_at = answer.message.split("from simulated time ")[1]
            cleared_at = cleared.message.split("at simulated time ")[1]
            self.assertEqual(injected_at, cleared_at, "the node stayed paused")
        finally:
            rospy.ServiceProxy("/quadcopter/sim/unpause", Empty)()


if __name__ == "__main__":
    rostest.rosrun(PACKAGE, "faults", Faults)
