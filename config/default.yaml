# quadcopter_sim: default parameters (private namespace of the node).
# Model parameters are Table 1 of the paper (Luukkonen, "Modelling and control of
# quadcopter"). Every key is optional: an absent key takes the value shown here (the
# node's parameter table; a test keeps this file equal to it), and the node's start-up
# line lists the keys that did. launch/sim.launch loads this file first and then the
# user's file on top of it.

# --- Model (eqs. 6-11, 21) ---
gravity: 9.81                 # g [m/s^2]
mass: 0.468                   # m [kg]
arm_length: 0.225             # l, rotor axis to centre of mass [m]
thrust_coefficient: 2.980e-6  # k, rotor thrust f = k w^2 (eq. 6) [N s^2/rad^2]
torque_coefficient: 1.140e-7  # b, rotor drag torque tau_M = b w^2 (eq. 6) [N m s^2/rad^2]
rotor_inertia: 3.357e-5       # I_M, rotor inertia of the I_M dw/dt yaw torque (eq. 6) [kg m^2]
# gyro_rotor_inertia: 3.357e-5  # I_r of the gyroscopic term (eq. 11) [kg m^2]; unset = rotor_inertia
inertia:                      # principal moments of inertia (eq. 5) [kg m^2]
  xx: 4.856e-3
  yy: 4.856e-3
  zz: 8.801e-3
linear_drag:                  # A_x, A_y, A_z, air drag -A v / m (eq. 21) [kg/s]
  x: 0.25
  y: 0.25
  z: 0.25
motor_time_constant: 0.0      # first-order motor lag [s]; 0 = ideal motors, as in the paper
max_rotor_speed: 1000.0       # rotor commands are clamped to [0, max] [rad/s]
model: newton_euler           # rotational dynamics: newton_euler (quaternion, eqs. 9-11) or euler_lagrange (eqs. 13-20)
integrator: rk4               # fixed-step integrator: rk4 or euler (first order, for comparison)

# --- Ground plane (not in the paper; see docs/model.md) ---
ground:
  enabled: true               # a horizontal ground plane exists
  height: 0.0                 # its z in the world frame [m]

# --- Timing ---
physics_rate: 1000.0          # physics steps per second of simulated time [Hz], 10..100000
odom_rate: 100.0              # odom publication rate [Hz], <= physics_rate
imu_rate: 200.0               # imu publication rate [Hz], <= physics_rate
# tf_rate: 100.0              # world -> body tf rate [Hz]; unset = odom_rate
# rotor_speeds_rate: 100.0    # rotor_speeds rate [Hz]; unset = odom_rate
command_timeout: 0.0          # [s] of simulated time without a valid command before the command becomes zero; 0 = never

# --- Frames (tf2 frame ids) ---
world_frame: world            # ENU world frame, z up
base_frame: base_link         # FLU body frame at the centre of mass

# --- Initial state ---
initial_position: [0.0, 0.0, 0.0]  # [x, y, z] in the world frame [m]; z must not be below ground/height
initial_rpy: [0.0, 0.0, 0.0]       # [roll phi, pitch theta, yaw psi], Z-Y-X (eq. 3) [rad]
initial_rotor_speeds: [0.0, 0.0, 0.0, 0.0]  # rotor speeds and command at start [rad/s]

# --- Time (see docs/time.md) ---
publish_clock: false          # the node is the time source: publishes /clock (set /use_sim_time true; sim.launch does)
clock_rate: 1000.0            # /clock messages per simulated second [Hz], <= physics_rate
clock_wall_rate: 0.0          # > 0: /clock faster than real time at most this many per wall second [Hz], in lockstep once per period; 0 = at clock_rate (sim.launch: 10000)
real_time_factor: 1.0         # simulated seconds per wall-clock second; 0 = as fast as possible without losing messages
lossless_real_time_factor: 5.0      # the factor that real_time_factor 0 runs at (measured lossless with rosbag record; docs/benchmarks.md)
start_paused: false           # start paused (services ~pause / ~unpause)
lockstep: false               # advance only when a command arrives, by lockstep_period, then publish and wait
lockstep_period: 0.01         # simulated time per command in lockstep [s]; a whole number of physics steps
output_queue_size: 1000       # publisher queue length [messages], 1..1000000

