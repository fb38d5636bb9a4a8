# quadcopter_sim reference controller: gains and limits (private namespace of the
# controller node, quadcopter_sim_controller). Every key is optional: an absent key
# takes the value shown here (the controller's parameter table; a test keeps this
# file equal to it). The loops are PD laws; each pair (kp, kd) below makes a
# second-order loop with natural frequency sqrt(kp) [rad/s] and damping ratio
# kd / (2 sqrt(kp)); the defaults are critically damped (ratio 1), the attitude
# loop about four times faster than the position loop. See the README ("Tuning").

# Where the vehicle parameters (gravity, mass, arm_length, thrust_coefficient,
# torque_coefficient, inertia/xx|yy|zz, max_rotor_speed; the keys and units of
# config/default.yaml) are read. Relative names are resolved in the controller's
# namespace, so the default "sim" is the simulator node next to it; "/a/b" is
# absolute; "~vehicle" reads them from the controller's own private namespace
# (e.g. to fly with a deliberately wrong model). Absent vehicle keys are Table 1 of
# the paper, as for the simulator. Default sim.
vehicle_parameters: sim

position:            # position/velocity PD -> desired acceleration a_d = kp e - kd v (world frame)
  kp_xy: 4.0         # horizontal position gain [1/s^2] (natural frequency 2 rad/s)
  kd_xy: 4.0         # horizontal velocity gain [1/s] (damping ratio 1 with kp_xy = 4)
  kp_z: 6.25         # vertical position gain [1/s^2] (natural frequency 2.5 rad/s)
  kd_z: 5.0          # vertical velocity gain [1/s] (damping ratio 1 with kp_z = 6.25)

attitude:            # Euler-angle PD -> torque tau = I (kp (eta_d - eta) - kd d(eta)/dt)
  kp_roll_pitch: 100.0  # roll and pitch angle gain [1/s^2] (natural frequency 10 rad/s)
  kd_roll_pitch: 20.0   # roll and pitch rate gain [1/s] (damping ratio 1)
  kp_yaw: 16.0          # yaw angle gain [1/s^2] (natural frequency 4 rad/s)
  kd_yaw: 8.0           # yaw rate gain [1/s] (damping ratio 1)

limits:
  max_tilt: 0.5                   # largest commanded roll or pitch, and tilt of the thrust [rad], in (0, pi/2)
  max_vertical_acceleration: 5.0  # |desired vertical acceleration| limit [m/s^2], in (0, gravity)
