// flight_limits.hpp, vehicle_presets.hpp: the flight envelope and the named vehicle presets.
#include "aerograsp/model/flight_limits.hpp"

#include <sstream>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "aerograsp/model/vehicle_presets.hpp"
#include "aerograsp/planning/plan_envelope.hpp"
#include "bindings.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using aerograsp::FlightLimits;
using aerograsp::VehiclePreset;

namespace {

std::string repr(const FlightLimits& l) {
    std::ostringstream s;
    s.precision(10);
    s << "FlightLimits(ground=" << l.ground << ", ground_clearance=" << l.ground_clearance << ", geofence_min=["
      << l.geofence_min.transpose() << "], geofence_max=[" << l.geofence_max.transpose()
      << "], max_speed=" << l.max_speed << ", max_tilt=" << l.max_tilt
      << ", max_horizontal_acceleration=" << l.max_horizontal_acceleration
      << ", max_vertical_acceleration_up=" << l.max_vertical_acceleration_up
      << ", max_vertical_acceleration_down=" << l.max_vertical_acceleration_down
      << ", max_body_rate=" << l.max_body_rate << ", max_jerk=" << l.max_jerk
      << ", approach_duration=" << l.approach_duration << ", approach_max_acceleration=" << l.approach_max_acceleration
      << ", approach_max_jerk=" << l.approach_max_jerk << ")";
    return s.str();
}

}  // namespace