# --- Sensors and disturbances (all off by default). Model and presets: docs/noise.md ---
seed: 0                       # seeds every random generator of the node; same seed, same samples; ~reset re-seeds
noise_enabled: true           # sensor noise as configured; false = every sensor reads the truth (also a dynamic_reconfigure knob)
imu:                          # IMU noise per axis [x, y, z], body frame; all zero = the paper's noise-free model
  gyroscope:
    noise_density: [0.0, 0.0, 0.0]        # white noise [rad/s/sqrt(Hz)]; per-sample std dev = density * sqrt(imu_rate)
    bias_random_walk: [0.0, 0.0, 0.0]     # bias random walk [rad/s^2/sqrt(Hz)]
    turn_on_bias: [0.0, 0.0, 0.0]         # fixed turn-on bias [rad/s]
    turn_on_bias_stddev: [0.0, 0.0, 0.0]  # random turn-on bias, drawn at start and reset [rad/s]
    scale_factor_error: [0.0, 0.0, 0.0]   # reads (1 + s) * truth [1]
  accelerometer:
    noise_density: [0.0, 0.0, 0.0]        # [m/s^2/sqrt(Hz)]
    bias_random_walk: [0.0, 0.0, 0.0]     # [m/s^3/sqrt(Hz)]
    turn_on_bias: [0.0, 0.0, 0.0]         # [m/s^2]
    turn_on_bias_stddev: [0.0, 0.0, 0.0]  # [m/s^2]
    scale_factor_error: [0.0, 0.0, 0.0]   # [1]
  orientation_noise: [0.0, 0.0, 0.0]      # orientation error about world x, y, z [rad], std dev
  frame: ''                   # '' = base_frame (at the centre of mass, body axes)
  position: [0.0, 0.0, 0.0]   # in the base frame [m]: the lever arm
  rpy: [0.0, 0.0, 0.0]        # axes in the base frame, Z-Y-X [rad]
