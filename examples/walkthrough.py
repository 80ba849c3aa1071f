# SPDX-License-Identifier: MIT
# %% [markdown]
# # perimeter walkthrough
# A notebook-style tour (cells marked `# %%`: VS Code, Spyder, Jupytext open it as
# a notebook; `python3 walkthrough.py` runs it top to bottom). Every cell checks
# what it shows, so the test suite runs this file.
#
#     PYTHONPATH=build/python /usr/bin/python3 examples/walkthrough.py

# %% The curve: alpha1 = 0 (a cylinder) meets alpha2 = 0 (a surface) in Gamma, eq. (3)
import numpy as np

import perimeter

curve = perimeter.make_paper_curve()  # Sec. 5.3; make_paper_curve(a=..., e=...) overrides
theta = np.linspace(0, 2 * np.pi, 7)[:-1]
# points of Gamma: solve alpha1 = 0 along rays (alpha1 is a quartic in the radius), then alpha2 = 0 for z
c, s = np.cos(theta), np.sin(theta)
r = (0.3 * c**4 - 0.03 * c**2 * s**2 + 0.3 * s**4) ** -0.25
xy = np.column_stack([r * c, r * s])
z = -0.5 * (xy**2).sum(axis=1) - 1.0
gamma = np.column_stack([xy, z])
print("alpha1, alpha2 on Gamma:", np.abs(curve.alpha1(gamma)).max(), np.abs(curve.alpha2(gamma)).max())
assert np.abs(curve.alpha1(gamma)).max() < 1e-12 and np.abs(curve.alpha2(gamma)).max() < 1e-12

# %% The tangent t = grad alpha1 x grad alpha2 is orthogonal to both gradients
t = curve.tangent(gamma)
assert np.allclose((t * curve.grad_alpha1(gamma)).sum(1), 0, atol=1e-12)
assert np.allclose((t * curve.grad_alpha2(gamma)).sum(1), 0, atol=1e-12)
print("|t| on Gamma:", np.linalg.norm(t, axis=1).round(3))

# %% Your own curve from expressions (exact derivatives, no finite differences)
ellipse = perimeter.make_expression_curve("x^2/4 + y^2 - 1", "0.5*sin(x) + 0.2*y")
print(ellipse)
print("Hessian of alpha1 at (1, 1, 0):\n", ellipse.hessian_alpha1([1.0, 1.0, 0.0]))

# %% One robot's decision: a neighbour inside 2 r~ + eps stops it (Def. 4)
ctl = perimeter.Controller(curve, perimeter.TeamParams(augmented_radius=0.6, epsilon=0.1, v_max=0.2))
q = np.array([2.2, 0.0, -1.0])
far = ctl.compute(q, perimeter.RobotParams(), np.array([[2.2, 1.38, -1.0]]))
near = ctl.compute(q, perimeter.RobotParams(), np.array([[2.2, 1.25, -1.0]]))
print("far :", far)
print("near:", near, near.reports["delta_star"])
assert near.theta < 1 and near.state == perimeter.ModulationState.emergency

# %% A team from a dict: a ring of 5 robots, 20 s
sc = perimeter.load_scenario({
    "curve": {"preset": "paper"},
    "team": {"augmented_radius": 0.6, "defaults": {"radius": 0.3, "sensing_radius": 1.4},
             "generate": {"layout": "ring", "count": 5, "radius": 2.6, "center": [0, 0, -1]}},
    "simulation": {"dt": 0.02, "duration": 20},
})
res = perimeter.run(sc, log_every=25)
print(sc, res)
W = res.metrics["W"]
print("W every 0.5 s:", W.round(3)[:8], "...")
assert W[-1] < W[0] and res.summary["collisions"] == 0

# %% Step it by hand: commands from one snapshot, then everybody moves (eq. (1))
swarm = perimeter.KinematicSwarm(sc)
for k in range(3):
    metrics, touching = swarm.compute_commands(k * sc.simulation.dt)
    swarm.advance(sc.simulation.dt)
print("after 3 steps:", swarm.positions[0], "min distance", round(metrics.min_distance, 4))

# %% The vehicle: a Hummingbird with 5 % extra thrust climbs 0.5 * 0.05 * g in 1 s
vp = perimeter.QuadrotorParams.hummingbird()
vp.tau_m = 0.0  # instant rotors for the textbook number
final, traj = perimeter.integrate(vp, perimeter.hover_state(vp, np.zeros(3)), np.full(4, 1.05 * vp.hover_thrust()), 1.0)
print(f"z(1 s) = {final.position[2]:.6f} m (0.5 * 0.05 * 9.81 = {0.5 * 0.05 * 9.81:.6f})")
assert abs(final.position[2] - 0.5 * 0.05 * 9.81) < 1e-9

# %% The SE(3) controller of eq. (9) for a state and a desired state
se3 = perimeter.Se3Controller(vp, perimeter.Se3ControllerParams.hummingbird())
out = se3.compute(perimeter.hover_state(vp, np.zeros(3)), perimeter.DesiredState(q_d=[0.1, 0.0, 0.0]))
print("f =", round(out.f, 6), "N, M =", out.M, "\nR_d =\n", out.R_d.round(4))
print("rotor commands:", se3.rotor_commands(out))
print("walkthrough: ok")
