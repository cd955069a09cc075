// controller.hpp, simulator.hpp, simulation.hpp: the geometric controller, the simulated
// vehicle and the closed-loop simulation of plans and missions (numpy records).
#include "aerograsp/model/drag_flatness.hpp"
#include "aerograsp/simulation/allocation.hpp"
#include "aerograsp/simulation/controller.hpp"
#include "aerograsp/simulation/simulation.hpp"
#include "aerograsp/simulation/simulator.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace aerograsp;

namespace {

void bind_allocation(py::module_& m) {
    py::enum_<AllocationMode>(m, "AllocationMode", "How a wrench the rotors cannot produce is brought within range.")
        .value("prioritized", AllocationMode::Prioritized)
        .value("clamp", AllocationMode::Clamp);
    py::class_<Allocation>(m, "Allocation", "Rotor speeds of allocate_wrench and what it gave up.")
        .def_readonly("rotor_speeds", &Allocation::rotor_speeds, "rad/s, in [w_min, w_max], (4,)")
        .def_readonly("wrench", &Allocation::wrench, "(u1, tau) the rotor speeds produce, (4,)")
        .def_readonly("saturated", &Allocation::saturated)
        .def_readonly("thrust_limited", &Allocation::thrust_limited)
        .def_readonly("attitude_limited", &Allocation::attitude_limited)
        .def_readonly("yaw_limited", &Allocation::yaw_limited);
    m.def("allocate_wrench", &allocate_wrench, "vehicle"_a, "thrust"_a, "torque"_a,
          "mode"_a = AllocationMode::Prioritized,
          "Rotor speeds within [w_min, w_max] for (thrust, torque): roll/pitch before thrust before yaw.");
    m.def("flat_to_full_state_with_drag", &flat_to_full_state_with_drag, "sigma"_a, "vehicle"_a, "drag"_a,
          "Flatness map of a vehicle with linear rotor drag diag(drag), 1/s (Faessler et al. 2018).");
}

void bind_controller(py::module_& m) {
    py::class_<ControllerOptions>(m, "ControllerOptions",
                                  "Allocation at the rotor limits, anti-windup and optional feed-forward.")
        .def(py::init<>())
        .def_readwrite("allocation", &ControllerOptions::allocation, "AllocationMode")
        .def_readwrite("anti_windup", &ControllerOptions::anti_windup, "hold the integral while thrust/attitude is limited")
        .def_readwrite("drag", &ControllerOptions::drag, "rotor-drag coefficients the feed-forward assumes, 1/s, (3,)")
        .def_readwrite("motor_time_constant", &ControllerOptions::motor_time_constant,
                       "s, rotor lag the feed-forward leads by (0: none)")
        .def("validate", &ControllerOptions::validate);
    py::class_<GeometricControllerGains>(m, "GeometricControllerGains",
                                         "Gains of the geometric SE(3) controller (per axis, (3,) arrays).")
        .def(py::init<>())
        .def_readwrite("position", &GeometricControllerGains::position, "k_x, N/m")
        .def_readwrite("velocity", &GeometricControllerGains::velocity, "k_v, N s/m")
        .def_readwrite("attitude", &GeometricControllerGains::attitude, "k_R, N m/rad")
        .def_readwrite("angular_rate", &GeometricControllerGains::angular_rate, "k_Omega, N m s/rad")
        .def_readwrite("position_integral", &GeometricControllerGains::position_integral, "k_I, N/(m s), >= 0")
        .def_readwrite("integral_limit", &GeometricControllerGains::integral_limit, "m s, anti-windup clamp")
        .def("validate", &GeometricControllerGains::validate)
        .def_static("for_vehicle", &GeometricControllerGains::for_vehicle, "vehicle"_a,
                    "Default gains rescaled by the vehicle's mass and inertia.");

    py::class_<ControlOutput>(m, "ControlOutput", "One evaluation of the geometric controller.")
        .def_readonly("thrust", &ControlOutput::thrust, "u1, N (before saturation)")
        .def_readonly("torque", &ControlOutput::torque, "(u2, u3, u4), N m (before saturation)")
        .def_readonly("rotor_speeds", &ControlOutput::rotor_speeds, "rad/s, allocated within [w_min, w_max], (4,)")
        .def_readonly("saturated", &ControlOutput::saturated)
        .def_readonly("thrust_limited", &ControlOutput::thrust_limited)
        .def_readonly("attitude_limited", &ControlOutput::attitude_limited)
        .def_readonly("yaw_limited", &ControlOutput::yaw_limited)
        .def_readonly("desired_attitude", &ControlOutput::desired_attitude, "R_d, (3, 3)")
        .def_readonly("position_error", &ControlOutput::position_error, "e_x = r - r_d, m, (3,)")
        .def_readonly("attitude_error", &ControlOutput::attitude_error, "e_R, rad, (3,)");

    py::class_<GeometricController>(m, "GeometricController",
                                    "Geometric tracking on SE(3) (Lee, Leok, McClamroch 2010) with flatness "
                                    "feed-forward and optional integral action.")
        .def(py::init([](const VehicleParams& v, const std::optional<GeometricControllerGains>& g,
                         const ControllerOptions& o) {
                 return GeometricController(v, g.value_or(GeometricControllerGains::for_vehicle(v)), o);
             }),
             "vehicle"_a, "gains"_a = py::none(), "options"_a = ControllerOptions{},
             "vehicle: the model the controller believes in; gains: None for for_vehicle(vehicle).")
        .def("compute", &GeometricController::compute, "state"_a, "reference"_a,
             "position_error_integral"_a = Eigen::Vector3d::Zero().eval(), "ahead"_a = py::none(),
             "ControlOutput tracking the flat-state reference from the measured RigidBodyState "
             "(ahead: the reference at t + options.motor_time_constant, for the motor-lag feed-forward).")
        .def("integrate_position_error",
             py::overload_cast<const Eigen::Vector3d&, const Eigen::Vector3d&, double>(
                 &GeometricController::integrate_position_error, py::const_),
             "integral"_a, "position_error"_a, "dt"_a, "The integral of e_x advanced by dt (s), clamped.")
        .def("integrate_position_error",
             py::overload_cast<const Eigen::Vector3d&, const Eigen::Vector3d&, double, const ControlOutput&>(
                 &GeometricController::integrate_position_error, py::const_),
             "integral"_a, "position_error"_a, "dt"_a, "last"_a,
             "The same, held while `last` gave up thrust or roll/pitch (options.anti_windup).")
        .def_property_readonly("vehicle", &GeometricController::vehicle)
        .def_property_readonly("gains", &GeometricController::gains)
        .def_property_readonly("options", &GeometricController::options);
}

void bind_simulator(py::module_& m) {
    py::class_<WindGust>(m, "WindGust", "A constant force (N, W) on the body over [start, start + duration] (s).")
        .def(py::init<>())
        .def_readwrite("start", &WindGust::start)
        .def_readwrite("duration", &WindGust::duration)
        .def_readwrite("force", &WindGust::force);
    py::class_<SimulatorOptions>(m, "SimulatorOptions", "Imperfections of the simulated vehicle.")
        .def(py::init<>())
        .def_readwrite("motor_time_constant", &SimulatorOptions::motor_time_constant, "s, first-order rotor lag")
        .def_readwrite("mass_scale", &SimulatorOptions::mass_scale, "true mass / nominal mass")
        .def_readwrite("inertia_scale", &SimulatorOptions::inertia_scale, "true inertia / nominal inertia")
        .def_readwrite("drag", &SimulatorOptions::drag, "linear rotor drag (d_x, d_y, d_z), 1/s, (3,)")
        .def_readwrite("gust", &SimulatorOptions::gust)
        .def("validate", &SimulatorOptions::validate);
    py::class_<QuadrotorSimulator>(m, "QuadrotorSimulator",
                                   "Eq. (2)-(3) integrated with RK4; rotor speeds saturated, optionally lagging.")
        .def(py::init<const VehicleParams&, const SimulatorOptions&, const RigidBodyState&, const Eigen::Vector4d&,
                      double>(),
             "vehicle"_a, "options"_a, "initial_state"_a, "initial_rotor_speeds"_a, "start_time"_a = 0.0)
        .def("step", &QuadrotorSimulator::step, "rotor_speed_command"_a, "dt"_a,
             "Advance by dt (s) holding the rotor-speed command (rad/s, (4,); saturated).")
        .def("time", &QuadrotorSimulator::time, "s")
        .def("state", &QuadrotorSimulator::state, "The true RigidBodyState (a copy).")
        .def("rotor_speeds", &QuadrotorSimulator::rotor_speeds, "Actual rotor speeds, rad/s, (4,).")
        .def("mass", &QuadrotorSimulator::mass, "kg, including payload")
        .def("add_payload", &QuadrotorSimulator::add_payload, "mass"_a, "kg at the centre of mass (negative removes)")
        .def("true_vehicle", &QuadrotorSimulator::true_vehicle);
}

py::dict record_to_dict(const SimulationRecord& r) {
    return py::dict("time"_a = r.time, "task"_a = r.task, "phase"_a = r.phase, "position"_a = r.position,
                    "velocity"_a = r.velocity, "quaternion"_a = r.quaternion, "omega"_a = r.omega,
                    "reference_position"_a = r.reference_position, "reference_velocity"_a = r.reference_velocity,
                    "reference_yaw"_a = r.reference_yaw, "rotor_speeds"_a = r.rotor_speeds,
                    "rotor_commands"_a = r.rotor_commands, "saturated"_a = r.saturated, "gripper"_a = r.gripper,
                    "target"_a = r.target, "closure"_a = r.closure);
}

void bind_closed_loop(py::module_& m) {
    py::class_<SensorNoise>(m, "SensorNoise", "Standard deviations of the measurement noise (SI).")
        .def(py::init<>())
        .def_readwrite("position", &SensorNoise::position, "m")
        .def_readwrite("velocity", &SensorNoise::velocity, "m/s")
        .def_readwrite("attitude", &SensorNoise::attitude, "rad")
        .def_readwrite("angular_rate", &SensorNoise::angular_rate, "rad/s");
    py::class_<SimulationOptions>(m, "SimulationOptions", "Every option of the closed-loop simulation.")
        .def(py::init<>())
        .def_readwrite("physics_rate", &SimulationOptions::physics_rate, "Hz, >= 500")
        .def_readwrite("control_rate", &SimulationOptions::control_rate, "Hz, <= physics_rate")
        .def_readwrite("record_rate", &SimulationOptions::record_rate, "Hz, <= control_rate")
        .def_readwrite("model", &SimulationOptions::model, "SimulatorOptions")
        .def_readwrite("sensor_noise", &SimulationOptions::sensor_noise)
        .def_readwrite("noise", &SimulationOptions::noise, "SensorNoise")
        .def_readwrite("seed", &SimulationOptions::seed)
        .def_readwrite("gains", &SimulationOptions::gains, "GeometricControllerGains or None (for_vehicle)")
        .def_readwrite("controller", &SimulationOptions::controller, "ControllerOptions")
        .def_readwrite("capture_position_tolerance", &SimulationOptions::capture_position_tolerance, "m")
        .def_readwrite("capture_velocity_tolerance", &SimulationOptions::capture_velocity_tolerance, "m/s")
        .def_readwrite("payload_mass", &SimulationOptions::payload_mass, "kg")
        .def_readwrite("hold_time", &SimulationOptions::hold_time, "s")
        .def_readwrite("ground", &SimulationOptions::ground,
                       "m, height of the ground plane in W: touching it fails the flight")
        .def("validate", &SimulationOptions::validate);
    py::class_<GraspEvent>(m, "GraspEvent", "One closure or opening and whether the gripper stayed on the target.")
        .def_readonly("task", &GraspEvent::task)
        .def_readonly("action", &GraspEvent::action)
        .def_readonly("start_time", &GraspEvent::start_time, "s")
        .def_readonly("end_time", &GraspEvent::end_time, "s")
        .def_readonly("success", &GraspEvent::success)
        .def_readonly("max_position_error", &GraspEvent::max_position_error, "m")
        .def_readonly("max_velocity_error", &GraspEvent::max_velocity_error, "m/s");
    py::class_<SimulationResult>(m, "SimulationResult", "Outcome of a closed-loop simulation.")
        .def_property_readonly("record", [](const SimulationResult& r) { return record_to_dict(r.record); },
                               "dict of arrays at record_rate")
        .def_readonly("grasps", &SimulationResult::grasps)
        .def_readonly("success", &SimulationResult::success)
        .def_readonly("max_tracking_error", &SimulationResult::max_tracking_error, "m")
        .def_readonly("rms_tracking_error", &SimulationResult::rms_tracking_error, "m")
        .def_readonly("saturation_time", &SimulationResult::saturation_time, "s")
        .def_readonly("min_body_height", &SimulationResult::min_body_height, "m, min z(O_B) - ground")
        .def_readonly("min_gripper_height", &SimulationResult::min_gripper_height,
                      "m, min z(O_G) - ground outside the closures")
        .def_readonly("ground_contact_time", &SimulationResult::ground_contact_time,
                      "s, when the vehicle first touched the ground (None: never)");
    m.def("simulate_mission", &simulate_mission, "mission"_a, "vehicle"_a, "gripper"_a,
          "options"_a = SimulationOptions{}, py::call_guard<py::gil_scoped_release>(),
          "Fly the plans of a mission back to back in closed loop.");
    m.def("simulate_plan", &simulate_plan, "plan"_a, "vehicle"_a, "gripper"_a, "options"_a = SimulationOptions{},
          py::call_guard<py::gil_scoped_release>(), "Fly one plan in closed loop.");
}

}  // namespace

void bind_simulation(py::module_& m) {
    bind_allocation(m);
    bind_controller(m);
    bind_simulator(m);
    bind_closed_loop(m);
}
