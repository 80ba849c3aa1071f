# SPDX-License-Identifier: MIT
"""Rotor speeds, k_eta and any rotor geometry (issue 18, comparing with
other simulators): thrust f = k_eta omega^2 in and out, free rotor positions
and yaw directions (RotorLayout.custom), and QuadrotorParams.crazyflie_rotorpy(),
RotorPy's Crazyflie as RotorPy flies it, against an independent model written
in RotorPy's own terms (rotor speeds in rad/s as state, scalar-last
quaternion, yaw moment rotor_directions_i k_m omega_i^2)."""
import math

import numpy as np
import pytest

import perimeter as p

# RotorPy's rotorpy/vehicles/crazyflie_params.py, as published.
CF = dict(mass=0.03, Ixx=1.43e-5, Iyy=1.43e-5, Izz=2.89e-5, d=0.043, k_eta=2.3e-08, k_m=7.8e-10, tau_m=0.072,
          rotor_speed_max=2500.0, rotor_directions=np.array([1.0, -1.0, 1.0, -1.0]))
CF["rotor_pos"] = CF["d"] * np.array([[0.70710678118, 0.70710678118, 0], [0.70710678118, -0.70710678118, 0],
                                      [-0.70710678118, -0.70710678118, 0], [-0.70710678118, 0.70710678118, 0]])


def test_k_eta_and_rotor_speeds_in_and_out():
    v = p.QuadrotorParams.crazyflie()
    assert v.k_eta == 2.3e-8 and p.QuadrotorParams.hummingbird().k_eta == 5.57e-6
    # k_m = c k_eta = 7.8e-10; omega_max = sqrt(f_max / k_eta) = 2500 rad/s (f_max = k_eta 2500^2)
    assert math.isclose(v.k_m, 7.8e-10, rel_tol=1e-15)
    assert math.isclose(v.rotor_speed_max, 2500.0, rel_tol=1e-15)
    # Hover: omega = sqrt(m g / (4 k_eta)) = sqrt(0.03 * 9.81 / (4 * 2.3e-8)) = 1788.55 rad/s (RotorPy's
    # Multirotor starts at 1788.53 rad/s)
    assert math.isclose(v.hover_rotor_speed(), math.sqrt(0.2943 / 4 / 2.3e-8), rel_tol=1e-14)
    assert abs(v.hover_rotor_speed() - 1788.53) < 0.05
    # thrust <-> speed, any shape, f = k_eta w^2; negative values count as 0
    w = np.array([[0.0, 1000.0], [2500.0, -5.0]])
    f = v.thrusts_from_rotor_speeds(w)
    np.testing.assert_array_equal(f, [[0.0, 2.3e-8 * 1e6], [2.3e-8 * 2500.0 ** 2, 0.0]])
    np.testing.assert_allclose(v.rotor_speeds(f), [[0.0, 1000.0], [2500.0, 0.0]], rtol=1e-15)
    assert v.rotor_speeds(v.hover_thrust()) == v.hover_rotor_speed()
    # Setting k_m or rotor_speed_max sets c and f_max
    v.k_m = 2 * 7.8e-10
    assert math.isclose(v.c, 2 * 7.8e-10 / 2.3e-8, rel_tol=1e-15)
    v.rotor_speed_max = 2000.0
    assert math.isclose(v.f_max, 2.3e-8 * 4e6, rel_tol=1e-15)
    v.k_eta = 0.0
    with pytest.raises(ValueError, match=r"QuadrotorParams\.k_eta must be finite and > 0"):
        v.validate()


def test_commands_as_rotor_speeds_fly_as_the_same_thrusts():
    v = p.QuadrotorParams.crazyflie_rotorpy()
    s0 = p.hover_state(v, np.zeros(3))
    w = np.array([1800.0, 1790.0, 1800.0, 1785.0])  # rad/s
    a, ta = p.integrate(v, s0, w, 0.2, command="rotor_speed")
    b, tb = p.integrate(v, s0, v.thrusts_from_rotor_speeds(w), 0.2)
    for k in ("position", "velocity", "R", "Omega", "rotor_thrusts", "rotor_speeds"):
        np.testing.assert_array_equal(ta[k], tb[k])
    # The speeds logged are sqrt(f / k_eta) of the thrusts logged, and follow the rotor-speed lag exactly:
    # tau_m wdot = w_cmd - w, so w(t) = w_cmd + (w0 - w_cmd) exp(-t / tau_m)
    np.testing.assert_allclose(ta["rotor_speeds"], np.sqrt(ta["rotor_thrusts"] / v.k_eta), rtol=1e-15)
    w0 = v.hover_rotor_speed()
    expect = w + (w0 - w) * math.exp(-0.2 / 0.072)
    np.testing.assert_allclose(ta["rotor_speeds"][-1], expect, rtol=1e-12)
    # step() takes them too
    s = s0.copy()
    p.step(v, s, w, 1e-3, command="rotor_speed")
    np.testing.assert_array_equal(s.position, ta["position"][1])
    with pytest.raises(ValueError, match=r"^command: expected 'thrust' or 'rotor_speed', got 'rpm'$"):
        p.step(v, s, w, 1e-3, command="rpm")


