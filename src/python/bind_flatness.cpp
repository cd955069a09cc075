// flatness.hpp: the flatness map sigma -> (state, inputs), its inverse at a boundary, and a
// vectorised flat_to_full_states over N samples (numpy arrays in and out).
#include "aerograsp/model/flatness.hpp"

#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include "bindings.hpp"
#include "numpy_helpers.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using aerograsp::BoundaryState;
using aerograsp::FlatState;
using aerograsp::FullState;
using aerograsp::python::DoubleArray;

namespace {

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

void bind_flat_state(py::module_& m) {
    py::class_<FlatState>(m, "FlatState",
                          "Flat outputs and their derivatives at one instant: body position r (W) up "
                          "to snap, yaw psi (Z-Y-X Euler yaw) up to its second derivative.")
        .def(py::init([](const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                         const Eigen::Vector3d& acceleration, const Eigen::Vector3d& jerk,
                         const Eigen::Vector3d& snap, double yaw, double yaw_rate, double yaw_acc) {
                 return FlatState{position, velocity, acceleration, jerk, snap, yaw, yaw_rate, yaw_acc};
             }),
             py::kw_only(), "position"_a = kZero, "velocity"_a = kZero, "acceleration"_a = kZero,
             "jerk"_a = kZero, "snap"_a = kZero, "yaw"_a = 0.0, "yaw_rate"_a = 0.0, "yaw_acc"_a = 0.0)
        .def_readwrite("position", &FlatState::position, "m, W, (3,)")
        .def_readwrite("velocity", &FlatState::velocity, "m/s, W, (3,)")
        .def_readwrite("acceleration", &FlatState::acceleration, "m/s^2, W, (3,)")
        .def_readwrite("jerk", &FlatState::jerk, "m/s^3, W, (3,)")
        .def_readwrite("snap", &FlatState::snap, "m/s^4, W, (3,)")
        .def_readwrite("yaw", &FlatState::yaw, "rad")
        .def_readwrite("yaw_rate", &FlatState::yaw_rate, "rad/s")
        .def_readwrite("yaw_acc", &FlatState::yaw_acc, "rad/s^2");

    py::class_<FullState>(m, "FullState", "Everything the flat outputs determine: state, its derivatives and the inputs.")
        .def(py::init([] {
            return FullState{kZero,     kZero, kZero, Eigen::Matrix3d::Identity(), kZero, kZero, 0.0,
                             0.0,       kZero, Eigen::Vector4d::Zero()};
        }))
        .def_readwrite("position", &FullState::position, "m, W, (3,)")
        .def_readwrite("velocity", &FullState::velocity, "m/s, W, (3,)")
        .def_readwrite("acceleration", &FullState::acceleration, "m/s^2, W, (3,)")
        .def_readwrite("attitude", &FullState::attitude, "R = W_R_B, (3, 3)")
        .def_readwrite("omega", &FullState::omega, "body rates (p, q, r) in B, rad/s, (3,)")
        .def_readwrite("omega_dot", &FullState::omega_dot, "body angular acceleration in B, rad/s^2, (3,)")
        .def_readwrite("thrust", &FullState::thrust, "u1, N")
        .def_readwrite("thrust_rate", &FullState::thrust_rate, "du1/dt, N/s")
        .def_readwrite("torque", &FullState::torque, "(u2, u3, u4), N m, eq. (3), (3,)")
        .def_readwrite("rotor_speeds", &FullState::rotor_speeds,
                       "w1..w4, rad/s, (4,) (signed: negative = unproducible)");

    py::class_<BoundaryState>(m, "BoundaryState", "A boundary state as a user or a flight stack knows it.")
        .def(py::init([](const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                         const Eigen::Matrix3d& attitude, const Eigen::Vector3d& omega, double thrust,
                         double thrust_rate) {
                 return BoundaryState{position, velocity, attitude, omega, thrust, thrust_rate};
             }),
             py::kw_only(), "position"_a = kZero, "velocity"_a = kZero,
             "attitude"_a = Eigen::Matrix3d::Identity().eval(), "omega"_a = kZero, "thrust"_a = 0.0,
             "thrust_rate"_a = 0.0)
        .def_readwrite("position", &BoundaryState::position, "m, W, (3,)")
        .def_readwrite("velocity", &BoundaryState::velocity, "m/s, W, (3,)")
        .def_readwrite("attitude", &BoundaryState::attitude, "R = W_R_B, (3, 3)")
        .def_readwrite("omega", &BoundaryState::omega, "rad/s, body frame, (3,)")
        .def_readwrite("thrust", &BoundaryState::thrust, "u1, N (> 0)")
        .def_readwrite("thrust_rate", &BoundaryState::thrust_rate, "du1/dt, N/s");
}

// flat_to_full_state over N samples given as (N, 3) and (N,) arrays.
py::dict flat_to_full_states(const DoubleArray& positions, const DoubleArray& velocities,
                             const DoubleArray& accelerations, const DoubleArray& jerks,
                             const DoubleArray& snaps, const DoubleArray& yaws,
                             const DoubleArray& yaw_rates, const DoubleArray& yaw_accs,
                             const aerograsp::VehicleParams& vehicle) {
    using aerograsp::python::check_finite;
    using aerograsp::python::check_shape;
    const py::ssize_t n = check_shape(positions, "positions", -1, 3);
    check_shape(velocities, "velocities", n, 3);
    check_shape(accelerations, "accelerations", n, 3);
    check_shape(jerks, "jerks", n, 3);
    check_shape(snaps, "snaps", n, 3);
    check_shape(yaws, "yaws", n, 0);
    check_shape(yaw_rates, "yaw_rates", n, 0);
    check_shape(yaw_accs, "yaw_accs", n, 0);
    check_finite(positions, "positions");
    check_finite(velocities, "velocities");
    check_finite(accelerations, "accelerations");
    check_finite(jerks, "jerks");
    check_finite(snaps, "snaps");
    check_finite(yaws, "yaws");
    check_finite(yaw_rates, "yaw_rates");
    check_finite(yaw_accs, "yaw_accs");
    vehicle.validate();

    using aerograsp::python::new_array;
    auto attitude = new_array({n, 3, 3});
    auto omega = new_array({n, 3}), omega_dot = new_array({n, 3}), torque = new_array({n, 3});
    auto thrust = new_array({n}), thrust_rate = new_array({n});
    auto rotor_speeds = new_array({n, 4});

    const auto row = [](const DoubleArray& a, py::ssize_t i) {
        return Eigen::Map<const Eigen::Vector3d>(a.data() + 3 * i);
    };
    double* R_out = attitude.mutable_data();
    double *w_out = omega.mutable_data(), *wd_out = omega_dot.mutable_data();
    double *tau_out = torque.mutable_data(), *u_out = thrust.mutable_data();
    double *du_out = thrust_rate.mutable_data(), *rotor_out = rotor_speeds.mutable_data();
    {
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < n; ++i) {
            const FlatState sigma{row(positions, i), row(velocities, i), row(accelerations, i),
                                  row(jerks, i),     row(snaps, i),      yaws.data()[i],
                                  yaw_rates.data()[i], yaw_accs.data()[i]};
            FullState x;
            try {
                x = aerograsp::flat_to_full_state(sigma, vehicle);
            } catch (const aerograsp::SingularConfiguration& e) {
                throw aerograsp::SingularConfiguration("sample " + std::to_string(i) + ": " + e.what());
            }
            Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R_out + 9 * i) = x.attitude;
            Eigen::Map<Eigen::Vector3d>(w_out + 3 * i) = x.omega;
            Eigen::Map<Eigen::Vector3d>(wd_out + 3 * i) = x.omega_dot;
            Eigen::Map<Eigen::Vector3d>(tau_out + 3 * i) = x.torque;
            Eigen::Map<Eigen::Vector4d>(rotor_out + 4 * i) = x.rotor_speeds;
            u_out[i] = x.thrust;
            du_out[i] = x.thrust_rate;
        }
    }
    return py::dict("attitude"_a = attitude, "omega"_a = omega, "omega_dot"_a = omega_dot,
                    "thrust"_a = thrust, "thrust_rate"_a = thrust_rate, "torque"_a = torque,
                    "rotor_speeds"_a = rotor_speeds);
}

}  // namespace

