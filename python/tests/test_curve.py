# SPDX-License-Identifier: MIT
"""Curves from Python: the paper preset by hand (Sec. 5.3), expression curves
equal to it term by term, vectorised calls equal to one-point calls, exact
Hessians by hand, and errors with the scenario loader's messages."""
import numpy as np
import pytest

import perimeter

RNG = np.random.default_rng(7)
PTS = RNG.uniform(-3, 3, size=(50, 3))


def paper_by_hand(q, a=0.3, b=0.03, c=0.3, d=-0.5, e=1.0):
    x, y, z = q[:, 0], q[:, 1], q[:, 2]
    a1 = a * x**4 - b * x**2 * y**2 + c * y**4 - 1
    a2 = z - d * (x**2 + y**2) + e
    g1 = np.column_stack([4 * a * x**3 - 2 * b * x * y**2, -2 * b * x**2 * y + 4 * c * y**3, 0 * x])
    g2 = np.column_stack([-2 * d * x, -2 * d * y, np.ones_like(x)])
    h1 = np.zeros((len(x), 3, 3))
    h1[:, 0, 0] = 12 * a * x**2 - 2 * b * y**2
    h1[:, 0, 1] = h1[:, 1, 0] = -4 * b * x * y
    h1[:, 1, 1] = -2 * b * x**2 + 12 * c * y**2
    h2 = np.zeros((len(x), 3, 3))
    h2[:, 0, 0] = h2[:, 1, 1] = -2 * d
    return a1, a2, g1, g2, h1, h2


@pytest.mark.parametrize("params", [{}, {"a": 0.5, "b": 0.1, "c": 0.2, "d": -0.3, "e": 2.0}])
def test_paper_preset_by_hand(params):
    curve = perimeter.make_paper_curve(**params)
    a1, a2, g1, g2, h1, h2 = paper_by_hand(PTS, **params)
    np.testing.assert_allclose(curve.alpha1(PTS), a1, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(curve.alpha2(PTS), a2, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(curve.grad_alpha1(PTS), g1, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(curve.grad_alpha2(PTS), g2, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(curve.tangent(PTS), np.cross(g1, g2), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(curve.hessian_alpha1(PTS), h1, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(curve.hessian_alpha2(PTS), h2, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(curve.lyapunov(PTS), a1**2 + a2**2, rtol=1e-12, atol=1e-12)


def test_vectorised_equals_single_points_bit_for_bit():
    curve = perimeter.make_paper_curve()
    a1, g1, t, h = curve.alpha1(PTS), curve.grad_alpha1(PTS), curve.tangent(PTS), curve.hessian_alpha1(PTS)
    assert a1.shape == (50,) and g1.shape == (50, 3) and h.shape == (50, 3, 3)
    for i, q in enumerate(PTS):
        s = curve.evaluate(q)
        assert isinstance(curve.alpha1(q), float) and curve.alpha1(q) == a1[i] == s.alpha1
        assert curve.alpha2(q) == s.alpha2
        np.testing.assert_array_equal(curve.grad_alpha1(q), g1[i])
        np.testing.assert_array_equal(s.tangent, t[i])
        np.testing.assert_array_equal(curve.hessian_alpha1(q), h[i])
    # lists and integer arrays are converted
    assert curve.alpha1([1, 2, 3]) == curve.alpha1(np.array([1.0, 2.0, 3.0]))


def test_expression_curve_equals_preset():
    # The paper preset written as expressions (alpha2 = sigma z - phi, phi = d (x^2+y^2) - e)
    e = perimeter.make_expression_curve("0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1", "-0.5*(x^2 + y^2) - 1", 1.0)
    p = perimeter.make_paper_curve()
    for f in ("alpha1", "alpha2", "grad_alpha1", "grad_alpha2", "tangent", "hessian_alpha1", "hessian_alpha2"):
        np.testing.assert_allclose(getattr(e, f)(PTS), getattr(p, f)(PTS), rtol=1e-13, atol=1e-12)
    assert e.sigma == 1.0 and e.alpha1_expression.startswith("0.3*x^4")


def test_sigma_scales_alpha2_and_its_gradient():
    # alpha2 = sigma z - phi: with phi = sin(x) + y^2, sigma = -2
    c = perimeter.Curve("x^2/4 + y^2 - 1", "sin(x) + y^2", -2.0)
    x, y, z = PTS.T
    np.testing.assert_allclose(c.alpha2(PTS), -2 * z - (np.sin(x) + y**2), rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(c.grad_alpha2(PTS), np.column_stack([-np.cos(x), -2 * y, -2 * np.ones_like(x)]),
                               rtol=1e-14, atol=1e-14)
    h = c.hessian_alpha2(PTS)
    np.testing.assert_allclose(h[:, 0, 0], np.sin(x), rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(h[:, 1, 1], -2.0, rtol=1e-14)
    assert np.all(h[:, 2, :] == 0) and np.all(h[:, :, 2] == 0)


def test_planar_function_arrays():
    f = perimeter.make_expression_function("x^3*y + atan2(y, x)")
    x, y = PTS[:, 0], PTS[:, 1]
    np.testing.assert_allclose(f.value(x, y), x**3 * y + np.arctan2(y, x), rtol=1e-14, atol=1e-14)
    g = f.gradient(x, y)
    r2 = x**2 + y**2
    np.testing.assert_allclose(g[:, 0], 3 * x**2 * y - y / r2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(g[:, 1], x**3 + x / r2, rtol=1e-12, atol=1e-12)
    h = f.hessian(x, y)
    np.testing.assert_allclose(h[:, 0], 6 * x * y + 2 * x * y / r2**2, rtol=1e-11, atol=1e-11)
    gg = f.eval_grad(1.5, -0.5)
    assert gg.value == f.value(np.array([1.5]), np.array([-0.5]))[0]
    c = perimeter.Curve(f, perimeter.make_expression_function("0"), 1.0)
    assert c.alpha1([1.5, -0.5, 7.0]) == gg.value


def test_curve_errors_carry_the_scenario_messages():
    with pytest.raises(perimeter.InputError) as e:
        perimeter.make_expression_curve("x^2 + * y", "0")
    assert str(e.value).startswith("curve.alpha1: invalid expression at column ")
    assert isinstance(e.value, ValueError)
    with pytest.raises(perimeter.ExpressionError) as e2:
        perimeter.make_expression_function("sin(x")
    assert str(e2.value).startswith("column ")
    assert isinstance(e2.value, perimeter.InputError)
    with pytest.raises(perimeter.InputError, match=r"^curve.sigma: must not be 0"):
        perimeter.make_expression_curve("x^2 + y^2 - 1", "0", 0.0)
    with pytest.raises(perimeter.InputError, match=r"points: expected an array of shape \(3,\) or \(n, 3\), got shape \(4, 2\)"):
        perimeter.make_paper_curve().alpha1(np.zeros((4, 2)))
