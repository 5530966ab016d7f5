"""The one trim loop of the comprehensive analysis.

:meth:`TrimLoop.trim` trims the coaxial rotor to its six targets
(:func:`rotorcore.trim.coaxial.newton_trim`) with the inflow update the CA
holds, whatever its coupling:

1. trim with the current inflow (for a wake-type coupling its frozen geometry,
   influence coefficients reused throughout), warm-started from the previous
   controls, Jacobian and periodic solution (:meth:`TrimLoop.trim_stage`);
2. for an update that ``relaxes`` (wake-type coupling), ask it for its
   relaxed successor (:meth:`~rotorcore.ca.wake_coupling.WakeInflowUpdate.relaxed`);
   a momentum-type update has nothing to relax and the trim is done;
3. otherwise repeat with the new update until the final state is a joint
   solution: the last trim converged with its frozen geometry, that geometry's
   relaxation residual for the trimmed loading (RMS / R of X* - X over the free
   nodes) below ``geometry_tolerance`` and the last update's control change
   below ``control_tolerance`` (Johnson 2013 sec. 11.9, the CAMRAD II wake/trim
   loop).  The rule is checked on the returned state, not on the change between
   two updates.

The cadence is ``analysis.free_wake.coupling.trim_iterations_per_update``: 0
trims fully between geometry updates; k > 0 updates the geometry after every k
Newton iterations (the trim continues from its best state), with a final full
trim.  The modal model is linearised about the collective its modes were
computed at, so that collective is part of the state: a trim is re-moded at its
own collective and trimmed again, continuing from the previous response
projected on the new modes (:func:`project_solution`), until the two agree
(``CASettings.remode_threshold``; at most :data:`MAX_REMODES` trims).  With an
update that asks for a ``reference_start`` (the wakes) every evaluation of a
trim stage starts from the stage's reference response: at some controls the
response and wake have two periodic solutions, and a chain of warm starts lets
finite-difference columns and line-search trials hop between them.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from rotorcore.errors import ConvergenceError
from rotorcore.response.periodic import PeriodicSolution, RotorState
from rotorcore.trim.coaxial import (
    TrimResult,
    continuation_trim,
    newton_trim,
    residual_rows,
    response_tolerance_for_trim,
    trim_residuals,
)


def project_solution(old_models, new_models, sol):
    """Warm start for rebuilt modes: the old response projected on the new mode shapes.

    The deflections (w, v, u and c_ref phi, c_ref = 0.3 m) of the old modal
    response at the structural quadrature points are fitted by least squares
    with the new shapes; the inflow is kept.

    Parameters
    ----------
    old_models, new_models : sequence of rotorcore.response.periodic.RotorModel
    sol : PeriodicSolution or warm start with ``states`` and ``inflow``

    Returns
    -------
    PeriodicSolution
        Modal response in the new modes (no loads evaluated).
    """
    states = []
    for mo, mn, st in zip(old_models, new_models, sol.states, strict=True):

        def stack(sh):
            return np.concatenate([sh.w, sh.v, sh.u, 0.3 * sh.phi], axis=1)  # (n_modes, 4 n_s)

        So, Sn = stack(mo.struct_shapes), stack(mn.struct_shapes)
        d = So.T @ st.q  # (4 n_s, n_psi)
        q, *_ = np.linalg.lstsq(Sn.T, d, rcond=None)
        states.append(RotorState(q=q))
    return PeriodicSolution(
        psi=getattr(sol, "psi", None),
        states=states,
        aero=[],
        Q=[],
        controls=[],
        inflow=[lam.copy() for lam in sol.inflow],
        inflow_summary={},
        iterations=0,
    )


#: Trims (each followed by re-moding at the trimmed collective) before giving up.
MAX_REMODES = 6

#: A geometry update whose control change exceeds this fraction of the previous one's
#: halves the weight of the following geometry updates (a trim/wake cycle).
GEOMETRY_CONTRACTION = 0.7
#: Smallest weight of an under-relaxed geometry update.
MIN_GEOMETRY_WEIGHT = 0.25

#: Re-anchorings of a stalled trim stage at its best state (see :meth:`TrimLoop._anchored_newton`).
MAX_REANCHORS = 3


class TrimLoop:
    """The trim loop of :class:`rotorcore.ca.CoaxialCA` (a base class of it).

    Uses the CA's ``models``, ``inflow``, ``settings``, ``targets``, ``omega``,
    ``x_start``, ``n_solves`` and its methods ``check_ibc``, ``remode`` and
    ``response``.
    """

    def trim(
        self, ibc=(), deltas=None, x0=None, J0=None, initial=None, settings=None
    ) -> TrimResult:
        """Trim to the six targets, with the inflow converged with the trim.

        Parameters
        ----------
        ibc : sequence of (n, A, Phi)
            IBC harmonics (rad).
        deltas : sequence of rotorcore.response.periodic.DeltaAirloads, optional
            Frozen additive section loads per rotor.
        x0 : ndarray, shape (6,), optional
            Starting controls (rad); default: the momentum estimate.
        J0 : ndarray, shape (6, 6), optional
            Starting Jacobian.
        initial : PeriodicSolution or warm start, optional
            Starting periodic response (in the modes of the controls x0).
        settings : rotorcore.inflow.free_wake.WakeCouplingSettings, optional
            Loop settings of a wake-type coupling; default from the study's
            ``analysis.free_wake.coupling``.

        Returns
        -------
        TrimResult
            With the final inflow update left in ``self.inflow`` (so that further
            trims, e.g. IBC cases, reuse a converged wake); its
            ``coupling_history`` holds (control change (rad), geometry change (/R))
            per geometry update.

        Raises
        ------
        ConvergenceError
            With the residual history when the trim does not converge, or with
            the (control change, geometry change) history when trim and wake do
            not converge together in ``max_updates`` updates.  ``self.inflow`` is
            then restored.
        """
        from rotorcore import progress
        from rotorcore.inflow.free_wake import coupling_settings_from_config

        upd0 = self.inflow
        cs = settings or coupling_settings_from_config(
            getattr(self.study.analysis, "free_wake", None) or {}
        )
        relaxes = getattr(upd0, "relaxes", False)
        if relaxes and ibc and initial is None:
            # a cold IBC trim is a continuation in the IBC from the cold baseline: from the
            # momentum-type start the wake response with IBC need not converge (3P 1 deg @
            # 270 deg, quick profile: 200 iterations at 2e-4), from the trimmed baseline's
            # response and wake it does (as rotorcore sweep-case --from starts)
            self.check_ibc(ibc)
            n0 = self.n_solves
            base = self.trim((), deltas, x0, J0, None, settings)
            try:
                res = self.trim(ibc, deltas, base.x, base.jacobian, base.solution, settings)
            except BaseException:
                self.inflow = upd0
                raise
            res.response_solves = self.n_solves - n0
            return res
        k = cs.trim_iterations_per_update if relaxes else 0
        history: list = []
        n0 = self.n_solves
        stages: list = []  # residual rows of each trim stage so far

        def trim_stage(*args):
            # a stage that fails raises with the rows of every stage before it and its own
            try:
                out = self.trim_stage(*args)
            except ConvergenceError as exc:
                if not stages:
                    raise
                rows = residual_rows(exc.history)
                own = exc.message if len(rows) == len(exc.history) else str(exc)
                n_rows = [len(h) for h in stages] + [len(rows)]
                raise ConvergenceError(
                    f"trim stage {len(stages) + 1} did not converge: {own}; the history "
                    f"holds the rows of every stage ({'+'.join(map(str, n_rows))})",
                    [h for st in stages for h in st] + rows,
                ) from exc
            stages.append(residual_rows(out[0].history))
            return out

        try:
            if initial is None:
                initial = upd0.start_solution(self, x0, ibc, deltas)
            else:
                # a given response (a warm start) is in the modes of its own controls x0
                self.remode(self.x_start if x0 is None else np.asarray(x0, dtype=float))
            res, converged = trim_stage(ibc, deltas, x0, J0, initial, k)
            if relaxes:
                dx = math.nan  # control change of the last geometry update (none yet)
                dx_prev, omega = math.inf, 1.0
                for n in range(cs.max_updates + 1):
                    # the stopping rule is checked on the final state itself: the geometry the
                    # trim used must be the relaxed wake of the trimmed loading (its relaxation
                    # residual, evaluated for that loading, below the tolerance), the trim
                    # converged with it
                    upd = self.inflow
                    progress.report(
                        f"wake geometry update {len(history) + 1}: relaxing the free wake"
                    )
                    nxt, dg = upd.relaxed(res.solution)
                    history.append((dx, dg))
                    progress.report(
                        f"wake geometry update {len(history)}: max control change "
                        f"{math.degrees(dx):.3f} deg, relaxation residual {dg:.2e} R "
                        f"(tolerances {math.degrees(cs.control_tolerance):.3f} deg, "
                        f"{cs.geometry_tolerance:.1e} R)"
                    )
                    if dg < cs.geometry_tolerance and (n == 0 or dx < cs.control_tolerance):
                        if converged:
                            upd.coupling_history = history
                            break
                        new, converged = trim_stage(
                            ibc, deltas, res.x, res.jacobian, res.solution, 0
                        )
                    else:
                        if n == cs.max_updates:
                            raise ConvergenceError(
                                f"trim and wake geometry did not converge together in "
                                f"{cs.max_updates} geometry updates; history of (max control "
                                "change of the update (rad), geometry relaxation residual (R))",
                                history,
                            )
                        # under-relax the geometry once the control change stops contracting
                        # (a trim/wake cycle): the joint solution is the same fixed point
                        if n >= 2 and dx > GEOMETRY_CONTRACTION * dx_prev:
                            omega = max(omega * 0.5, MIN_GEOMETRY_WEIGHT)
                        if omega < 1.0:
                            progress.report(f"geometry update under-relaxed by {omega:.2f}")
                            nxt = upd.toward(nxt, omega)
                        self.inflow = nxt
                        new, converged = trim_stage(
                            ibc, deltas, res.x, res.jacobian, res.solution, k
                        )
                    if dx == dx:  # not nan
                        dx_prev = dx
                    dx = float(np.max(np.abs(new.x - res.x)))
                    res = new
                else:
                    raise ConvergenceError(
                        f"trim and wake geometry did not converge together in {cs.max_updates} "
                        "geometry updates; history of (max control change of the update (rad), "
                        "geometry relaxation residual (R))",
                        history,
                    )
        except BaseException:
            self.inflow = upd0
            raise
        res.response_solves = self.n_solves - n0  # all stages
        return res

    def trim_stage(self, ibc, deltas, x0, J0, initial, iterations):
        """One trim stage with the current (frozen) inflow: (TrimResult, converged).

        ``iterations`` > 0 stops after that many Newton iterations, returning the
        evaluated state with the smallest residual (and the Jacobian it started
        from, computed here by forward differences when none is given) so that
        the trim continues from it after the geometry update.  ``iterations`` = 0
        trims to the tolerance.  Up to three rebuilds of the modes for a changed
        collective (module docstring).
        """
        self.check_ibc(ibc)
        x0 = self.x_start if x0 is None else np.asarray(x0, dtype=float)
        reference = getattr(self.inflow, "reference_start", False)
        old = self.models
        if self.remode(x0) and initial is not None:
            initial = project_solution(old, self.models, initial)
        n0 = self.n_solves
        best = {}
        start = {"initial": initial}

        def evaluate(x, warm_sol):
            if reference or warm_sol is None:
                warm_sol = start["initial"]
            sol = self.trim_response(x, ibc, deltas, warm_sol)
            r, _ = trim_residuals(sol, self.models, self.omega, self.targets)
            nr = float(np.linalg.norm(r))
            if not best or nr < best["norm"]:
                best.update(norm=nr, x=np.array(x, dtype=float), sol=sol)
            return r, sol

        st = self.settings.trim
        if iterations:
            st = dataclasses.replace(st, max_iterations=iterations)
        converged = True
        for _ in range(MAX_REMODES):
            if iterations and J0 is None:  # a Jacobian that survives a partial stage
                r0, sol0 = evaluate(x0, None)
                J0 = np.empty((r0.size, x0.size))
                for j in range(x0.size):
                    xp = x0.copy()
                    xp[j] += st.fd_step
                    rp, _ = evaluate(xp, sol0)
                    J0[:, j] = (rp - r0) / st.fd_step
                start["initial"] = sol0
            try:
                x, r, J, sol, its, hist = self._anchored_newton(
                    evaluate, x0, st, J0, best, start, reference and not iterations
                )
            except ConvergenceError as exc:
                if not iterations:
                    raise
                converged = False
                x, sol, J, its = best["x"], best["sol"], J0, iterations
                hist = residual_rows(exc.history)
            old = self.models
            if not self.remode(x):
                break
            # continue from the response projected on the new modes (not a cold start)
            start["initial"] = project_solution(old, self.models, sol)
            best.clear()
            if not converged:
                sol = self.response(x, ibc, deltas, start["initial"])
                break
            x0, J0 = x, J
        else:
            raise ConvergenceError("trim: modes kept changing with the collective", [])
        r, loads = trim_residuals(sol, self.models, self.omega, self.targets)
        res = TrimResult(
            x=x,
            residuals=r,
            jacobian=J,
            solution=sol,
            loads=loads,
            iterations=its,
            response_solves=self.n_solves - n0,
            history=hist,
        )
        return res, converged

    def trim_response(self, x, ibc, deltas, warm):
        """The periodic response of a trim evaluation, converged as far as the trim needs.

        The response iterates to its configured tolerance (``analysis.response.tolerance``,
        a relative change per iteration).  When it stalls above that tolerance but below
        :func:`~rotorcore.trim.coaxial.response_tolerance_for_trim` (what the trim's
        residuals and forward-difference Jacobian need), it is solved again with that
        tolerance, from a fresh factorisation of the response Jacobian: its error is then
        below 1 % of the trim tolerance and of the change of a Jacobian column over the FD
        step.  A response that stalls above it raises.
        """
        try:
            return self.response(x, ibc, deltas, warm)
        except ConvergenceError as exc:
            need = response_tolerance_for_trim(self.settings.trim)
            got = [float(h) for h in exc.history if isinstance(h, float) and h == h]
            rs = self.settings.response
            if not got or min(got) > need or need <= rs.tolerance:
                raise
            from rotorcore import progress

            progress.report(
                f"response stalled at a change of {min(got):.2e} (tolerance {rs.tolerance:g}): "
                f"solved again to the trim's response tolerance {need:.1e}"
            )
            s0 = self.settings
            self.settings = dataclasses.replace(
                s0, response=dataclasses.replace(rs, tolerance=need)
            )
            # from a fresh factorisation (not the one the stalled iteration left behind)
            for H in getattr(self, "_operators", ()):
                H.lu = None
            try:
                return self.response(x, ibc, deltas, warm)
            finally:
                self.settings = s0

    def _anchored_newton(self, evaluate, x0, st, J0, best, start, anchor):
        """Newton trim of one stage; with ``anchor``, re-anchored at its best state when it stalls.

        Every evaluation of a stage starts from one reference response
        (``start["initial"]``), which makes the residual a function of the controls.
        Where the response has two periodic solutions (free-wake.md, limitation 8)
        that function jumps where the reference's basin ends, and Newton can stall
        against the jump.  The best evaluated state is then a periodic solution on
        one branch; it becomes the reference (the response continued from it picks
        that branch continuously) and Newton restarts there with a fresh
        forward-difference Jacobian.  At most :data:`MAX_REANCHORS` times, and only
        while each restart lowers the best residual norm by 10 %; otherwise the
        :class:`ConvergenceError` carries the residual history of all restarts.

        Returns
        -------
        (x, r, J, solution, iterations, history)
        """
        from rotorcore import progress

        history: list = []
        n_best = math.inf
        used = 0  # Newton iterations of the stage so far: restarts share max_iterations
        x_start, J_start, ref_start = np.array(x0, dtype=float), J0, start["initial"]
        for a in range(MAX_REANCHORS + 1):
            try:
                sa = dataclasses.replace(st, max_iterations=st.max_iterations - used)
                x, r, J, sol, its, _, hist = newton_trim(evaluate, x0, sa, J0)
                return x, r, J, sol, used + its, history + list(hist)
            except ConvergenceError as exc:
                history += residual_rows(exc.history)
                used += max(len(residual_rows(exc.history)) - 1, 0)
                if (
                    not anchor
                    or not best
                    or a == MAX_REANCHORS
                    or best["norm"] > 0.9 * n_best
                    or used >= st.max_iterations
                ):
                    # last resort: the continuation from the stage's own start
                    start["initial"] = ref_start
                    best.clear()
                    try:
                        x, r, J, sol, its, _, hist = continuation_trim(
                            evaluate, x_start, st, J_start, failed=exc
                        )
                        # hist and its begin with the failed attempt's, already counted
                        n_old = len(residual_rows(exc.history))
                        its = used + its - max(n_old - 1, 0)
                        return x, r, J, sol, its, history + list(hist)[n_old:]
                    except ConvergenceError as cexc:
                        history += residual_rows(cexc.history)[len(residual_rows(exc.history)) :]
                        exc = cexc
                    if a == 0 and len(residual_rows(exc.history)) == len(history):
                        raise exc
                    # every attempt's rows (the direct trim, each restart, the continuation),
                    # the last the residual the stage stopped at
                    raise ConvergenceError(
                        f"trim did not converge to {st.tolerance:g} after {a} restarts at "
                        f"its best state (last attempt: {exc.message}); target residuals "
                        "(lift, torque_balance, roll_moment, pitch_moment, "
                        "differential_roll_lift_offset, differential_pitch_moment)",
                        history,
                    ) from exc
                n_best = best["norm"]
                progress.report(
                    f"trim stalled at residual norm {n_best:.2e}: restarting from its best "
                    f"state ({a + 1} of {MAX_REANCHORS})"
                )
                x0 = best["x"]
                start["initial"] = best["sol"]
                J0 = None
                best.clear()
        raise AssertionError("unreachable")
