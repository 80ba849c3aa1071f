# SPDX-License-Identifier: MIT
"""No leaks over 10^5 calls: the resident set (/proc/self/statm) and the
Python heap (tracemalloc) stay flat while the bound functions are called
10^5 times each, including calls that raise."""
import gc
import os
import tracemalloc

import numpy as np

import perimeter

CALLS = 100_000
PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE


def growth(fn, calls=CALLS):
    """(RSS growth, Python heap growth) in bytes over `calls` calls, after a warm-up."""
    for _ in range(2000):
        fn()
    gc.collect()
    tracemalloc.start()
    heap0 = tracemalloc.get_traced_memory()[0]
    rss0 = rss_bytes()
    for _ in range(calls):
        fn()
    gc.collect()
    rss1 = rss_bytes()
    heap1 = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    return rss1 - rss0, heap1 - heap0


# A leak of one 3-double array per call would be >= 2.4 MB over 10^5 calls.
RSS_BOUND = 1 << 20
HEAP_BOUND = 64 << 10

CURVE = perimeter.make_paper_curve()
CTL = perimeter.Controller(CURVE)
Q = np.array([2.2, 0.1, -1.0])
NB = np.array([[2.9, 0.2, -1.0], [1.5, 0.4, -1.1], [2.2, 1.5, -0.8]])
PTS = np.random.default_rng(1).uniform(-3, 3, (16, 3))
PARAMS = perimeter.RobotParams()
VP = perimeter.QuadrotorParams.hummingbird()
SE3 = perimeter.Se3Controller(VP, perimeter.Se3ControllerParams.hummingbird())
STATE = perimeter.hover_state(VP, np.zeros(3))
DES = perimeter.DesiredState(q_d=[0.1, 0, 0])
CMD = np.full(4, VP.hover_thrust())
TEAM = np.array([[2.2, 0, -1], [-2.2, 0, -1], [0, 2.0, -1]])


def compute():
    o = CTL.compute(Q, PARAMS, NB)
    return o.u, o.reports


def curve_vectorised():
    return CURVE.alpha1(PTS), CURVE.tangent(PTS), CURVE.hessian_alpha2(PTS)


def team():
    return CTL.compute_team(TEAM)


def quad():
    s = STATE.copy()
    perimeter.step(VP, s, CMD, 1e-3)
    return SE3.compute(s, DES).M


def raising():
    try:
        CURVE.alpha1(np.zeros((2, 2)))
    except perimeter.InputError as e:
        return str(e)
    raise AssertionError("expected InputError")


def test_controller_compute_does_not_leak():
    rss, heap = growth(compute)
    assert rss < RSS_BOUND and heap < HEAP_BOUND, (rss, heap)


def test_curve_vectorised_does_not_leak():
    rss, heap = growth(curve_vectorised)
    assert rss < RSS_BOUND and heap < HEAP_BOUND, (rss, heap)


def test_compute_team_does_not_leak():
    rss, heap = growth(team)
    assert rss < RSS_BOUND and heap < HEAP_BOUND, (rss, heap)


def test_quadrotor_step_and_se3_do_not_leak():
    rss, heap = growth(quad)
    assert rss < RSS_BOUND and heap < HEAP_BOUND, (rss, heap)


def test_raising_input_error_does_not_leak():
    rss, heap = growth(raising)
    assert rss < RSS_BOUND and heap < HEAP_BOUND, (rss, heap)


def test_leak_detector_detects_a_leak():
    # The oracle's own check: keeping one small array per call is seen.
    kept = []
    rss, heap = growth(lambda: kept.append(CURVE.grad_alpha1(Q)), calls=20_000)
    assert heap > 20_000 * 24
