// gripper.hpp: GripperParams, the grasp point O_G rigidly attached to the body (Sec. II).
#include "aerograsp/model/gripper.hpp"

#include <sstream>

#include <pybind11/eigen.h>

#include "bindings.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using aerograsp::GripperParams;

void bind_gripper(py::module_& m) {
    const GripperParams d;
    py::class_<GripperParams>(m, "GripperParams",
                              "Position of O_G in B in spherical coordinates, and the closure time "
                              "of the gripper. Not validated on construction: call validate().")
        .def(py::init([](double alpha, double beta, double rho, double grasp_time_min) {
                 return GripperParams{alpha, beta, rho, grasp_time_min};
             }),
             py::kw_only(), "alpha"_a = d.alpha, "beta"_a = d.beta, "rho"_a = d.rho,
             "grasp_time_min"_a = d.grasp_time_min)
        .def_readwrite("alpha", &GripperParams::alpha, "rad, azimuth of O_G in B")
        .def_readwrite("beta", &GripperParams::beta, "rad, zenith distance of O_G from z_B, in [0, pi]")
        .def_readwrite("rho", &GripperParams::rho, "m, distance |O_B O_G| > 0")
        .def_readwrite("grasp_time_min", &GripperParams::grasp_time_min,
                       "s, T_g^min > 0: time the gripper needs to close")
        .def("validate", &GripperParams::validate,
             "Raise InvalidParameterError (field 'gripper.<name>') unless every value is finite, "
             "beta in [0, pi], rho > 0 and grasp_time_min > 0.")
        .def("offset_body", &GripperParams::offset_body,
             "r_G^B = rho (sin b cos a, sin b sin a, cos b), m, (3,).")
        .def("position_world", &GripperParams::position_world, "position"_a, "attitude"_a,
             "O_G in W (m) for the body at `position` (m) with attitude R, eq. (5).")
        .def("velocity_world", &GripperParams::velocity_world, "velocity"_a, "attitude"_a, "omega"_a,
             "Velocity of O_G in W (m/s), eq. (4)/(6); omega is the body rate in B (rad/s).")
        .def("__copy__", [](const GripperParams& g) { return g; })
        .def("__deepcopy__", [](const GripperParams& g, const py::object&) { return g; }, "memo"_a)
        .def("__repr__", [](const GripperParams& g) {
            std::ostringstream s;
            s.precision(10);
            s << "GripperParams(alpha=" << g.alpha << ", beta=" << g.beta << ", rho=" << g.rho
              << ", grasp_time_min=" << g.grasp_time_min << ")";
            return s.str();
        });
}
