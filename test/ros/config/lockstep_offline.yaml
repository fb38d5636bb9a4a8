# Lockstep run that the offline simulator must reproduce exactly: motor lag on,
# ground off, a tilted start.
lockstep: true
publish_clock: true
lockstep_period: 0.01
motor_time_constant: 0.02
ground: {enabled: false}
initial_position: [0.5, -0.5, 2.0]
initial_rpy: [0.05, -0.03, 0.4]
initial_rotor_speeds: [620.0, 620.0, 620.0, 620.0]
# Noise on, so that the comparison also proves the sensor models reproducible.
seed: 42
imu:
  gyroscope: {noise_density: [8.7e-5, 8.7e-5, 8.7e-5], bias_random_walk: [1.0e-5, 1.0e-5, 1.0e-5],
              turn_on_bias_stddev: [0.01, 0.01, 0.01]}
  accelerometer: {noise_density: [3.9e-3, 3.9e-3, 3.9e-3], turn_on_bias_stddev: [0.05, 0.05, 0.05]}
  orientation_noise: [0.001, 0.001, 0.002]
odometry_sensor: {enabled: true, rate: 50.0, position_noise: [0.01, 0.01, 0.02]}
wind: [0.5, -0.2, 0.0]
# The sensor suite too: the barometer delayed by 20 physics steps, the GNSS by 120 (PX4's
# 0.12 s) with its antenna away from the centre of mass, the magnetometer noisy and turned.
baro: {enabled: true, rate: 50.0, delay: 0.02}
gnss: {enabled: true, rate: 5.0, delay: 0.12, frame: gnss_antenna, position: [0.1, 0.0, 0.05]}
mag: {enabled: true, rate: 50.0, noise: [2.0e-7, 2.0e-7, 2.0e-7], frame: mag_link, rpy: [0.0, 0.0, 0.3]}
range: {enabled: true, rate: 50.0, noise: 0.01}
# A fault schedule (docs/faults.md): rotor/2 at 70 % from 0.5 s for 0.6 s, the barometer
# biased from 0.8 s for 0.4 s, rotor/4's motor slower from 1.2 s (its start and the
# barometer's end at one step), so that the comparison also proves the schedule
# reproducible (and the faults topic in the bag).
faults:
  - {at: 0.5, target: rotor/2, type: efficiency, value: 0.7, duration: 0.6}
  - {at: 0.8, target: baro, type: bias, value: 50.0, duration: 0.4}
  - {at: 1.2, target: rotor/4, type: time_constant, value: 0.05}
