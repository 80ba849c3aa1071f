# SPDX-License-Identifier: MIT
"""numpy conventions of the API (issue 18): the array attributes of states
and parameters are writable views of the C++ object (reading and writing);
non-finite vehicle states, commands and desired states raise ValueError
naming the argument; wrong shapes raise ValueError and wrong types
TypeError, both naming the argument and the expected shape in one wording:
"NAME: expected an array of shape S, got shape T"."""
import numpy as np
import pytest

import perimeter as p

NAN = float("nan")


def test_state_arrays_are_writable_views():
    # Given a state and a view of its position
    s = p.QuadrotorState(position=[1.0, 2.0, 3.0])
    q = s.position
    assert q.flags.writeable and not q.flags.owndata
    # When the view is written (the docstring's example)
    s.position[2] = 1.0
    # Then the state changed, and the earlier view sees it (one object, no copies)
    assert list(s.position) == [1.0, 2.0, 1.0] and q[2] == 1.0
    s.R[0, 1] = 0.5  # (3, 3) in numpy's [row, column] order, whatever Eigen's storage
    assert s.R[0, 1] == 0.5 and s.R[1, 0] == 0.0
    s.rotor_thrusts[3] = 2.5
    s.velocity += 1.0  # in place
    s.Omega[:] = [0.1, 0.2, 0.3]
    c = s.copy()
    assert list(c.rotor_thrusts) == [0, 0, 0, 2.5] and list(c.velocity) == [1, 1, 1] and list(c.Omega) == [0.1, 0.2, 0.3]
    assert c.R[0, 1] == 0.5
    c.position[0] = 9.0  # a copy is its own object
    assert s.position[0] == 1.0
    # Assigning a whole array also works, and is checked
    s.position = [4.0, 5.0, 6.0]
    assert list(q) == [4.0, 5.0, 6.0]
    with pytest.raises(ValueError, match=r"^position: expected an array of shape \(3,\), got shape \(2,\)$"):
        s.position = [1.0, 2.0]
    with pytest.raises(ValueError, match=r"^R: expected finite values"):
        s.R = np.full((3, 3), NAN)


def test_a_view_keeps_its_state_alive():
    q = p.QuadrotorState(position=[7.0, 8.0, 9.0]).position  # the state has no other reference
    import gc
    gc.collect()
    assert list(q) == [7.0, 8.0, 9.0]


def test_written_state_is_what_step_flies():
    # Given a hovering vehicle with instant rotors, moved 1 m up through the view
    params = p.QuadrotorParams.hummingbird()
    params.tau_m = 0.0
    s = p.hover_state(params, np.zeros(3))
    s.position[2] = 1.0
    s.velocity[0] = 0.5
    # When it flies 0.1 s at the hover thrust (no net force: uniform motion)
    p.step(params, s, np.full(4, params.hover_thrust()), 0.1)
    # Then it started from the written state: z = 1, x = 0.5 * 0.1
    assert s.position[2] == pytest.approx(1.0, abs=1e-12)
    assert s.position[0] == pytest.approx(0.05, rel=1e-12)


def test_params_J_is_a_writable_view():
    # Given the Hummingbird's J (3.65e-3 on the diagonal)
    params = p.QuadrotorParams.hummingbird()
    assert params.J[0, 0] == 3.65e-3 and params.J.flags.writeable
    # When J_xx is doubled through the view
    params.J[0, 0] *= 2
    # Then the angular acceleration about x under a pure roll moment halves
    # (J w' = M; integrate 1 ms from rest: w_x = M_x dt / J_xx)
    params.tau_m = 0.0
    M_x = 1e-3  # [N m], a pure roll moment at the hover thrust (unmix: the exact inverse of mix)
    f = p.unmix(params, 4 * params.hover_thrust(), [M_x, 0.0, 0.0])
    np.testing.assert_allclose(p.mix(params, f).M, [M_x, 0, 0], atol=1e-15)
    s, _ = p.integrate(params, p.hover_state(params, np.zeros(3)), f, 1e-3, dt=1e-3)
    assert s.Omega[0] == pytest.approx(M_x * 1e-3 / (2 * 3.65e-3), rel=1e-9)
    params.J = np.diag([1e-3, 2e-3, 3e-3])
    assert list(np.diag(params.J)) == [1e-3, 2e-3, 3e-3]
    with pytest.raises(ValueError, match=r"^J: expected an array of shape \(3, 3\), got shape \(3,\)$"):
        params.J = [1, 2, 3]


