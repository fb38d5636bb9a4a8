# The arming test: nothing flies until ~arm is called.
arm_on_first_setpoint: false
