#!/usr/bin/env python3
"""The swarm node (quadcopter_sim_swarm) under rostest. One script, one scenario per
launch file (the `scenario` private parameter):

- lockstep: 20 vehicles in lockstep, each given its own random rotor commands; a
  single quadcopter_sim_node in lockstep is given each vehicle's commands in turn (reset
  between vehicles: the dynamics do not depend on the time) and every odometry and IMU
  message of every vehicle equals the single node's, bit for bit.
- real_time: a small swarm in real time flies to setpoints with its in-process
  controllers; one /tf message carries every vehicle; frames are <name>/base_link.
- crash, push: two vehicles fly into each other; the contact is counted (~contacts, and
  /diagnostics); crash: both fall to the ground; push: both stay in the air, apart.
  crash also asks /uav1/sim/set_state: the reply is the single node's ("state set at
  simulated time ... s", or the reason it was refused).
- fleet: two swarm processes under one master, each owning half of one fleet; one tf
  tree with every vehicle, and each process flies its own.
- bad_parameters: bad per-vehicle values stop the node, naming the vehicle and the key.
- levels: in real time, one vehicle flies by cmd_vel and another by attitude_target
  (their in-process controllers, the controller node's topics); a wind on a third one
  moves only that one; a hostile wind is rejected and counted; finite but absurd
  values (a setpoint 1e300 m away, 1e300 m/s, 1e300 rad/s) are rejected and counted
  under their level and change no target; a level without input falls back to
  holding; controller/disarm stops a vehicle's rotors.
- pause: in real time, /uav1/sim/pause stops uav1 alone: it publishes nothing (odom,
  imu, rotor_speeds, its /tf transform) while the others fly on and /diagnostics names
  it; after /uav1/sim/unpause it goes on from where it stopped (stamps of the swarm's
  clock) and reaches its setpoint.
- pause_lockstep: two identical swarms in lockstep, every vehicle flown by rotor
  commands; b1 is paused for PAUSED_PERIODS periods (its command for the period it
  resumes in sent just before the pause), a1 not: a0 and b0 pace the periods on while b1
  is paused and publishes nothing; given the same commands per period of its own time,
  b1 goes on exactly as a1 (bit for bit, its stamps later by the pause), a0 as b0.
- mixed_lockstep: two identical swarms in lockstep, each with one vehicle commanded from
  outside (it paces the periods) and one flown by its in-process controller: the periods
  advance, the controlled vehicle flies, and the two swarms agree bit for bit.
"""
import math
import os
import random
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rosunit
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, TwistStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from std_msgs.msg import UInt64
from std_srvs.srv import Empty, Trigger
from tf2_msgs.msg import TFMessage

from flight_util import Vehicle, absurd_messages, distance, wait_until

PACKAGE = "quadcopter_sim"
STARTUP_TIMEOUT = 60.0  # [s] of wall time for nodes to come up
PERIOD = 0.01  # lockstep_period of the launch files [s] (10 physics steps of 1 ms)
PERIODS = 30  # lockstep periods flown by each vehicle
SEED = 20261216
ARRIVAL_TOLERANCE = 0.05  # [m] after the flight below
FLIGHT = 6.0  # [s] of simulated time to arrive
COMMAND_RATE = 20.0  # [Hz] of the command-level messages (cmd_vel, attitude_target, wind)
FORWARD_SPEED = 0.5  # [m/s] of the cmd_vel flight
SPEED_TOLERANCE = 0.1  # [m/s] of the mean forward speed over the last second of it
ROLL = 0.1  # [rad] of the attitude_target flight
ROLL_TOLERANCE = 0.02  # [rad] of the mean roll over the last second of it
LEVEL_FLIGHT = 2.5  # [s] of simulated time flown by each level
WIND = 5.0  # [m/s] along x on one vehicle: about 0.7 m off its setpoint (drag 0.25 kg/s)
WIND_OFFSET = 0.3  # [m]: it moved at least this far downwind
HOLD_SPEED = 0.05  # [m/s]: stopped after the fallback to holding
PAUSE = 2.0  # [s] of simulated time that uav1 is paused for while the others fly
RESUME_TOLERANCE = 0.05  # [m]: climbing at < 2 m/s, the odometry before and after within 20 ms of its time
MIXED_PERIODS = 150
PAUSE_PERIODS = 80  # lockstep periods of the pause_lockstep scenario
PAUSE_AT = 30  # b1 paused before this period runs
PAUSED_PERIODS = 20  # for this many periods  # lockstep periods of the mixed swarms (1.5 s: the take-off is under way)


def rotor_speeds_message(speeds):
    from quadcopter_sim.msg import RotorSpeeds

    message = RotorSpeeds()
    message.angular_velocities = list(speeds)
    return message


class Recorder:
    """Every message of one topic, kept in arrival order."""

    def __init__(self, topic, kind):
        self.lock = threading.Lock()
        self.messages = []
        self.subscriber = rospy.Subscriber(topic, kind, self._on, queue_size=10000, tcp_nodelay=True)

    def _on(self, message):
        with self.lock:
            self.messages.append(message)

    def all(self):
        with self.lock:
            return list(self.messages)

    def stamped(self, stamp):
        """The last message stamped `stamp` (a rospy.Time, to the microsecond), or None."""
        with self.lock:
            for message in reversed(self.messages):
                if abs((message.header.stamp - stamp).to_nsec()) < 1000:
                    return message
        return None