odometry_sensor:              # optional noisy odometry on odometry_sensor/odom (odom stays ground truth)
  enabled: false
  rate: 100.0                 # [Hz], <= physics_rate
  position_noise: [0.0, 0.0, 0.0]          # world frame [m], std dev
  attitude_noise: [0.0, 0.0, 0.0]          # about world x, y, z [rad], std dev
  linear_velocity_noise: [0.0, 0.0, 0.0]   # body frame [m/s], std dev
  angular_velocity_noise: [0.0, 0.0, 0.0]  # body frame [rad/s], std dev
  frame: ''                   # '' = base_frame; its odom's child_frame_id
  position: [0.0, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
# The sensor suite (docs/sensors.md, models in docs/noise.md). Each sensor is off
# unless enabled; <sensor>/delay is simulated time from measurement to publication (a
# whole number of physics steps), the message keeps the measurement's stamp.
# <sensor>/frame, /position, /rpy: where it sits in the body (the lever arm is physics:
# the IMU reads the centripetal term, the antenna moves with R (nu x r)); a frame other
# than base_frame is published on /tf_static.
geodetic_origin: [47.397742, 8.545594, 488.0]  # [lat deg, lon deg, alt m above WGS-84] of the world frame's origin (ENU)
gnss:                         # gnss/fix (sensor_msgs/NavSatFix) and gnss/vel (TwistWithCovarianceStamped, ENU)
  enabled: false
  rate: 10.0                  # [Hz]
  delay: 0.0                  # [s]
  horizontal_noise: 0.5       # white position noise, east and north [m] (u-blox NEO-M8N class, docs/noise.md)
  vertical_noise: 1.0         # white, up [m]
  horizontal_drift: 2.0       # Gauss-Markov error, stationary std dev, east and north [m]
  vertical_drift: 4.0         # Gauss-Markov, up [m]
  correlation_time: 60.0      # tau of the Gauss-Markov error [s]
  horizontal_velocity_noise: 0.05  # [m/s]
  vertical_velocity_noise: 0.1     # [m/s]
  frame: ''                   # '' = base_frame
  position: [0.0, 0.0, 0.0]   # antenna in the base frame [m]
  rpy: [0.0, 0.0, 0.0]        # [rad]
baro:                         # baro/pressure (sensor_msgs/FluidPressure), ISA pressure at its altitude
  enabled: false
  rate: 50.0                  # [Hz], <= physics_rate
  delay: 0.0                  # [s]
  noise: 1.2                  # white noise std dev [Pa] (MS5611 RMS resolution)
  bias_random_walk: 0.1       # bias random walk [Pa/sqrt(s)]
  turn_on_bias: 0.0           # bias at start and reset [Pa]
  sea_level_pressure: 101325.0     # p0 of the International Standard Atmosphere [Pa]
  sea_level_temperature: 288.15    # T0 [K]
  frame: ''
  position: [0.0, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
mag:                          # mag (sensor_msgs/MagneticField) [T], sensor frame
  enabled: false
  rate: 50.0                  # [Hz]
  delay: 0.0                  # [s]
  declination: 0.05969026041820607   # 3.42 deg east: WMM2025 at the default origin [rad]
  inclination: 1.1082840750163994    # 63.50 deg down [rad]
  intensity: 4.8318e-05              # [T]
  noise: [0.0, 0.0, 0.0]             # white noise std dev per axis [T]
  hard_iron: [0.0, 0.0, 0.0]         # constant bias, sensor frame [T]
  soft_iron: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]  # 3x3 row-major S: reads S R^T B + hard_iron
  frame: ''
  position: [0.0, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
range:                        # range (sensor_msgs/Range) to the plane z = ground/height, REP 117
  enabled: false
  rate: 50.0                  # [Hz]
  delay: 0.0                  # [s]
  min_range: 0.2              # closer reads -Inf [m]
  max_range: 40.0             # farther, or no return, reads +Inf [m]
  field_of_view: 0.008        # [rad]
  radiation_type: 1           # 0 ultrasound, 1 infrared
  noise: 0.0                  # white noise std dev [m]
  frame: range_link
  position: [0.0, 0.0, 0.0]
  rpy: [0.0, 1.5707963267948966, 0.0]  # the ray is the frame's +x: looking down
wind: [0.0, 0.0, 0.0]         # constant wind, world frame [m/s]; enters the drag of eq. (21); also topic "wind"
wrench_duration: 0.0          # how long a wrench on topic "external_wrench" acts [s]; 0 = until the next one

# --- Visualisation ---
markers:
  enabled: false              # publish the airframe (arms, rotors by spin direction, thrust arrows) on "markers"
  rate: 20.0                  # [Hz]

# --- Plausibility: inputs beyond these (set_state, wind, external wrench) are
# rejected with a reason; generous, far beyond what the vehicle can do ---
limits:
  max_position: 100000.0      # largest |position| [m]
  max_velocity: 1000.0        # largest |velocity| [m/s]
  max_body_rate: 1000.0       # largest |body rate| [rad/s]
  max_wind: 200.0             # largest |wind| [m/s]
  max_external_force: 10000.0 # largest |external force| [N]
  max_external_torque: 1000.0 # largest |external torque| [N m]

# --- Faults to test against (docs/faults.md): each entry acts from the physics step
# of `at` [s of simulated time] for `duration` [s] (0 or absent = until
# ~clear_faults); target rotor/1..rotor/4, imu, odometry_sensor, gnss, baro, mag,
# range; type and value as the ~inject_fault service (value: a number, a list, or
# absent for none). For example:
#   faults:
#     - {at: 5.0, target: rotor/2, type: efficiency, value: 0.5}
#     - {at: 8.0, target: imu, type: bias, value: [0.1, 0, 0, 0, 0, 0], duration: 2.0}
faults: []