def test_rotorpy_crazyflie_preset_is_rotorpys_layout():
    v = p.QuadrotorParams.crazyflie_rotorpy()
    assert v.layout == p.RotorLayout.custom and v.lag == p.MotorLag.rotor_speed
    assert (v.mass, v.d, v.tau_m, v.k_eta) == (0.03, 0.043, 0.072, 2.3e-8)
    np.testing.assert_array_equal(np.diag(v.J), [1.43e-5, 1.43e-5, 2.89e-5])
    np.testing.assert_allclose(v.k_m, 7.8e-10, rtol=1e-15)
    np.testing.assert_array_equal(v.rotor_positions, CF["rotor_pos"])
    np.testing.assert_array_equal(v.rotor_directions, CF["rotor_directions"])
    # Its mixer by hand, s = d / sqrt 2: M1 = sum y_i f_i, M2 = -sum x_i f_i, M3 = c sum dir_i f_i
    s, c = 0.043 * 0.70710678118, v.c
    np.testing.assert_array_equal(p.mixer_matrix(v), [[1, 1, 1, 1], [s, -s, -s, s], [-s, -s, s, s],
                                                      [c, -c, c, -c]])
    # The plus and x presets report their own geometry (docs/conventions.md's table)
    plus = p.QuadrotorParams.hummingbird()
    np.testing.assert_array_equal(plus.rotor_positions, [[0, 0.17, 0], [-0.17, 0, 0], [0, -0.17, 0], [0.17, 0, 0]])
    np.testing.assert_array_equal(plus.rotor_directions, [-1, 1, -1, 1])
    hb = p.QuadrotorParams.hummingbird_rotorpy()
    assert hb.layout == p.RotorLayout.custom and hb.k_eta == 5.57e-6 and hb.tau_m == 0.005
    np.testing.assert_array_equal(hb.rotor_directions, [1, -1, 1, -1])


def test_custom_geometry_equal_to_a_layout_flies_the_same():
    # The plus and x frames given as free rotor positions and directions: the same matrix, the same
    # unmix, the same moment-priority allocation (the general algorithm against the layouts' own), and
    # the same flight.
    rng = np.random.default_rng(3)
    for layout in (p.RotorLayout.plus, p.RotorLayout.x):
        ref = p.QuadrotorParams.hummingbird()
        ref.layout = layout
        cus = p.QuadrotorParams.hummingbird()
        cus.set_rotors(ref.rotor_positions, ref.rotor_directions)
        assert cus.layout == p.RotorLayout.custom
        np.testing.assert_allclose(p.mixer_matrix(cus), p.mixer_matrix(ref), rtol=0, atol=1e-17)
        for _ in range(50):
            f = rng.uniform(-5, 60)
            M = rng.normal(scale=[1.5, 1.5, 0.5])
            np.testing.assert_allclose(p.unmix(cus, f, M), p.unmix(ref, f, M), atol=1e-12)
            np.testing.assert_allclose(p.allocate(cus, f, M, p.Allocation.moment_priority),
                                       p.allocate(ref, f, M, p.Allocation.moment_priority), atol=1e-12)
        s0 = p.QuadrotorState(Omega=[0.3, -0.2, 0.1], rotor_thrusts=np.full(4, ref.hover_thrust()))
        cmd = ref.hover_thrust() * np.array([1.02, 0.99, 1.01, 0.97])
        np.testing.assert_allclose(p.integrate(cus, s0, cmd, 0.5)[0].R, p.integrate(ref, s0, cmd, 0.5)[0].R, atol=1e-13)


def test_moment_priority_on_an_uneven_frame():
    # Rotors of an uneven frame (centre of mass 1 cm behind the middle, longer front arms): the
    # allocation keeps M exactly and gives up collective thrust, within [0, f_max].
    v = p.QuadrotorParams.hummingbird()
    v.set_rotors([[0.2, 0.15], [-0.15, 0.15], [-0.15, -0.15], [0.2, -0.15]], [-1, 1, -1, 1])
    for f, M in ((20.0, [0.3, -0.2, 0.05]), (0.5, [0.4, 0.1, 0.0]), (49.0, [0.2, 0.2, 0.1])):
        u = p.allocate(v, f, M, p.Allocation.moment_priority)
        assert u.min() >= 0 and u.max() <= v.f_max
        w = p.mix(v, u)
        np.testing.assert_allclose(w.M, M, atol=1e-12)
    # Unsaturated: exactly the wrench asked for
    u = p.allocate(v, 20.0, [0.3, -0.2, 0.05], p.Allocation.moment_priority)
    np.testing.assert_allclose(u, p.unmix(v, 20.0, [0.3, -0.2, 0.05]), atol=1e-12)


