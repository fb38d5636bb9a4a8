#!/usr/bin/env python3
"""The demo mission for the reference controller: take off to 1 m, hold, move 2 m
forward, turn 90 degrees, land, and wait until the controller has disarmed by
itself (rotors stopped; it disarms once landed: thrust below the weight, at rest).

Publishes geometry_msgs/PoseStamped setpoints on `setpoint` (in the odometry's world
frame) and watches `odom`. Each phase waits until the vehicle has arrived (position,
speed and heading within tolerance), then holds the setpoint for `~hold` seconds.
Durations and timeouts are simulated time (the odometry stamps), with a wall-clock
deadline on the whole mission. Ends by itself and prints one line saying how the
mission went; the same line goes to `~summary_file` when that is set, and the
parameters `~result` ("success" or "failure") and `~final_error` [m] (-1 on failure) are set.

With `~fault` (scripts/demo --fault, launch/demo_fault.launch) a fault is injected
through the simulator's `inject_fault` service (docs/faults.md) at the start of the
forward leg, the instant the forward setpoint is first sent: the mission's timeline
depends on when the vehicle arrives, so the instant is known only while flying (a
schedule entry would need it in advance). From then on the arrival tolerances are
`~fault_position_tolerance` and `~fault_yaw_tolerance`, and every odometry message is
measured: the position error off the path (on the way to a setpoint, the distance to
the straight segment from the previous setpoint to it; once arrived, the distance to
the setpoint; while landing, to the segment down to the landing setpoint), the tilt
(the angle between body z and world z) and the heading error (on the way, the
distance to the arc from the previous yaw setpoint to the new one; once arrived, to
the setpoint). The result line ends with the fault, its instant and the largest of
each; the parameter `~fault_time` is the simulated time [s] of the injection (the
latest odometry stamp when the service answered; the fault acts from the simulator's
next step).

Private parameters (all optional):
  ~takeoff_height  1.0   [m]    climb above the start position
  ~forward         2.0   [m]    distance to fly along the initial heading
  ~turn            pi/2  [rad]  heading change after the move (positive = left)
  ~hold            3.0   [s]    time to hold each setpoint after arriving (the hold error
                               reported is the worst in the second half of the holds)
  ~land_below      0.2   [m]    the landing setpoint lies this far below the start, pressing onto the ground
                               (with less than the controller's landed_thrust_ratio of the weight)
  ~disarm_timeout  10.0  [s]    simulated time allowed after landing for the controller to disarm
  ~position_tolerance 0.05 [m]  arrival: distance to the setpoint
  ~speed_tolerance 0.1   [m/s]  arrival: speed
  ~yaw_tolerance   0.035 [rad]  arrival: heading error (2 degrees)
  ~phase_timeout   20.0  [s]    simulated time allowed to arrive in each phase
  ~wall_deadline   180.0 [s]    wall-clock limit of the whole mission
  ~summary_file    ""           file that receives the result line
  ~fault           ""           "TARGET TYPE [VALUE ...]", e.g. "rotor/1 efficiency 0.7": injected at
                               the start of the forward leg; "" = none
  ~fault_service   "sim/inject_fault"  the simulator's service (quadcopter_sim/InjectFault)
  ~fault_position_tolerance  ~position_tolerance  [m]   arrival after the fault
  ~fault_yaw_tolerance       ~yaw_tolerance       [rad] arrival after the fault
"""
import math
import sys
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from quadcopter_sim.msg import RotorSpeeds