def test_other_vectors_are_views_too():
    d = p.DesiredState()
    d.q_d[1] = 2.0
    assert d.q_d[1] == 2.0
    w = p.Wrench(1.0, [0, 0, 0])
    w.M[2] = 0.5
    assert w.M[2] == 0.5
    r = p.RobotSpec(3, [1.0, 2.0, 3.0])
    r.position[0] = -1.0
    assert list(r.position) == [-1.0, 2.0, 3.0]


BAD_STATES = {
    "position": dict(position=[NAN, 0, 0]),
    "velocity": dict(velocity=[0, np.inf, 0]),
    "R": dict(R=[[1, 0, 0], [0, 1, 0], [0, 0, NAN]]),
    "Omega": dict(Omega=[0, 0, -np.inf]),
    "rotor_thrusts": dict(rotor_thrusts=[1, 1, NAN, 1]),
}


@pytest.mark.parametrize("name", sorted(BAD_STATES))
def test_no_nan_state_is_accepted(name):
    params = p.QuadrotorParams.hummingbird()
    # The constructor refuses it, naming the argument
    with pytest.raises(ValueError, match=rf"^{name}: expected finite values, got \["):
        p.QuadrotorState(**BAD_STATES[name])
    # A state made non-finite through its views is refused by whatever would fly it
    s = p.hover_state(params, np.zeros(3))
    getattr(s, name).flat[-1] = NAN
    hov = np.full(4, params.hover_thrust())
    with pytest.raises(ValueError, match=rf"^state\.{name}: expected finite values"):
        p.step(params, s, hov, 1e-3)
    with pytest.raises(ValueError, match=rf"^state\.{name}: expected finite values"):
        p.integrate(params, s, hov, 0.01)
    with pytest.raises(ValueError, match=rf"^state\.{name}: expected finite values"):
        p.Se3Controller().compute(s, p.DesiredState())


def test_no_nan_in_other_vehicle_arguments():
    params = p.QuadrotorParams.hummingbird()
    s = p.hover_state(params, np.zeros(3))
    with pytest.raises(ValueError, match=r"^position: expected finite values, got \[0.0, nan, 0.0\]$"):
        p.hover_state(params, [0, NAN, 0])
    with pytest.raises(ValueError, match=r"^rotor_commands: expected finite values"):
        p.step(params, s, [1, 1, 1, NAN], 1e-3)
    with pytest.raises(ValueError, match=r"^rotor_commands: expected finite values"):
        p.integrate(params, s, np.full((10, 4), NAN), 0.01)
    with pytest.raises(ValueError, match=r"^q_d: expected finite values"):
        p.DesiredState(q_d=[0, 0, NAN])
    d = p.DesiredState()
    d.qddot_d[0] = np.inf
    with pytest.raises(ValueError, match=r"^desired\.qddot_d: expected finite values"):
        p.Se3Controller().compute(s, d)
    # The state is untouched by a refused step
    assert list(s.position) == [0, 0, 0]