def test_set_rotors_refuses_what_cannot_hover():
    v = p.QuadrotorParams.hummingbird()
    with pytest.raises(ValueError, match=r"level hover needs a positive thrust on every rotor"):
        v.set_rotors([[0.1, 0.1], [0.2, 0.1], [0.2, -0.1], [0.1, -0.1]], [-1, 1, -1, 1])  # all in front of the CoM
    with pytest.raises(ValueError, match=r"invertible mixer matrix"):
        v.set_rotors([[0.1, 0], [-0.1, 0], [0.2, 0], [-0.2, 0]], [-1, 1, -1, 1])  # all on the x axis: no roll
    with pytest.raises(ValueError, match=r"^directions: expected \+1 or -1 for each rotor, got \[1\.0, 0\.5, -1\.0, 1\.0\]$"):
        v.set_rotors(np.zeros((4, 3)), [1, 0.5, -1, 1])
    with pytest.raises(ValueError, match=r"^positions: expected an array of shape \(4, 3\) or \(4, 2\), got shape \(3, 3\)$"):
        v.set_rotors(np.zeros((3, 3)), [1, -1, 1, -1])
    assert v.layout == p.RotorLayout.plus  # a refused geometry changes nothing


# ------------------------------------------------------------ RotorPy's model, independently

def quat_to_R(q):
    """(x, y, z, w), scalar last (RotorPy, scipy), to body-to-world R."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rotorpy_rates(x, w_cmd):
    """RotorPy's Multirotor with aero=False, in its own terms: state [x (3), v (3), q (4, scalar last),
    w (3), rotor speeds (4)]; thrust k_eta omega^2 along b3 at rotor_pos, yaw moment
    rotor_directions k_m omega^2, tau_m omegadot = omega_cmd - omega."""
    v, q, Om, wr = x[3:6], x[6:10], x[10:13], x[13:17]
    I = np.diag([CF["Ixx"], CF["Iyy"], CF["Izz"]])
    T = CF["k_eta"] * wr ** 2
    M = np.zeros(3)
    for i in range(4):
        M += np.cross(CF["rotor_pos"][i], [0, 0, T[i]])
    M[2] += np.sum(CF["rotor_directions"] * CF["k_m"] * wr ** 2)
    R = quat_to_R(q / np.linalg.norm(q))
    dx = np.empty(17)
    dx[0:3] = v
    dx[3:6] = (R @ [0, 0, T.sum()] + [0, 0, -CF["mass"] * 9.81]) / CF["mass"]
    qv, qw = q[:3], q[3]
    dx[6:9] = 0.5 * (qw * Om + np.cross(qv, Om))  # q' = q (x) (Omega, 0) / 2
    dx[9] = -0.5 * qv @ Om
    dx[10:13] = np.linalg.solve(I, M - np.cross(Om, I @ Om))
    dx[13:17] = (w_cmd - wr) / CF["tau_m"]
    return dx


def rotorpy_fly(x, w_cmd, t, h):
    for _ in range(int(round(t / h))):
        k1 = rotorpy_rates(x, w_cmd)
        k2 = rotorpy_rates(x + 0.5 * h * k1, w_cmd)
        k3 = rotorpy_rates(x + 0.5 * h * k2, w_cmd)
        k4 = rotorpy_rates(x + h * k3, w_cmd)
        x = x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_crazyflie_rotorpy_matches_rotorpys_equations():
    # Given a state in RotorPy's terms (quaternion scalar last, rotor speeds in rad/s) and constant
    # commanded rotor speeds around hover with a differential (the vehicle turns)
    v = p.QuadrotorParams.crazyflie_rotorpy()
    q0 = np.array([0.1, -0.2, 0.3, 0.9])
    q0 /= np.linalg.norm(q0)
    w0 = np.array([1700.0, 1900.0, 1750.0, 1850.0])
    w_cmd = np.array([1820.0, 1780.0, 1830.0, 1770.0])
    s0 = p.QuadrotorState(position=[0.1, 0.2, 1.0], velocity=[0.2, -0.1, 0.05], Omega=[0.5, -0.3, 0.2],
                          rotor_thrusts=v.thrusts_from_rotor_speeds(w0))
    s0.quaternion = q0
    x0 = np.concatenate([s0.position, s0.velocity, q0, s0.Omega, w0])
    # When both fly 0.5 s
    final, traj = p.integrate(v, s0, w_cmd, 0.5, dt=1e-4, command="rotor_speed")
    x1 = rotorpy_fly(x0, w_cmd, 0.5, 1e-4)
    # Then they agree: position, velocity, attitude, rates and rotor speeds
    np.testing.assert_allclose(final.position, x1[0:3], atol=1e-9)
    np.testing.assert_allclose(final.velocity, x1[3:6], atol=1e-9)
    q1 = x1[6:10] / np.linalg.norm(x1[6:10])
    np.testing.assert_allclose(final.R, quat_to_R(q1), atol=1e-9)
    np.testing.assert_allclose(final.Omega, x1[10:13], atol=1e-8)
    np.testing.assert_allclose(traj["rotor_speeds"][-1], x1[13:17], rtol=1e-12)
    # and the case is not trivial: the yaw differential turned it
    assert np.abs(final.Omega - s0.Omega).max() > 1.0
