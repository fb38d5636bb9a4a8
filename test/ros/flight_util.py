"""Helpers shared by the rostests that fly the reference controller: a vehicle's
odometry history and its setpoint publisher, and waits with wall-clock deadlines."""
import math
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry

SETPOINT_RATE = 20.0  # [Hz]


def wait_until(predicate, timeout):
    """Polls `predicate` until it is true or `timeout` seconds of wall time passed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class Vehicle:
    """One vehicle seen through its namespace's topics."""

    def __init__(self, namespace):
        self.namespace = namespace.rstrip("/")
        self.lock = threading.Lock()
        self.odometry = []
        self.setpoint = None
        self.subscriber = rospy.Subscriber(self.namespace + "/odom", Odometry, self._on_odom, queue_size=1000)
        self.publisher = rospy.Publisher(self.namespace + "/setpoint", PoseStamped, queue_size=10)
        self.timer = rospy.Timer(rospy.Duration(1.0 / SETPOINT_RATE), self._publish)

    def _on_odom(self, message):
        with self.lock:
            self.odometry.append(message)

    def _publish(self, _event):
        with self.lock:
            setpoint = self.setpoint
        if setpoint is not None:
            self.publisher.publish(setpoint)

    def history(self):
        with self.lock:
            return list(self.odometry)

    def latest(self):
        with self.lock:
            return self.odometry[-1] if self.odometry else None

    def wait_ready(self, timeout):
        """True when odometry arrives and the controller listens to the setpoints."""
        return wait_until(lambda: self.latest() is not None and self.publisher.get_num_connections() > 0, timeout)

    def fly_to(self, x, y, z, yaw=0.0, frame=None):
        """Publishes this setpoint from now on; returns the stamp of the latest odometry."""
        message = PoseStamped()
        message.header.frame_id = frame if frame is not None else self.latest().header.frame_id
        message.header.stamp = self.latest().header.stamp
        message.pose.position.x, message.pose.position.y, message.pose.position.z = x, y, z
        message.pose.orientation.z = math.sin(0.5 * yaw)
        message.pose.orientation.w = math.cos(0.5 * yaw)
        with self.lock:
            self.setpoint = message
        self.publisher.publish(message)
        return message.header.stamp

    def stop(self):
        """Stops publishing setpoints."""
        with self.lock:
            self.setpoint = None

    def wait_simulated(self, seconds, timeout):
        """Waits until odometry stamped `seconds` after the latest one arrives."""
        until = self.latest().header.stamp + rospy.Duration(seconds)
        return wait_until(lambda: self.latest().header.stamp >= until, timeout)


def distance(odom, point):
    p = odom.pose.pose.position
    return math.sqrt((p.x - point[0]) ** 2 + (p.y - point[1]) ** 2 + (p.z - point[2]) ** 2)
