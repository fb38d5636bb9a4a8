// Reading a parameter tree: now part of the parameter toolkit (parameter_table.h),
// kept so that code including this header keeps building.
#pragma once

#include "quadcopter_sim/ros/parameter_table.h"
