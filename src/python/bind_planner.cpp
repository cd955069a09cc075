// plan.hpp, planner.hpp, sampling.hpp: Algorithm 1, the compound plan and its sampling
// into the columns of trajectory.csv (numpy arrays).
#include "aerograsp/planning/paper_examples.hpp"
#include "aerograsp/planning/plan.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/model/sampling.hpp"

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace aerograsp;

namespace {

void bind_plan(py::module_& m) {
    py::enum_<Phase>(m, "Phase", "Phases of a plan (CSV names transfer_in, grasp, transfer_out).")
        .value("transfer_in", Phase::TransferIn)
        .value("grasp", Phase::Grasp)
        .value("transfer_out", Phase::TransferOut);
    m.def("phase_name", py::overload_cast<Phase>(&aerograsp::to_string), "phase"_a, "CSV name of a phase.");
    py::enum_<GripperAction>(m, "GripperAction", "Close on the target (grasp) or open to let it go (release).")
        .value("grasp", GripperAction::Grasp)
        .value("release", GripperAction::Release);

    py::class_<KnownTargetMotion>(m, "KnownTargetMotion",
                                  "O_T(t) = position + velocity (t - reference_time) over [window_start, window_end].")
        .def(py::init<>())
        .def_readwrite("position", &KnownTargetMotion::position, "m, (3,)")
        .def_readwrite("velocity", &KnownTargetMotion::velocity, "m/s, (3,)")
        .def_readwrite("reference_time", &KnownTargetMotion::reference_time, "s")
        .def_readwrite("window_start", &KnownTargetMotion::window_start, "s")
        .def_readwrite("window_end", &KnownTargetMotion::window_end, "s")
        .def("position_at", &KnownTargetMotion::position_at, "t"_a, "O_T(t), m.");

    py::class_<GraspPlan>(m, "GraspPlan",
                          "Transfer in, gripper closure, transfer out: one continuous flat trajectory in "
                          "absolute time (s).")
        .def_property_readonly("start_time", &GraspPlan::start_time, "s")
        .def_property_readonly("grasp_start_time", &GraspPlan::grasp_start_time, "t_g, s")
        .def_property_readonly("grasp_end_time", &GraspPlan::grasp_end_time, "t_g + T_g, s")
        .def_property_readonly("end_time", &GraspPlan::end_time, "s")
        .def_property_readonly("total_time", &GraspPlan::total_time, "T_i + T_g + T_f, s")
        .def_property_readonly("transfer_in_duration", &GraspPlan::transfer_in_duration, "T_i, s")
        .def_property_readonly("grasp_duration", &GraspPlan::grasp_duration, "T_g, s")
        .def_property_readonly("transfer_out_duration", &GraspPlan::transfer_out_duration, "T_f, s")
        .def_property_readonly("action", &GraspPlan::action)
        .def_property_readonly("maneuver_yaw_offset", &GraspPlan::maneuver_yaw_offset,
                               "rad added to the maneuver's yaw (a multiple of 2 pi)")
        .def("flat_state", &GraspPlan::flat_state, "t"_a, "Flat outputs at t (s); the later phase at a boundary.")
        .def("phase", &GraspPlan::phase, "t"_a)
        .def("gripper_closure", &GraspPlan::gripper_closure, "t"_a, "0 open ... 1 closed.")
        .def("target_position", &GraspPlan::target_position, "t"_a, "O_T(t) where known, else None.")
        .def("transfer_in", &GraspPlan::transfer_in, py::return_value_policy::reference_internal)
        .def("transfer_out", &GraspPlan::transfer_out, py::return_value_policy::reference_internal)
        .def("maneuver", &GraspPlan::maneuver, py::return_value_policy::reference_internal);
}

void bind_problem(py::module_& m) {
    py::enum_<TargetTiming>(m, "TargetTiming")
        .value("free", TargetTiming::Free, "rendezvous wherever the UAV meets the target state")
        .value("fixed", TargetTiming::Fixed, "known motion in time; the grasp must lie in the window");

    py::class_<TargetSpec>(m, "TargetSpec", "The target as a scenario describes it (CONVENTIONS.md).")
        .def(py::init<>())
        .def_readwrite("position", &TargetSpec::position, "m: at the grasp start (free) or at reference_time (fixed)")
        .def_readwrite("velocity", &TargetSpec::velocity, "m/s, constant during the grasp")
        .def_readwrite("timing", &TargetSpec::timing)
        .def_readwrite("reference_time", &TargetSpec::reference_time, "s, fixed timing only")
        .def_readwrite("window_start", &TargetSpec::window_start, "s, fixed timing only")
        .def_readwrite("window_end", &TargetSpec::window_end, "s, fixed timing only");

    py::class_<GraspProblem>(m, "GraspProblem", "Problem 1: start -> goal, grasping the target on the way.")
        .def(py::init<>())
        .def_readwrite("vehicle", &GraspProblem::vehicle)
        .def_readwrite("gripper", &GraspProblem::gripper)
        .def_readwrite("start", &GraspProblem::start, "FlatState: r..r''' and psi, psi' are used")
        .def_readwrite("start_time", &GraspProblem::start_time, "s")
        .def_readwrite("goal", &GraspProblem::goal)
        .def_readwrite("target", &GraspProblem::target)
        .def_readwrite("action", &GraspProblem::action)
        .def_readwrite("limits", &GraspProblem::limits, "FlightLimits: the envelope of the whole plan")
        .def("validate", &GraspProblem::validate, "Raises InvalidParameterError naming the field.");

    py::class_<ManeuverParameters>(m, "ManeuverParameters", "Parameters of a gripper-closure maneuver.")
        .def(py::init([](double zeta_g, double xi_g, double xi_dot_g, double grasp_duration) {
                 return ManeuverParameters{zeta_g, xi_g, xi_dot_g, grasp_duration};
             }),
             py::kw_only(), "zeta_g"_a, "xi_g"_a, "xi_dot_g"_a = 0.0, "grasp_duration"_a)
        .def_readwrite("zeta_g", &ManeuverParameters::zeta_g, "rad")
        .def_readwrite("xi_g", &ManeuverParameters::xi_g, "rad")
        .def_readwrite("xi_dot_g", &ManeuverParameters::xi_dot_g, "rad/s (Class II)")
        .def_readwrite("grasp_duration", &ManeuverParameters::grasp_duration, "T_g, s");

    py::class_<ManeuverGuess>(m, "ManeuverGuess",
                              "Initial guess; None entries take the paper's hovering guess (zeta_g = pi/2, "
                              "xi_g = pi - beta, xi_dot_g = 0, T_g = T_g^min).")
        .def(py::init<>())
        .def_readwrite("zeta_g", &ManeuverGuess::zeta_g)
        .def_readwrite("xi_g", &ManeuverGuess::xi_g)
        .def_readwrite("xi_dot_g", &ManeuverGuess::xi_dot_g)
        .def_readwrite("grasp_duration", &ManeuverGuess::grasp_duration)
        .def("resolve", &ManeuverGuess::resolve, "gripper"_a);
}

void bind_planner_api(py::module_& m) {
    py::class_<PlannerProgress>(m, "PlannerProgress", "Progress of a running plan (passed to the callback).")
        .def_readonly("kind", &PlannerProgress::kind)
        .def_readonly("case_index", &PlannerProgress::case_index)
        .def_readonly("case_count", &PlannerProgress::case_count)
        .def_readonly("evaluations", &PlannerProgress::evaluations)
        .def_readonly("max_evaluations", &PlannerProgress::max_evaluations)
        .def_readonly("best_total_time", &PlannerProgress::best_total_time, "s, inf while none is feasible");

    py::enum_<LocalAlgorithm>(m, "LocalAlgorithm", "Derivative-free NLopt algorithm of the per-case search.")
        .value("bobyqa", LocalAlgorithm::Bobyqa, "LN_BOBYQA (default)")
        .value("cobyla", LocalAlgorithm::Cobyla, "LN_COBYLA")
        .value("subplex", LocalAlgorithm::Subplex, "LN_SBPLX")
        .value("nelder_mead", LocalAlgorithm::NelderMead, "LN_NELDERMEAD");
    m.def("local_algorithm_from_string", &local_algorithm_from_string, "name"_a,
          "LocalAlgorithm of a scenario name; InvalidParameterError 'planner.local_algorithm' otherwise.");

    py::enum_<GlobalStrategy>(m, "GlobalStrategy", "Global stage run per case after the local search.")
        .value("none", GlobalStrategy::None, "local search from the initial guess only (the paper)")
        .value("multistart", GlobalStrategy::Multistart, "seeded Latin-hypercube samples, local searches from the best")
        .value("direct_l", GlobalStrategy::DirectL, "NLopt GN_DIRECT_L, then a local search (default)");
    m.def("global_strategy_from_string", &global_strategy_from_string, "name"_a,
          "GlobalStrategy of a scenario name; InvalidParameterError 'planner.global_strategy' otherwise.");

    py::class_<PlannerOptions>(m, "PlannerOptions", "Settings of Algorithm 1.")
        .def(py::init<>())
        .def_readwrite("maneuvers", &PlannerOptions::maneuvers, "cases to try, list of ManeuverKind")
        .def_readwrite("initial_guess", &PlannerOptions::initial_guess)
        .def_readwrite("transfer", &PlannerOptions::transfer, "TransferOptions of both transfers")
        .def_readwrite("local_algorithm", &PlannerOptions::local_algorithm)
        .def_readwrite("max_evaluations", &PlannerOptions::max_evaluations, "objective evaluations per case")
        .def_readwrite("relative_tolerance", &PlannerOptions::relative_tolerance)
        .def_readwrite("max_grasp_duration_factor", &PlannerOptions::max_grasp_duration_factor,
                       "T_g is searched in [T_g^min, factor T_g^min]")
        .def_readwrite("global_strategy", &PlannerOptions::global_strategy)
        .def_readwrite("global_max_evaluations", &PlannerOptions::global_max_evaluations,
                       "objective evaluations of the global stage per case")
        .def_readwrite("global_time_budget_s", &PlannerOptions::global_time_budget_s,
                       "wall-clock cap of the global stage per case, s")
        .def_readwrite("time_budget_s", &PlannerOptions::time_budget_s,
                       "wall-clock budget of the whole solve, s (inf: none); then the best plan so far")
        .def_readwrite("global_samples", &PlannerOptions::global_samples, "Multistart samples per case")
        .def_readwrite("global_starts", &PlannerOptions::global_starts, "Multistart local searches per case")
        .def_readwrite("seed", &PlannerOptions::seed, "seed of the Multistart samples")
        .def_readwrite("polish_extra_control_points", &PlannerOptions::polish_extra_control_points,
                       "extra position control points of the final transfers (0: the paper's minimal splines)")
        .def_readwrite("polish_extra_yaw_control_points", &PlannerOptions::polish_extra_yaw_control_points,
                       "extra yaw control points of the same polish (used only when polish_extra_control_points > 0)")
        .def_readwrite("polish_max_rotor_acceleration", &PlannerOptions::polish_max_rotor_acceleration,
                       "rad/s^2, |dw_i/dt| bound of the polish's bounded levels, or of all of it (inf: off)")
        .def_readwrite("polish_bounded_extra_control_points", &PlannerOptions::polish_bounded_extra_control_points,
                       "further polish levels whose transfers keep polish_max_rotor_acceleration")
        .def_readwrite("polish_max_end_angular_acceleration_jump", &PlannerOptions::polish_max_end_angular_acceleration_jump,
                       "rad/s^2, jump of omega_dot where the polished transfers meet the maneuver (inf: off)")
        .def_readwrite("rotor_speed_margin", &PlannerOptions::rotor_speed_margin,
                       "fraction of [w_min, w_max] kept for feedback, in [0, 0.45]")
        .def_readwrite("progress", &PlannerOptions::progress,
                       "callable(PlannerProgress) called after every evaluation, or None")
        .def("validate", &PlannerOptions::validate);

    py::class_<CandidateOutcome>(m, "CandidateOutcome", "Outcome of one maneuver case.")
        .def_readonly("kind", &CandidateOutcome::kind)
        .def_readonly("feasible", &CandidateOutcome::feasible)
        .def_readonly("reason", &CandidateOutcome::reason)
        .def_readonly("total_time", &CandidateOutcome::total_time, "s (0 when infeasible)")
        .def_readonly("initial_guess_total_time", &CandidateOutcome::initial_guess_total_time, "s")
        .def_readonly("initial_guess_feasible", &CandidateOutcome::initial_guess_feasible)
        .def_readonly("parameters", &CandidateOutcome::parameters)
        .def_readonly("evaluations", &CandidateOutcome::evaluations);

    py::class_<PlanResult>(m, "PlanResult", "Result of plan_grasp.")
        .def_readonly("feasible", &PlanResult::feasible)
        .def_readonly("reason", &PlanResult::reason)
        .def_property_readonly(
            "plan", [](const PlanResult& r) -> const GraspPlan* { return r.plan ? &*r.plan : nullptr; },
            py::return_value_policy::reference_internal, "The best GraspPlan, or None when infeasible.")
        .def_readonly("kind", &PlanResult::kind)
        .def_readonly("parameters", &PlanResult::parameters)
        .def_readonly("candidates", &PlanResult::candidates)
        .def_readonly("solve_time_s", &PlanResult::solve_time_s)
        .def_readonly("time_budget_spent", &PlanResult::time_budget_spent,
                      "the search was cut short by options.time_budget_s");

    m.def("paper_example_a", &paper_example_a,
          "The paper's Fig. 6 scenario (Sec. V) with the default vehicle and gripper: examples/paper_a.yaml.");
    m.def("paper_example_b", &paper_example_b,
          "The paper's Fig. 7 scenario (Sec. V) with the default vehicle and gripper: examples/paper_b.yaml.");
    m.def("plan_grasp", &plan_grasp, "problem"_a, "options"_a = PlannerOptions{},
          py::call_guard<py::gil_scoped_release>(),
          "Algorithm 1 over options.maneuvers: the minimum-time plan, never slower than the initial "
          "guess's and never violating the rotor bounds. Infeasibility is a result (feasible False, reason).");
    m.def("evaluate_candidate", &evaluate_candidate, "problem"_a, "kind"_a, "parameters"_a,
          "options"_a = PlannerOptions{}, py::call_guard<py::gil_scoped_release>(),
          "The plan of one case with the given maneuver parameters, without optimization (transfer "
          "settings and rotor_speed_margin from options). Deterministic: rebuilds a plan exactly.");
}

py::dict samples_to_dict(const PlanSamples& s) {
    return py::dict("time"_a = s.time, "phase"_a = s.phase, "flat"_a = s.flat, "yaw"_a = s.yaw,
                    "quaternion"_a = s.quaternion, "body_rates"_a = s.body_rates, "thrust"_a = s.thrust,
                    "torque"_a = s.torque, "rotor_speeds"_a = s.rotor_speeds, "gripper"_a = s.gripper,
                    "target"_a = s.target, "target_known"_a = s.target_known,
                    "gripper_closure"_a = s.gripper_closure);
}

}  // namespace

void bind_planner(py::module_& m) {
    bind_plan(m);
    bind_problem(m);
    bind_planner_api(m);
    m.attr("MAX_SAMPLE_RATE") = kMaxSampleRate;
    m.def("plan_sample_times", &plan_sample_times, "plan"_a, "rate"_a,
          "Sample times (s): k / rate from the start, the phase boundaries and the end.");
    m.def(
        "sample_plan",
        [](const GraspPlan& plan, const VehicleParams& vehicle, const GripperParams& gripper, double rate) {
            PlanSamples s;
            {
                py::gil_scoped_release release;
                s = sample_plan(plan, vehicle, gripper, rate);
            }
            return samples_to_dict(s);
        },
        "plan"_a, "vehicle"_a, "gripper"_a, "rate"_a,
        "Every column of trajectory.csv as arrays: time (N,), phase (N,) ints of Phase, flat (N, 15) "
        "position..snap, yaw (N, 3), quaternion (N, 4) wxyz, body_rates (N, 3), thrust (N,), torque (N, 3), "
        "rotor_speeds (N, 4), gripper (N, 3), target (N, 3), target_known (N,), gripper_closure (N,).");
}