class Diagnostics:
    """Every swarm node's latest status on /diagnostics, from one subscriber kept for the
    whole test. Not a fresh wait_for_message per look: with two swarm processes
    publishing at the same period, the one that publishes a few ms after the other
    falls into the gap while a new subscriber connects, every period, and is never
    seen."""

    def __init__(self):
        self.condition = threading.Condition()
        self.latest = {}  # status name -> (count of messages so far, the latest status)
        self.count = 0
        self.subscriber = rospy.Subscriber("/diagnostics", DiagnosticArray, self._on, queue_size=100)

    def _on(self, message):
        with self.condition:
            self.count += 1
            for status in message.status:
                self.latest[status.name] = (self.count, status)
            self.condition.notify_all()

    def next_status(self, node, timeout):
        """The first status published after this call (of the node `node`, a status
        named "<node>: ...", when given), or None after `timeout` s of wall time."""

        def fresh(after):
            found = [(n, s) for name, (n, s) in self.latest.items()
                     if n > after and (node is None or name.startswith(node + ":"))]
            return max(found, key=lambda f: f[0])[1] if found else None

        deadline = time.monotonic() + timeout
        with self.condition:
            after = self.count
            while fresh(after) is None and not rospy.is_shutdown():
                left = deadline - time.monotonic()
                if left <= 0.0:
                    return None
                self.condition.wait(min(left, 0.1))
            return fresh(after)


_diagnostics = None


def diagnostics():
    """The test's one Diagnostics (made at the first use)."""
    global _diagnostics
    if _diagnostics is None:
        _diagnostics = Diagnostics()
    return _diagnostics


def odom_numbers(m):
    p, q, v, w = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist.linear, m.twist.twist.angular
    return (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z)


def imu_numbers(m):
    a, w, q = m.linear_acceleration, m.angular_velocity, m.orientation
    return (a.x, a.y, a.z, w.x, w.y, w.z, q.x, q.y, q.z, q.w)


def commands_for(vehicle):
    """PERIODS rotor commands of one vehicle: near hover, each rotor on its own."""
    rng = random.Random(SEED + vehicle)
    return [[rng.uniform(640.0, 680.0) for _ in range(4)] for _ in range(PERIODS)]


def fly_above_start(vehicles, altitude):
    """Sends every vehicle to `altitude` above its start; returns their targets by name."""
    targets = {}
    for n, v in vehicles.items():
        start = v.latest().pose.pose.position
        targets[n] = (start.x, start.y, altitude)
        v.fly_to(*targets[n])
    return targets


