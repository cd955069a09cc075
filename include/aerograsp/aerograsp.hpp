// aerograsp: minimum-time aerial grasping of a moving target (Spica et al., IROS 2012).
// The facade: include this header to get the whole C++ API.
#pragma once

#include "aerograsp/bspline.hpp"
#include "aerograsp/controller.hpp"
#include "aerograsp/errors.hpp"
#include "aerograsp/feasibility.hpp"
#include "aerograsp/flatness.hpp"
#include "aerograsp/gripper.hpp"
#include "aerograsp/horizontal_maneuver.hpp"
#include "aerograsp/maneuver.hpp"
#include "aerograsp/piecewise_polynomial.hpp"
#include "aerograsp/plan.hpp"
#include "aerograsp/planner.hpp"
#include "aerograsp/replanner.hpp"
#include "aerograsp/replanning_simulation.hpp"
#include "aerograsp/sampling.hpp"
#include "aerograsp/simulation.hpp"
#include "aerograsp/simulator.hpp"
#include "aerograsp/target_estimator.hpp"
#include "aerograsp/transfer.hpp"
#include "aerograsp/vehicle.hpp"
#include "aerograsp/vertical_maneuver.hpp"
