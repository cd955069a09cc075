"""Bad inputs from Python raise typed errors (ValueError subclasses) that name the field."""
import contextlib
import copy
import math
import pickle

import numpy as np
import pytest

import aerograsp as ag

NAN = float("nan")


@contextlib.contextmanager
def raises_field(field, exc=ag.InvalidParameterError):
    """The block raises `exc` whose .field is `field` (or one of a set) and whose message
    starts with that field."""
    fields = {field} if isinstance(field, str) else set(field)
    with pytest.raises(exc) as info:
        yield info
    assert info.value.field in fields, (info.value.field, str(info.value))
    assert str(info.value).startswith(info.value.field + ":")


# --- the exception classes -----------------------------------------------------------------


def test_exception_hierarchy():
    assert issubclass(ag.InvalidParameterError, ag.AerograspError)
    assert issubclass(ag.InvalidParameterError, ValueError)
    assert issubclass(ag.SingularConfigurationError, ag.AerograspError)
    assert issubclass(ag.SingularConfigurationError, ValueError)
    assert issubclass(ag.InfeasibleError, ag.AerograspError)
    assert not issubclass(ag.InfeasibleError, ValueError)
    assert issubclass(ag.AerograspError, Exception)
    assert ag.InvalidParameterError.__module__ == "aerograsp"


def test_invalid_parameter_error_from_python_keeps_field_through_pickle():
    err = ag.InvalidParameterError("start.position: must have 3 entries", "start.position")
    assert err.field == "start.position"
    again = pickle.loads(pickle.dumps(err))
    assert type(again) is ag.InvalidParameterError
    assert again.field == "start.position"
    assert str(again) == str(err)


def test_require_finite():
    ag.require_finite(1.0, "x")
    with raises_field("scenario.value"):
        ag.require_finite(NAN, "scenario.value")
    with raises_field("scenario.value"):
        ag.require_finite(math.inf, "scenario.value")


# --- vehicle -------------------------------------------------------------------------------


def test_default_vehicle_is_valid():
    ag.default_vehicle().validate()
    ag.VehicleParams().validate()


@pytest.mark.parametrize("value", [NAN, math.inf, -1.0, 0.0])
def test_bad_mass(value):
    with raises_field("vehicle.mass"):
        ag.VehicleParams(mass=value).validate()


@pytest.mark.parametrize(
    "name", ["arm_length", "k_f", "k_m", "rotor_speed_min", "rotor_speed_max", "gravity"]
)
def test_nan_parameter_names_its_field(name):
    with raises_field("vehicle." + name):
        ag.VehicleParams(**{name: NAN}).validate()


@pytest.mark.parametrize("w_min, w_max", [(900.0, 900.0), (950.0, 900.0)])
def test_rotor_speed_min_not_below_max(w_min, w_max):
    with raises_field({"vehicle.rotor_speed_min", "vehicle.rotor_speed_max"}):
        ag.VehicleParams(rotor_speed_min=w_min, rotor_speed_max=w_max).validate()


@pytest.mark.parametrize(
    "inertia",
    [
        [0.012, -0.001, 0.022],  # a negative principal moment
        [0.012, 0.0, 0.022],  # singular
        [[0.012, 0.02, 0.0], [0.02, 0.012, 0.0], [0.0, 0.0, 0.022]],  # symmetric, indefinite
        [[0.012, 0.001, 0.0], [0.0, 0.012, 0.0], [0.0, 0.0, 0.022]],  # not symmetric
        [[0.012, 0.0, 0.0], [0.0, NAN, 0.0], [0.0, 0.0, 0.022]],
    ],
)
def test_inertia_not_positive_definite(inertia):
    with raises_field("vehicle.inertia"):
        ag.VehicleParams(inertia=inertia).validate()


