// maneuver.hpp, horizontal_maneuver.hpp, vertical_maneuver.hpp: the gripper-closure
// maneuvers of Sec. III (Class I horizontal, Class II vertical), with a vectorised
// flat_states(times). Maneuvers are held by std::shared_ptr.
#include "aerograsp/maneuvers/horizontal_maneuver.hpp"
#include "aerograsp/maneuvers/maneuver.hpp"
#include "aerograsp/maneuvers/vertical_maneuver.hpp"

#include <memory>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include "bindings.hpp"
#include "numpy_helpers.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using aerograsp::GraspManeuver;
using aerograsp::HorizontalCircularManeuver;
using aerograsp::ManeuverInputs;
using aerograsp::ManeuverKind;
using aerograsp::TargetMotion;
using aerograsp::VerticalCircularManeuver;

namespace {

// The flat states at N times, as arrays: position .. snap (N, 3), yaw .. yaw_acc (N,).
py::dict flat_states(const GraspManeuver& maneuver, const aerograsp::python::DoubleArray& times) {
    const py::ssize_t n = aerograsp::python::check_shape(times, "times", -1, 0);
    aerograsp::python::check_finite(times, "times");
    using aerograsp::python::new_array;
    py::array_t<double> vectors[5] = {new_array({n, 3}), new_array({n, 3}), new_array({n, 3}),
                                      new_array({n, 3}), new_array({n, 3})};
    py::array_t<double> scalars[3] = {new_array({n}), new_array({n}), new_array({n})};
    double* v[5];
    double* s[3];
    for (int k = 0; k < 5; ++k) v[k] = vectors[k].mutable_data();
    for (int k = 0; k < 3; ++k) s[k] = scalars[k].mutable_data();
    {
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < n; ++i) {
            const aerograsp::FlatState f = maneuver.flat_state(times.data()[i]);
            const Eigen::Vector3d* derivatives[5] = {&f.position, &f.velocity, &f.acceleration, &f.jerk,
                                                     &f.snap};
            for (int k = 0; k < 5; ++k) Eigen::Map<Eigen::Vector3d>(v[k] + 3 * i) = *derivatives[k];
            s[0][i] = f.yaw;
            s[1][i] = f.yaw_rate;
            s[2][i] = f.yaw_acc;
        }
    }
    return py::dict("position"_a = vectors[0], "velocity"_a = vectors[1], "acceleration"_a = vectors[2],
                    "jerk"_a = vectors[3], "snap"_a = vectors[4], "yaw"_a = scalars[0],
                    "yaw_rate"_a = scalars[1], "yaw_acc"_a = scalars[2]);
}

void bind_common(py::module_& m) {
    py::class_<TargetMotion>(m, "TargetMotion",
                             "Target motion during the grasp: O_T(t) = position + velocity (t - t_g).")
        .def(py::init([](const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
                 return TargetMotion{position, velocity};
             }),
             py::kw_only(), "position"_a = Eigen::Vector3d::Zero().eval(),
             "velocity"_a = Eigen::Vector3d::Zero().eval())
        .def_readwrite("position", &TargetMotion::position, "m, O_T at the grasp start t_g, (3,)")
        .def_readwrite("velocity", &TargetMotion::velocity, "m/s, constant, (3,)");

    py::enum_<ManeuverKind>(m, "ManeuverKind", "The three cases of Algorithm 1, by scenario-file name.")
        .value("horizontal_ccw", ManeuverKind::HorizontalCCW, "Class I, Omega >= 0")
        .value("horizontal_cw", ManeuverKind::HorizontalCW, "Class I, Omega < 0")
        .value("vertical", ManeuverKind::Vertical, "Class II");
    m.def("to_string", py::overload_cast<ManeuverKind>(&aerograsp::to_string), "kind"_a,
          "Scenario-file name of a maneuver kind ('horizontal_ccw', 'horizontal_cw', 'vertical').");
    m.def("maneuver_kind_from_string", &aerograsp::maneuver_kind_from_string, "name"_a,
          "ManeuverKind of a scenario-file name; InvalidParameterError on an unknown name.");

    py::class_<ManeuverInputs>(m, "ManeuverInputs", "Inputs that the paper gives in closed form for a maneuver.")
        .def(py::init([] { return ManeuverInputs{0.0, Eigen::Vector3d::Zero(), Eigen::Vector4d::Zero()}; }))
        .def_readwrite("thrust", &ManeuverInputs::thrust, "u1, N: eq. (9) or Sec. III-B")
        .def_readwrite("torque", &ManeuverInputs::torque, "(u2, u3, u4), N m: eq. (11) / (14), (3,)")
        .def_readwrite("rotor_speeds", &ManeuverInputs::rotor_speeds,
                       "rad/s, eq. (12) / (15), (4,) (signed as in signed_sqrt)");

    py::class_<GraspManeuver, std::shared_ptr<GraspManeuver>>(
        m, "GraspManeuver", "A gripper-closure maneuver over [start_time, start_time + duration] (abstract).")
        .def("kind", &GraspManeuver::kind)
        .def("start_time", &GraspManeuver::start_time, "t_g, s")
        .def("duration", &GraspManeuver::duration, "T_g, s")
        .def("end_time", &GraspManeuver::end_time, "t_g + T_g, s")
        .def("target", &GraspManeuver::target, "The TargetMotion (a copy).")
        .def("flat_state", &GraspManeuver::flat_state, "t"_a,
             "Flat outputs of the body up to snap at time t (s); InvalidParameterError 't' outside "
             "[t_g, t_g + T_g] (up to 1e-9 s).")
        .def("flat_states", &flat_states, "times"_a,
             "flat_state at N times (s, (N,) array), as a dict of arrays: position, velocity, "
             "acceleration, jerk, snap (N, 3) and yaw, yaw_rate, yaw_acc (N,).")
        .def("closed_form_inputs", &GraspManeuver::closed_form_inputs, "t"_a,
             "Thrust, torques and rotor speeds at time t (s) from the closed forms of Sec. III.")
        .def("attitude", &GraspManeuver::attitude, "t"_a, "Attitude R(t) fixed by the grasp geometry, (3, 3).")
        .def("body_rates", &GraspManeuver::body_rates, "t"_a, "Body rates omega(t) in B, rad/s, (3,).")
        .def("start_flat_state", &GraspManeuver::start_flat_state, "Flat state at t_g (transfer-in goal).")
        .def("end_flat_state", &GraspManeuver::end_flat_state, "Flat state at t_g + T_g (transfer-out start).")
        .def("target_position", &GraspManeuver::target_position, "t"_a, "O_T(t), m, (3,).")
        .def("rotor_speed_range", &GraspManeuver::rotor_speed_range,
             "Minimum and maximum rotor speed over the whole maneuver, rad/s, (2,).")
        .def("respects_rotor_bounds", &GraspManeuver::respects_rotor_bounds,
             "True when every rotor speed stays in [w_min, w_max] for the whole maneuver.")
        .def("vehicle", &GraspManeuver::vehicle, "The VehicleParams (a copy).")
        .def("gripper", &GraspManeuver::gripper, "The GripperParams (a copy).");

    m.def("grasp_attitude", &aerograsp::grasp_attitude, "gripper"_a, "zeta"_a, "xi"_a, "yaw_if_free"_a,
          "Attitude that puts the gripper on the target for O_B at spherical coordinates (zeta, xi) "
          "(rad) around O_T; for beta in {0, pi} the free rotation about z_B is fixed by yaw_if_free.");
}

}  // namespace