void bind_limits(py::module_& m) {
    py::class_<FlightLimits>(m, "FlightLimits",
                             "The flight envelope (SI units, radians). Every bound is off (infinity; -infinity "
                             "for geofence_min) by default except the ground at z = 0, which O_B clears by "
                             "ground_clearance. Not validated on construction: call validate().")
        .def(py::init<>())
        .def_readwrite("ground", &FlightLimits::ground, "m, height of the ground plane in W (always on)")
        .def_readwrite("ground_clearance", &FlightLimits::ground_clearance,
                       "m, >= 0: O_B keeps z >= ground + ground_clearance (default 0.2 m)")
        .def_readwrite("geofence_min", &FlightLimits::geofence_min, "m, (3,); -inf on an axis: unbounded")
        .def_readwrite("geofence_max", &FlightLimits::geofence_max, "m, (3,); +inf on an axis: unbounded")
        .def_readwrite("max_speed", &FlightLimits::max_speed, "m/s, |r'| (inf: off)")
        .def_readwrite("max_tilt", &FlightLimits::max_tilt, "rad, angle between z_B and the vertical (inf: off)")
        .def_readwrite("max_horizontal_acceleration", &FlightLimits::max_horizontal_acceleration,
                       "m/s^2, |(r''_x, r''_y)| (inf: off)")
        .def_readwrite("max_vertical_acceleration_up", &FlightLimits::max_vertical_acceleration_up,
                       "m/s^2, r''_z <= this (inf: off)")
        .def_readwrite("max_vertical_acceleration_down", &FlightLimits::max_vertical_acceleration_down,
                       "m/s^2, -r''_z <= this (inf: off)")
        .def_readwrite("max_body_rate", &FlightLimits::max_body_rate, "rad/s, |omega| (inf: off)")
        .def_readwrite("max_jerk", &FlightLimits::max_jerk, "m/s^3, |r'''| (inf: off)")
        .def_readwrite("approach_duration", &FlightLimits::approach_duration,
                       "s, >= 0 (0: off): the last seconds of every transfer into a closure, where the "
                       "approach bounds hold too")
        .def_readwrite("approach_max_acceleration", &FlightLimits::approach_max_acceleration,
                       "m/s^2, |r''| over the approach (inf: off)")
        .def_readwrite("approach_max_jerk", &FlightLimits::approach_max_jerk,
                       "m/s^3, |r'''| over the approach (inf: off)")
        .def("validate", &FlightLimits::validate,
             "Raise InvalidParameterError naming the field (e.g. 'limits.max_tilt') on a bad value.")
        .def("limits_motion", &FlightLimits::limits_motion,
             "Whether any bound beyond the ground and the geofence is set (the approach's too).")
        .def("has_approach", &FlightLimits::has_approach, "Whether the calm approach is on.")
        .def("has_geofence", &FlightLimits::has_geofence, "Whether the geofence bounds any axis.")
        .def("lowest_body_height", &FlightLimits::lowest_body_height, "ground + ground_clearance, m.")
        .def("__copy__", [](const FlightLimits& l) { return l; })
        .def("__deepcopy__", [](const FlightLimits& l, const py::object&) { return l; }, "memo"_a)
        .def("__repr__", &repr);

    py::class_<VehiclePreset>(m, "VehiclePreset", "A named vehicle with the flight envelope it is flown with.")
        .def_readonly("name", &VehiclePreset::name)
        .def_readonly("description", &VehiclePreset::description)
        .def_readonly("vehicle", &VehiclePreset::vehicle, "VehicleParams (a copy on access)")
        .def_readonly("limits", &VehiclePreset::limits, "FlightLimits (a copy on access)");

    m.def("vehicle_preset", &aerograsp::vehicle_preset, "name"_a, py::return_value_policy::copy,
          "The preset called `name`; InvalidParameterError ('vehicle.preset') listing the available ones.");
    m.def("vehicle_preset_names", &aerograsp::vehicle_preset_names, "Names of every vehicle preset.");

    using aerograsp::PlanEnvelope;
    py::class_<PlanEnvelope>(m, "PlanEnvelope",
                             "A plan's peaks against its problem's limits (exact extrema of every part).")
        .def_property_readonly("feasible", [](const PlanEnvelope& e) { return e.report.feasible; })
        .def_property_readonly("max_violation", [](const PlanEnvelope& e) { return e.report.max_violation; },
                               "max normalized violation (<= 0: inside; rates relative, positions in m)")
        .def_property_readonly("binding_limit", [](const PlanEnvelope& e) { return e.report.binding_limit(); },
                               "the limit closest to (or most over) its bound, e.g. 'limits.max_tilt'")
        .def_property_readonly("binding_time", [](const PlanEnvelope& e) { return e.report.binding_time; }, "s")
        .def_readonly("min_body_height", &PlanEnvelope::min_body_height, "m, min z(O_B) - ground")
        .def_readonly("min_gripper_height", &PlanEnvelope::min_gripper_height,
                      "m, min z(O_G) - ground outside the closure")
        .def_readonly("min_geofence_margin", &PlanEnvelope::min_geofence_margin, "m (None without a geofence)")
        .def_readonly("max_speed", &PlanEnvelope::max_speed, "m/s")
        .def_readonly("max_tilt", &PlanEnvelope::max_tilt, "rad")
        .def_readonly("max_horizontal_acceleration", &PlanEnvelope::max_horizontal_acceleration, "m/s^2")
        .def_readonly("max_vertical_acceleration_up", &PlanEnvelope::max_vertical_acceleration_up, "m/s^2")
        .def_readonly("max_vertical_acceleration_down", &PlanEnvelope::max_vertical_acceleration_down, "m/s^2")
        .def_readonly("max_body_rate", &PlanEnvelope::max_body_rate, "rad/s")
        .def_readonly("max_jerk", &PlanEnvelope::max_jerk, "m/s^3")
        .def_readonly("approach_max_acceleration", &PlanEnvelope::approach_max_acceleration,
                      "m/s^2, |r''| of the transfer in over its approach (None without an approach)")
        .def_readonly("approach_max_jerk", &PlanEnvelope::approach_max_jerk,
                      "m/s^3, |r'''| of the transfer in over its approach (None without an approach)");
    m.def("plan_envelope", &aerograsp::plan_envelope, "plan"_a, "problem"_a,
          "The peaks of a plan against problem.limits (transfers with the gripper height, closure without).");
}
