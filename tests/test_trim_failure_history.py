"""A trim that does not converge raises with the residual history of every attempt.

Synthetic residuals with known roots stand for the trim residual: r(x) = A (x - x*), the
root x* beyond a wall x_0 > WALL where the periodic response fails (a ConvergenceError of
the evaluation, carrying the response's own change history, as
rotorcore.response.periodic.solve_periodic raises). The trim can only approach the wall;
the forward-difference column of x_0 then crosses it. The error that stops the trim must
carry the trim's residual rows (one 6-vector per accepted iterate), the last of them
A (x_b - x*) at the base point x_b of the column that failed (closed form), through the
restarts at the best state, the continuation and the stages of the trim/wake loop, and the
failed-case files (``trim_failed``, ``openloop_failed``) must hold that table. Before, a
response failure in a Jacobian column left the trim with the response's scalar history
only, which residual_rows() drops: "residual history (last 0): []" (the 3P+4P open-loop
verification trim of the default study, docs/validation.md, "The open-loop verification
trims beyond the sweep").
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from rotorcore.ca.trim_loop import TrimLoop
from rotorcore.errors import ConvergenceError
from rotorcore.trim.coaxial import TrimResult, TrimSettings, newton_trim

WALL = 0.3
X_STAR = np.full(6, 1.0)
A = np.eye(6) + 0.1 * np.triu(np.ones((6, 6)), 1)  # well conditioned, not diagonal
ST = TrimSettings(tolerance=1e-8, max_iterations=30, fd_step=1e-3, max_step=0.2)


def _walled():
    """evaluate(x, warm) -> (A (x - x*), None); a response failure where x_0 > WALL."""
    log = {"failed": []}

    def evaluate(x, warm):
        if x[0] > WALL:
            log["failed"].append(np.array(x))
            raise ConvergenceError("periodic blade response stalled", [2.1e-4, 1.9e-4, 2.0e-4])
        return A @ (np.asarray(x) - X_STAR), None

    return evaluate, log


def _column_base(x_fail):
    """The iterate whose forward-difference column in x_0 is x_fail (x_b = x_fail - h e_0)."""
    xb = np.array(x_fail)
    xb[0] -= ST.fd_step
    return xb


def test_a_response_failure_in_a_jacobian_column_keeps_the_trim_history():
    evaluate, log = _walled()
    with pytest.raises(ConvergenceError) as e:
        newton_trim(evaluate, np.zeros(6), ST)
    hist = e.value.history
    assert len(hist) >= 2 and all(np.shape(h) == (6,) for h in hist)
    xb = _column_base(log["failed"][-1])
    assert WALL - ST.fd_step < xb[0] <= WALL  # the iterate next to the wall
    np.testing.assert_allclose(hist[-1], A @ (xb - X_STAR), rtol=0, atol=1e-14)
    assert "periodic blade response stalled" in str(e.value)
    assert e.value.response_history == [2.1e-4, 1.9e-4, 2.0e-4]


def test_restarts_and_continuation_keep_every_row():
    """_anchored_newton: the direct attempt, its restart at the best state and the
    continuation all end at the wall; the error carries all their rows (more than the
    direct attempt's), the last the residual of the state it stopped at."""
    evaluate, log = _walled()
    with pytest.raises(ConvergenceError) as e0:
        newton_trim(evaluate, np.zeros(6), ST)
    n_direct = len(e0.value.history)

    evaluate, log = _walled()
    best, start = {}, {"initial": None}

    def tracked(x, warm):
        r, p = evaluate(x, warm)
        nr = float(np.linalg.norm(r))
        if not best or nr < best["norm"]:
            best.update(norm=nr, x=np.array(x), sol=None)
        return r, p

    with pytest.raises(ConvergenceError) as e:
        TrimLoop._anchored_newton(None, tracked, np.zeros(6), ST, None, best, start, True)
    hist = e.value.history
    assert len(hist) > n_direct and all(np.shape(h) == (6,) for h in hist)
    np.testing.assert_allclose(hist[:n_direct], e0.value.history, rtol=0, atol=1e-14)
    # the last row is r(x) = A (x - x*) at an evaluated state next to the wall
    x_last = X_STAR + np.linalg.solve(A, hist[-1])
    assert WALL - 0.1 < x_last[0] <= WALL
    assert "periodic blade response stalled" in str(e.value)


class _Loop(TrimLoop):
    """A trim/wake loop whose stages are canned: stage 1 converges, stage 2 fails."""

    def __init__(self, rows_ok, exc):
        self.rows_ok, self.exc = rows_ok, exc
        self.n_solves = 0
        self.x_start = np.zeros(6)
        upd = SimpleNamespace(relaxes=True, relaxed=lambda sol: (upd, 0.1), toward=None)
        upd.start_solution = lambda *a: None
        self.inflow = upd

    def check_ibc(self, ibc):
        pass

    def trim_stage(self, ibc, deltas, x0, J0, initial, iterations):
        if self.exc is None or not hasattr(self, "_done"):
            self._done = True
            res = TrimResult(np.zeros(6), self.rows_ok[-1], np.eye(6), None, [], 3, 3,
                             list(self.rows_ok))  # fmt: skip
            return res, True
        raise self.exc


def test_a_failed_stage_carries_the_rows_of_every_stage_before_it():
    from rotorcore.inflow.free_wake import WakeCouplingSettings

    rows1 = [np.full(6, 1e-2), np.full(6, 1e-3), np.full(6, 1e-6)]
    rows2 = [np.full(6, 4e-4), np.full(6, 2e-4)]
    loop = _Loop(rows1, ConvergenceError("trim did not converge", rows2))
    with pytest.raises(ConvergenceError) as e:
        loop.trim(settings=WakeCouplingSettings())
    np.testing.assert_array_equal(np.array(e.value.history), np.array(rows1 + rows2))
    assert "trim stage 2" in e.value.message and "(3+2)" in e.value.message
    # a stage that stops on a response failure at its start (no row of its own)
    loop = _Loop(rows1, ConvergenceError("periodic blade response stalled", [3e-4, 2e-4]))
    with pytest.raises(ConvergenceError) as e:
        loop.trim(settings=WakeCouplingSettings())
    np.testing.assert_array_equal(np.array(e.value.history), np.array(rows1))
    assert "periodic blade response stalled" in e.value.message


def test_failed_case_files_hold_the_history(tmp_path, study, monkeypatch):
    """record_failed_trim (sweep cases) and openloop_case (openloop_failed) write the rows."""
    import rotorcore.control.cases as cases
    from rotorcore.ca.service import NOT_CONVERGED, TrimCaseResult
    from rotorcore.io import read_result

    evaluate, log = _walled()
    with pytest.raises(ConvergenceError) as e:
        newton_trim(evaluate, np.zeros(6), ST)
    exc = e.value
    res = TrimCaseResult(
        status=NOT_CONVERGED,
        message=exc.message,
        residual_history=list(exc.history),
        condition=None,
        ibc=(),
        ca=None,
    )
    out = cases.record_failed_trim(study, tmp_path / "case.h5", res)
    data, attrs = read_result(out)
    assert attrs["kind"] == "trim_failed"
    np.testing.assert_array_equal(np.asarray(data["residual_history"]), np.array(exc.history))

    hs = study.control.harmonics
    rng = np.random.default_rng(1)
    T = rng.normal(scale=0.5, size=(12, 2 * len(hs)))
    monkeypatch.setattr(cases, "read_identification", lambda p: ({"T": T}, hs))
    base = {"z": rng.normal(scale=0.1, size=12), "vi": 0.2, "lift_to_drag_e": 6.0}
    monkeypatch.setattr(cases, "read_kind", lambda p, kind=None: (base, {}))

    def failing(*a, **k):
        raise exc

    monkeypatch.setattr(cases, "trim_into", failing)
    out = tmp_path / "3P.h5"
    assert cases.openloop_case(study, None, "ident.h5", "base.h5", "3P", out) == {}
    data, attrs = read_result(out)
    assert attrs["kind"] == "openloop_failed"
    hist = np.asarray(data["residual_history"])
    np.testing.assert_array_equal(hist, np.array(exc.history))
    np.testing.assert_allclose(hist[-1], A @ (_column_base(log["failed"][-1]) - X_STAR), atol=1e-14)
    assert "residual history (last 0)" not in str(data["message"])
