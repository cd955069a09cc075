// Declarations of the pieces of the aerograsp._core extension module.
//
// Each bind_*() adds the classes and functions of one header of include/aerograsp/ to the
// module. module.cpp calls them in the order below: a later piece may use types bound by
// an earlier one (every piece needs the error translation of bind_errors, the maneuvers
// need VehicleParams, GripperParams and FlatState, ...).
#pragma once

#include <pybind11/pybind11.h>

void bind_errors(pybind11::module_& m);     // errors.hpp: exception classes and translation
void bind_vehicle(pybind11::module_& m);    // vehicle.hpp
void bind_limits(pybind11::module_& m);     // flight_limits.hpp, vehicle_presets.hpp
void bind_gripper(pybind11::module_& m);    // gripper.hpp
void bind_flatness(pybind11::module_& m);   // flatness.hpp (+ vectorised flat_to_full_states)
void bind_maneuvers(pybind11::module_& m);  // maneuver.hpp, horizontal_/vertical_maneuver.hpp
void bind_transfer(pybind11::module_& m);   // bspline.hpp, transfer.hpp
void bind_simulation(pybind11::module_& m); // controller.hpp, simulator.hpp, simulation.hpp
void bind_planner(pybind11::module_& m);    // plan.hpp, planner.hpp, sampling.hpp
void bind_replanning(pybind11::module_& m); // target_estimator.hpp, replanner.hpp, replanning_simulation.hpp
