# An attitude + collective thrust, or body rates + collective thrust, target for the
# reference controller (topic `attitude_target` of quadcopter_sim_controller).
# The fields mirror mavros_msgs/AttitudeTarget, so a controller written for MAVROS
# offboard control needs a one-line adapter (copy the fields; set thrust_mode).
#
# Which level is meant is decided by type_mask, as in MAVROS:
#  - IGNORE_ATTITUDE clear: attitude + thrust. `orientation` is followed; `body_rate`
#    is added as a feedforward (axes whose IGNORE_*_RATE bit is set contribute 0).
#  - IGNORE_ATTITUDE set: body rates + thrust. `body_rate` is followed (axes whose
#    IGNORE_*_RATE bit is set are commanded 0 rad/s).
#  - IGNORE_THRUST set: rejected (the collective thrust is always required).
# Frames (REP 103, the package's conventions): `orientation` maps the body (FLU) frame
# into the world (ENU) frame; `body_rate` is (p, q, r) in the body frame [rad/s].
# header.stamp is informational; header.frame_id, when not empty, must be the world
# frame of the odometry.

std_msgs/Header header

uint8 type_mask
uint8 IGNORE_ROLL_RATE = 1   # body_rate.x
uint8 IGNORE_PITCH_RATE = 2  # body_rate.y
uint8 IGNORE_YAW_RATE = 4    # body_rate.z
uint8 IGNORE_THRUST = 64
uint8 IGNORE_ATTITUDE = 128  # orientation

geometry_msgs/Quaternion orientation  # unit norm (within 1e-3), body to world
geometry_msgs/Vector3 body_rate       # [rad/s], body frame
float32 thrust                         # collective thrust, in the unit that thrust_mode says

# Not in mavros_msgs/AttitudeTarget: how `thrust` is meant. The default (0) is the
# MAVROS convention, normalised.
uint8 thrust_mode
uint8 THRUST_NORMALISED = 0  # thrust in [0, 1]: the fraction of the largest thrust 4 k w_max^2 (linear in N)
uint8 THRUST_ABSOLUTE = 1    # thrust in [0, 4 k w_max^2] N
