# quadcopter_sim reference controller: gains and limits (private namespace of the
# controller node, quadcopter_sim_controller). Every key is optional: an absent key
# takes the value shown here (the controller's parameter table; a test keeps this
# file equal to it). The controller is a cascade of
# P loops (position -> velocity -> attitude + thrust -> body rates -> torques ->
# rotor speeds); each pair (kp, kd) below is two adjacent loops: the outer loop's
# gain is kp/kd [1/s], the inner loop's kd [1/s]. Together they make a second-order
# loop with natural frequency sqrt(kp) [rad/s] and damping ratio kd / (2 sqrt(kp));
# the defaults are critically damped (ratio 1), the attitude pair about four times
# faster than the position pair. See the README ("Command levels", "Tuning").

# Where the vehicle parameters (gravity, mass, arm_length, thrust_coefficient,
# torque_coefficient, inertia/xx|yy|zz, max_rotor_speed; the keys and units of
# config/default.yaml) are read. Relative names are resolved in the controller's
# namespace, so the default "sim" is the simulator node next to it; "/a/b" is
# absolute; "~vehicle" reads them from the controller's own private namespace
# (e.g. to fly with a deliberately wrong model). Absent vehicle keys are Table 1 of
# the paper, as for the simulator (linear_drag/*, rotor_inertia and
# gyro_rotor_inertia too, which the velocity and rate loops compensate). The vehicle's
# plausibility bounds are read there too, limits/max_position [m], limits/max_velocity
# [m/s] and limits/max_body_rate [rad/s] (defaults 100000, 1000, 1000, as in
# config/default.yaml): a message beyond them (a setpoint farther from the origin than
# max_position, a velocity above max_velocity, a body rate on any axis or a yaw rate
# above max_body_rate) is rejected and counted under its level, as the simulator
# rejects a set_state beyond them. Default sim.
vehicle_parameters: sim

position:            # position loop v_d = (kp/kd) e, velocity loop a_d = kd (v_d - v) + (A/m) v (world frame)
  kp_xy: 4.0         # horizontal position gain of the pair [1/s^2] (natural frequency 2 rad/s; position loop 1 /s)
  kd_xy: 4.0         # horizontal velocity loop gain [1/s] (damping ratio 1 with kp_xy = 4)
  kp_z: 6.25         # vertical position gain of the pair [1/s^2] (natural frequency 2.5 rad/s; position loop 1.25 /s)
  kd_z: 5.0          # vertical velocity loop gain [1/s] (damping ratio 1 with kp_z = 6.25)

attitude:            # attitude loop nu_d = (kp/kd) * rotation vector of q^-1 q_d; rate loop
                     # tau = I kd (nu_d - nu) + nu x I nu + gyroscopic term (eq. (11) inverted)
  kp_roll_pitch: 100.0  # roll and pitch angle gain of the pair [1/s^2] (natural frequency 10 rad/s; attitude loop 5 /s)
  kd_roll_pitch: 20.0   # roll and pitch rate loop gain [1/s] (damping ratio 1; time constant 50 ms)
  kp_yaw: 16.0          # yaw angle gain of the pair [1/s^2] (natural frequency 4 rad/s; attitude loop 2 /s)
  kd_yaw: 8.0           # yaw rate loop gain [1/s] (damping ratio 1; time constant 125 ms)

limits:
  max_tilt: 0.5                   # largest commanded roll or pitch, and tilt of the thrust [rad], in (0, pi/2)
  max_vertical_acceleration: 5.0  # |desired vertical acceleration| limit [m/s^2], in (0, gravity)
  max_horizontal_speed: 5.0       # limit of the horizontal velocity setpoint (position loop, cmd_vel) [m/s], > 0; default 5
  max_vertical_speed: 3.0         # limit of |vertical velocity setpoint| [m/s], > 0; default 3
  max_roll_pitch_rate: 10.0       # limit of |p|, |q| of the body-rate setpoint [rad/s], > 0; default 10
  max_yaw_rate: 5.0               # limit of |r| of the body-rate setpoint and of the cmd_vel yaw rate [rad/s], > 0; default 5

# Command levels (README "Command levels"). The level in use is the one of the last
# message accepted. A level without a message for its timeout holds the position
# where it timed out; after timeouts/hold of holding the vehicle lands. Simulated
# seconds (the odometry's stamps); 0 = never.
timeouts:
  position: 0.0      # setpoint (PoseStamped) [s]; default 0: a setpoint holds until the next
  velocity: 0.5      # cmd_vel, cmd_vel_stamped [s]; default 0.5
  attitude: 0.5      # attitude_target with the attitude [s]; default 0.5
  body_rates: 0.5    # attitude_target with IGNORE_ATTITUDE [s]; default 0.5
  rotor_speeds: 0.5  # cmd_rotor_speeds [s]; default 0.5
  hold: 10.0         # holding before landing [s]; default 10; 0 = hold for ever

landing:             # landing: the setpoint descends at `speed`; landed = the thrust asked for is below
                     # landed_thrust_ratio m g and the speed below landed_speed for landed_time: then disarm
  speed: 0.5                # descent speed [m/s], > 0; default 0.5
  landed_thrust_ratio: 0.9  # [1], in (0, 1); default 0.9
  landed_speed: 0.1         # [m/s], > 0; default 0.1
  landed_time: 2.0          # [s], > 0; default 2

# Arming. Disarmed = zero rotor speed commands. ~arm / ~disarm (std_srvs/Trigger).
arm_on_first_setpoint: true  # the first message of any level after start arms; later arming is by ~arm; default true

# The frame of cmd_vel (geometry_msgs/Twist carries none): "body" = the heading frame
# (x forward along the yaw, z up; the tilt is ignored) or "world". Default body.
# cmd_vel_stamped takes the frame from its header (the odometry's world or body frame).
cmd_vel_frame: body
