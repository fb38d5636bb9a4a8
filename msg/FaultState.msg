# The faults acting on a vehicle (topic `faults`, latched): published at the start and
# whenever the set changes (a fault starts, ends, is replaced or cleared, a reset).
#
# header.stamp: the simulation time of the step from which this set acts.
# header.frame_id: the vehicle's base frame.
# active: in the order the faults started; empty when nothing has failed.
std_msgs/Header header
FaultEntry[] active