void bind_maneuvers(py::module_& m) {
    bind_common(m);

    py::class_<HorizontalCircularManeuver, GraspManeuver, std::shared_ptr<HorizontalCircularManeuver>>(
        m, "HorizontalCircularManeuver",
        "Class I (eq. 9-12, 16): O_B turns about the vertical through O_T at a constant rate Omega "
        "with constant zenith distance xi_g; zeta(t) = zeta_g + Omega (t - t_g).")
        .def(py::init<const aerograsp::VehicleParams&, const aerograsp::GripperParams&, double, double, int,
                      double, double, const TargetMotion&>(),
             "vehicle"_a, "gripper"_a, "zeta_g"_a, "xi_g"_a, "omega_sign"_a, "duration"_a, "start_time"_a,
             "target"_a,
             "zeta_g, xi_g in rad; omega_sign >= 0 picks Omega >= 0 (counter-clockwise seen from "
             "above), < 0 the other branch; duration T_g and start_time t_g in s. Raises "
             "InvalidParameterError for xi_g outside eq. (16) ('xi_g'), duration < T_g^min "
             "('duration') or a non-finite value.")
        .def_static("admissible_xi_interval", &HorizontalCircularManeuver::admissible_xi_interval, "beta"_a,
                    "Admissible xi_g of eq. (16), rad: (lower, upper] with lower = max(0, pi/2 - beta), "
                    "upper = pi - beta; for beta = pi the single hovering point {0}.")
        .def("omega", &HorizontalCircularManeuver::omega, "Omega, rad/s, eq. (10)")
        .def("zeta_g", &HorizontalCircularManeuver::zeta_g, "rad")
        .def("xi_g", &HorizontalCircularManeuver::xi_g, "rad");

    py::class_<VerticalCircularManeuver, GraspManeuver, std::shared_ptr<VerticalCircularManeuver>>(
        m, "VerticalCircularManeuver",
        "Class II (eq. 13-15): O_B stays in the vertical plane of azimuth zeta_g through O_T while "
        "xi(t) obeys eq. (13) from xi(t_g) = xi_g, xi'(t_g) = xi_dot_g.")
        .def(py::init<const aerograsp::VehicleParams&, const aerograsp::GripperParams&, double, double, double,
                      double, double, const TargetMotion&>(),
             "vehicle"_a, "gripper"_a, "zeta_g"_a, "xi_g"_a, "xi_dot_g"_a, "duration"_a, "start_time"_a,
             "target"_a,
             "zeta_g, xi_g in rad, xi_dot_g in rad/s, duration and start_time in s. Raises "
             "InvalidParameterError for a non-finite value, beta = pi/2 ('gripper.beta'), "
             "duration < T_g^min or longer than the thrust stays positive ('duration').")
        .def_static("max_admissible_duration", &VerticalCircularManeuver::max_admissible_duration,
                    "vehicle"_a, "gripper"_a, "xi_g"_a, "xi_dot_g"_a, "keep_rotor_bounds"_a = true,
                    "horizon"_a = 10.0,
                    "Longest duration (s) from (xi_g, xi_dot_g) over which u1 > 0 and, when "
                    "keep_rotor_bounds, every rotor speed stays in [w_min, w_max]; searched up to "
                    "horizon seconds. 0 when the start itself violates a bound.")
        .def("xi_derivatives", &VerticalCircularManeuver::xi_derivatives, "t"_a,
             "(xi, xi', xi'', xi''', xi'''') at time t, rad and rad/s^k, (5,).")
        .def("zeta_g", &VerticalCircularManeuver::zeta_g, "rad")
        .def("xi_g", &VerticalCircularManeuver::xi_g, "rad")
        .def("xi_dot_g", &VerticalCircularManeuver::xi_dot_g, "rad/s");
}
