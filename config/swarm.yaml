# quadcopter_sim swarm node (quadcopter_sim_swarm): the keys of the swarm itself, in
# the node's private namespace. Every key of config/default.yaml is read there too
# and is shared by every vehicle (launch/swarm.launch loads default.yaml first, then
# config/controller.yaml into controller/, then this file). Each vehicle gets the
# single node's topics, services and frames under /<name>/ (see the README, "Swarm").

# The vehicles, by name (a letter, then letters, digits or _). Either this list...
#vehicles: [alpha, bravo, charlie]
# ...or the grid shorthand (not both):
grid:
  #count: 4           # N vehicles, named <name_prefix>0 .. <name_prefix>N-1. No default: give vehicles or
                      # grid/count (launch/swarm.launch sets it from its count argument; count:="" leaves it out)
  name_prefix: uav    # optional; default uav
  spacing: 2.0        # distance between neighbours [m]; optional; default 2.0. Only for grid/count: a vehicles
                      # list starts at initial_position (shared, or overrides/<name>/initial_position)
  columns: 0          # vehicles per row (along x; rows along y); optional; default 0 = ceil(sqrt(N)), a square
  origin: [0.0, 0.0, 0.0]  # initial_position of the first vehicle [m]; optional; default [0, 0, 0]
  # On the grid, vehicle i starts at origin + spacing (i mod columns, i div columns, 0);
  # its overrides/<name>/initial_position still wins.

# Per-vehicle values of ANY vehicle key (those of config/default.yaml, and controller/...),
# laid over the shared ones key by key. A bad value stops the node naming the vehicle
# and this key, e.g. /swarm/overrides/uav2/mass. Optional; default none.
# The random generators: a vehicle without a seed of its own (overrides/<name>/seed)
# gets the shared seed plus its index in the fleet's list (uav0: seed, uav1: seed + 1,
# ..., the same in every process of a fleet), so no two vehicles share their noise; a
# single node given that seed draws the same samples.
overrides: {}
#overrides:
#  uav2: {mass: 0.6, initial_rpy: [0.0, 0.0, 1.57]}
#  uav3: {controller: {enabled: false}}   # flown by rotor-speed commands from outside

# In-process controllers (the core's FlightController, as quadcopter_sim_controller
# runs it): one per vehicle, from its true state, reading the controller node's
# topics under /<name>/: setpoint (geometry_msgs/PoseStamped, world frame), cmd_vel,
# cmd_vel_stamped, attitude_target, cmd_rotor_speeds; services /<name>/controller/arm
# and /<name>/controller/disarm. A vehicle stands on the ground (its initial rotor
# speeds) until its controller is armed (by the first input, arm_on_first_setpoint).
# Every key of config/controller.yaml is read under controller/ (gains, limits,
# timeouts/*, landing/*, arm_on_first_setpoint, cmd_vel_frame), per vehicle
# overridable (overrides/<name>/controller/...); the vehicle parameters are the
# vehicle's own (vehicle_parameters is not used).
controller:
  enabled: true       # optional; default false. With false, /<name>/command/rotor_speeds flies it
  rate: 100.0         # control steps per simulated second [Hz], a whole divisor of physics_rate;
                      # optional; default odom_rate (an external controller answers each odom)
# In lockstep, the vehicles without a controller pace the periods (at least one is needed).

# Vehicle-vehicle contacts: each vehicle a sphere of radius `radius` about its centre
# of mass; two touch when their centres are closer than 2 radius. Only between vehicles
# of one process (a fleet split over processes has no contacts across them).
contacts:
  enabled: false      # optional; default false
  radius: 0.3         # [m], > 0; optional; default 0.3 (Table 1's arm is 0.225 m)
  response: none      # none (count only) | crash (both rotors stop, commands refused until
                      # sim/reset; they fall) | push (elastic: momentum and energy kept);
                      # optional; default none

# A fleet split over several swarm processes under one master: every process reads the
# same list, checks every vehicle, and runs only those selected here (launch/fleet.launch).
select:
  first: 0            # index of the first vehicle in the list; optional; default 0
  #count: 10          # how many from `first`; optional; default all the rest
  name_prefix: ""     # only names starting with this; optional; default "" (all)

# The own recording, as the single node's record/ keys (README, parameter table): every
# vehicle's outputs of this process into ONE bag (/<name>/odom, /<name>/imu, ..., one
# /tf per period with every vehicle), losslessly at any real-time factor and in every
# time mode; complete when the node stops. A key of the whole swarm (not per vehicle).
record:
  path: ""            # the bag's path; optional; default "" = no recording
                      # (launch/swarm.launch: record_outputs:=<path>)
  #topics: [odom, imu, tf, rotor_speeds]   # any of odom, imu, tf, rotor_speeds, odometry_sensor,
                      # markers, clock; optional; default these four (+ odometry_sensor when a
                      # vehicle has it enabled)