class SwarmTest(unittest.TestCase):
    def scenario(self):
        return rospy.get_param("~scenario")

    # -- lockstep: each vehicle bit-identical to a single node ---------------------------
    def test_lockstep(self):
        if self.scenario() != "lockstep":
            self.skipTest("scenario lockstep only")
        from quadcopter_sim.msg import RotorSpeeds

        count = rospy.get_param("~count")
        steps_per_period = int(round(PERIOD / 0.001))
        swarm_odom = [Recorder("/v%d/odom" % i, Odometry) for i in range(count)]
        swarm_imu = [Recorder("/v%d/imu" % i, Imu) for i in range(count)]
        single_odom = Recorder("/single/odom", Odometry)
        single_imu = Recorder("/single/imu", Imu)
        for r in swarm_odom + [single_odom]:
            self.assertTrue(wait_until(lambda: r.all(), STARTUP_TIMEOUT), "no initial odometry")
        commands = [commands_for(i) for i in range(count)]

        # The swarm: every vehicle's command of period k, then the next period.
        publishers = [rospy.Publisher("/v%d/command/rotor_speeds" % i, RotorSpeeds, queue_size=100)
                      for i in range(count)]
        self.assertTrue(wait_until(lambda: all(p.get_num_connections() > 0 for p in publishers), STARTUP_TIMEOUT))
        for k in range(PERIODS):
            for i in range(count):
                publishers[i].publish(rotor_speeds_message(commands[i][k]))
            stamp = rospy.Time(0, (k + 1) * steps_per_period * 1000000)
            # Both topics to the end of the period: each arrives in order, but one topic
            # may be behind the other.
            self.assertTrue(wait_until(lambda: all(r.stamped(stamp) is not None for r in swarm_odom + swarm_imu),
                                       20.0), "the swarm did not advance period %d" % k)

        # The single node: each vehicle's commands in turn, after a reset (simulated time
        # runs on; the dynamics do not depend on it).
        reset = rospy.ServiceProxy("/single/sim/reset", Empty)
        reset.wait_for_service(STARTUP_TIMEOUT)
        single = rospy.Publisher("/single/command/rotor_speeds", RotorSpeeds, queue_size=100)
        self.assertTrue(wait_until(lambda: single.get_num_connections() > 0, STARTUP_TIMEOUT))
        compared_odom = compared_imu = 0
        for i in range(count):
            reset()
            offset = i * PERIODS * steps_per_period  # [steps] of the single node's time at the reset
            for k in range(PERIODS):
                single.publish(rotor_speeds_message(commands[i][k]))
                stamp = rospy.Time(0, (offset + (k + 1) * steps_per_period) * 1000000)
                self.assertTrue(wait_until(lambda: single_odom.stamped(stamp) is not None and
                                           single_imu.stamped(stamp) is not None, 20.0),
                                "the single node did not advance")
            by_step = lambda recorder, shift: {int(round(m.header.stamp.to_nsec() / 1e6)) - shift: m
                                               for m in recorder.all()}
            single_o, single_i = by_step(single_odom, offset), by_step(single_imu, offset)
            swarm_o, swarm_i = by_step(swarm_odom[i], 0), by_step(swarm_imu[i], 0)
            for step in range(1, PERIODS * steps_per_period + 1):
                if step in swarm_o or step in single_o:
                    self.assertIn(step, swarm_o, "v%d: no odometry at step %d" % (i, step))
                    self.assertIn(step, single_o, "single node: no odometry at step %d" % step)
                    self.assertEqual(odom_numbers(swarm_o[step]), odom_numbers(single_o[step]),
                                     "v%d odometry at step %d" % (i, step))
                    compared_odom += 1
                if step in swarm_i or step in single_i:
                    self.assertIn(step, swarm_i, "v%d: no imu at step %d" % (i, step))
                    self.assertIn(step, single_i, "single node: no imu at step %d" % step)
                    self.assertEqual(imu_numbers(swarm_i[step]), imu_numbers(single_i[step]),
                                     "v%d imu at step %d" % (i, step))
                    compared_imu += 1
        # Odometry at 100 Hz and imu at 200 Hz: every period has one and two.
        self.assertEqual(compared_odom, count * PERIODS)
        self.assertEqual(compared_imu, 2 * count * PERIODS)
        # The commands flew them, differently: the comparison is not of vehicles at rest.
        for i in range(count):
            self.assertGreater(swarm_odom[i].all()[-1].pose.pose.position.z, 0.001, "v%d did not climb" % i)
        self.assertNotEqual(odom_numbers(swarm_odom[0].all()[-1]), odom_numbers(swarm_odom[1].all()[-1]))

    # -- real time ---------------------------------------------------------------------
    def test_real_time(self):
        if self.scenario() != "real_time":
            self.skipTest("scenario real_time only")
        names = ["uav%d" % i for i in range(rospy.get_param("~count"))]
        tf_messages = Recorder("/tf", TFMessage)
        vehicles = self.vehicles_up(names)
        # Standing on the ground until the first setpoint.
        time.sleep(0.5)
        for n, v in vehicles.items():
            self.assertEqual(v.latest().pose.pose.position.z, 0.0, n)
        targets = {}
        for i, n in enumerate(names):
            start = vehicles[n].latest().pose.pose.position
            targets[n] = (start.x + 0.5, start.y - 0.5, 1.0 + 0.25 * i)
            vehicles[n].fly_to(*targets[n])
        self.assertTrue(vehicles[names[-1]].wait_simulated(FLIGHT, 60.0))
        for n, v in vehicles.items():
            self.assertLess(distance(v.latest(), targets[n]), ARRIVAL_TOLERANCE, n)
            self.assertEqual(v.latest().child_frame_id, n + "/base_link")
        # One /tf message per tf period carries every vehicle.
        full = [m for m in tf_messages.all() if len(m.transforms) == len(names)]
        self.assertGreater(len(full), 100)
        self.assertEqual(len(full), len(tf_messages.all()), "a /tf message without every vehicle")
        self.assertEqual(sorted(t.child_frame_id for t in full[-1].transforms), sorted(n + "/base_link" for n in names))

    # -- one vehicle paused ------------------------------------------------------------
    def test_pause(self):
        if self.scenario() != "pause":
            self.skipTest("scenario pause only")
        from quadcopter_sim.msg import RotorSpeeds

        imu = Recorder("/uav1/imu", Imu)
        rotor_speeds = Recorder("/uav1/rotor_speeds", RotorSpeeds)
        tf_messages = Recorder("/tf", TFMessage)
        vehicles = self.vehicles_up(["uav0", "uav1", "uav2"])
        targets = fly_above_start(vehicles, 1.0)
        self.assertTrue(vehicles["uav1"].wait_simulated(0.5, 60.0))  # climbing
        rospy.wait_for_service("/uav1/sim/pause", STARTUP_TIMEOUT)
        rospy.ServiceProxy("/uav1/sim/pause", Empty)()
        time.sleep(0.2)  # messages under way arrive
        held = vehicles["uav1"].latest()
        counts = (len(vehicles["uav1"].history()), len(imu.all()), len(rotor_speeds.all()))
        self.assertGreater(held.twist.twist.linear.z, 0.05, "uav1 was not climbing when paused")
        tf_from = len(tf_messages.all())
        # The others fly on: 2 s of simulated time.
        self.assertTrue(vehicles["uav0"].wait_simulated(PAUSE, 60.0))
        self.assertEqual((len(vehicles["uav1"].history()), len(imu.all()), len(rotor_speeds.all())), counts,
                         "uav1 published while paused")
        later_tf = tf_messages.all()[tf_from:]
        self.assertGreater(len(later_tf), 50)
        for m in later_tf:
            frames = sorted(t.child_frame_id for t in m.transforms)
            self.assertEqual(frames, ["uav0/base_link", "uav2/base_link"], "a /tf message with uav1 while paused")
        self.assertTrue(wait_until(lambda: self.diagnostics_value("paused vehicles") == "1", 20.0))
        self.assertEqual(self.diagnostics_value("paused vehicle names"), "uav1")
        self.assertEqual(self.diagnostics_value("paused"), "False")

        rospy.ServiceProxy("/uav1/sim/unpause", Empty)()
        self.assertTrue(wait_until(lambda: len(vehicles["uav1"].history()) > counts[0], 20.0),
                        "uav1 did not go on after unpause")
        resumed = vehicles["uav1"].history()[counts[0]]
        # From where it stopped (one output period of its own time later), on the swarm's clock.
        self.assertLess(distance(resumed, (held.pose.pose.position.x, held.pose.pose.position.y,
                                           held.pose.pose.position.z)), RESUME_TOLERANCE)
        self.assertGreater((resumed.header.stamp - held.header.stamp).to_sec(), PAUSE)
        self.assertTrue(wait_until(lambda: len(imu.all()) > counts[1] and len(rotor_speeds.all()) > counts[2], 20.0))
        self.assertTrue(vehicles["uav1"].wait_simulated(FLIGHT, 90.0))
        for n, v in vehicles.items():
            self.assertLess(distance(v.latest(), targets[n]), ARRIVAL_TOLERANCE, n)
        self.assertTrue(wait_until(lambda: self.diagnostics_value("paused vehicles") == "0", 20.0))

    # -- contacts ----------------------------------------------------------------------
    def fly_into_each_other(self):
        contacts = Recorder("/swarm/contacts", UInt64)
        a, b = Vehicle("/uav0"), Vehicle("/uav1")
        for v in (a, b):
            self.assertTrue(v.wait_ready(STARTUP_TIMEOUT))
        # uav0 from (0, 0) and uav1 from (2, 0) to the same point (1, 0, 1).
        a.fly_to(1.0, 0.0, 1.0)
        b.fly_to(1.0, 0.0, 1.0)
        self.assertTrue(wait_until(lambda: contacts.all() and contacts.all()[-1].data >= 1, 60.0),
                        "no contact counted")
        self.assertTrue(b.wait_simulated(3.0, 60.0))
        return a, b, contacts

    def vehicles_up(self, names):
        """A Vehicle for each name, once every one has come up."""
        vehicles = {n: Vehicle("/" + n) for n in names}
        for n, v in vehicles.items():
            self.assertTrue(v.wait_ready(STARTUP_TIMEOUT), "%s did not come up" % n)
        return vehicles

    def diagnostics_values(self, keys):
        """The values of `keys` in one /diagnostics message (the next), by key."""
        status = diagnostics().next_status(None, 10.0)
        self.assertIsNotNone(status, "no /diagnostics for 10 s")
        return {kv.key: kv.value for kv in status.values if kv.key in keys}

    def diagnostics_value(self, key, node=None):
        """`key` of the next /diagnostics message (of the swarm node `node`, e.g.
        "swarm_a", when given), or None."""
        status = diagnostics().next_status(node, 10.0)
        self.assertIsNotNone(status, "no /diagnostics%s for 10 s" % ("" if node is None else " of " + node))
        for kv in status.values:
            if kv.key == key:
                return kv.value
        return None

    def test_crash(self):
        if self.scenario() != "crash":
            self.skipTest("scenario crash only")
        a, b, _ = self.fly_into_each_other()
        for v in (a, b):
            self.assertLess(v.latest().pose.pose.position.z, 1e-6, "a crashed vehicle is not on the ground")
        self.assertTrue(wait_until(lambda: self.diagnostics_value("crashed vehicles") == "2", 10.0))
        # A reset brings the vehicle back and it flies again.
        rospy.ServiceProxy("/uav0/sim/reset", Empty)()
        a.fly_to(0.0, -1.0, 1.0)
        self.assertTrue(a.wait_simulated(FLIGHT, 60.0))
        self.assertLess(distance(a.latest(), (0.0, -1.0, 1.0)), ARRIVAL_TOLERANCE)

    def test_set_state_replies_as_the_single_node(self):
        if self.scenario() != "crash":
            self.skipTest("scenario crash only")
        from quadcopter_sim.srv import SetState, SetStateRequest

        rospy.wait_for_service("/uav1/sim/set_state", STARTUP_TIMEOUT)
        set_state = rospy.ServiceProxy("/uav1/sim/set_state", SetState)
        request = SetStateRequest()
        request.pose.position.z = 2.0
        request.pose.orientation.w = 1.0
        answer = set_state(request)
        self.assertTrue(answer.success, answer.message)
        self.assertRegex(answer.message, r"^state set at simulated time [0-9]+\.[0-9]{6} s$")
        request.pose.orientation.w = 0.0  # not a unit quaternion
        answer = set_state(request)
        self.assertFalse(answer.success)
        self.assertIn("unit norm", answer.message)

    def test_push(self):
        if self.scenario() != "push":
            self.skipTest("scenario push only")
        a, b, contacts = self.fly_into_each_other()
        self.assertGreaterEqual(contacts.all()[-1].data, 1)
        for v in (a, b):
            self.assertGreater(v.latest().pose.pose.position.z, 0.5, "a pushed vehicle fell")
        # The push keeps them apart: never much closer than two radii (0.3 m each).
        pa, pb = a.latest().pose.pose.position, b.latest().pose.pose.position
        self.assertGreater(math.hypot(pa.x - pb.x, pa.y - pb.y), 0.5)
        self.assertEqual(self.diagnostics_value("crashed vehicles"), "0")

    # -- command levels, per-vehicle wind, arming -----------------------------------------
    def publish_for(self, publisher, message, seconds, vehicle):
        """Publishes `message` at COMMAND_RATE until `seconds` of simulated time passed
        (by `vehicle`'s odometry); returns the odometry stamp at the start."""
        start = vehicle.latest().header.stamp
        deadline = time.monotonic() + 60.0
        rate = rospy.Rate(COMMAND_RATE)
        while vehicle.latest().header.stamp < start + rospy.Duration(seconds) and time.monotonic() < deadline:
            publisher.publish(message)
            rate.sleep()
        return start

    def test_levels(self):
        if self.scenario() != "levels":
            self.skipTest("scenario levels only")
        from quadcopter_sim.msg import AttitudeTarget

        vehicles = self.vehicles_up(["uav0", "uav1", "uav2"])
        targets = fly_above_start(vehicles, 1.5)
        self.assertTrue(vehicles["uav2"].wait_simulated(FLIGHT, 90.0))
        for n, v in vehicles.items():
            self.assertLess(distance(v.latest(), targets[n]), ARRIVAL_TOLERANCE, n)

        # Wind on uav2 only: it is blown downwind (its P position loop leaves an offset);
        # the others stay where they are.
        wind = rospy.Publisher("/uav2/wind", Vector3Stamped, queue_size=10)
        self.assertTrue(wait_until(lambda: wind.get_num_connections() > 0, STARTUP_TIMEOUT))
        message = Vector3Stamped()
        message.vector.x = WIND
        self.publish_for(wind, message, 4.0, vehicles["uav2"])
        self.assertGreater(vehicles["uav2"].latest().pose.pose.position.x - targets["uav2"][0], WIND_OFFSET)
        for n in ("uav0", "uav1"):
            self.assertLess(distance(vehicles[n].latest(), targets[n]), ARRIVAL_TOLERANCE, n)
        # A hostile wind, and a wrench beyond the limits, are rejected by their vehicle, and counted.
        message.vector.x = 1e300
        wind.publish(message)
        self.assertTrue(wait_until(lambda: self.diagnostics_value("rejected disturbances") == "1", 20.0))
        wrench = rospy.Publisher("/uav0/external_wrench", WrenchStamped, queue_size=10, latch=True)
        self.assertTrue(wait_until(lambda: wrench.get_num_connections() > 0, STARTUP_TIMEOUT))
        hostile = WrenchStamped()
        hostile.wrench.force.z = 1e9
        wrench.publish(hostile)
        self.assertTrue(wait_until(lambda: self.diagnostics_value("rejected disturbances") == "2", 20.0))

        # uav0 by cmd_vel (the heading frame: forward is +x at yaw 0), uav1 by
        # attitude_target (a roll: it drifts towards -y), at the same time.
        for n in ("uav0", "uav1"):
            vehicles[n].stop()
        cmd_vel = rospy.Publisher("/uav0/cmd_vel", Twist, queue_size=10)
        attitude = rospy.Publisher("/uav1/attitude_target", AttitudeTarget, queue_size=10)
        self.assertTrue(wait_until(lambda: cmd_vel.get_num_connections() > 0 and attitude.get_num_connections() > 0,
                                   STARTUP_TIMEOUT))
        mass, gravity = rospy.get_param("/swarm/mass"), rospy.get_param("/swarm/gravity")
        twist = Twist()
        twist.linear.x = FORWARD_SPEED
        target = AttitudeTarget()
        target.orientation.x, target.orientation.w = math.sin(0.5 * ROLL), math.cos(0.5 * ROLL)
        target.thrust = mass * gravity / math.cos(ROLL)  # holds the altitude while tilted
        target.thrust_mode = AttitudeTarget.THRUST_ABSOLUTE
        rate = rospy.Rate(COMMAND_RATE)
        start = vehicles["uav0"].latest().header.stamp
        deadline = time.monotonic() + 90.0
        while vehicles["uav0"].latest().header.stamp < start + rospy.Duration(LEVEL_FLIGHT) and \
                time.monotonic() < deadline:
            cmd_vel.publish(twist)
            target.header.stamp = rospy.Time.now()
            attitude.publish(target)
            rate.sleep()
        last = start + rospy.Duration(LEVEL_FLIGHT - 1.0)
        forward = [m.twist.twist.linear.x for m in vehicles["uav0"].history() if m.header.stamp >= last]
        self.assertGreater(len(forward), 50)
        self.assertLess(abs(sum(forward) / len(forward) - FORWARD_SPEED), SPEED_TOLERANCE)
        roll = []
        for m in vehicles["uav1"].history():
            if m.header.stamp >= last:
                q = m.pose.pose.orientation
                roll.append(math.atan2(2.0 * (q.w * q.x + q.y * q.z), 1.0 - 2.0 * (q.x * q.x + q.y * q.y)))
        self.assertGreater(len(roll), 50)
        self.assertLess(abs(sum(roll) / len(roll) - ROLL), ROLL_TOLERANCE)
        self.assertLess(vehicles["uav1"].latest().pose.pose.position.y, targets["uav1"][1] - 0.1)
        self.assertGreater(vehicles["uav0"].latest().pose.pose.position.x, targets["uav0"][0] + 0.5)
        self.assertEqual(self.diagnostics_value("velocity inputs rejected"), "0")
        self.assertEqual(self.diagnostics_value("attitude inputs rejected"), "0")
        self.assertNotEqual(self.diagnostics_value("velocity inputs accepted"), "0")
        self.assertNotEqual(self.diagnostics_value("attitude inputs accepted"), "0")

        # A velocity in a frame the vehicle does not know: rejected and counted, nothing changes.
        stamped = rospy.Publisher("/uav0/cmd_vel_stamped", TwistStamped, queue_size=10, latch=True)
        self.assertTrue(wait_until(lambda: stamped.get_num_connections() > 0, STARTUP_TIMEOUT))
        unknown = TwistStamped()
        unknown.header.frame_id = "mars"
        unknown.twist.linear.x = 1.0
        stamped.publish(unknown)
        self.assertTrue(wait_until(lambda: self.diagnostics_value("velocity inputs rejected") == "1", 20.0))

        # Finite but absurd values: a setpoint 1e300 m away (and 0.5 m up) and 1e300 m/s
        # for uav0, 1e300 rad/s for uav1 (a body rate, an attitude's feedforward): rejected
        # by their controllers and counted under the level; neither changes its target
        # (neither climbs). The counts are read from one status each (a status every
        # 0.5 s), so that the hold below ends before its timeout (10 s) lands them.
        altitude = {n: vehicles[n].latest().pose.pose.position.z for n in ("uav0", "uav1")}
        levels = ("position", "velocity", "attitude", "body_rates")
        keys = [level + " inputs rejected" for level in levels] + \
            [level + " inputs clamped" for level in ("velocity", "attitude", "body_rates")]
        before = self.diagnostics_values(keys)
        setpoint, fast, spin, twirl = absurd_messages(vehicles["uav0"].latest().header.frame_id,
                                                      (0.0, 0.0, altitude["uav0"]))
        vehicles["uav0"].publisher.publish(setpoint)
        stamped.publish(fast)
        attitude.publish(spin)
        attitude.publish(twirl)
        now = {}

        def counted():
            now.update(self.diagnostics_values(keys))
            return all(int(now[level + " inputs rejected"]) >= int(before[level + " inputs rejected"]) + 1
                       for level in levels)
        self.assertTrue(wait_until(counted, 20.0), now)
        for level in levels:
            key = level + " inputs rejected"
            self.assertEqual(int(now[key]), int(before[key]) + 1, key)
        for level in ("velocity", "attitude", "body_rates"):
            self.assertEqual(now[level + " inputs clamped"], "0", level)

        # No more input: both fall back to holding (timeouts 0.5 s) and stop.
        self.assertTrue(vehicles["uav0"].wait_simulated(4.0, 60.0))
        for n in ("uav0", "uav1"):
            v = vehicles[n].latest().twist.twist.linear
            self.assertLess(math.sqrt(v.x ** 2 + v.y ** 2 + v.z ** 2), HOLD_SPEED, n)
            self.assertLess(abs(vehicles[n].latest().pose.pose.position.z - altitude[n]), 0.1, n)
        self.assertEqual(self.diagnostics_value("armed controllers"), "3")

        # Disarm uav2: its rotors stop and it falls; the others hold.
        vehicles["uav2"].stop()
        answer = rospy.ServiceProxy("/uav2/controller/disarm", Trigger)()
        self.assertTrue(answer.success, answer.message)
        self.assertTrue(vehicles["uav2"].wait_simulated(2.0, 60.0))
        self.assertLess(vehicles["uav2"].latest().pose.pose.position.z, 0.05)
        self.assertGreater(vehicles["uav0"].latest().pose.pose.position.z, 1.3)
        self.assertTrue(wait_until(lambda: self.diagnostics_value("armed controllers") == "2", 20.0))

    # -- a mixed swarm in lockstep, deterministic --------------------------------------------
    def test_mixed_lockstep(self):
        if self.scenario() != "mixed_lockstep":
            self.skipTest("scenario mixed_lockstep only")
        from geometry_msgs.msg import PoseStamped
        from quadcopter_sim.msg import RotorSpeeds

        steps_per_period = int(round(PERIOD / 0.001))
        odom = {n: Recorder("/%s/odom" % n, Odometry) for n in ("a0", "a1", "b0", "b1")}
        for n, r in odom.items():
            self.assertTrue(wait_until(lambda: r.all(), STARTUP_TIMEOUT), "%s: no initial odometry" % n)
        # The controlled vehicles' setpoint, taken at step 0 (before any period runs).
        for swarm, name in (("swarm_a", "a1"), ("swarm_b", "b1")):
            setpoint = rospy.Publisher("/%s/setpoint" % name, PoseStamped, queue_size=1, latch=True)
            self.assertTrue(wait_until(lambda: setpoint.get_num_connections() > 0, STARTUP_TIMEOUT))
            start = odom[name].all()[0].pose.pose.position
            message = PoseStamped()
            message.pose.position.x, message.pose.position.y, message.pose.position.z = start.x, start.y, 1.0
            message.pose.orientation.w = 1.0
            setpoint.publish(message)
            self.assertTrue(wait_until(lambda: self.diagnostics_value("position inputs accepted", swarm) == "1",
                                       30.0), "%s did not take the setpoint" % name)
        commands = commands_for(0) * (MIXED_PERIODS // PERIODS + 1)
        publishers = [rospy.Publisher("/%s/command/rotor_speeds" % n, RotorSpeeds, queue_size=100)
                      for n in ("a0", "b0")]
        self.assertTrue(wait_until(lambda: all(p.get_num_connections() > 0 for p in publishers), STARTUP_TIMEOUT))
        for k in range(MIXED_PERIODS):
            for p in publishers:
                p.publish(rotor_speeds_message(commands[k]))
            stamp = rospy.Time(0, (k + 1) * steps_per_period * 1000000)
            self.assertTrue(wait_until(lambda: all(r.stamped(stamp) is not None for r in odom.values()), 20.0),
                            "the swarms did not advance period %d" % k)
        numbers = {n: [(m.header.stamp.to_nsec(), odom_numbers(m)) for m in r.all()] for n, r in odom.items()}
        # One odometry message per period (100 Hz), and the initial one.
        self.assertEqual(len(numbers["a1"]), MIXED_PERIODS + 1)
        self.assertEqual(numbers["a0"], numbers["b0"])
        self.assertEqual(numbers["a1"], numbers["b1"])
        # The in-process controller flew its vehicle up; the outside commands flew the other.
        self.assertGreater(numbers["a1"][-1][1][2], 0.3)
        self.assertGreater(numbers["a0"][-1][1][2], 0.001)
        self.assertNotEqual(numbers["a0"][-1][1], numbers["a1"][-1][1])

    # -- one vehicle paused in lockstep --------------------------------------------------
    def test_pause_lockstep(self):
        if self.scenario() != "pause_lockstep":
            self.skipTest("scenario pause_lockstep only")
        from quadcopter_sim.msg import RotorSpeeds

        steps_per_period = int(round(PERIOD / 0.001))
        names = ("a0", "a1", "b0", "b1")
        odom = {n: Recorder("/%s/odom" % n, Odometry) for n in names}
        for n, r in odom.items():
            self.assertTrue(wait_until(lambda: r.all(), STARTUP_TIMEOUT), "%s: no initial odometry" % n)
        publishers = {n: rospy.Publisher("/%s/command/rotor_speeds" % n, RotorSpeeds, queue_size=100) for n in names}
        self.assertTrue(wait_until(lambda: all(p.get_num_connections() > 0 for p in publishers.values()),
                                   STARTUP_TIMEOUT))
        for service in ("/b1/sim/pause", "/b1/sim/unpause"):
            rospy.wait_for_service(service, STARTUP_TIMEOUT)
        pause, unpause = rospy.ServiceProxy("/b1/sim/pause", Empty), rospy.ServiceProxy("/b1/sim/unpause", Empty)
        pacing = commands_for(0) * (PAUSE_PERIODS // PERIODS + 1)  # a0, b0: one per period
        own = commands_for(1) * (PAUSE_PERIODS // PERIODS + 1)  # a1, b1: one per period of their own time
        b1_period, b1_sent, b1_paused = 0, False, False
        for k in range(PAUSE_PERIODS):
            if k == PAUSE_AT:
                # Its command for the period it will resume in, then the pause (in either
                # order on the physics thread: taken before the pause or kept for after it).
                publishers["b1"].publish(rotor_speeds_message(own[b1_period]))
                b1_period, b1_sent = b1_period + 1, True
                pause()
                b1_paused = True
            if k == PAUSE_AT + PAUSED_PERIODS:
                unpause()
                b1_paused = False
            for n in ("a0", "b0"):
                publishers[n].publish(rotor_speeds_message(pacing[k]))
            publishers["a1"].publish(rotor_speeds_message(own[k]))
            if not b1_paused:
                if b1_sent:
                    b1_sent = False
                else:
                    publishers["b1"].publish(rotor_speeds_message(own[b1_period]))
                    b1_period += 1
            stamp = rospy.Time(0, (k + 1) * steps_per_period * 1000000)
            running = ["a0", "a1", "b0"] + ([] if b1_paused else ["b1"])
            self.assertTrue(wait_until(lambda: all(odom[n].stamped(stamp) is not None for n in running), 20.0),
                            "the swarms did not advance period %d" % k)
        time.sleep(0.5)  # anything late of b1 would arrive
        numbers = {n: [(m.header.stamp.to_nsec(), odom_numbers(m)) for m in r.all()] for n, r in odom.items()}
        self.assertEqual(len(numbers["a1"]), PAUSE_PERIODS + 1)
        self.assertEqual(numbers["a0"], numbers["b0"])
        # b1: nothing while paused, then a1's values, its stamps later by the pause.
        self.assertEqual(len(numbers["b1"]), PAUSE_PERIODS + 1 - PAUSED_PERIODS)
        shift = PAUSED_PERIODS * steps_per_period * 1000000
        for j, (stamp, values) in enumerate(numbers["b1"]):
            a_stamp, a_values = numbers["a1"][j]
            self.assertEqual(values, a_values, "b1's odometry %d differs from a1's" % j)
            self.assertEqual(stamp, a_stamp + (shift if j > PAUSE_AT else 0), "b1's odometry %d" % j)
        self.assertGreater(numbers["b1"][-1][1][2], 0.001)  # it flew
        self.assertNotEqual(numbers["b1"][-1][1], numbers["a1"][-1][1])  # a1 flew further: the check can fail

    # -- a fleet in two processes --------------------------------------------------------
    def test_fleet(self):
        if self.scenario() != "fleet":
            self.skipTest("scenario fleet only")
        count = rospy.get_param("~count")
        names = ["uav%d" % i for i in range(count)]
        buffer = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(buffer)  # kept: it listens while it lives
        vehicles = self.vehicles_up(names)
        frames = [n + "/base_link" for n in names]
        self.assertTrue(wait_until(lambda: all(buffer.can_transform("world", f, rospy.Time(0)) for f in frames), 20.0),
                        "one tf tree does not hold every vehicle of both processes")
        # The two processes publish their own vehicles (the publisher of each odom topic).
        import rosgraph

        master = rosgraph.Master("/test_swarm")
        publishers = {topic: nodes for topic, nodes in master.getSystemState()[0]}
        owners = {n: publishers["/%s/odom" % n] for n in names}
        self.assertEqual(set(owners["uav0"]), {"/swarm_a"})
        self.assertEqual(set(owners[names[-1]]), {"/swarm_b"})
        for n, v in vehicles.items():
            start = v.latest().pose.pose.position
            v.fly_to(start.x, start.y, 1.0)
        self.assertTrue(vehicles[names[-1]].wait_simulated(FLIGHT, 60.0))
        for n, v in vehicles.items():
            self.assertGreater(v.latest().pose.pose.position.z, 1.0 - ARRIVAL_TOLERANCE, n)

    # -- bad parameters ------------------------------------------------------------------
    def run_swarm(self, overrides):
        import rosparam
        import roslib.packages
        import rospkg

        root = rospkg.RosPack().get_path(PACKAGE)
        target = "/bad/swarm"
        rosparam.delete_param("/bad") if rosparam.list_params("/bad") else None
        for path, ns in ((os.path.join(root, "config", "default.yaml"), target),
                         (os.path.join(root, "config", "controller.yaml"), target + "/controller"),
                         (os.path.join(root, "config", "swarm.yaml"), target)):
            for params, _ in rosparam.load_file(path, default_namespace=ns):
                rosparam.upload_params(ns, params)
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
            f.write(overrides)
            path = f.name
        try:
            for params, _ in rosparam.load_file(path, default_namespace=target):
                rosparam.upload_params(target, params)
        finally:
            os.unlink(path)
        binary = roslib.packages.find_node(PACKAGE, "quadcopter_sim_swarm")[0]
        result = subprocess.run([binary, "__ns:=/bad", "__name:=swarm"], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, timeout=30.0, universal_newlines=True)
        return result.returncode, result.stdout

    def test_bad_parameters(self):
        if self.scenario() != "bad_parameters":
            self.skipTest("scenario bad_parameters only")
        cases = [
            ("grid: {count: 4}\noverrides: {uav2: {mass: -1.0}}\n", "/bad/swarm/overrides/uav2/mass", "vehicle uav2"),
            ("grid: {count: 4}\noverrides: {uav1: {imu_rate: fast}}\n", "/bad/swarm/overrides/uav1/imu_rate",
             "vehicle uav1"),
            ("grid: {count: 3}\noverrides: {uav0: {controller: {position: {kp_xy: -1}}}}\n",
             "/bad/swarm/overrides/uav0/controller/position/kp_xy", "vehicle uav0"),
            ("grid: {count: 3}\noverrides: {uav7: {mass: 1.0}}\n", "/bad/swarm/overrides/uav7", "no vehicle"),
            # The own recording: a bag that cannot be opened, an output that does not exist.
            ("grid: {count: 2}\nrecord: {path: /nonexistent/directory/swarm.bag}\n", "/bad/swarm/record/path",
             "cannot open the bag"),
            ("grid: {count: 2}\nrecord: {topics: [odom, sonar]}\n", "/bad/swarm/record/topics", "entry 1"),
        ]
        for overrides, key, words in cases:
            status, output = self.run_swarm(overrides)
            self.assertNotEqual(status, 0, "the swarm ran with %r:\n%s" % (overrides, output))
            self.assertIn(key, output, output)
            self.assertIn(words, output, output)
            self.assertIn("FATAL", output)


if __name__ == "__main__":
    rospy.init_node("test_swarm")
    rosunit.unitrun(PACKAGE, "test_swarm_" + rospy.get_param("~scenario"), SwarmTest, sys.argv)
