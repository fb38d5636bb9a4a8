# One active fault of a vehicle (docs/faults.md; the fault types and their values are
# those of the ~inject_fault service and of the `faults` schedule parameter).
#
# target:   "rotor/1" .. "rotor/4", "imu", "odometry_sensor", "gnss", "baro", "mag", "range"
# type:     "off", "stuck", "efficiency", "time_constant", "bias", "noise_scale",
#           "delay", "intermittent", "garbage"
# value:    the fault's values (empty for a type without one), units as the type's
#           (rad/s for a rotor's stuck speed, s for a time constant or a delay, the
#           target's axes for a bias)
# since:    simulated time of the fault's first step [s]
# duration: how long it acts [s of simulated time]; 0 = until cleared
string target
string type
float64[] value
float64 since
float64 duration