void bind_flatness(py::module_& m) {
    bind_flat_state(m);

    m.def("flat_to_full_state", &aerograsp::flat_to_full_state, "sigma"_a, "vehicle"_a,
          "Flatness map sigma -> FullState (state and inputs). Raises SingularConfigurationError "
          "where it is not defined: thrust near zero (free fall) or z_B parallel to the yaw "
          "reference y_C.");
    m.def("flat_to_rotor_speeds", &aerograsp::flat_to_rotor_speeds, "sigma"_a, "vehicle"_a,
          "Only the rotor speeds (rad/s, (4,)) of flat_to_full_state.");
    m.def("flat_to_full_states", &flat_to_full_states, "positions"_a, "velocities"_a,
          "accelerations"_a, "jerks"_a, "snaps"_a, "yaws"_a, "yaw_rates"_a, "yaw_accs"_a, "vehicle"_a,
          "flat_to_full_state over N samples. positions .. snaps are (N, 3) arrays (m, m/s, m/s^2, "
          "m/s^3, m/s^4, W), yaws, yaw_rates, yaw_accs (N,) arrays (rad, rad/s, rad/s^2). Returns a "
          "dict of arrays: attitude (N, 3, 3), omega (N, 3), omega_dot (N, 3), thrust (N,), "
          "thrust_rate (N,), torque (N, 3), rotor_speeds (N, 4). Raises InvalidParameterError "
          "(field = the argument's name) on a wrong shape or a non-finite value, and "
          "SingularConfigurationError naming the first singular sample.");

    m.def("flat_state_from_boundary", &aerograsp::flat_state_from_boundary, "boundary"_a, "vehicle"_a,
          "Inverse map at a boundary: (r, v, R, omega, u1, du1) -> FlatState up to jerk and yaw rate "
          "(snap and yaw_acc zero). Raises SingularConfigurationError when u1 <= 0, x_B is vertical or "
          "z_B points downwards, InvalidParameterError when R is not a rotation matrix.");
    m.def("boundary_from_full_state", &aerograsp::boundary_from_full_state, "state"_a,
          "The BoundaryState of a FullState, for round trips.");
    m.def("yaw_derivatives", &aerograsp::yaw_derivatives, "attitude"_a, "omega"_a, "omega_dot"_a,
          "(psi, psi', psi'') (rad, rad/s, rad/s^2) from R and the body rates omega, omega_dot in B. "
          "Raises SingularConfigurationError when x_B is vertical.");
    m.def("attitude_from_thrust_direction_and_yaw", &aerograsp::attitude_from_thrust_direction_and_yaw,
          "z_body"_a, "yaw"_a,
          "Attitude R from a thrust direction z_B and a yaw psi (rad). Raises "
          "SingularConfigurationError when z_B is parallel to y_C.");
}
