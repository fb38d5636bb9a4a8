"""Helpers shared by the rostests that fly the reference controller: a vehicle's
odometry history and its setpoint publisher, and waits with wall-clock deadlines."""
import importlib.machinery
import importlib.util
import math
import os
import threading
import time
import xmlrpc.client

import rosgraph
import rosnode
import rospkg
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


def absurd_messages(frame, position):
    """Finite but absurd messages of four controller levels, which the controller must
    refuse: a setpoint 1e300 m away along x and 0.5 m above `position` (one taken would
    move the vehicle even where the 1e300 does not), a velocity of 1e300 m/s, a body
    rate of 1e300 rad/s at a normalised thrust of 0.4, and a level attitude at that
    thrust with a feedforward yaw rate of 1e300 rad/s, in the world frame `frame`."""
    from geometry_msgs.msg import TwistStamped
    from quadcopter_sim.msg import AttitudeTarget

    setpoint = PoseStamped()
    setpoint.header.frame_id = frame
    setpoint.pose.position.x, setpoint.pose.position.y, setpoint.pose.position.z = 1e300, position[1], \
        position[2] + 0.5
    setpoint.pose.orientation.w = 1.0
    velocity = TwistStamped()
    velocity.header.frame_id = frame
    velocity.twist.linear.x = 1e300
    rates = AttitudeTarget()
    rates.header.frame_id = frame
    rates.type_mask = AttitudeTarget.IGNORE_ATTITUDE
    rates.body_rate.y = 1e300
    rates.thrust = 0.4
    attitude = AttitudeTarget()
    attitude.header.frame_id = frame
    attitude.orientation.w = 1.0
    attitude.body_rate.z = 1e300
    attitude.thrust = 0.4
    return setpoint, velocity, rates, attitude


def distance(odom, point):
    p = odom.pose.pose.position
    return math.sqrt((p.x - point[0]) ** 2 + (p.y - point[1]) ** 2 + (p.z - point[2]) ** 2)



def _connected_to(subscriber, topics):
    """True when a node whose name contains `subscriber` subscribes to each of `topics`
    and every publisher of them has an open connection to it (from their bus information)."""
    caller = rospy.get_name()
    master = rosgraph.Master(caller)
    publishers, subscribers, _ = master.getSystemState()
    publishers, subscribers = dict(publishers), dict(subscribers)
    for topic in topics:
        if not any(subscriber in node for node in subscribers.get(topic, [])):
            return False
        for node in publishers.get(topic, []):
            info = xmlrpc.client.ServerProxy(rosnode.get_api_uri(master, node)).getBusInfo(caller)[2]
            # [connection id, the node at the other end, direction, transport, topic, connected, ...]
            if not any(c[4] == topic and c[2] == "o" and subscriber in c[1] and c[5] for c in info):
                return False
    return True


def wait_connected(subscriber, topics, timeout):
    """Waits until a node whose name contains `subscriber` (e.g. "record" for rosbag
    record) subscribes to each of `topics` and every publisher of them is connected to it."""
    def connected():
        try:
            return _connected_to(subscriber, topics)
        except (OSError, rosgraph.MasterException, rosnode.ROSNodeIOException):
            return False  # a node is starting or stopping: ask again
    return wait_until(connected, timeout)


def cpu_seconds(pid):
    """User + system CPU time of process `pid` [s] (/proc/<pid>/stat)."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / float(os.sysconf("SC_CLK_TCK"))


def wait_idle(pid, quiet, timeout):
    """Waits until process `pid` uses no CPU time for `quiet` seconds of wall time
    (e.g. a recorder that has written everything it received)."""
    state = {"cpu": cpu_seconds(pid), "since": time.monotonic()}

    def idle():
        now, cpu = time.monotonic(), cpu_seconds(pid)
        if cpu != state["cpu"]:
            state["cpu"], state["since"] = cpu, now
        return now - state["since"] >= quiet
    return wait_until(idle, timeout)


def load_plot_bag():
    """scripts/plot_bag as a module (it has no .py suffix)."""
    path = os.path.join(rospkg.RosPack().get_path("quadcopter_sim"), "scripts", "plot_bag")
    loader = importlib.machinery.SourceFileLoader("plot_bag", path)
    spec = importlib.util.spec_from_loader("plot_bag", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module
