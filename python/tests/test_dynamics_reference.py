# SPDX-License-Identifier: MIT
"""The rigid-body model (dynamics::step at 1 kHz, Sec. 5.1) against an
independently written reference: plain numpy, attitude as a unit quaternion
(not a rotation matrix), the rotor lag as part of a 17-state ODE, the wrench
from the rotor table of docs/conventions.md (not mixer_matrix()), classical
RK4 at 1e-4 s. Random initial states and constant rotor thrust commands, with
tau_m = 0 and tau_m > 0 (both lag laws), both layouts: positions, velocities,
R, Omega and rotor thrusts agree to 1e-6 over 1 s (measured: 3e-12 with
tau_m = 0, 1.5e-8 with tau_m = 5 ms, 7e-9 with 72 ms; |Omega| reaches 14 rad/s).

This is also the recipe to compare with another simulator: build the same
QuadrotorState, call perimeter.integrate() with the constant commands, and
compare traj[...] with its trajectory (docs/conventions.md maps RotorPy)."""
import functools
import math

import numpy as np
import pytest

import perimeter as p

T = 1.0          # [s]
H_REF = 1e-4     # reference step [s] (its own error: test_reference_is_converged)
DT = 1e-3        # the model's step (the simulator's 1 kHz)
TOL = 1e-6


# ------------------------------------------------------------ reference

def rotor_table(layout, d, c):
    """(positions (4, 2), yaw moment per newton (4,)) from the table in
    docs/conventions.md: CCW rotors give -c f, CW rotors +c f."""
    if layout == "plus":
        pos = [(0.0, d), (-d, 0.0), (0.0, -d), (d, 0.0)]
    else:
        s = d / math.sqrt(2.0)
        pos = [(s, s), (-s, s), (-s, -s), (s, -s)]
    spin = [-c, c, -c, c]  # rotors 1, 3 CCW; 2, 4 CW
    return np.array(pos), np.array(spin)