def test_inertia_wrong_shape_is_rejected_on_assignment():
    with raises_field("vehicle.inertia"):
        ag.VehicleParams(inertia=[1.0, 2.0])
    v = ag.VehicleParams()
    with raises_field("vehicle.inertia"):
        v.inertia = np.eye(4)


@pytest.mark.parametrize("mass", [3.0, 0.01])
def test_infeasible_hover(mass):
    # 3 kg weighs more than the full thrust 4 k_f w_max^2 = 19.4 N; 10 g less than idle thrust.
    v = ag.VehicleParams(mass=mass)
    assert not (4 * v.k_f * v.rotor_speed_min**2 <= v.mass * v.gravity <= 4 * v.k_f * v.rotor_speed_max**2)
    with raises_field("vehicle.mass"):
        v.validate()


def test_vehicle_keyword_defaults_are_the_default_vehicle():
    d = ag.default_vehicle()
    v = ag.VehicleParams(mass=1.5)
    assert v.mass == 1.5
    np.testing.assert_array_equal(v.inertia, d.inertia)
    for name in ["arm_length", "k_f", "k_m", "rotor_speed_min", "rotor_speed_max", "gravity"]:
        assert getattr(v, name) == getattr(d, name)
    v.inertia = [0.01, 0.02, 0.03]
    np.testing.assert_array_equal(v.inertia, np.diag([0.01, 0.02, 0.03]))
    w = copy.deepcopy(v)
    w.mass = 2.0
    assert v.mass == 1.5


# --- gripper -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"rho": 0.0}, "gripper.rho"),
        ({"rho": -0.1}, "gripper.rho"),
        ({"beta": 3.5}, "gripper.beta"),
        ({"beta": -0.1}, "gripper.beta"),
        ({"alpha": NAN}, "gripper.alpha"),
        ({"grasp_time_min": 0.0}, "gripper.grasp_time_min"),
    ],
)
def test_bad_gripper(kwargs, field):
    with raises_field(field):
        ag.GripperParams(**kwargs).validate()


# --- maneuvers -----------------------------------------------------------------------------


def _target():
    return ag.TargetMotion(position=[0.0, 0.0, 0.478], velocity=[0.0, 1.0, 0.0])


def test_grasp_shorter_than_closure_time_is_rejected():
    v, g = ag.default_vehicle(), ag.GripperParams()
    xi_hover = math.pi - g.beta
    with raises_field("duration"):
        ag.HorizontalCircularManeuver(v, g, math.pi / 2, xi_hover, 1, 0.9 * g.grasp_time_min, 0.0, _target())
    with raises_field("duration"):
        ag.VerticalCircularManeuver(v, g, math.pi / 2, xi_hover, 0.0, 0.9 * g.grasp_time_min, 0.0, _target())
    # the same maneuvers with T_g = T_g^min are fine
    ag.HorizontalCircularManeuver(v, g, math.pi / 2, xi_hover, 1, g.grasp_time_min, 0.0, _target())
    ag.VerticalCircularManeuver(v, g, math.pi / 2, xi_hover, 0.0, g.grasp_time_min, 0.0, _target())


def test_xi_outside_admissible_interval_is_rejected():
    v, g = ag.default_vehicle(), ag.GripperParams()
    lower, upper = ag.HorizontalCircularManeuver.admissible_xi_interval(g.beta)
    with raises_field("xi_g"):
        ag.HorizontalCircularManeuver(v, g, 0.0, upper + 0.05, 1, 1.0, 0.0, _target())
    with raises_field({"xi_g", "zeta_g"}):
        ag.HorizontalCircularManeuver(v, g, 0.0, NAN, 1, 1.0, 0.0, _target())


def test_maneuver_time_outside_window():
    v, g = ag.default_vehicle(), ag.GripperParams()
    m = ag.HorizontalCircularManeuver(v, g, 0.0, math.pi - g.beta, 1, 1.0, 2.0, _target())
    with raises_field("t"):
        m.flat_state(1.5)
    with raises_field("t"):
        m.flat_states(np.array([2.0, 3.5]))
    with raises_field("times"):
        m.flat_states(np.array([2.0, NAN]))
    with raises_field("times"):
        m.flat_states(np.zeros((2, 2)))


