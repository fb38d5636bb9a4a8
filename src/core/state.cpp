#include "quadcopter_sim/state.h"

// State::isValid() is defined inline in the header: the simulator calls it every step.
