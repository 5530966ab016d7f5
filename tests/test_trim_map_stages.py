"""tools/trim_convergence_map.py --stages: where a trim that fails stopped, per Newton stage.

A synthetic linear residual with a closed-form root and a residual whose root lies beyond
a control bound stand for the trim residual (each test names what it compares with).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorcore.errors import ConvergenceError
from rotorcore.trim.coaxial import TrimSettings

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

from trim_convergence_map import _RecordStages, best_evaluations  # noqa: E402

DEG = math.pi / 180


def test_best_evaluation_is_the_smallest_residual_norm():
    """Hand-made stages: the best state is the one of smallest 2-norm of r (the trim's
    measure), not of smallest max |r|; a stage without evaluations is left out."""
    x = [np.full(6, k, dtype=float) for k in range(3)]
    r_a = np.array([0.05, 0.05, 0.05, 0.05, 0.05, 0.05])  # max 0.05, norm 0.122
    r_b = np.array([0.06, 0, 0, 0, 0, 0])  # max 0.06, norm 0.06: the best
    r_c = np.array([0.2, 0, 0, 0, 0, 0])
    out = best_evaluations([[(x[0], r_a), (x[1], r_b), (x[2], r_c)], [], [(x[2], r_c)]])
    assert [(k, n) for k, n, _, _ in out] == [(0, 3), (2, 1)]
    np.testing.assert_array_equal(out[0][2], x[1])
    np.testing.assert_array_equal(out[0][3], r_b)


def test_recorded_stages_end_at_the_closed_form_root_and_at_the_bound():
    """The trim loop's Newton stage, recorded: on r = A x - b the best recorded state is
    the closed-form root A^-1 b (to the trim tolerance); with the root's first control
    beyond its bound the trim raises, and the best recorded state sits at the bound.
    The original newton_trim is restored after the context."""
    import rotorcore.ca.trim_loop as tl

    rng = np.random.default_rng(5)
    a = np.eye(6) + 0.1 * rng.normal(size=(6, 6))
    root = np.radians([8.0, 0.2, 1.0, -5.0, 1.2, -4.0])
    b = a @ root

    def evaluate(x, warm):
        return a @ x - b, None

    orig = tl.newton_trim
    st = TrimSettings(tolerance=1e-8)
    with _RecordStages() as rs:
        tl.newton_trim(evaluate, np.zeros(6), st)
    assert tl.newton_trim is orig
    ((k, n, xb, rb),) = best_evaluations(rs.stages)
    np.testing.assert_allclose(xb, root, atol=1e-6)
    assert np.max(np.abs(rb)) < 1e-8

    bounds = ((-2 * DEG, 6 * DEG),) + ((-20 * DEG, 20 * DEG),) * 5  # theta0 root 8 deg > 6
    with _RecordStages() as rs, pytest.raises(ConvergenceError, match="theta0"):
        tl.newton_trim(evaluate, np.zeros(6), TrimSettings(bounds=bounds))
    ((_, _, xb, _),) = best_evaluations(rs.stages)
    assert xb[0] == pytest.approx(6 * DEG, abs=1e-12)
