// vehicle.hpp: VehicleParams, the allocation matrix of eq. (1), rigid-body dynamics (2)-(3).
#include "aerograsp/model/vehicle.hpp"

#include <sstream>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include "bindings.hpp"
#include "numpy_helpers.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using aerograsp::RigidBodyState;
using aerograsp::RigidBodyStateDot;
using aerograsp::VehicleParams;

namespace {

// Inertia from a (3,) diagonal [Jxx, Jyy, Jzz] or a full (3, 3) matrix, kg m^2.
Eigen::Matrix3d inertia_from(const py::object& value) {
    const auto a = aerograsp::python::DoubleArray::ensure(value);
    if (a && a.ndim() == 1 && a.shape(0) == 3) {
        return Eigen::Vector3d(a.at(0), a.at(1), a.at(2)).asDiagonal();
    }
    if (a && a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) {
        Eigen::Matrix3d J;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) J(i, j) = a.at(i, j);
        return J;
    }
    throw aerograsp::InvalidParameter("vehicle.inertia",
                                      "expected a diagonal [Jxx, Jyy, Jzz] or a 3x3 matrix");
}

std::string repr(const VehicleParams& v) {
    std::ostringstream s;
    s.precision(10);
    s << "VehicleParams(mass=" << v.mass << ", inertia=[";
    for (int i = 0; i < 3; ++i) {
        s << (i ? ", [" : "[");
        for (int j = 0; j < 3; ++j) s << (j ? ", " : "") << v.inertia(i, j);
        s << "]";
    }
    s << "], arm_length=" << v.arm_length << ", k_f=" << v.k_f << ", k_m=" << v.k_m
      << ", rotor_speed_min=" << v.rotor_speed_min << ", rotor_speed_max=" << v.rotor_speed_max
      << ", gravity=" << v.gravity << ")";
    return s.str();
}

void bind_params(py::module_& m) {
    const VehicleParams d = aerograsp::default_vehicle();
    py::class_<VehicleParams>(m, "VehicleParams",
                              "Physical parameters of the quadrotor (SI units). Not validated on "
                              "construction: call validate().")
        .def(py::init([](double mass, const py::object& inertia, double arm_length, double k_f,
                         double k_m, double rotor_speed_min, double rotor_speed_max, double gravity) {
                 VehicleParams v = aerograsp::default_vehicle();
                 v.mass = mass;
                 if (!inertia.is_none()) v.inertia = inertia_from(inertia);
                 v.arm_length = arm_length;
                 v.k_f = k_f;
                 v.k_m = k_m;
                 v.rotor_speed_min = rotor_speed_min;
                 v.rotor_speed_max = rotor_speed_max;
                 v.gravity = gravity;
                 return v;
             }),
             py::kw_only(), "mass"_a = d.mass, "inertia"_a = py::none(), "arm_length"_a = d.arm_length,
             "k_f"_a = d.k_f, "k_m"_a = d.k_m, "rotor_speed_min"_a = d.rotor_speed_min,
             "rotor_speed_max"_a = d.rotor_speed_max, "gravity"_a = d.gravity,
             "Every value defaults to the default vehicle's (default_vehicle()); inertia is a "
             "diagonal [Jxx, Jyy, Jzz] or a full 3x3 matrix, kg m^2 (None: the default's).")
        .def_readwrite("mass", &VehicleParams::mass, "kg")
        .def_property(
            "inertia", [](const VehicleParams& v) { return v.inertia; },
            [](VehicleParams& v, const py::object& value) { v.inertia = inertia_from(value); },
            "kg m^2, body frame, (3, 3); assign a (3, 3) matrix or a diagonal [Jxx, Jyy, Jzz]. "
            "Reading returns a copy.")
        .def_readwrite("arm_length", &VehicleParams::arm_length, "m, l in eq. (1)")
        .def_readwrite("k_f", &VehicleParams::k_f, "N/(rad/s)^2, rotor thrust F_i = k_f w_i^2")
        .def_readwrite("k_m", &VehicleParams::k_m, "N m/(rad/s)^2, rotor drag moment M_i = k_m w_i^2")
        .def_readwrite("rotor_speed_min", &VehicleParams::rotor_speed_min, "rad/s, w_min > 0")
        .def_readwrite("rotor_speed_max", &VehicleParams::rotor_speed_max, "rad/s, w_max > w_min")
        .def_readwrite("gravity", &VehicleParams::gravity, "m/s^2")
        .def("validate", &VehicleParams::validate,
             "Raise InvalidParameterError (field 'vehicle.<name>') unless every parameter is "
             "finite, mass > 0, inertia symmetric positive-definite, l, k_f, k_m > 0, "
             "0 < w_min < w_max and hover is feasible: m g in [4 k_f w_min^2, 4 k_f w_max^2].")
        .def("thrust_to_weight", &VehicleParams::thrust_to_weight,
             "Thrust-to-weight ratio at full rotor speed, 4 k_f w_max^2 / (m g).")
        .def("hover_rotor_speed", &VehicleParams::hover_rotor_speed,
             "Rotor speed at which the four rotors together balance gravity, rad/s.")
        .def("__copy__", [](const VehicleParams& v) { return v; })
        .def("__deepcopy__", [](const VehicleParams& v, const py::object&) { return v; }, "memo"_a)
        .def("__repr__", &repr);

    m.def("default_vehicle", &aerograsp::default_vehicle,
          "The documented default vehicle preset (a 1 kg quadrotor; see vehicle.cpp for sources).");
}