def test_unknown_maneuver_name():
    assert ag.maneuver_kind_from_string("vertical") == ag.ManeuverKind.vertical
    assert ag.to_string(ag.ManeuverKind.horizontal_cw) == "horizontal_cw"
    with pytest.raises(ag.InvalidParameterError):
        ag.maneuver_kind_from_string("sideways")


# --- flatness: singular configurations and malformed arrays --------------------------------


def test_free_fall_is_singular():
    v = ag.default_vehicle()
    sigma = ag.FlatState(acceleration=[0.0, 0.0, -v.gravity])
    with pytest.raises(ag.SingularConfigurationError):
        ag.flat_to_full_state(sigma, v)
    with pytest.raises(ValueError):  # callers may catch the standard type
        ag.flat_to_rotor_speeds(sigma, v)


def test_thrust_along_yaw_reference_is_singular():
    v = ag.default_vehicle()
    # yaw 0: y_C = e2; a + g e3 = (0, 5, 0) puts z_B on y_C, so x_B has no direction
    sigma = ag.FlatState(acceleration=[0.0, 5.0, -v.gravity], yaw=0.0)
    with pytest.raises(ag.SingularConfigurationError):
        ag.flat_to_full_state(sigma, v)


def test_boundary_with_zero_thrust_is_singular():
    v = ag.default_vehicle()
    with pytest.raises(ag.SingularConfigurationError):
        ag.flat_state_from_boundary(ag.BoundaryState(thrust=0.0), v)
    with raises_field("attitude"):
        ag.flat_state_from_boundary(ag.BoundaryState(attitude=2 * np.eye(3), thrust=9.81), v)


def _arrays(n):
    return dict(
        positions=np.zeros((n, 3)),
        velocities=np.zeros((n, 3)),
        accelerations=np.zeros((n, 3)),
        jerks=np.zeros((n, 3)),
        snaps=np.zeros((n, 3)),
        yaws=np.zeros(n),
        yaw_rates=np.zeros(n),
        yaw_accs=np.zeros(n),
    )


@pytest.mark.parametrize(
    "name, bad",
    [
        ("velocities", np.zeros((4, 3))),
        ("jerks", np.zeros((5, 2))),
        ("snaps", np.zeros(15)),
        ("yaws", np.zeros((5, 1))),
        ("yaw_rates", np.zeros(4)),
        ("yaw_accs", np.zeros((5, 3))),
        ("positions", np.zeros((5, 4))),
    ],
)
def test_vectorised_flatness_rejects_mismatched_shapes(name, bad):
    args = _arrays(5)
    args[name] = bad
    with raises_field(name):
        ag.flat_to_full_states(vehicle=ag.default_vehicle(), **args)


@pytest.mark.parametrize("name", list(_arrays(1)))
@pytest.mark.parametrize("value", [NAN, math.inf])
def test_vectorised_flatness_rejects_non_finite(name, value):
    args = _arrays(5)
    args[name][3] = value
    with raises_field(name) as info:
        ag.flat_to_full_states(vehicle=ag.default_vehicle(), **args)
    assert "row 3" in str(info.value)


def test_vectorised_flatness_names_the_singular_sample():
    v = ag.default_vehicle()
    args = _arrays(5)
    args["accelerations"][2] = [0.0, 0.0, -v.gravity]
    with pytest.raises(ag.SingularConfigurationError, match="sample 2"):
        ag.flat_to_full_states(vehicle=v, **args)


def test_vectorised_flatness_validates_the_vehicle():
    with raises_field("vehicle.mass"):
        ag.flat_to_full_states(vehicle=ag.VehicleParams(mass=-1.0), **_arrays(3))