def test_controller_compute_refuses_an_undefined_curve_as_compute_team():
    # phi = log(x) is undefined at x = -1: compute names the position, compute_team the robot
    ctl = p.Controller(p.make_expression_curve("x^2 + y^2 - 1", "log(x)"))
    with pytest.raises(ValueError, match=r"^q: the curve is not finite at \[-1.0, 0.0, 0.0\] \(the expressions are undefined there\)$"):
        ctl.compute([-1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"^robot 0: the curve is not finite at its position \(the expressions are undefined there\)$"):
        ctl.compute_team([[-1.0, 0.0, 0.0]])
    out = ctl.compute([1.0, 0.0, 0.5])  # defined: alpha1 = 0, alpha2 = 0.5 - log(1) = 0.5
    assert out.alpha1 == 0.0 and out.alpha2 == 0.5 and out.finite()


SHAPES = [
    # (call, argument, expected shape, shape given)
    (lambda a: p.QuadrotorState(position=a), "position", r"\(3,\)", np.zeros(4)),
    (lambda a: p.QuadrotorState(R=a), "R", r"\(3, 3\)", np.zeros((3, 4))),
    (lambda a: p.QuadrotorState(rotor_thrusts=a), "rotor_thrusts", r"\(4,\)", np.zeros(3)),
    (lambda a: p.hover_state(p.QuadrotorParams(), a), "position", r"\(3,\)", np.zeros((1, 3))),
    (lambda a: p.step(p.QuadrotorParams(), p.QuadrotorState(), a, 1e-3), "rotor_commands", r"\(4,\)", np.zeros(3)),
    (lambda a: p.mix(p.QuadrotorParams(), a), "rotor_thrusts", r"\(4,\)", np.zeros(5)),
    (lambda a: p.DesiredState(q_d=a), "q_d", r"\(3,\)", np.zeros(2)),
    (lambda a: p.Wrench(1.0, a), "M", r"\(3,\)", np.zeros(2)),
    (lambda a: p.attitude_error(a, np.eye(3)), "R", r"\(3, 3\)", np.eye(2)),
    (lambda a: p.make_paper_curve().evaluate(a), "q", r"\(3,\)", np.zeros((2, 3))),
    (lambda a: p.make_paper_curve().alpha1(a), "points", r"\(3,\) or \(n, 3\)", np.zeros(2)),
    (lambda a: p.Controller(p.make_paper_curve()).compute(a), "q", r"\(3,\)", np.zeros(2)),
    (lambda a: p.Controller(p.make_paper_curve()).compute([3, 0, 0], neighbours=a), "neighbours", r"\(n, 3\)", np.zeros(3)),
    (lambda a: p.Controller(p.make_paper_curve()).compute_team(a), "positions", r"\(n, 3\)", np.zeros(3)),
    (lambda a: p.RobotSpec(0, a), "position", r"\(3,\)", np.zeros(2)),
]


def shape_of(a):
    return "(" + ", ".join(map(str, a.shape)) + ("," if a.ndim == 1 else "") + ")"


@pytest.mark.parametrize("k", range(len(SHAPES)))
def test_wrong_shapes_and_types_name_the_argument(k):
    call, name, expected, given = SHAPES[k]
    got = shape_of(given).replace("(", r"\(").replace(")", r"\)")
    # A wrong shape: ValueError (perimeter.InputError), the one wording
    with pytest.raises(ValueError, match=rf"^{name}: expected an array of shape {expected}, got shape {got}"):
        call(given)
    # Not numbers at all: TypeError naming the argument and the expected shape
    for bad, type_name in (("abc", "str"), (None, "NoneType"), ({"x": 1}, "dict")):
        with pytest.raises(TypeError, match=rf"^{name}: expected an array of shape {expected} of numbers, got {type_name}$"):
            call(bad)


def test_quaternion_in_and_out():
    # A quarter turn about z: R = [[0, -1, 0], [1, 0, 0], [0, 0, 1]], q = (0, 0, sin 45, cos 45) (x, y, z, w)
    s = p.QuadrotorState(R=[[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    h = np.sqrt(0.5)
    np.testing.assert_allclose(s.quaternion, [0, 0, h, h], atol=1e-16)
    # -q is the same rotation: given with w < 0, read back with w >= 0
    s.quaternion = [0, 0, -2 * h, -2 * h]  # not unit: normalised
    np.testing.assert_allclose(s.quaternion, [0, 0, h, h], atol=1e-16)
    np.testing.assert_allclose(s.R, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    # Half a turn about x: q = (1, 0, 0, 0), R = diag(1, -1, -1)
    s.quaternion = [1, 0, 0, 0]
    np.testing.assert_allclose(s.R, np.diag([1.0, -1.0, -1.0]), atol=1e-16)
    # Round trips over seeded random rotations (Rodrigues' formula as the oracle)
    rng = np.random.default_rng(1)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, np.pi)
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        s.R = R
        np.testing.assert_allclose(s.quaternion, [*(np.sin(angle / 2) * axis), np.cos(angle / 2)], atol=1e-14)
        s.quaternion = s.quaternion
        np.testing.assert_allclose(s.R, R, atol=1e-14)
    with pytest.raises(ValueError, match=r"^quaternion: expected a non-zero \(x, y, z, w\), got norm 0$"):
        s.quaternion = [0, 0, 0, 0]
    with pytest.raises(ValueError, match=r"^quaternion: expected an array of shape \(4,\), got shape \(3,\)$"):
        s.quaternion = [0, 0, 1]


def test_presets_say_what_differs_from_rotorpy():
    # The presets fly the plus layout with thrust lag (README's table); the docstrings say so and how to match RotorPy
    for make in (p.QuadrotorParams.hummingbird, p.QuadrotorParams.crazyflie):
        v = make()
        assert v.layout == p.RotorLayout.plus and v.lag == p.MotorLag.thrust
        assert "plus" in make.__doc__ and "thrust lag" in make.__doc__ and "MotorLag.rotor_speed" in make.__doc__


# ------------------------------------------------------------ scalar arguments (issue 18)

def _vehicle():
    v = p.QuadrotorParams.hummingbird()
    return v, p.hover_state(v, np.zeros(3)), np.full(4, v.hover_thrust())


def _sc():
    return p.load_scenario({"curve": {"preset": "paper"},
                            "team": {"augmented_radius": 0.6, "generate": {"layout": "ring", "count": 2, "radius": 2.2,
                                                                           "center": [0, 0, -1]}},
                            "simulation": {"duration": 0.1}})


def _setter(obj, name):
    return lambda x: setattr(obj, name, x)


# (call with the scalar, the name the message gives, whether NaN is refused by that name)
SCALARS = [
    (lambda x: p.integrate(*_vehicle(), x), "duration", False),
    (lambda x: p.integrate(*_vehicle(), 0.01, dt=x), "dt", False),
    (lambda x: p.step(*_vehicle(), x), "dt", False),
    (lambda x: p.unmix(_vehicle()[0], x, [0, 0, 0]), "f", True),
    (lambda x: p.allocate(_vehicle()[0], x, [0, 0, 0]), "f", True),
    (lambda x: p.Wrench(x), "f", True),
    (lambda x: p.Se3ControllerParams(k_R=x), "k_R", True),
    (lambda x: p.Se3GainDesign(omega_q=x), "omega_q", True),
    (lambda x: p.DesiredState(psi_d=x), "psi_d", True),
    (lambda x: p.shape_command(p.CommandShapingState(), [0, 0, 0], x), "dt", False),
    (lambda x: p.TeamParams(augmented_radius=x), "augmented_radius", True),
    (lambda x: p.RobotParams(sensing_radius=x), "sensing_radius", True),
    (lambda x: p.limit_velocity([1, 0, 0], x), "v_max", True),
    (lambda x: p.make_paper_curve(b=x), "b", True),
    (lambda x: p.make_expression_curve("x^2 + y^2 - 1", "0", sigma=x), "sigma", True),
    (lambda x: p.PaperCurveParams(e=x), "e", True),
    (lambda x: p.SimulationConfig(duration=x), "duration", True),
    (lambda x: p.KinematicSwarm(_sc()).advance(x), "dt", False),
    (lambda x: p.KinematicSwarm(_sc()).compute_commands(x), "t", True),
    (_setter(p.QuadrotorParams(), "mass"), "QuadrotorParams.mass", True),
    (_setter(p.QuadrotorParams(), "k_eta"), "QuadrotorParams.k_eta", True),
    (_setter(p.Se3ControllerParams(), "k_q"), "Se3ControllerParams.k_q", True),
    (_setter(p.TeamParams(), "v_max"), "TeamParams.v_max", True),
    (_setter(p.RobotParams(), "radius"), "RobotParams.radius", True),
    (_setter(p.DesiredState(), "psi_d"), "DesiredState.psi_d", True),
    (_setter(p.SimulationConfig(), "dt"), "SimulationConfig.dt", True),
]


@pytest.mark.parametrize("k", range(len(SCALARS)))
def test_scalar_arguments_of_the_wrong_type_name_the_argument(k):
    call, name, nan_refused = SCALARS[k]
    # Not a number: TypeError naming the argument (not pybind11's "incompatible function arguments")
    for bad, type_name in (("1.0", "str"), (None, "NoneType"), ([1.0], "list"), (True, "bool")):
        with pytest.raises(TypeError, match=rf"^{name}: expected a number, got {type_name}$"):
            call(bad)
    # NaN: ValueError naming it
    with pytest.raises(ValueError, match=rf"^{name}: expected a finite number" if nan_refused else rf"^{name}: "):
        call(NAN)
    # numpy scalars and ints are numbers (a value may still be refused, but not as a type)
    for ok in (np.float64(0.01), np.int32(1), 1):
        try:
            call(ok)
        except ValueError:
            pass


def test_integer_arguments_name_the_argument():
    sc = _sc()
    for bad, type_name in (("2", "str"), (1.5, "float"), (None, "NoneType"), (True, "bool")):
        with pytest.raises(TypeError, match=rf"^log_every: expected an integer, got {type_name}$"):
            p.run(sc, log_every=bad)
        with pytest.raises(TypeError, match=rf"^threads: expected an integer, got {type_name}$"):
            p.run(sc, threads=bad)
    with pytest.raises(ValueError, match=r"^log_every: expected an integer >= 1, got 0$"):
        p.run(sc, log_every=0)
    with pytest.raises(TypeError, match=r"^trajectory: expected a str, got int$"):
        p.run(sc, trajectory=1)
    with pytest.raises(TypeError, match=r"^alpha1: expected a str, got float$"):
        p.make_expression_curve(1.0, "0")
    assert p.run(sc, log_every=np.int64(2)).positions.shape == (4, 2, 3)  # steps 0, 2, 4 and the last, 5


def test_docstrings_use_the_shapes_the_errors_use():
    # The errors say "(n, 3)" for a list of points; the docstrings do not say "(m, 3)" for the same
    for f in (p.Controller.compute, p.Controller.compute_team, p.Curve.alpha1, p.control_step):
        assert "(m, 3)" not in f.__doc__, f
    assert "neighbours (n, 3)" in p.Controller.compute.__doc__
