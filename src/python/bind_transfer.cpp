// bspline.hpp, piecewise_polynomial.hpp, feasibility.hpp, transfer.hpp: B-splines, the
// transfer trajectories of Algorithm 2 and their minimum duration. Names mirror C++.
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "aerograsp/transfer/bspline.hpp"
#include "aerograsp/model/feasibility.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "bindings.hpp"
#include "numpy_helpers.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace aerograsp;
using aerograsp::python::DoubleArray;

namespace {

void bind_splines(py::module_& m) {
    py::class_<PiecewisePolynomial>(m, "PiecewisePolynomial",
                                    "Vector-valued piecewise polynomial; piece k is sum_j c_kj (t - breaks[k])^j. "
                                    "At a break the piece on the right is used (the last piece at the end).")
        .def(py::init<Eigen::VectorXd, Eigen::MatrixXd, int>(), "breaks"_a, "coefficients"_a, "degree"_a,
             "breaks: increasing times (s); coefficients: (dim, pieces * (degree + 1)), ascending powers "
             "per piece.")
        .def_property_readonly("degree", &PiecewisePolynomial::degree)
        .def_property_readonly("dimension", &PiecewisePolynomial::dimension)
        .def_property_readonly("num_pieces", &PiecewisePolynomial::num_pieces)
        .def_property_readonly("breaks", &PiecewisePolynomial::breaks, "break times, s")
        .def("piece_coefficients",
             [](const PiecewisePolynomial& p, int k) { return Eigen::MatrixXd(p.piece_coefficients(k)); }, "k"_a,
             "(dim, degree + 1) ascending-power coefficients of piece k in local time (s)")
        .def("piece_index", &PiecewisePolynomial::piece_index, "t"_a, "index of the piece holding t (s)")
        .def("evaluate", &PiecewisePolynomial::evaluate, "t"_a, "order"_a = 0,
             "order-th time derivative at t (s); raises InvalidParameterError outside the domain")
        .def("evaluate_piece", &PiecewisePolynomial::evaluate_piece, "k"_a, "tau"_a, "order"_a = 0,
             "order-th derivative of piece k at local time tau (s): one-sided limits at breaks");

    py::class_<BSplineBasis>(m, "BSplineBasis",
                             "Basis of a clamped B-spline with uniform interior knots on [0, duration].")
        .def(py::init<int, int, double>(), "degree"_a, "num_control_points"_a, "duration"_a)
        .def_property_readonly("degree", &BSplineBasis::degree)
        .def_property_readonly("num_control_points", &BSplineBasis::num_control_points)
        .def_property_readonly("num_spans", &BSplineBasis::num_spans)
        .def_property_readonly("duration", &BSplineBasis::duration, "s")
        .def_property_readonly("knots", &BSplineBasis::knots, "n + p + 1 knots, s")
        .def("basis_row", &BSplineBasis::basis_row, "t"_a, "order"_a,
             "order-th derivatives of all n basis functions at t (s)");

    py::class_<BSpline>(m, "BSpline",
                        "Vector-valued clamped B-spline c(t) = sum_j P_j B_j^p(t) with uniform interior knots, "
                        "t in [0, duration] (s).")
        .def(py::init<int, double, Eigen::MatrixXd>(), "degree"_a, "duration"_a, "control_points"_a,
             "control_points: (dim, n), one column per control point")
        .def_property_readonly("degree", &BSpline::degree)
        .def_property_readonly("dimension", &BSpline::dimension)
        .def_property_readonly("num_control_points", &BSpline::num_control_points)
        .def_property_readonly("duration", &BSpline::duration, "s")
        .def_property_readonly("control_points", &BSpline::control_points, "(dim, n)")
        .def_property_readonly("knots", &BSpline::knots, "s")
        .def_property_readonly("basis", &BSpline::basis)
        .def("evaluate", &BSpline::evaluate, "t"_a, "order"_a = 0,
             "order-th time derivative at t in [0, duration] (units / s^order)")
        .def("derivatives", &BSpline::derivatives, "t"_a, "max_order"_a,
             "(dim, max_order + 1): derivatives 0..max_order at t")
        .def("to_piecewise", &BSpline::to_piecewise, "the same curve as one polynomial per knot span");
}

void bind_feasibility(py::module_& m) {
    py::class_<FeasibilityOptions>(m, "FeasibilityOptions", "Knobs of the rotor-speed check (Constraint 2).")
        .def(py::init<>())
        .def_readwrite("samples_per_piece", &FeasibilityOptions::samples_per_piece,
                       "uniform sub-intervals per polynomial piece, both ends sampled")
        .def_readwrite("refine_band", &FeasibilityOptions::refine_band,
                       "fraction of the bound within which sampled extrema are refined")
        .def_readwrite("refine_time_tolerance", &FeasibilityOptions::refine_time_tolerance,
                       "Brent tolerance on an extremum's time, relative to the piece length")
        .def_readwrite("stop_at_first_violation", &FeasibilityOptions::stop_at_first_violation)
        .def_readwrite("exact_range", &FeasibilityOptions::exact_range)
        .def("validate", &FeasibilityOptions::validate);

    py::class_<RotorSpeedExtremum>(m, "RotorSpeedExtremum", "Where a rotor speed extremum occurs.")
        .def_readonly("speed", &RotorSpeedExtremum::speed, "rad/s")
        .def_readonly("time", &RotorSpeedExtremum::time, "s")
        .def_readonly("rotor", &RotorSpeedExtremum::rotor, "0..3 (rotor 1..4)")
        .def_readonly("position_piece", &RotorSpeedExtremum::position_piece)
        .def_readonly("yaw_piece", &RotorSpeedExtremum::yaw_piece);

    py::class_<FeasibilityReport>(m, "FeasibilityReport", "Outcome of the rotor-speed check.")
        .def_readonly("feasible", &FeasibilityReport::feasible)
        .def_readonly("lowest", &FeasibilityReport::lowest)
        .def_readonly("highest", &FeasibilityReport::highest)
        .def_property_readonly("rotor_speed_min", &FeasibilityReport::rotor_speed_min, "rad/s")
        .def_property_readonly("rotor_speed_max", &FeasibilityReport::rotor_speed_max, "rad/s")
        .def_readonly("max_violation", &FeasibilityReport::max_violation,
                      "max((w_hi - w_max)/w_max, (w_min - w_lo)/w_min); <= 0 when feasible")
        .def_readonly("singular", &FeasibilityReport::singular)
        .def_readonly("stopped_early", &FeasibilityReport::stopped_early)
        .def_readonly("evaluations", &FeasibilityReport::evaluations);

    m.def("check_rotor_speeds", &check_rotor_speeds, "position"_a, "yaw"_a, "vehicle"_a,
          "options"_a = FeasibilityOptions(), "hint_time"_a = -1.0,
          "Constraint 2 along a flat trajectory given as piecewise polynomials (position: dim 3, yaw: dim 1).");
}

py::dict sample(const TransferTrajectory& tr, const DoubleArray& times) {
    using aerograsp::python::check_finite;
    using aerograsp::python::check_shape;
    using aerograsp::python::new_array;
    const py::ssize_t n = check_shape(times, "times", -1, 0);
    check_finite(times, "times");
    py::array_t<double> pos = new_array({n, 3}), vel = new_array({n, 3}), acc = new_array({n, 3}),
                        jerk = new_array({n, 3}), snap = new_array({n, 3});
    py::array_t<double> yaw = new_array({n}), yaw_rate = new_array({n}), yaw_acc = new_array({n});
    auto p = pos.mutable_unchecked<2>(), v = vel.mutable_unchecked<2>(), a = acc.mutable_unchecked<2>(),
         j = jerk.mutable_unchecked<2>(), s = snap.mutable_unchecked<2>();
    auto y = yaw.mutable_unchecked<1>(), yr = yaw_rate.mutable_unchecked<1>(), ya = yaw_acc.mutable_unchecked<1>();
    const double* t = times.data();
    for (py::ssize_t i = 0; i < n; ++i) {
        const FlatState f = tr.evaluate(t[i]);
        for (int d = 0; d < 3; ++d) {
            p(i, d) = f.position(d);
            v(i, d) = f.velocity(d);
            a(i, d) = f.acceleration(d);
            j(i, d) = f.jerk(d);
            s(i, d) = f.snap(d);
        }
        y(i) = f.yaw;
        yr(i) = f.yaw_rate;
        ya(i) = f.yaw_acc;
    }
    return py::dict("t"_a = py::array_t<double>(times), "position"_a = pos, "velocity"_a = vel,
                    "acceleration"_a = acc, "jerk"_a = jerk, "snap"_a = snap, "yaw"_a = yaw,
                    "yaw_rate"_a = yaw_rate, "yaw_acc"_a = yaw_acc);
}

void bind_trajectory(py::module_& m) {
    py::class_<TransferShape>(m, "TransferShape", "Control point counts and offsets of the free control points.")
        .def(py::init<>())
        .def_readwrite("position_control_points", &TransferShape::position_control_points, "m_r >= 8")
        .def_readwrite("yaw_control_points", &TransferShape::yaw_control_points, "m_psi >= 4")
        .def_readwrite("position_offsets", &TransferShape::position_offsets,
                       "(3, m_r - 8) offsets (m) of the free position control points; empty = 0")
        .def_readwrite("yaw_offsets", &TransferShape::yaw_offsets,
                       "(m_psi - 4,) offsets (rad) of the free yaw control points; empty = 0")
        .def_readwrite("position_breaks", &TransferShape::position_breaks,
                       "(m_r - 5,) interior knots of the position spline, fractions of T; empty = uniform")
        .def_readwrite("snap_continuous_ends", &TransferShape::snap_continuous_ends,
                       "also meet the boundary states' snap and yaw_acc (then m_r >= 10, m_psi >= 6 and the "
                       "offsets are those of the m_r - 10 and m_psi - 6 free points)")
        .def("validate", &TransferShape::validate);

    py::class_<TransferTrajectory>(m, "TransferTrajectory",
                                   "Transfer sigma(t) = (r(t), psi(t)), t in [0, duration] (s): position a "
                                   "degree-4 and yaw a degree-2 clamped B-spline meeting r..r''' and psi, psi' "
                                   "of both states. The goal yaw is unwrapped to the equivalent nearest the start.")
        .def(py::init<const FlatState&, const FlatState&, double, const TransferShape&>(), "start"_a, "goal"_a,
             "duration"_a, "shape"_a = TransferShape(), "the interpolating transfer of the given duration (s)")
        .def(py::init<BSpline, BSpline>(), "position"_a, "yaw"_a, "from explicit splines")
        .def_property_readonly("duration", &TransferTrajectory::duration, "T, s")
        .def("evaluate", &TransferTrajectory::evaluate, "t"_a,
             "FlatState at t in [0, T] (s); raises InvalidParameterError outside")
        .def("sample", &sample, "times"_a,
             "Flat outputs at the given times (s), (N,): dict of numpy arrays t (N,), position, velocity, "
             "acceleration, jerk, snap (N, 3) in m, m/s, m/s^2, m/s^3, m/s^4, and yaw, yaw_rate, yaw_acc (N,) "
             "in rad, rad/s, rad/s^2.")
        .def("start_state", &TransferTrajectory::start_state)
        .def("goal_state", &TransferTrajectory::goal_state)
        .def_property_readonly("position_spline", &TransferTrajectory::position_spline)
        .def_property_readonly("yaw_spline", &TransferTrajectory::yaw_spline)
        .def_property_readonly("position_polynomial", &TransferTrajectory::position_polynomial)
        .def_property_readonly("yaw_polynomial", &TransferTrajectory::yaw_polynomial)
        .def("check_rotor_speeds", &TransferTrajectory::check_rotor_speeds, "vehicle"_a,
             "options"_a = FeasibilityOptions(), "Constraint 2 along the whole transfer");
}

void bind_planning(py::module_& m) {
    py::enum_<TransferShapeSearch>(m, "TransferShapeSearch", "How the free control points are optimized.")
        .value("gradient", TransferShapeSearch::Gradient)
        .value("subplex", TransferShapeSearch::Subplex)
        .value("both", TransferShapeSearch::Both);

    py::class_<TransferOptions>(m, "TransferOptions", "Knobs of the minimum-duration search (Algorithm 2).")
        .def(py::init<>())
        .def_readwrite("extra_position_control_points", &TransferOptions::extra_position_control_points,
                       "position control points beyond the minimal 8, optimized with T")
        .def_readwrite("extra_yaw_control_points", &TransferOptions::extra_yaw_control_points,
                       "yaw control points beyond the minimal 4, optimized with T")
        .def_readwrite("duration_min", &TransferOptions::duration_min, "s, lower end of the searched range")
        .def_readwrite("duration_max", &TransferOptions::duration_max, "s, upper end of the searched range")
        .def_readwrite("grid_ratio", &TransferOptions::grid_ratio, "ratio of the geometric bracketing grid, > 1")
        .def_readwrite("duration_tolerance", &TransferOptions::duration_tolerance, "relative tolerance on T")
        .def_readwrite("max_refine_evaluations", &TransferOptions::max_refine_evaluations)
        .def_readwrite("max_shape_evaluations", &TransferOptions::max_shape_evaluations)
        .def_readwrite("shape_search", &TransferOptions::shape_search, "TransferShapeSearch of the extra points")
        .def_readwrite("free_knots", &TransferOptions::free_knots,
                       "also place the position spline's interior knots (one more gradient level; never longer)")
        .def_readwrite("snap_continuous_ends", &TransferOptions::snap_continuous_ends,
                       "every transfer also meets the boundary states' snap and yaw_acc (minimal 10 and 6 "
                       "control points): no step of the angular acceleration where it meets a maneuver")
        .def_readwrite("max_rotor_acceleration", &TransferOptions::max_rotor_acceleration,
                       "rad/s^2, |dw_i/dt| within every smooth piece, certified (inf: off)")
        .def_readwrite("bounded_extra_position_control_points", &TransferOptions::bounded_extra_position_control_points,
                       "further gradient levels whose transfers keep max_rotor_acceleration")
        .def_readwrite("max_end_angular_acceleration_jump", &TransferOptions::max_end_angular_acceleration_jump,
                       "rad/s^2, jump of omega_dot at both ends against the boundary states' (inf: off)")
        .def_readwrite("search_samples_per_piece", &TransferOptions::search_samples_per_piece)
        .def_readwrite("feasibility", &TransferOptions::feasibility, "FeasibilityOptions of the certification")
        .def("validate", &TransferOptions::validate);

    py::enum_<TransferStatus>(m, "TransferStatus")
        .value("feasible", TransferStatus::Feasible)
        .value("infeasible", TransferStatus::Infeasible);

    py::class_<TransferResult>(m, "TransferResult", "Outcome of plan_transfer.")
        .def_readonly("status", &TransferResult::status)
        .def_property_readonly("feasible", &TransferResult::feasible)
        .def_readonly("reason", &TransferResult::reason, "why it is infeasible (empty when feasible)")
        .def_readonly("duration", &TransferResult::duration, "s, minimum T (0 when infeasible)")
        .def_readonly("trajectory", &TransferResult::trajectory, "TransferTrajectory or None")
        .def_readonly("shape", &TransferResult::shape)
        .def_readonly("rotor_speed_min", &TransferResult::rotor_speed_min, "rad/s over the trajectory")
        .def_readonly("rotor_speed_max", &TransferResult::rotor_speed_max, "rad/s over the trajectory")
        .def_readonly("max_violation", &TransferResult::max_violation, "normalized, <= 0 when feasible")
        .def_readonly("duration_evaluations", &TransferResult::duration_evaluations)
        .def_readonly("rotor_speed_evaluations", &TransferResult::rotor_speed_evaluations);

    m.def("plan_transfer", &plan_transfer, "start"_a, "goal"_a, "vehicle"_a, "options"_a = TransferOptions(),
          "Algorithm 2: the minimum T in [duration_min, duration_max] (s) such that the transfer from start to "
          "goal (FlatStates) keeps every rotor speed in [w_min, w_max]; an infeasible result carries its reason.");
    m.def("plan_transfer_to_drifting_goal", &plan_transfer_to_drifting_goal, "start"_a, "goal"_a, "goal_drift"_a,
          "vehicle"_a, "options"_a = TransferOptions(),
          "Algorithm 2 towards a goal whose position moves by goal_drift * T (m/s, 3-vector) with the duration T: "
          "the transfer in of a grasp at a fixed time of a target moving at constant velocity.");
    m.def("unwrap_yaw_near", &unwrap_yaw_near, "yaw"_a, "reference"_a,
          "yaw + 2 pi k closest to reference (rad)");
    m.def("boundary_state_infeasibility", &boundary_state_infeasibility, "state"_a, "vehicle"_a, "name"_a,
          "why no trajectory can fly this boundary state, or an empty string");
}

}  // namespace

void bind_transfer(py::module_& m) {
    bind_splines(m);
    bind_feasibility(m);
    bind_trajectory(m);
    bind_planning(m);
}
