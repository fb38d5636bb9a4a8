#!/usr/bin/env python3
"""The swarm demo mission: every vehicle of a quadcopter_sim_swarm, flown by its
in-process controller (/<name>/setpoint, geometry_msgs/PoseStamped in the world
frame), takes off, flies to its point of a ring, holds the formation, flies back
above its start and lands there.

The ring is centred over the centroid of the start positions, at `~altitude` above
the starts, with the vehicles evenly spaced on it in the angular order of their
start positions about the centroid (so the paths out and back do not cross); its
radius is `~radius`, or by default the larger of N x (smallest distance between two
starts) / (2 pi) (neighbours on the ring as far apart as on the ground) and the
farthest start + half that distance (every path points outwards).

Each phase waits until every vehicle has arrived (within `~position_tolerance` of its
setpoint, slower than `~speed_tolerance`), with a timeout of simulated time. While
it flies it watches the smallest distance between two vehicles (centres, from the
latest odometry of each, sampled at 20 Hz) and the swarm's contact count
(<swarm>/contacts). Durations are simulated time (the odometry stamps); the whole
mission has a wall-clock deadline. Ends by itself and prints a summary: time to
formation, distance to the formation points (max and mean over the vehicles, worst
over the second half of the hold), minimum separation, contacts, and how many
vehicles landed back within `~return_tolerance` of their start. Succeeds when the
formation was reached and every vehicle got back.

Private parameters (all optional):
  ~swarm              /swarm  the swarm node (its vehicles and ~contacts)
  ~vehicles           []      vehicle names; default: the swarm's (vehicles, or grid/count + grid/name_prefix)
  ~altitude           2.5 [m] of the ring above the start positions
  ~radius             0   [m] of the ring; 0 = as above
  ~hold               3.0 [s] time to hold the formation once reached
  ~position_tolerance 0.1 [m]   arrival: distance to the setpoint
  ~speed_tolerance    0.1 [m/s] arrival: speed
  ~return_tolerance   0.1 [m]   got back: landed this close (horizontally) to its start
  ~land_below         0.2 [m]   the landing setpoint lies this far below the start, pressing onto the ground
  ~phase_timeout      30  [s]   simulated time allowed for every vehicle to arrive in each phase
  ~wall_deadline      120 [s]   wall-clock limit of the whole mission
  ~summary_file       ""        file that receives the summary
  ~results_file       ""        JSON file with every vehicle's start and formation point and the figures
                                (scripts/plot_swarm draws them over the tracks)
Sets ~result ("success" or "failure") and, once the formation was reached,
~formation_error_max, ~formation_error_mean [m] and ~time_to_formation [s].
"""
import json
import math
import os
import sys
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import UInt64

LOOP_PERIOD = 0.05  # [s] of wall time: setpoints and checks at 20 Hz


class MissionFailed(Exception):
    pass


def ring(starts, altitude, radius=0.0):
    """The formation: for start positions [(x, y, z)], one point each on a ring over
    their centroid at `altitude` above each start, in the angular order of the starts
    about the centroid. Returns (points, centre (x, y), radius)."""
    n = len(starts)
    cx = sum(p[0] for p in starts) / n
    cy = sum(p[1] for p in starts) / n
    if radius <= 0.0:
        nearest = min((math.hypot(a[0] - b[0], a[1] - b[1]) for i, a in enumerate(starts) for b in starts[i + 1:]),
                      default=1.0)
        farthest = max(math.hypot(p[0] - cx, p[1] - cy) for p in starts)
        radius = max(n * nearest / (2.0 * math.pi), farthest + 0.5 * nearest)
    angles = [math.atan2(p[1] - cy, p[0] - cx) for p in starts]
    order = sorted(range(n), key=lambda i: (angles[i], i))
    # Turn the ring so that the slots are on average at the starts' angles.
    slot = [0] * n
    for k, i in enumerate(order):
        slot[i] = k
    offset = math.atan2(sum(math.sin(angles[i] - 2.0 * math.pi * slot[i] / n) for i in range(n)),
                        sum(math.cos(angles[i] - 2.0 * math.pi * slot[i] / n) for i in range(n)))
    points = []
    for i, p in enumerate(starts):
        a = offset + 2.0 * math.pi * slot[i] / n
        points.append((cx + radius * math.cos(a), cy + radius * math.sin(a), p[2] + altitude))
    return points, (cx, cy), radius


def min_separation(positions):
    """(smallest distance between two of `positions` [(x, y, z)], i, j)."""
    best = (math.inf, -1, -1)
    for i in range(len(positions)):
        for j in range(i + 1, len(positions)):
            d = math.dist(positions[i], positions[j])
            if d < best[0]:
                best = (d, i, j)
    return best