void bind_rigid_body(py::module_& m) {
    py::class_<RigidBodyState>(m, "RigidBodyState",
                               "Rigid-body state of eq. (2)-(3), in W except omega (body frame B).")
        .def(py::init([](const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                         const Eigen::Matrix3d& attitude, const Eigen::Vector3d& omega) {
                 return RigidBodyState{position, velocity, attitude, omega};
             }),
             py::kw_only(), "position"_a = Eigen::Vector3d::Zero().eval(),
             "velocity"_a = Eigen::Vector3d::Zero().eval(),
             "attitude"_a = Eigen::Matrix3d::Identity().eval(), "omega"_a = Eigen::Vector3d::Zero().eval())
        .def_readwrite("position", &RigidBodyState::position, "m, W, (3,)")
        .def_readwrite("velocity", &RigidBodyState::velocity, "m/s, W, (3,)")
        .def_readwrite("attitude", &RigidBodyState::attitude, "R = W_R_B, (3, 3)")
        .def_readwrite("omega", &RigidBodyState::omega, "rad/s, body rates in B, (3,)");

    py::class_<RigidBodyStateDot>(m, "RigidBodyStateDot", "Time derivative of a RigidBodyState.")
        .def(py::init([] {
            return RigidBodyStateDot{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                     Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero()};
        }))
        .def_readwrite("velocity", &RigidBodyStateDot::velocity, "dr/dt, m/s, (3,)")
        .def_readwrite("acceleration", &RigidBodyStateDot::acceleration, "d2r/dt2, m/s^2, eq. (2), (3,)")
        .def_readwrite("attitude_rate", &RigidBodyStateDot::attitude_rate, "dR/dt = R [omega]x, 1/s, (3, 3)")
        .def_readwrite("omega_dot", &RigidBodyStateDot::omega_dot, "rad/s^2, eq. (3), (3,)");

    m.def("dynamics", &aerograsp::dynamics, "vehicle"_a, "state"_a, "thrust"_a, "torque"_a,
          "Right-hand side of eq. (2)-(3) for thrust u1 (N) and body torque tau (N m).");
}

}  // namespace

void bind_vehicle(py::module_& m) {
    bind_params(m);

    m.def("allocation_matrix", &aerograsp::allocation_matrix, "vehicle"_a,
          "Allocation matrix A of eq. (1), (4, 4): (u1, u2, u3, u4) = A (w1^2, w2^2, w3^2, w4^2).");
    m.def("wrench_from_rotor_speeds", &aerograsp::wrench_from_rotor_speeds, "vehicle"_a,
          "rotor_speeds"_a,
          "Thrust u1 (N) and body torques (u2, u3, u4) (N m), as a (4,) array, produced by the "
          "rotor speeds w (rad/s).");
    m.def("squared_rotor_speeds", &aerograsp::squared_rotor_speeds, "vehicle"_a, "thrust"_a, "torque"_a,
          "Squared rotor speeds A^-1 u, (rad/s)^2, for thrust u1 (N) and torque tau (N m); "
          "entries are negative when the wrench is not producible.");
    m.def("signed_sqrt", &aerograsp::signed_sqrt, "squared"_a,
          "sign(s) sqrt(|s|) of squared rotor speeds s: negative entries stay below w_min, not NaN.");
    m.def("rotor_speeds_from_wrench", &aerograsp::rotor_speeds_from_wrench, "vehicle"_a, "thrust"_a,
          "torque"_a, "Rotor speeds (rad/s, signed as in signed_sqrt) for the wrench (u1, tau).");

    bind_rigid_body(m);

    m.def("hat", &aerograsp::hat, "a"_a, "Skew-symmetric matrix [a]x with [a]x b = a x b.");
    m.def("vee", &aerograsp::vee, "m"_a, "Inverse of hat() for a (nearly) skew-symmetric matrix.");
}