def yaw_of(q):
    """Yaw psi of a quaternion under the Z-Y-X convention of the paper's eq. (3)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


def tilt_of(q):
    """The angle between body z and world z [rad]: acos(R33), R33 = 1 - 2 (qx^2 + qy^2)."""
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (q.x * q.x + q.y * q.y))))


def segment_distance(p, a, b):
    """Distance [m] of the point p to the segment from a to b (3-tuples)."""
    ab = [b[i] - a[i] for i in range(3)]
    length2 = sum(v * v for v in ab)
    t = 0.0 if length2 == 0.0 else max(0.0, min(1.0, sum((p[i] - a[i]) * ab[i] for i in range(3)) / length2))
    return math.sqrt(sum((p[i] - a[i] - t * ab[i]) ** 2 for i in range(3)))


def arc_distance(yaw, a, b):
    """Angle [rad] of the heading yaw to the shorter arc from heading a to heading b."""
    span, offset = wrap(b - a), wrap(yaw - a)
    if (span >= 0.0 and 0.0 <= offset <= span) or (span < 0.0 and span <= offset <= 0.0):
        return 0.0
    return min(abs(offset), abs(wrap(yaw - b)))


class AfterFault:
    """The largest errors after the fault, updated with every odometry message (see the
    module's docstring): position off the path [m], tilt [rad], heading error [rad].
    The phase (the previous and the current setpoint, arrived or not, landing) is set
    by Mission.fly()."""

    def __init__(self, previous, setpoint):
        self.phase = (previous, setpoint, False, False)
        self.position = 0.0
        self.tilt = 0.0
        self.heading = 0.0
        self.count = 0

    def update(self, odom):
        previous, setpoint, arrived, landing = self.phase
        p = odom.pose.pose.position
        q = odom.pose.pose.orientation
        position = (p.x, p.y, p.z)
        yaw = yaw_of(q)
        if arrived and not landing:
            off_path = segment_distance(position, setpoint[:3], setpoint[:3])
            heading = abs(wrap(yaw - setpoint[3]))
        else:
            off_path = segment_distance(position, previous[:3], setpoint[:3])
            heading = arc_distance(yaw, previous[3], setpoint[3])
        self.position = max(self.position, off_path)
        self.tilt = max(self.tilt, tilt_of(q))
        self.heading = max(self.heading, heading)
        self.count += 1


class Vehicle:
    """The latest odometry, in world coordinates: position, speed, yaw, stamp; and the
    latest rotor-speed command of the controller. `watch` (None or a callable) sees
    every odometry message."""

    def __init__(self):
        self.lock = threading.Lock()
        self.odom = None
        self.command = None
        self.watch = None
        rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=10)
        rospy.Subscriber("command/rotor_speeds", RotorSpeeds, self.on_command, queue_size=10)

    def on_odom(self, message):
        with self.lock:
            self.odom = message
            if self.watch is not None:
                self.watch(message)

    def on_command(self, message):
        with self.lock:
            self.command = message

    def latest_command(self):
        with self.lock:
            return self.command

    def latest(self):
        with self.lock:
            return self.odom


class MissionFailed(Exception):
    pass


class Mission:
    def __init__(self):
        self.takeoff_height = rospy.get_param("~takeoff_height", 1.0)
        self.forward = rospy.get_param("~forward", 2.0)
        self.turn = rospy.get_param("~turn", 0.5 * math.pi)
        self.hold = rospy.get_param("~hold", 3.0)
        self.land_below = rospy.get_param("~land_below", 0.2)
        self.disarm_timeout = rospy.get_param("~disarm_timeout", 10.0)
        self.position_tolerance = rospy.get_param("~position_tolerance", 0.05)
        self.speed_tolerance = rospy.get_param("~speed_tolerance", 0.1)
        self.yaw_tolerance = rospy.get_param("~yaw_tolerance", 0.035)
        self.phase_timeout = rospy.get_param("~phase_timeout", 20.0)
        self.wall_deadline = time.monotonic() + rospy.get_param("~wall_deadline", 180.0)
        self.fault = rospy.get_param("~fault", "")
        self.fault_service = rospy.get_param("~fault_service", "sim/inject_fault")
        self.fault_position_tolerance = rospy.get_param("~fault_position_tolerance", self.position_tolerance)
        self.fault_yaw_tolerance = rospy.get_param("~fault_yaw_tolerance", self.yaw_tolerance)
        self.fault_request = None  # (target, type, values) of ~fault
        self.inject = None  # the service proxy
        self.fault_time = None  # rospy.Time of the injection
        self.after_fault = None  # AfterFault, from the injection on
        self.start_time = None  # rospy.Time of the first odometry message
        self.publisher = rospy.Publisher("setpoint", PoseStamped, queue_size=10)
        self.vehicle = Vehicle()
        self.frame = ""
        # [m], largest distance to the setpoint in the second half of each hold at altitude
        self.worst_hold_error = 0.0

    def wait_for_odometry(self):
        while not rospy.is_shutdown() and time.monotonic() < self.wall_deadline:
            odom = self.vehicle.latest()
            if odom is not None:
                return odom
            time.sleep(0.05)
        raise MissionFailed("no odometry on %s" % rospy.resolve_name("odom"))

    def publish(self, setpoint, stamp):
        x, y, z, yaw = setpoint
        message = PoseStamped()
        message.header.stamp = stamp
        message.header.frame_id = self.frame
        message.pose.position.x, message.pose.position.y, message.pose.position.z = x, y, z
        message.pose.orientation.z = math.sin(0.5 * yaw)
        message.pose.orientation.w = math.cos(0.5 * yaw)
        self.publisher.publish(message)

    @staticmethod
    def errors(odom, setpoint):
        """(distance to the setpoint [m], speed [m/s], heading error [rad]) of an odometry message."""
        p = odom.pose.pose.position
        v = odom.twist.twist.linear  # body frame; its norm is the speed
        distance = math.sqrt((p.x - setpoint[0]) ** 2 + (p.y - setpoint[1]) ** 2 + (p.z - setpoint[2]) ** 2)
        speed = math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z)
        return distance, speed, abs(wrap(yaw_of(odom.pose.pose.orientation) - setpoint[3]))

    def prepare_fault(self):
        """Parses ~fault and connects to the simulator's fault service before the flight
        (so that the injection itself does not wait). Raises MissionFailed."""
        words = self.fault.split()
        try:
            values = [float(v) for v in words[2:]]
        except ValueError:
            values = None
        if len(words) < 2 or values is None:
            raise MissionFailed("~fault must be \"TARGET TYPE [VALUE ...]\", e.g. \"rotor/1 efficiency 0.7\" "
                                "(got %r)" % self.fault)
        self.fault_request = (words[0], words[1], values)
        try:
            from quadcopter_sim.srv import InjectFault  # only a fault demo needs the service's type
        except ImportError as error:
            raise MissionFailed("no fault service type (quadcopter_sim/InjectFault): %s" % error)

        name = rospy.resolve_name(self.fault_service)
        try:
            rospy.wait_for_service(name, timeout=max(1.0, self.wall_deadline - time.monotonic()))
        except rospy.ROSException:
            raise MissionFailed("no fault service %s" % name)
        self.inject = rospy.ServiceProxy(name, InjectFault)

    def inject_fault(self, previous, setpoint):
        """Injects ~fault now (until cleared) and starts measuring the errors after it."""
        target, kind, values = self.fault_request
        try:
            answer = self.inject(target, kind, values, 0.0)
        except rospy.ServiceException as error:
            raise MissionFailed("the fault service failed: %s" % error)
        if not answer.accepted:
            raise MissionFailed("the fault \"%s\" was rejected: %s" % (self.fault, answer.message))
        self.fault_time = self.vehicle.latest().header.stamp
        self.after_fault = AfterFault(previous, setpoint)
        self.vehicle.watch = self.after_fault.update
        self.position_tolerance = self.fault_position_tolerance
        self.yaw_tolerance = self.fault_yaw_tolerance
        rospy.loginfo("mission: fault %s injected at t = %.3f s (%s)", self.fault, self.fault_time.to_sec(),
                      answer.message)

    def fly(self, name, setpoint, arrived, hold, track_hold_error=False, previous=None, landing=False):
        """Publishes `setpoint` until `arrived(odom)` has held, then for `hold` more
        seconds of simulated time. Raises MissionFailed on a timeout. `previous` is the
        setpoint before (for the errors after a fault); `landing`: the setpoint is below
        the ground."""
        rospy.loginfo("mission: %s -> (%.2f, %.2f, %.2f) m, yaw %.1f deg", name, setpoint[0], setpoint[1],
                      setpoint[2], math.degrees(setpoint[3]))
        if self.after_fault is not None:
            self.after_fault.phase = (previous, setpoint, False, landing)
        start = self.vehicle.latest().header.stamp
        arrived_at = None
        while not rospy.is_shutdown():
            odom = self.vehicle.latest()
            now = odom.header.stamp
            self.publish(setpoint, now)
            if arrived_at is None:
                if arrived(odom):
                    arrived_at = now
                    if self.after_fault is not None:
                        self.after_fault.phase = (previous, setpoint, True, landing)
                    rospy.loginfo("mission: %s: arrived after %.2f s", name, (now - start).to_sec())
                elif (now - start).to_sec() > self.phase_timeout:
                    distance, speed, yaw_error = self.errors(odom, setpoint)
                    raise MissionFailed("%s: not there after %.0f s (distance %.3f m, speed %.3f m/s, heading error "
                                        "%.1f deg)" % (name, self.phase_timeout, distance, speed,
                                                       math.degrees(yaw_error)))
            else:
                if track_hold_error and (now - arrived_at).to_sec() >= 0.5 * hold:
                    self.worst_hold_error = max(self.worst_hold_error, self.errors(odom, setpoint)[0])
                if (now - arrived_at).to_sec() >= hold:
                    return odom
            if time.monotonic() > self.wall_deadline:
                raise MissionFailed("%s: wall-clock deadline passed" % name)
            time.sleep(0.02)  # 50 Hz of setpoints
        raise MissionFailed("shut down during %s" % name)

    def wait_disarmed(self, since):
        """Waits (without sending setpoints) until the controller commands zero rotor
        speeds: it has disarmed by itself after the landing."""
        while not rospy.is_shutdown():
            command = self.vehicle.latest_command()
            if command is not None and command.header.stamp > since and not any(command.angular_velocities):
                rospy.loginfo("mission: disarmed, rotors stopped after %.2f s on the ground",
                              (command.header.stamp - since).to_sec())
                return
            if (self.vehicle.latest().header.stamp - since).to_sec() > self.disarm_timeout:
                raise MissionFailed("landed, but the controller did not disarm within %.0f s" % self.disarm_timeout)
            if time.monotonic() > self.wall_deadline:
                raise MissionFailed("disarm: wall-clock deadline passed")
            time.sleep(0.02)
        raise MissionFailed("shut down while waiting for the disarm")

    def run(self):
        first = self.wait_for_odometry()
        self.frame = first.header.frame_id
        p0 = first.pose.pose.position
        yaw0 = yaw_of(first.pose.pose.orientation)
        x0, y0, z0 = p0.x, p0.y, p0.z
        height = z0 + self.takeoff_height
        xf = x0 + self.forward * math.cos(yaw0)
        yf = y0 + self.forward * math.sin(yaw0)
        yaw1 = wrap(yaw0 + self.turn)
        start_time = self.start_time = first.header.stamp

        def at(setpoint):
            def check(odom):
                distance, speed, yaw_error = self.errors(odom, setpoint)
                return (distance < self.position_tolerance and speed < self.speed_tolerance and
                        yaw_error < self.yaw_tolerance)

            return check

        if self.fault:
            self.prepare_fault()
        start = (x0, y0, z0, yaw0)
        takeoff = (x0, y0, height, yaw0)
        self.fly("take off to %.1f m" % self.takeoff_height, takeoff, at(takeoff), self.hold, True, start)
        ahead = (xf, yf, height, yaw0)
        if self.fault:
            self.inject_fault(takeoff, ahead)  # the start of the cruise
        self.fly("move %.1f m forward" % self.forward, ahead, at(ahead), self.hold, True, takeoff)
        turned = (xf, yf, height, yaw1)
        self.fly("turn %.0f deg" % math.degrees(self.turn), turned, at(turned), self.hold, True, ahead)
        # Land: aim below the ground so the vehicle settles on it (the simulator's ground
        # holds it once the thrust is below the weight).
        landing = (xf, yf, z0 - self.land_below, yaw1)

        def landed(odom):
            v = odom.twist.twist.linear
            return (odom.pose.pose.position.z - z0 < 0.005 and
                    math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z) < 0.01)

        final = self.fly("land", landing, landed, 1.0, previous=turned, landing=True)
        self.wait_disarmed(final.header.stamp)
        p = final.pose.pose.position
        final_error = math.sqrt((p.x - xf) ** 2 + (p.y - yf) ** 2 + (p.z - z0) ** 2)
        heading_error = wrap(yaw_of(final.pose.pose.orientation) - yaw1)
        travelled = math.hypot(p.x - x0, p.y - y0)
        duration = (final.header.stamp - start_time).to_sec()
        line = ("mission: completed in %.1f s of simulated time; held within %.2f mm at altitude; landed %.3f m "
                "from the start at heading %+.1f deg; final position error %.3f mm, heading error %.2f deg; disarmed, "
                "rotors stopped" %
                (duration, 1e3 * self.worst_hold_error, travelled, math.degrees(yaw_of(final.pose.pose.orientation)),
                 1e3 * final_error, abs(math.degrees(heading_error))))
        return line + self.fault_summary(start_time), final_error

    def fault_summary(self, start_time):
        """"; fault ... at t = ... s ...: afterwards the largest ..." or "" without a fault."""
        if self.after_fault is None:
            return ""
        a = self.after_fault
        return ("; fault %s injected %.2f s into the mission (the start of the forward leg); afterwards the largest "
                "position error off the path %.1f mm, tilt %.1f deg, heading error %.1f deg (%d odometry messages; "
                "arrival within %.0f mm and %.1f deg)" %
                (self.fault, (self.fault_time - start_time).to_sec(), 1e3 * a.position, math.degrees(a.tilt),
                 math.degrees(a.heading), a.count, 1e3 * self.fault_position_tolerance,
                 math.degrees(self.fault_yaw_tolerance)))


def main():
    rospy.init_node("mission")
    summary_file = rospy.get_param("~summary_file", "")
    mission = Mission()
    try:
        line, final_error = mission.run()
        ok = True
    except MissionFailed as failure:
        line, final_error, ok = "mission: FAILED: %s" % failure, -1.0, False
        if mission.after_fault is not None:
            line += mission.fault_summary(mission.start_time)
    if mission.fault_time is not None:
        rospy.set_param("~fault_time", mission.fault_time.to_sec())
    print(line, flush=True)
    # The file before ~result, so that who sees ~result finds it written.
    if summary_file:
        with open(summary_file, "w") as f:
            f.write(line + "\n")
    rospy.set_param("~final_error", final_error)
    rospy.set_param("~result", "success" if ok else "failure")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
