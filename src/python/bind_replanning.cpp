// target_estimator.hpp, replanner.hpp, replanning_simulation.hpp: the target filter, the
// online re-planner and the closed-loop simulation with re-planning (numpy records).
#include "aerograsp/replanning/replanner.hpp"
#include "aerograsp/replanning/replanning_simulation.hpp"
#include "aerograsp/replanning/target_estimator.hpp"

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace aerograsp;

namespace {

void bind_estimator(py::module_& m) {
    py::class_<TargetEstimatorOptions>(m, "TargetEstimatorOptions",
                                       "Options of the constant-velocity Kalman filter of the target (SI).")
        .def(py::init<>())
        .def_readwrite("process_noise", &TargetEstimatorOptions::process_noise,
                       "q, m^2/s^3: PSD of the target's white acceleration, > 0")
        .def_readwrite("measurement_noise", &TargetEstimatorOptions::measurement_noise,
                       "r, m: standard deviation of a position measurement per axis, > 0")
        .def_readwrite("initial_position_std", &TargetEstimatorOptions::initial_position_std, "m, > 0")
        .def_readwrite("initial_velocity_std", &TargetEstimatorOptions::initial_velocity_std, "m/s, > 0")
        .def_readwrite("maneuver_threshold", &TargetEstimatorOptions::maneuver_threshold,
                       "threshold (> 3, or inf: off) on the running average of the normalized innovation squared")
        .def_readwrite("maneuver_window", &TargetEstimatorOptions::maneuver_window,
                       "measurements averaged by the maneuver detector, >= 1")
        .def("validate", &TargetEstimatorOptions::validate);

    py::class_<TargetEstimate>(m, "TargetEstimate", "A target estimate at one instant (W frame).")
        .def(py::init<>())
        .def_readwrite("time", &TargetEstimate::time, "s")
        .def_readwrite("position", &TargetEstimate::position, "m, (3,)")
        .def_readwrite("velocity", &TargetEstimate::velocity, "m/s, (3,)")
        .def_readwrite("covariance", &TargetEstimate::covariance, "(6, 6) of [p, v]")
        .def("position_at", &TargetEstimate::position_at, "t"_a, "O_T predicted at t (s), m.");

    py::class_<TargetEstimator>(m, "TargetEstimator",
                                "Constant-velocity Kalman filter of the target with maneuver detection.")
        .def(py::init<const TargetEstimatorOptions&, double, const Eigen::Vector3d&, const Eigen::Vector3d&>(),
             "options"_a, "time"_a, "position"_a, "velocity"_a,
             "Starts at time (s) with the estimate (position m, velocity m/s).")
        .def("predict", &TargetEstimator::predict, "dt"_a, "Propagate by dt (s, >= 0).")
        .def("update", &TargetEstimator::update, "measurement"_a, "Fuse one position measurement (m, (3,)).")
        .def("time", &TargetEstimator::time, "s")
        .def("position", &TargetEstimator::position, "m, (3,)")
        .def("velocity", &TargetEstimator::velocity, "m/s, (3,)")
        .def("covariance", &TargetEstimator::covariance, "(6, 6) of [p, v]")
        .def("last_innovation", &TargetEstimator::last_innovation, "z - p of the last update, m, (3,)")
        .def("average_nis", &TargetEstimator::average_nis, "running average of the normalized innovation squared")
        .def("maneuvers_detected", &TargetEstimator::maneuvers_detected)
        .def("estimate", &TargetEstimator::estimate)
        .def("estimate_at", &TargetEstimator::estimate_at, "t"_a, "The estimate predicted to t >= time() (s).")
        .def("options", &TargetEstimator::options);
}

void bind_replanner(py::module_& m) {
    py::class_<ReplannerOptions>(m, "ReplannerOptions", "Settings of the online re-planner (SI).")
        .def(py::init<>())
        .def_readwrite("planner", &ReplannerOptions::planner,
                       "PlannerOptions of every re-plan (maneuvers, guess, budget, global stage replaced)")
        .def_readwrite("max_evaluations", &ReplannerOptions::max_evaluations, "objective evaluations per re-plan")
        .def_readwrite("deadline", &ReplannerOptions::deadline, "s of wall-clock time, > 0")
        .def_readwrite("position_tolerance", &ReplannerOptions::position_tolerance, "m")
        .def_readwrite("velocity_tolerance", &ReplannerOptions::velocity_tolerance, "m/s")
        .def_readwrite("min_improvement", &ReplannerOptions::min_improvement, "s")
        .def_readwrite("freeze_time", &ReplannerOptions::freeze_time, "s before the grasp without re-plans")
        .def_readwrite("latency", &ReplannerOptions::latency, "s: a re-plan at t starts from the reference at t + latency")
        .def_readwrite("blend_time", &ReplannerOptions::blend_time, "s over which an adopted plan is blended in")
        .def_readwrite("max_angular_acceleration", &ReplannerOptions::max_angular_acceleration,
                       "rad/s^2 (inf: none): peak feed-forward |omega'| a new plan may ask for before the grasp")
        .def_readwrite("scan_start_fraction", &ReplannerOptions::scan_start_fraction,
                       "transfer searches start at this fraction of the shorter remaining transfer, in [0, 1)")
        .def("validate", &ReplannerOptions::validate);

    py::enum_<ReplanDecision>(m, "ReplanDecision", "What one re-plan decided.")
        .value("adopted", ReplanDecision::Adopted)
        .value("not_faster", ReplanDecision::NotFaster)
        .value("infeasible", ReplanDecision::Infeasible)
        .value("committed", ReplanDecision::Committed)
        .value("too_aggressive", ReplanDecision::TooAggressive);
    m.def("replan_decision_name", py::overload_cast<ReplanDecision>(&aerograsp::to_string), "decision"_a);

    py::class_<ReplanOutcome>(m, "ReplanOutcome", "Outcome of one re-plan.")
        .def_readonly("decision", &ReplanOutcome::decision)
        .def_readonly("time", &ReplanOutcome::time, "s")
        .def_readonly("reason", &ReplanOutcome::reason)
        .def_readonly("solve_time_s", &ReplanOutcome::solve_time_s, "s of wall-clock time")
        .def_readonly("evaluations", &ReplanOutcome::evaluations)
        .def_readonly("deadline_reached", &ReplanOutcome::deadline_reached,
                      "the deadline cut the search short (its best plan was judged)")
        .def_readonly("predicted_miss", &ReplanOutcome::predicted_miss, "m, of the plan held before")
        .def_readonly("predicted_velocity_miss", &ReplanOutcome::predicted_velocity_miss, "m/s")
        .def_readonly("end_time", &ReplanOutcome::end_time, "s, of the plan held after")
        .def_readonly("grasp_start_time", &ReplanOutcome::grasp_start_time, "s, of the plan held after");

    py::class_<Replanner>(m, "Replanner", "Online re-planner: holds the plan flown, re-plans from its reference.")
        .def(py::init<const GraspProblem&, const PlanResult&, const ReplannerOptions&>(), "problem"_a, "initial"_a,
             "options"_a = ReplannerOptions{})
        .def("replan", &Replanner::replan, "t"_a, "estimate"_a, py::call_guard<py::gil_scoped_release>(),
             "One re-plan at t (s) for the TargetEstimate; returns a ReplanOutcome.")
        .def("replanning_problem", &Replanner::replanning_problem, "t"_a, "estimate"_a)
        .def(
            "plan", [](const Replanner& r) { return r.plan(); }, "A copy of the plan currently held.")
        .def("reference", &Replanner::reference, "t"_a, "The flown reference at t (plans blended), a FlatState.")
        .def("kind", &Replanner::kind)
        .def("parameters", &Replanner::parameters)
        .def("problem", &Replanner::problem)
        .def("options", &Replanner::options)
        .def("adopted_count", &Replanner::adopted_count);
}

py::dict record_to_dict(const ReplanningRecord& r) {
    return py::dict("time"_a = r.time, "phase"_a = r.phase, "position"_a = r.position, "velocity"_a = r.velocity,
                    "reference_position"_a = r.reference_position, "gripper"_a = r.gripper, "target"_a = r.target,
                    "estimated_position"_a = r.estimated_position, "estimated_velocity"_a = r.estimated_velocity,
                    "closure"_a = r.closure, "saturated"_a = r.saturated);
}

void bind_closed_loop(py::module_& m) {
    py::class_<TargetTruth>(m, "TargetTruth",
                            "True target: position + velocity (t - time), velocity_change added at change_time.")
        .def(py::init<>())
        .def_readwrite("position", &TargetTruth::position, "m at time, (3,)")
        .def_readwrite("velocity", &TargetTruth::velocity, "m/s before change_time, (3,)")
        .def_readwrite("time", &TargetTruth::time, "s")
        .def_readwrite("change_time", &TargetTruth::change_time, "s (inf: never)")
        .def_readwrite("velocity_change", &TargetTruth::velocity_change, "m/s, (3,)")
        .def("position_at", &TargetTruth::position_at, "t"_a)
        .def("velocity_at", &TargetTruth::velocity_at, "t"_a)
        .def("validate", &TargetTruth::validate);
    m.def("target_truth_from_plan", &target_truth_from_plan, "plan"_a, "true_velocity"_a,
          "The truth where the plan believes the target is at its start, moving at true_velocity (m/s).");

    py::class_<ReplanningSimulationOptions>(m, "ReplanningSimulationOptions",
                                            "Options of the closed-loop simulation with re-planning (SI).")
        .def(py::init<>())
        .def_readwrite("simulation", &ReplanningSimulationOptions::simulation, "SimulationOptions of the vehicle loop")
        .def_readwrite("estimator", &ReplanningSimulationOptions::estimator)
        .def_readwrite("replanner", &ReplanningSimulationOptions::replanner)
        .def_readwrite("measurement_rate", &ReplanningSimulationOptions::measurement_rate, "Hz")
        .def_readwrite("measurement_noise", &ReplanningSimulationOptions::measurement_noise, "m, true std per axis")
        .def_readwrite("replan_rate", &ReplanningSimulationOptions::replan_rate, "Hz")
        .def_readwrite("seed", &ReplanningSimulationOptions::seed)
        .def_readwrite("replanning", &ReplanningSimulationOptions::replanning)
        .def("validate", &ReplanningSimulationOptions::validate);

    py::class_<ReplanningSimulationResult>(m, "ReplanningSimulationResult",
                                           "Outcome of a closed-loop simulation with re-planning.")
        .def_property_readonly("record", [](const ReplanningSimulationResult& r) { return record_to_dict(r.record); },
                               "dict of arrays at the record rate")
        .def_readonly("grasp", &ReplanningSimulationResult::grasp)
        .def_readonly("success", &ReplanningSimulationResult::success)
        .def_readonly("replans", &ReplanningSimulationResult::replans)
        .def_property_readonly(
            "final_plan", [](const ReplanningSimulationResult& r) { return *r.final_plan; }, "The plan flown at the end.")
        .def_readonly("max_reference_jump", &ReplanningSimulationResult::max_reference_jump)
        .def_readonly("max_snap_jump", &ReplanningSimulationResult::max_snap_jump)
        .def_readonly("max_tracking_error", &ReplanningSimulationResult::max_tracking_error, "m")
        .def_readonly("rms_tracking_error", &ReplanningSimulationResult::rms_tracking_error, "m")
        .def_readonly("saturation_time", &ReplanningSimulationResult::saturation_time, "s");

    m.def("simulate_with_replanning", &simulate_with_replanning, "problem"_a, "initial"_a, "truth"_a,
          "options"_a = ReplanningSimulationOptions{}, py::call_guard<py::gil_scoped_release>(),
          "Fly the initial plan in closed loop, estimating the true target and re-planning during the transfer in.");
}

}  // namespace

void bind_replanning(py::module_& m) {
    bind_estimator(m);
    bind_replanner(m);
    bind_closed_loop(m);
}