class Vehicle:
    """One vehicle: its latest odometry and its setpoint publisher."""

    def __init__(self, name):
        self.name = name
        self.lock = threading.Lock()
        self.odom = None
        rospy.Subscriber("/%s/odom" % name, Odometry, self.on_odom, queue_size=1, tcp_nodelay=True)
        self.publisher = rospy.Publisher("/%s/setpoint" % name, PoseStamped, queue_size=10)

    def on_odom(self, message):
        with self.lock:
            self.odom = message

    def latest(self):
        with self.lock:
            return self.odom

    def send(self, point, frame, stamp):
        message = PoseStamped()
        message.header.stamp = stamp
        message.header.frame_id = frame
        message.pose.position.x, message.pose.position.y, message.pose.position.z = point
        message.pose.orientation.w = 1.0  # heading 0
        self.publisher.publish(message)


def position(odom):
    p = odom.pose.pose.position
    return (p.x, p.y, p.z)


def speed(odom):
    v = odom.twist.twist.linear  # body frame; its norm is the speed
    return math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z)


def swarm_vehicles(swarm):
    """The names of the swarm node's vehicles, from its parameters."""
    names = rospy.get_param(swarm + "/vehicles", None)
    if names:
        return list(names)
    count = rospy.get_param(swarm + "/grid/count", None)
    if count is None:
        raise MissionFailed("no ~vehicles given and %s has neither vehicles nor grid/count" % swarm)
    prefix = rospy.get_param(swarm + "/grid/name_prefix", "uav")
    return ["%s%d" % (prefix, i) for i in range(int(count))]


