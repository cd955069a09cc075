// The extension module aerograsp._core: the C++ core bound to Python (numpy in and out).
// The Python package aerograsp re-exports everything defined here.
#include "bindings.hpp"

#ifndef AEROGRASP_VERSION
#define AEROGRASP_VERSION "unknown"
#endif

PYBIND11_MODULE(_core, m) {
    m.doc() =
        "C++ core of aerograsp: quadrotor model, differential flatness, gripper-closure "
        "maneuvers and transfer trajectories (Spica et al.). SI units, world frame z up.";
    m.attr("__version__") = AEROGRASP_VERSION;

    bind_errors(m);
    bind_vehicle(m);
    bind_limits(m);
    bind_gripper(m);
    bind_flatness(m);
    bind_maneuvers(m);
    bind_transfer(m);
    bind_planner(m);
    bind_simulation(m);
    bind_replanning(m);
}
