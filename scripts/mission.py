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


class Vehicle:
    """The latest odometry, in world coordinates: position, speed, yaw, stamp; and the
    latest rotor-speed command of the controller."""

    def __init__(self):
        self.lock = threading.Lock()
        self.odom = None
        self.command = None
        rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=10)
        rospy.Subscriber("command/rotor_speeds", RotorSpeeds, self.on_command, queue_size=10)

    def on_odom(self, message):
        with self.lock:
            self.odom = message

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

    def fly(self, name, setpoint, arrived, hold, track_hold_error=False):
        """Publishes `setpoint` until `arrived(odom)` has held, then for `hold` more
        seconds of simulated time. Raises MissionFailed on a timeout."""
        rospy.loginfo("mission: %s -> (%.2f, %.2f, %.2f) m, yaw %.1f deg", name, setpoint[0], setpoint[1],
                      setpoint[2], math.degrees(setpoint[3]))
        start = self.vehicle.latest().header.stamp
        arrived_at = None
        while not rospy.is_shutdown():
            odom = self.vehicle.latest()
            now = odom.header.stamp
            self.publish(setpoint, now)
            if arrived_at is None:
                if arrived(odom):
                    arrived_at = now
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
        start_time = first.header.stamp

        def at(setpoint):
            def check(odom):
                distance, speed, yaw_error = self.errors(odom, setpoint)
                return (distance < self.position_tolerance and speed < self.speed_tolerance and
                        yaw_error < self.yaw_tolerance)

            return check

        takeoff = (x0, y0, height, yaw0)
        self.fly("take off to %.1f m" % self.takeoff_height, takeoff, at(takeoff), self.hold, True)
        ahead = (xf, yf, height, yaw0)
        self.fly("move %.1f m forward" % self.forward, ahead, at(ahead), self.hold, True)
        turned = (xf, yf, height, yaw1)
        self.fly("turn %.0f deg" % math.degrees(self.turn), turned, at(turned), self.hold, True)
        # Land: aim below the ground so the vehicle settles on it (the simulator's ground
        # holds it once the thrust is below the weight).
        landing = (xf, yf, z0 - self.land_below, yaw1)

        def landed(odom):
            v = odom.twist.twist.linear
            return (odom.pose.pose.position.z - z0 < 0.005 and
                    math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z) < 0.01)

        final = self.fly("land", landing, landed, 1.0)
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
        return line, final_error


def main():
    rospy.init_node("mission")
    summary_file = rospy.get_param("~summary_file", "")
    mission = Mission()
    try:
        line, final_error = mission.run()
        ok = True
    except MissionFailed as failure:
        line, final_error, ok = "mission: FAILED: %s" % failure, -1.0, False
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