class SwarmMission:
    def __init__(self):
        self.swarm = rospy.resolve_name(rospy.get_param("~swarm", "/swarm"))
        self.altitude = rospy.get_param("~altitude", 2.5)
        self.radius = rospy.get_param("~radius", 0.0)
        self.hold = rospy.get_param("~hold", 3.0)
        self.position_tolerance = rospy.get_param("~position_tolerance", 0.1)
        self.speed_tolerance = rospy.get_param("~speed_tolerance", 0.1)
        self.return_tolerance = rospy.get_param("~return_tolerance", 0.1)
        self.land_below = rospy.get_param("~land_below", 0.2)
        self.phase_timeout = rospy.get_param("~phase_timeout", 30.0)
        self.wall_deadline = time.monotonic() + rospy.get_param("~wall_deadline", 120.0)
        names = rospy.get_param("~vehicles", []) or swarm_vehicles(self.swarm)
        self.vehicles = [Vehicle(name) for name in names]
        self.contacts = None
        rospy.Subscriber(self.swarm + "/contacts", UInt64, self.on_contacts, queue_size=10)
        self.frame = ""
        self.separation = (math.inf, -1, -1)  # (distance [m], i, j), smallest while flying
        self.results = {}

    def on_contacts(self, message):
        self.contacts = message.data

    def check_deadline(self, what):
        if rospy.is_shutdown():
            raise MissionFailed("shut down during %s" % what)
        if time.monotonic() > self.wall_deadline:
            raise MissionFailed("%s: wall-clock deadline passed" % what)

    def wait_for_odometry(self):
        while True:
            latest = [v.latest() for v in self.vehicles]
            if all(latest):
                return latest
            try:
                self.check_deadline("waiting for odometry")
            except MissionFailed:
                missing = [v.name for v, o in zip(self.vehicles, latest) if o is None]
                raise MissionFailed("no odometry from %s" % ", ".join(missing))
            time.sleep(0.05)

    def snapshot(self):
        """The latest odometry of every vehicle, and the simulated time (the newest stamp)."""
        latest = [v.latest() for v in self.vehicles]
        return latest, max(o.header.stamp for o in latest)

    def fly(self, name, setpoints, arrived, hold=0.0, on_hold=None):
        """Sends every vehicle its setpoint until `arrived(i, odom)` holds for all of
        them at once, then for `hold` more seconds (calling `on_hold(latest, since)`).
        Returns (simulated seconds to arrive, the latest odometry). Raises
        MissionFailed on a timeout."""
        rospy.loginfo("swarm demo: %s", name)
        _, start = self.snapshot()
        arrived_at = None
        while True:
            latest, now = self.snapshot()
            for v, point in zip(self.vehicles, setpoints):
                v.send(point, self.frame, now)
            d = min_separation([position(o) for o in latest])
            if d[0] < self.separation[0]:
                self.separation = d
            if arrived_at is None:
                done = [arrived(i, o) for i, o in enumerate(latest)]
                if all(done):
                    arrived_at = now
                    rospy.loginfo("swarm demo: %s: every vehicle there after %.2f s", name, (now - start).to_sec())
                elif (now - start).to_sec() > self.phase_timeout:
                    late = [self.vehicles[i].name for i, ok in enumerate(done) if not ok]
                    worst = max(math.dist(position(latest[i]), setpoints[i]) for i, ok in enumerate(done) if not ok)
                    raise MissionFailed("%s: %d of %d vehicles not there after %.0f s (%s; worst %.3f m away)" %
                                        (name, len(late), len(done), self.phase_timeout, ", ".join(late[:5]), worst))
            if arrived_at is not None:
                if on_hold is not None:
                    on_hold(latest, (now - arrived_at).to_sec())
                if (now - arrived_at).to_sec() >= hold:
                    return (arrived_at - start).to_sec(), latest
            self.check_deadline(name)
            time.sleep(LOOP_PERIOD)

    def run(self):
        first = self.wait_for_odometry()
        self.frame = first[0].header.frame_id
        starts = [position(o) for o in first]
        formation, centre, radius = ring(starts, self.altitude, self.radius)
        n = len(starts)
        rospy.loginfo("swarm demo: %d vehicles; ring of radius %.2f m about (%.2f, %.2f) at %.1f m", n, radius,
                      centre[0], centre[1], self.altitude)
        self.results = {
            "vehicles": [{"name": v.name, "start": list(s), "formation": list(f)}
                         for v, s, f in zip(self.vehicles, starts, formation)],
            "ring": {"centre": list(centre), "radius": radius, "altitude": self.altitude},
        }

        def at(points):
            def check(i, odom):
                return (math.dist(position(odom), points[i]) < self.position_tolerance and
                        speed(odom) < self.speed_tolerance)
            return check

        above = [(x, y, z + self.altitude) for x, y, z in starts]
        self.fly("take off to %.1f m" % self.altitude, above, at(above))
        errors = [0.0] * n  # worst distance to the formation point in the second half of the hold

        def track(latest, since):
            if since >= 0.5 * self.hold:
                for i, o in enumerate(latest):
                    errors[i] = max(errors[i], math.dist(position(o), formation[i]))

        time_to_formation, _ = self.fly("fly to the ring", formation, at(formation), self.hold, track)
        self.results["time_to_formation"] = time_to_formation
        self.results["formation_errors"] = errors
        rospy.set_param("~time_to_formation", time_to_formation)
        rospy.set_param("~formation_error_max", max(errors))
        rospy.set_param("~formation_error_mean", sum(errors) / n)
        self.fly("back above the start", above, at(above))
        landing = [(x, y, z - self.land_below) for x, y, z in starts]

        def landed(i, odom):
            return position(odom)[2] - starts[i][2] < 0.005 and speed(odom) < 0.01

        _, final = self.fly("land", landing, landed, 1.0)
        back = [math.hypot(position(o)[0] - s[0], position(o)[1] - s[1]) for o, s in zip(final, starts)]
        returned = sum(1 for d in back if d < self.return_tolerance)
        self.results["return_errors"] = back
        self.results["returned"] = returned
        self.results["min_separation"] = self.separation[0]
        self.results["contacts"] = self.contacts
        names = (self.vehicles[self.separation[1]].name, self.vehicles[self.separation[2]].name)
        contacts = "not published" if self.contacts is None else "%d" % self.contacts
        lines = [
            "swarm demo: %d vehicles, ring of radius %.2f m at %.1f m" % (n, radius, self.altitude),
            "  formation reached after %.1f s of simulated time; over the second half of the %.0f s hold, "
            "distance to the formation point max %.1f mm, mean %.1f mm" %
            (time_to_formation, self.hold, 1e3 * max(errors), 1e3 * sum(errors) / n),
            "  minimum separation %.2f m (%s and %s; centres, sampled at %.0f Hz); contacts %s" %
            (self.separation[0], names[0], names[1], 1.0 / LOOP_PERIOD, contacts),
            "  back: %d of %d vehicles landed within %.0f mm of their start (worst %.1f mm)" %
            (returned, n, 1e3 * self.return_tolerance, 1e3 * max(back)),
        ]
        if returned < n:
            raise MissionFailed("\n".join(lines[1:]) + "\n  not every vehicle got back")
        return "swarm demo: completed\n" + "\n".join(lines)


def main():
    rospy.init_node("swarm_demo")
    summary_file = rospy.get_param("~summary_file", "")
    results_file = rospy.get_param("~results_file", "")
    mission = SwarmMission()
    try:
        text = mission.run()
        ok = True
    except MissionFailed as failure:
        text, ok = "swarm demo: FAILED: %s" % failure, False
    print(text, flush=True)
    # The files first, each written whole (a reader never sees a part of one), and the
    # ~result parameter last: who sees ~result finds the files complete.
    if summary_file:
        write_whole(summary_file, text + "\n")
    if results_file:
        mission.results["result"] = "success" if ok else "failure"
        write_whole(results_file, json.dumps(mission.results, indent=1))
    rospy.set_param("~result", "success" if ok else "failure")
    return 0 if ok else 1


def write_whole(path, text):
    """Writes text to path atomically: into a file beside it, then renamed over it."""
    part = "%s.part%d" % (path, os.getpid())
    with open(part, "w") as f:
        f.write(text)
    os.replace(part, path)


if __name__ == "__main__":
    sys.exit(main())