def quat_to_R(q):
    """Unit quaternion (w, x, y, z), K x 4, to body-to-world R, K x 3 x 3."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((q.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def R_to_quat(R):
    """Rotation matrix to unit quaternion (Shepperd's method, one matrix)."""
    tr = np.trace(R)
    if tr > 0:
        s = 2 * math.sqrt(1 + tr)
        return np.array([s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * math.sqrt(1 + R[i, i] - R[j, j] - R[k, k])
    q = np.empty(4)
    q[0] = (R[k, j] - R[j, k]) / s
    q[1 + i] = s / 4
    q[1 + j] = (R[j, i] + R[i, j]) / s
    q[1 + k] = (R[k, i] + R[i, k]) / s
    return q


class Reference:
    """One batch of K vehicles, each with its own parameters.
    x = [q (3), v (3), quat (4), Omega (3), lag state (4)]; the lag state is
    the thrust (thrust lag) or its square root (rotor-speed lag)."""

    def __init__(self, rows):
        # rows: dicts with mass, J, g, layout, d, c, tau, lag, cmd
        self.m = np.array([r["mass"] for r in rows])
        self.J = np.array([r["J"] for r in rows])
        self.Jinv = np.linalg.inv(self.J)
        self.g = np.array([r["g"] for r in rows])
        tables = [rotor_table(r["layout"], r["d"], r["c"]) for r in rows]
        self.pos = np.array([t[0] for t in tables])    # K x 4 x 2
        self.spin = np.array([t[1] for t in tables])   # K x 4
        self.tau = np.array([r["tau"] for r in rows])
        self.instant = self.tau == 0.0
        self.speed = np.array([r["lag"] == "rotor_speed" for r in rows])
        self.cmd = np.array([r["cmd"] for r in rows])  # constant commands
        self.target = np.where(self.speed[:, None], np.sqrt(self.cmd), self.cmd)
        self.inv_tau = np.where(self.instant, 0.0, 1.0 / np.where(self.instant, 1.0, self.tau))

    def thrust(self, z):
        f = np.where(self.speed[:, None], z * z, z)
        return np.where(self.instant[:, None], self.cmd, f)

    def rates(self, x):
        v, quat, Om, z = x[:, 3:6], x[:, 6:10], x[:, 10:13], x[:, 13:17]
        f = self.thrust(z)
        F = f.sum(axis=1)
        # r_i x (f_i e3) = (y_i f_i, -x_i f_i, 0), plus the reaction yaw moments.
        M = np.stack([np.sum(f * self.pos[:, :, 1], axis=1), -np.sum(f * self.pos[:, :, 0], axis=1),
                      np.sum(f * self.spin, axis=1)], axis=1)
        R = quat_to_R(quat)
        dx = np.empty_like(x)
        dx[:, 0:3] = v
        dx[:, 3:6] = (F / self.m)[:, None] * R[:, :, 2]
        dx[:, 5] -= self.g
        w, qv = quat[:, :1], quat[:, 1:]
        # quat' = quat (x) (0, Omega) / 2
        dx[:, 6] = -0.5 * np.sum(qv * Om, axis=1)
        dx[:, 7:10] = 0.5 * (w * Om + np.cross(qv, Om))
        JOm = np.einsum("kij,kj->ki", self.J, Om)
        dx[:, 10:13] = np.einsum("kij,kj->ki", self.Jinv, M - np.cross(Om, JOm))
        dx[:, 13:17] = (self.target - z) * self.inv_tau[:, None]
        return dx

    def fly(self, x, t, h):
        for _ in range(int(round(t / h))):
            k1 = self.rates(x)
            k2 = self.rates(x + 0.5 * h * k1)
            k3 = self.rates(x + 0.5 * h * k2)
            k4 = self.rates(x + h * k3)
            x = x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
        return x


# ------------------------------------------------------------ cases

def random_rotation(rng):
    q = rng.normal(size=4)
    return quat_to_R((q / np.linalg.norm(q))[None, :])[0]


CASES = [  # (preset, layout, tau_m, lag)
    ("hummingbird", "plus", 0.0, "thrust"),
    ("hummingbird", "x", 0.0, "thrust"),
    ("hummingbird", "plus", 0.005, "thrust"),
    ("hummingbird", "x", 0.005, "rotor_speed"),
    ("crazyflie", "plus", 0.072, "thrust"),
    ("crazyflie", "x", 0.072, "rotor_speed"),
]


K = 4  # random states per case


def make_case(preset, layout, tau, lag):
    rng = np.random.default_rng([ord(ch) for ch in f"{preset}{layout}{tau}{lag}"])
    params = getattr(p.QuadrotorParams, preset)()
    params.layout = getattr(p.RotorLayout, layout)
    params.tau_m = tau
    params.lag = getattr(p.MotorLag, lag)
    hover = params.hover_thrust()
    states, rows, x0 = [], [], []
    for _ in range(K):
        R = random_rotation(rng)
        s = p.QuadrotorState(position=rng.uniform(-2, 2, 3), velocity=rng.uniform(-1, 1, 3), R=R,
                             Omega=rng.uniform(-2, 2, 3), rotor_thrusts=hover * rng.uniform(0.5, 1.5, 4))
        # Constant commands: a collective between 0.6 and 1.4 hover, and a
        # differential of up to 3% of hover per rotor (the vehicle turns at
        # up to ~10-20 rad/s by t = 1 s).
        cmd = hover * (rng.uniform(0.6, 1.4) + rng.uniform(-0.03, 0.03, 4))
        states.append(s)
        rows.append(dict(mass=params.mass, J=np.array(params.J), g=params.g, layout=layout, d=params.d,
                         c=params.c, tau=tau, lag=lag, cmd=cmd))
        z0 = np.array(s.rotor_thrusts) if lag == "thrust" else np.sqrt(np.array(s.rotor_thrusts))
        x0.append(np.concatenate([s.position, s.velocity, R_to_quat(R), s.Omega, z0]))
    return params, states, rows, x0


@functools.lru_cache(maxsize=1)
def reference_flights():
    """Every case's K vehicles in one batch, flown once by the reference."""
    cases = [make_case(*c) for c in CASES]
    rows = [r for c in cases for r in c[2]]
    x0 = np.array([x for c in cases for x in c[3]])
    ref = Reference(rows)
    x1 = ref.fly(x0, T, H_REF)
    return cases, ref.thrust(x1[:, 13:17]), x1


@pytest.mark.parametrize("case", range(len(CASES)), ids=["-".join(map(str, c)) for c in CASES])
def test_step_at_1khz_matches_an_independent_reference(case):
    cases, f_ref_all, x1_all = reference_flights()
    params, states, rows, _ = cases[case]
    for k in range(K):
        row = case * K + k
        x1, f_ref = x1_all[row], f_ref_all[row]
        final, traj = p.integrate(params, states[k], rows[k]["cmd"], T, DT)
        assert traj["position"].shape == (1001, 3)
        assert not traj["saturated"].any()
        R_ref = quat_to_R((x1[6:10] / np.linalg.norm(x1[6:10]))[None, :])[0]
        err = {
            "position": np.abs(final.position - x1[0:3]).max(),
            "velocity": np.abs(final.velocity - x1[3:6]).max(),
            "R": np.abs(final.R - R_ref).max(),
            "Omega": np.abs(final.Omega - x1[10:13]).max(),
            "rotor_thrusts": np.abs(final.rotor_thrusts - f_ref).max(),
        }
        assert max(err.values()) < TOL, (k, err)
        # The case is not trivial: the vehicle moved and turned.
        assert np.linalg.norm(final.position - states[k].position) > 0.1
        assert np.abs(final.R - states[k].R).max() > 0.1


def test_reference_is_converged():
    # The reference's own error: halving its step changes the result by far
    # less than the tolerance (RK4: the error falls 16x per halving).
    params = p.QuadrotorParams.hummingbird()
    R = random_rotation(np.random.default_rng(7))
    x0 = np.concatenate([[0, 0, 0], [0.5, -0.2, 0.1], R_to_quat(R), [1.0, -1.5, 0.7],
                         np.full(4, 0.8 * params.hover_thrust())])[None, :]
    row = dict(mass=params.mass, J=np.array(params.J), g=params.g, layout="plus", d=params.d, c=params.c,
               tau=0.005, lag="thrust", cmd=params.hover_thrust() * np.array([1.02, 0.99, 1.01, 0.97]))
    ref = Reference([row])
    a = ref.fly(x0, 0.2, 2 * H_REF)
    b = ref.fly(x0, 0.2, H_REF)
    assert np.abs(a - b).max() < 1e-9
