# SPDX-License-Identifier: MIT
"""The vehicle model from Python: hover and climb oracles, rotor lag in
closed form, mixing by hand (Sec. 5.1), the eq. (9) controller's output by
hand, eq. (8) shaping, presets as published."""
import math

import numpy as np
import pytest

import perimeter as p

G = 9.81


def test_presets_as_published():
    h, c = p.QuadrotorParams.hummingbird(), p.QuadrotorParams.crazyflie()
    assert h.mass == 0.5 and c.mass == 0.03
    np.testing.assert_array_equal(np.diag(h.J), [3.65e-3, 3.68e-3, 7.03e-3])
    assert h.f_max == pytest.approx(5.57e-6 * 1500**2) and c.f_max == pytest.approx(2.3e-8 * 2500**2)
    assert c.tau_m == 0.072 and h.d == 0.17 and h.layout == p.RotorLayout.plus
    assert h.hover_thrust() == pytest.approx(0.5 * G / 4, rel=1e-15)


@pytest.mark.parametrize("preset", ["hummingbird", "crazyflie"])
def test_hover_stays_put(preset):
    params = getattr(p.QuadrotorParams, preset)()
    s0 = p.hover_state(params, np.array([1.0, -2.0, 3.0]))
    s, traj = p.integrate(params, s0, np.full(4, params.hover_thrust()), 1.0, 1e-3)
    assert traj["position"].shape == (1001, 3) and traj["R"].shape == (1001, 3, 3)
    np.testing.assert_allclose(s.position, [1.0, -2.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(s.velocity, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.R, np.eye(3), atol=1e-15)
    np.testing.assert_array_equal(s0.position, [1.0, -2.0, 3.0])  # integrate() flies a copy


def test_climb_with_5_percent_extra_thrust_instant_rotors():
    # tau_m = 0: f = 1.05 m g at once, a = 0.05 g, z(1 s) = 0.5 * 0.05 * 9.81 (RK4 is exact for t^2)
    params = p.QuadrotorParams.hummingbird()
    params.tau_m = 0.0
    s, traj = p.integrate(params, p.hover_state(params, np.zeros(3)), np.full(4, 1.05 * params.hover_thrust()), 1.0)
    assert s.position[2] == pytest.approx(0.5 * 0.05 * G, rel=1e-12)
    assert s.velocity[2] == pytest.approx(0.05 * G, rel=1e-12)
    np.testing.assert_allclose(s.position[:2], 0.0, atol=1e-15)
    np.testing.assert_allclose(traj["position"][:, 2], 0.5 * 0.05 * G * traj["t"] ** 2, rtol=1e-11, atol=1e-15)


def test_climb_with_rotor_lag_in_closed_form():
    # tau f' = f_c - f from f_h: a(t) = 0.05 g (1 - exp(-t/tau)), so
    # z(t) = 0.05 g (t^2/2 - tau t + tau^2 (1 - exp(-t/tau))). step() takes
    # the exact lag at the RK4 stage times: Simpson's error only (1.4e-9 m).
    params = p.QuadrotorParams.hummingbird()
    tau, a, t, dt = params.tau_m, 0.05 * G, 1.0, 1e-3
    s, _ = p.integrate(params, p.hover_state(params, np.zeros(3)), np.full(4, 1.05 * params.hover_thrust()), t, dt)
    z = a * (t * t / 2 - tau * t + tau * tau * (1 - math.exp(-t / tau)))
    assert abs(s.position[2] - z) <= 1e-8
    assert s.position[2] < 0.5 * a * t * t  # the lag costs height
    np.testing.assert_allclose(s.rotor_thrusts, 1.05 * params.hover_thrust(), rtol=1e-12)


def test_step_in_place_equals_integrate_and_reports_clamping():
    params = p.QuadrotorParams.hummingbird()
    s = p.hover_state(params, np.zeros(3))
    cmd = np.array([1.3, 1.2, 1.1, 1.25])
    final, _ = p.integrate(params, s, cmd, 0.05, 1e-3)
    for _ in range(50):
        st = p.step(params, s, cmd, 1e-3)
        assert not st.saturated()
    np.testing.assert_array_equal(s.position, final.position)
    np.testing.assert_array_equal(s.R, final.R)
    st = p.step(params, s, np.array([-1.0, 0.5, 100.0, 0.5]), 1e-3)
    assert st.clamped_low == 0b0001 and st.clamped_high == 0b0100 and st.saturated()


def test_per_step_commands():
    params = p.QuadrotorParams.hummingbird()
    params.tau_m = 0.0
    hov = params.hover_thrust()
    cmds = np.tile([hov, hov, hov, hov], (100, 1))
    cmds[:50] *= 1.1  # 50 ms at a = 0.1 g, then hover: constant climb rate 0.05 * 0.1 g
    s, traj = p.integrate(params, p.hover_state(params, np.zeros(3)), cmds, 0.1, 1e-3)
    assert s.velocity[2] == pytest.approx(0.1 * G * 0.05, rel=1e-12)
    with pytest.raises(p.InputError, match=r"rotor_commands: expected an array of shape \(4,\) or \(100, 4\) \(one row per step\), got shape \(10, 4\)"):
        p.integrate(params, s, cmds[:10], 0.1, 1e-3)
    with pytest.raises(p.InputError, match="not a whole number of steps"):
        p.integrate(params, s, cmds[0], 0.1005, 1e-3)


def test_mixer_plus_by_hand_and_unmix_inverse():
    params = p.QuadrotorParams.hummingbird()
    d, c = params.d, params.c
    A = np.array([[1, 1, 1, 1], [d, 0, -d, 0], [0, d, 0, -d], [-c, c, -c, c]])
    np.testing.assert_allclose(p.mixer_matrix(params), A, rtol=1e-15)
    f = np.array([1.0, 2.0, 3.0, 4.5])
    w = p.mix(params, f)
    np.testing.assert_allclose([w.f, *w.M], A @ f, rtol=1e-14)
    np.testing.assert_allclose(p.unmix(params, w.f, w.M), f, rtol=1e-13)
    params.layout = p.RotorLayout.x
    s = d / math.sqrt(2)
    Ax = np.array([[1, 1, 1, 1], [s, s, -s, -s], [-s, s, s, -s], [-c, c, -c, c]])
    np.testing.assert_allclose(p.mixer_matrix(params), Ax, rtol=1e-15)
    np.testing.assert_allclose(p.unmix(params, *(lambda w: (w.f, w.M))(p.mix(params, f))), f, rtol=1e-13)
    mp = p.allocate(params, 4.0, np.array([0.5, -0.3, 0.02]), p.Allocation.moment_priority)
    assert np.all(mp >= 0) and np.all(mp <= params.f_max)


def test_se3_output_by_hand():
    # eq. (9): F = -k_q e_q - k_v e_v + m g e3 + m qddot_d, f = F . R e3,
    # r3 = F / |F|, r2 = r3 x [cos psi, sin psi, 0] normalised, r1 = r2 x r3,
    # M = -k_R e_R - k_Omega e_Omega + Omega x J Omega.
    vp, gains = p.QuadrotorParams.hummingbird(), p.Se3ControllerParams.hummingbird()
    ctl = p.Se3Controller(vp, gains)
    state = p.QuadrotorState(position=[0.1, -0.2, 1.0], velocity=[0.05, 0.0, -0.1])
    state.Omega = np.array([0.1, -0.2, 0.3])
    des = p.DesiredState(q_d=[0, 0, 1.2], qdot_d=[0.1, 0, 0], qddot_d=[0, 0.2, 0])
    out = ctl.compute(state, des)
    e_q = state.position - des.q_d
    e_v = state.velocity - des.qdot_d
    F = -gains.k_q * e_q - gains.k_v * e_v + vp.mass * G * np.array([0, 0, 1]) + vp.mass * des.qddot_d
    np.testing.assert_allclose(out.F, F, rtol=1e-14)
    assert out.f == pytest.approx(F[2], rel=1e-14)  # R = I: b3 = e3
    r3 = F / np.linalg.norm(F)
    r2 = np.cross(r3, [1, 0, 0])
    r2 /= np.linalg.norm(r2)
    Rd = np.column_stack([np.cross(r2, r3), r2, r3])
    np.testing.assert_allclose(out.R_d, Rd, atol=1e-14)
    E = Rd.T @ state.R - state.R.T @ Rd
    e_R = np.array([E[2, 1], E[0, 2], E[1, 0]]) / (2 * math.sqrt(1 + np.trace(Rd.T @ state.R)))
    np.testing.assert_allclose(out.e_R, e_R, atol=1e-14)
    np.testing.assert_allclose(out.e_Omega, state.Omega, atol=1e-15)
    M = -gains.k_R * e_R - gains.k_Omega * state.Omega + np.cross(state.Omega, vp.J @ state.Omega)
    np.testing.assert_allclose(out.M, M, atol=1e-14)
    e, inverted = p.attitude_error(state.R, out.R_d)
    np.testing.assert_array_equal(e, out.e_R)
    assert inverted is False and out.status == 0
    np.testing.assert_allclose(ctl.rotor_commands(out), p.unmix(vp, out.f, out.M), rtol=1e-15)


def test_closed_loop_hover_recovers_from_offset():
    # The SE(3) loop at 1 kHz brings a 10 cm offset back (design: omega_q = 4 rad/s, zeta 0.9)
    vp = p.QuadrotorParams.hummingbird()
    ctl = p.Se3Controller(vp, p.Se3ControllerParams.hummingbird())
    s = p.hover_state(vp, np.array([0.1, 0.0, 0.0]))
    des = p.DesiredState()
    for _ in range(5000):
        p.step(vp, s, ctl.rotor_commands(ctl.compute(s, des), p.Allocation.moment_priority), 1e-3)
    assert np.linalg.norm(s.position) < 1e-3


def test_command_shaping_eq8():
    st = p.make_command_shaping_state(np.array([1.0, 2.0, 3.0]))
    d = p.shape_command(st, np.array([0.2, 0.0, -0.1]), 0.02)
    np.testing.assert_allclose(d.q_d, [1.004, 2.0, 2.998], rtol=1e-15)
    np.testing.assert_array_equal(d.qdot_d, [0.2, 0.0, -0.1])
    np.testing.assert_allclose(d.qddot_d, [10.0, 0.0, -5.0], rtol=1e-14)
    np.testing.assert_array_equal(st.u_prev, [0.2, 0.0, -0.1])
    np.testing.assert_array_equal(st.q_prev, d.q_d)


def test_design_gains_hummingbird_preset():
    g = p.design_gains(p.QuadrotorParams.hummingbird(), p.Se3GainDesign.hummingbird())
    ref = p.Se3ControllerParams.hummingbird()
    assert (g.k_q, g.k_v) == pytest.approx((ref.k_q, ref.k_v), rel=1e-12)
    assert g.k_R == pytest.approx(ref.k_R, rel=1e-9) and g.k_Omega == pytest.approx(ref.k_Omega, rel=1e-4)
