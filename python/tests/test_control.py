# SPDX-License-Identifier: MIT
"""The controller from Python: values equal `perimeter control` (same inputs,
same code: to 1e-15, in fact bit for bit) and the independent golden cases of
tests/reference/ (to 1e-9 relative); single-robot steps against eq. (4) and
Defs 3-4 evaluated by hand in numpy."""
import csv
import io

import numpy as np
import pytest

import perimeter
from conftest import REFERENCE_DIR

CASES = sorted(p.name[: -len(".yaml")] for p in REFERENCE_DIR.glob("*.yaml"))
COLUMNS = ["ux", "uy", "uz", "phi", "lambda", "rho", "vx", "vy", "vz"]


def read_csv(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    ids = np.array([int(r["id"]) for r in rows])
    values = np.array([[float(r[c]) for c in COLUMNS] for r in rows])
    return ids, values


def as_columns(d):
    return np.column_stack([d["u"], d["phi"], d["lambda"], d["rho"], d["v"]])


def test_reference_cases_exist():
    assert len(CASES) >= 6


@pytest.mark.parametrize("case", CASES)
def test_control_step_equals_cli(case, cli):
    # Given a reference scenario and positions
    yaml, pos = REFERENCE_DIR / f"{case}.yaml", REFERENCE_DIR / f"{case}.positions.csv"
    # When the CLI and the binding compute the same step
    r = cli("control", "--scenario", yaml, "--positions", pos)
    assert r.returncode == 0, r.stderr
    cli_ids, cli_values = read_csv(r.stdout)
    sc = perimeter.load_scenario(str(yaml))
    d = perimeter.control_step(sc, str(pos))
    # Then every value agrees to 1e-15 relative (the CLI prints %.17g: round trip)
    np.testing.assert_array_equal(d["id"], cli_ids)
    got = as_columns(d)
    assert np.all(np.abs(got - cli_values) <= 1e-15 * np.maximum(1.0, np.abs(cli_values)))
    assert np.array_equal(got, cli_values)  # the same code: the same bits


@pytest.mark.parametrize("case", CASES)
def test_control_step_matches_independent_reference(case):
    sc = perimeter.load_scenario(str(REFERENCE_DIR / f"{case}.yaml"))
    ref_ids, ref = read_csv((REFERENCE_DIR / f"{case}.expected.csv").read_text())
    d = perimeter.control_step(sc, str(REFERENCE_DIR / f"{case}.positions.csv"))
    order = {int(i): k for k, i in enumerate(d["id"])}
    got = as_columns(d)[[order[int(i)] for i in ref_ids]]
    assert np.max(np.abs(got - ref) / np.maximum(1.0, np.abs(ref))) <= 1e-9


@pytest.mark.parametrize("case", CASES)
def test_array_positions_and_compute_team_agree_with_csv_path(case):
    # Given the positions as an (N, 3) array in the scenario's order
    sc = perimeter.load_scenario(str(REFERENCE_DIR / f"{case}.yaml"))
    robots = perimeter.read_positions_csv(str(REFERENCE_DIR / f"{case}.positions.csv"), sc)
    q = np.array([r.position for r in robots])
    a = perimeter.control_step(sc, q)
    b = perimeter.control_step(sc, str(REFERENCE_DIR / f"{case}.positions.csv"))
    c = sc.controller().compute_team(q, [r.params for r in robots])
    for key in ["u", "v", "phi", "lambda", "rho", "theta", "xi_phi", "detected", "state"]:
        np.testing.assert_array_equal(a[key], b[key])
        np.testing.assert_array_equal(a[key], c[key])
    # And robot i alone, handed every other robot, gives the same bits
    ctl = sc.controller()
    for i in range(len(robots)):
        others = np.delete(q, i, axis=0)
        other_ids = [r.id for j, r in enumerate(robots) if j != i]
        o = ctl.compute(q[i], robots[i].params, others, id=robots[i].id, neighbour_ids=other_ids)
        np.testing.assert_array_equal(o.u, a["u"][i])
        np.testing.assert_array_equal(o.v, a["v"][i])
        assert (o.phi, o.lambda_, o.rho, o.theta) == (a["phi"][i], a["lambda"][i], a["rho"][i], a["theta"][i])
        assert int(o.state) == a["state"][i]
        assert len(o.reports["distance"]) == len(robots) - 1


def f_proj(g, b):
    """f of eq. (4): b, or b without its component along g when they compete."""
    gb = g @ b
    return b if gb >= 0 else b - gb / (g @ g) * g


def test_lone_robot_is_eq4_unmodulated():
    # Given the paper curve and a robot with no neighbour
    curve = perimeter.make_paper_curve()
    ctl = perimeter.Controller(curve, perimeter.TeamParams(v_max=0.2))
    q = np.array([2.2, 0.3, -1.0])
    o = ctl.compute(q, perimeter.RobotParams())
    # Then phi = lambda = rho = 1 and u is eq. (4) built from the curve's gradients
    a1, a2 = curve.alpha1(q), curve.alpha2(q)
    g1, g2 = curve.grad_alpha1(q), curve.grad_alpha2(q)
    b1, b2 = 2 * a1 * g1, 2 * a2 * g2
    u = -f_proj(b2, b1) - f_proj(b1, b2) + np.cross(g1, g2)
    assert (o.phi, o.lambda_, o.rho, o.theta, o.detected) == (1.0, 1.0, 1.0, 1.0, 0)
    assert o.state == perimeter.ModulationState.free
    np.testing.assert_allclose(o.u, u, rtol=1e-14, atol=1e-14)
    # and v is u clipped to v_max (|u| > v_max here)
    assert np.linalg.norm(o.u) > 0.2
    np.testing.assert_allclose(o.v, u * 0.2 / np.linalg.norm(u), rtol=1e-14)
    assert abs(np.linalg.norm(o.v) - 0.2) < 1e-15
    np.testing.assert_array_equal(o.v, perimeter.limit_velocity(o.u, 0.2))


def test_neighbour_reports_follow_defs_3_and_4():
    # r~ = 0.6, eps = 0.1: d0 = 1.2, d1 = 1.3; R = 1.4
    ctl = perimeter.Controller(perimeter.make_paper_curve(), perimeter.TeamParams(0.6, 0.1, 0.2))
    q = np.array([2.2, 0.0, -1.0])
    nb = q + np.array([[1.35, 0, 0], [0, 1.25, 0], [0, 0, 1.5], [0, 0, -1.1]])
    o = ctl.compute(q, perimeter.RobotParams(0.3, 1.4), nb)
    r = o.reports
    np.testing.assert_allclose(r["distance"], [1.35, 1.25, 1.5, 1.1], rtol=1e-15)
    np.testing.assert_array_equal(r["detected"], [True, True, False, True])  # Def. 1: Delta <= R
    # Def. 3: delta = (D^2 - d1^2) / (R^2 - d1^2) beyond d1, else 0
    assert r["delta"][0] == pytest.approx((1.35**2 - 1.3**2) / (1.4**2 - 1.3**2), rel=1e-12)
    assert r["delta"][1] == 0.0
    # Def. 4: delta* = 1 beyond d1, (D^2 - d0^2)/(d1^2 - d0^2) in [d0, d1], 0 inside d0
    assert r["delta_star"][0] == 1.0
    assert r["delta_star"][1] == pytest.approx((1.25**2 - 1.2**2) / (1.3**2 - 1.2**2), rel=1e-12)
    assert r["delta_star"][3] == 0.0
    # theta is the product of |delta*| over Theta_i: a body inside d0 stops the robot
    assert o.theta == 0.0 and o.phi == 0.0 and o.lambda_ == 0.0
    assert o.state == perimeter.ModulationState.emergency
    assert o.detected == 3
    assert len(o.neighbour_reports) == 4 and o.neighbour_reports[1].delta_star == r["delta_star"][1]


def test_compute_team_params_forms_and_errors():
    ctl = perimeter.Controller(perimeter.make_paper_curve())
    q = np.array([[2.2, 0, -1], [-2.2, 0, -1]])
    a = ctl.compute_team(q)
    b = ctl.compute_team(q, perimeter.RobotParams())
    c = ctl.compute_team(q, [perimeter.RobotParams(), perimeter.RobotParams()])
    for k in ("u", "v"):
        np.testing.assert_array_equal(a[k], b[k])
        np.testing.assert_array_equal(a[k], c[k])
    with pytest.raises(perimeter.InputError, match=r"params: expected one RobotParams per robot \(2\), got 1"):
        ctl.compute_team(q, [perimeter.RobotParams()])
    with pytest.raises(perimeter.InputError, match=r"positions: expected an array of shape"):
        ctl.compute_team(np.zeros((2, 2)))
    with pytest.raises(perimeter.InputError, match=r"q: expected finite values, got \[nan, 0.0, 0.0\]"):
        ctl.compute(np.array([np.nan, 0, 0]))
    with pytest.raises(perimeter.InputError, match=r"team.epsilon: expected a finite number > 0, got -1"):
        perimeter.Controller(perimeter.make_paper_curve(), perimeter.TeamParams(epsilon=-1))


def test_undefined_curve_raises_like_cli():
    curve = perimeter.make_expression_curve("x^2 + y^2 - 1", "log(x)")
    ctl = perimeter.Controller(curve)
    with pytest.raises(perimeter.InputError, match=r"robot 1: the curve is not finite at its position"):
        ctl.compute_team(np.array([[1.0, 0, 0], [-1.0, 0, 0]]))


def test_exact_tie_the_higher_id_yields_in_every_set():
    # Given the circle x^2 + y^2 = 9 (alpha2 = z) and a pair mapped onto each
    # other by a half turn: Lambda_ij == Lambda_ji, |alpha1| and |alpha2| tie
    # exactly (docs/priority.md). The paper's strict sets let neither yield.
    curve = perimeter.Curve(perimeter.make_expression_function("x^2 + y^2 - 9"),
                            perimeter.make_expression_function("0"), 1.0)
    ctl = perimeter.Controller(curve, perimeter.TeamParams(0.6, 0.1, 0.2))
    qa, qb = np.array([0.6, 0.3, 0.1]), np.array([-0.6, -0.3, 0.1])
    p = perimeter.RobotParams(0.3, 2.0)
    delta = 0.11 / 2.31  # Delta^2 = 1.8, d1^2 = 1.69, R^2 = 4 (Def. 3)
    for ida, idb in [(0, 1), (7, 2)]:
        oa = ctl.compute(qa, p, qb[None, :], id=ida, neighbour_ids=[idb])
        ob = ctl.compute(qb, p, qa[None, :], id=idb, neighbour_ids=[ida])
        lo, hi = (oa, ob) if ida < idb else (ob, oa)
        assert (lo.rho, lo.phi, lo.lambda_) == (1.0, 1.0, 1.0)
        assert hi.rho == pytest.approx(delta, rel=1e-14)
        assert hi.phi == pytest.approx(delta, rel=1e-14)
        assert bool(hi.reports["priority_rho"][0]) and not bool(lo.reports["priority_rho"][0])
    # compute_team gives robot k the id k: the same decisions, bit for bit
    team = ctl.compute_team(np.array([qa, qb]), p)
    o0 = ctl.compute(qa, p, qb[None, :], id=0, neighbour_ids=[1])
    o1 = ctl.compute(qb, p, qa[None, :], id=1, neighbour_ids=[0])
    np.testing.assert_array_equal(team["v"], np.array([o0.v, o1.v]))
    # By default the neighbours get ids id + 1, ...: the robot itself wins ties
    assert ctl.compute(qa, p, qb[None, :]).rho == 1.0
    with pytest.raises(perimeter.InputError, match="neighbour_ids"):
        ctl.compute(qa, p, qb[None, :], id=3, neighbour_ids=[3])
    with pytest.raises(perimeter.InputError, match="neighbour_ids"):
        ctl.compute(qa, p, qb[None, :], id=3, neighbour_ids=[1, 2])


def test_scaled_saturation_equals_normalize_for_a_free_robot():
    curve = perimeter.make_paper_curve()
    q = np.array([2.2, 0.3, -1.0])
    out = {}
    for mode in (perimeter.Saturation.normalize, perimeter.Saturation.scaled):
        out[mode] = perimeter.Controller(curve, perimeter.TeamParams(saturation=mode)).compute(q)
    np.testing.assert_array_equal(out[perimeter.Saturation.normalize].v, out[perimeter.Saturation.scaled].v)
    u = out[perimeter.Saturation.scaled].u
    np.testing.assert_array_equal(perimeter.limit_velocity(u, 0.2, perimeter.Saturation.scaled, u_free=u),
                                  perimeter.limit_velocity(u, 0.2, perimeter.Saturation.normalize))
    with pytest.raises(perimeter.InputError, match="u_free"):
        perimeter.limit_velocity(u, 0.2, perimeter.Saturation.scaled)
