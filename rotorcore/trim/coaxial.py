"""Six-control lift-offset trim of the coaxial rotor (seed paper, "CA analysis model").

Controls x (rad): mean collective theta0, differential collective dtheta0
(upper theta0 + dtheta0, lower theta0 - dtheta0), and the lateral and
longitudinal cyclic (theta1c, theta1s) of each rotor, in that rotor's own
azimuth.  Targets, each nondimensional (forces on W0, moments on W0 R):

1. total lift = weight:                 (Fz_u + Fz_l - W0) / W0
2. torque balance:                      (Q_u - Q_l) / (W0 R)
3. total roll moment zero:              Mx_total / (W0 R)   (about the system origin)
4. total pitch moment zero:             My_total / (W0 R)
5. differential roll = lift offset:     (s_u Mx_u + s_l Mx_l - LO L R) / (W0 R)
6. differential pitch moment zero:      (My_u - My_l) / (W0 R)

with each rotor's Mx, My the mean hub moments about its own hub centre and
L the total lift.  Newton's method with a forward-difference Jacobian, a
backtracking line search on the residual norm and Broyden updates between
Jacobian evaluations; when the Newton direction fails with a fresh Jacobian or the
residual stagnates (less than 5 % progress over four iterations), a Powell dogleg
trust region on a central-difference Jacobian from the best state
(:func:`newton_trim`); the Newton homotopy from the start as a last resort
(:func:`continuation_trim`).  Every trial is projected onto the physical control
range (:func:`control_bounds`, ``analysis.trim``).  A solution and Jacobian can
be given to start from (the 144 neighbouring cases of the IBC sweep).  A case that
does not trim raises :class:`ConvergenceError` with the target residual history.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from rotorcore.errors import ConvergenceError, InputError
from rotorcore.loads.hub import rotor_loads
from rotorcore.response.periodic import RotorControls

CONTROL_NAMES = (
    "theta0",
    "dtheta0",
    "theta1c_upper",
    "theta1s_upper",
    "theta1c_lower",
    "theta1s_lower",
)
TARGET_NAMES = (
    "lift",
    "torque_balance",
    "roll_moment",
    "pitch_moment",
    "differential_roll_lift_offset",
    "differential_pitch_moment",
)


@dataclass(frozen=True)
class TrimSettings:
    """Newton settings: tolerance on every nondimensional target residual."""

    tolerance: float = 1e-4
    max_iterations: int = 30
    fd_step: float = np.radians(0.05)
    max_step: float = np.radians(4.0)
    jacobian_every: int = 4
    #: Physical control range: ((lower, upper), ...) (rad) per control, or None (unbounded);
    #: see :func:`control_bounds`.
    bounds: tuple | None = None


def response_tolerance_for_trim(settings: TrimSettings) -> float:
    """Largest relative change per iteration of a periodic response that a trim can use.

    The trim residuals are hub loads over W0 and W0 R, of order one per unit relative
    change of the response, so a response converged to a relative change e carries a
    residual error of about e (measured: docs/validation.md, "Trim stalls").  The trim
    needs that error below 1 % of its tolerance (so that a converged residual is not
    the response's error) and below 1 % of the change of a Jacobian column over the
    forward-difference step (columns of order one per rad or larger):

        e_trim = 0.01 min(tolerance, fd_step / rad)

    (1e-6 for the tolerance 1e-4 and the step 0.05 deg).
    """
    return 0.01 * min(float(settings.tolerance), float(settings.fd_step))


def residual_rows(history) -> list:
    """The trim-residual rows (1-D arrays) of a :class:`ConvergenceError` history.

    A trim's history holds one residual vector per Newton iteration; a failure of the
    periodic response inside one of its evaluations carries the response's own history
    (one relative change per iteration, scalars), which is no trim residual and is left
    out (its message says what failed).
    """
    return [np.asarray(h, dtype=float) for h in history if np.ndim(h) == 1]


def control_bounds(collective_range, differential_limit, cyclic_limit) -> tuple:
    """The trim's physical control range ((lower, upper), ...) (rad), one pair per control.

    Parameters
    ----------
    collective_range : (float, float)
        Lower and upper mean collective theta0 (rad): theta0 is the pitch at 0.75 R.
    differential_limit : float
        Largest |dtheta0| (rad).
    cyclic_limit : float
        Largest |theta1c|, |theta1s| of each rotor (rad).

    Returns
    -------
    tuple of 6 (lower, upper) pairs, in the order of :data:`CONTROL_NAMES`.
    """
    lo, hi = (float(v) for v in collective_range)
    d, c = float(differential_limit), float(cyclic_limit)
    return ((lo, hi), (-d, d)) + ((-c, c),) * 4


@dataclass(frozen=True)
class TrimTargets:
    """Weight W0 (N), lift offset LO (-), radius R (m) used to nondimensionalise."""

    weight: float
    lift_offset: float
    radius: float


def controls_from_vector(x, ibc=()):
    """(upper, lower) :class:`RotorControls` from the trim vector x (rad)."""
    t0, d0, c_u, s_u, c_l, s_l = (float(v) for v in x)
    return (
        RotorControls(t0 + d0, c_u, s_u, tuple(ibc)),
        RotorControls(t0 - d0, c_l, s_l, tuple(ibc)),
    )


def trim_residuals(sol, models, omega, targets: TrimTargets):
    """Target residuals (6,) and the per-rotor loads of a periodic solution."""
    W, R = targets.weight, targets.radius
    loads = []
    for m, a, st, c in zip(models, sol.aero, sol.states, sol.controls, strict=True):
        th, d1, d2 = c.pitch(sol.psi)
        loads.append(rotor_loads(m, omega, a, st.q, (th, th - m.theta_ref, d2)))
    mean = [ld.hub.mean(axis=1) for ld in loads]
    mean_o = [ld.hub_origin.mean(axis=1) for ld in loads]
    Q = [float(ld.torque.mean()) for ld in loads]
    lift = mean[0][2] + mean[1][2]
    s = [m.rotation for m in models]
    total = mean_o[0] + mean_o[1]
    r = np.array(
        [
            (lift - W) / W,
            (Q[0] - Q[1]) / (W * R),
            total[3] / (W * R),
            total[4] / (W * R),
            (s[0] * mean[0][3] + s[1] * mean[1][3] - targets.lift_offset * lift * R) / (W * R),
            (mean[0][4] - mean[1][4]) / (W * R),
        ]
    )
    return r, loads


@dataclass
class TrimResult:
    """A trimmed (converged) coaxial rotor."""

    x: np.ndarray
    residuals: np.ndarray
    jacobian: np.ndarray
    solution: object
    loads: list
    iterations: int
    response_solves: int
    history: list = field(default_factory=list)


def _bounds_of(settings: TrimSettings, n: int):
    """(lower, upper) arrays (n,) of the control range (+-inf where unbounded)."""
    b = settings.bounds
    if b is None or len(b) != n:
        return np.full(n, -np.inf), np.full(n, np.inf)
    arr = np.asarray(b, dtype=float)
    return arr[:, 0].copy(), arr[:, 1].copy()


#: Config key of the range of each control (the InputError of a start outside it).
BOUND_KEYS = (
    "analysis.trim.collective_range_deg",
    "analysis.trim.differential_collective_limit_deg",
) + ("analysis.trim.cyclic_limit_deg",) * 4


def check_in_range(x, settings: TrimSettings, what: str = "trim start") -> None:
    """Raise :class:`~rotorcore.errors.InputError` when controls x lie outside the range.

    For controls given from outside (a warm-start file): a result on an implausible
    branch is refused with the key of the range it violates.
    """
    x = np.asarray(x, dtype=float)
    lower, upper = _bounds_of(settings, x.size)
    outside = np.nonzero((x < lower - 1e-9) | (x > upper + 1e-9))[0]
    if outside.size:
        raise InputError(
            f"{what} outside the physical control range: "
            + ", ".join(_bound_text(x, j, lower, upper) for j in outside),
            key=BOUND_KEYS[outside[0]] if x.size == len(BOUND_KEYS) else what,
        )


def _bound_text(x, j, lower, upper):
    name = CONTROL_NAMES[j] if x.size == len(CONTROL_NAMES) else f"control {j}"
    return (
        f"{name} {np.degrees(x[j]):.2f} deg not in "
        f"[{np.degrees(lower[j]):.2f}, {np.degrees(upper[j]):.2f}] deg"
    )


def newton_trim(evaluate, x0, settings: TrimSettings, J0=None):
    """Solve evaluate(x) -> (r, payload) = 0 for the 6 controls.

    ``evaluate(x, warm)`` returns residuals and a payload (the periodic
    solution used as the next warm start).  Returns (x, r, J, payload, its, n_evals, history).

    Two phases.  Newton: forward-difference Jacobian (refreshed every
    ``jacobian_every`` iterations, Broyden updates between), a backtracking line
    search on |r|.  When the line search fails with a fresh Jacobian, or the
    residual stagnates, the trim continues from its best state with a Powell dogleg
    trust region (:func:`_dogleg`) on a central-difference Jacobian: where the
    residual has kinks (table look-ups, stall onset) on the scale of the FD step,
    a one-sided column is off by tens of per cent, and with the trim Jacobian's
    weak direction (condition numbers near 100) the Newton step is not a descent
    direction (docs/validation.md, "Trim stalls").

    With ``settings.bounds`` the start and every trial are projected on the physical
    control range, and a trim held at a bound raises :class:`ConvergenceError` naming
    it (never a converged result beyond the range); controls given from outside are
    checked with :func:`check_in_range`.
    """
    from rotorcore import progress

    lower, upper = _bounds_of(settings, np.size(x0))

    def clip(v):
        return np.minimum(np.maximum(v, lower), upper)

    x = clip(np.asarray(x0, dtype=float).copy())  # a start is taken into the range
    r, pay = evaluate(x, None)
    n_eval = 1
    history = [r.copy()]
    # an evaluation the iteration cannot do without (a Jacobian column; a line-search trial
    # that fails is only a rejected trial) raises with the trim's own history
    evaluate = _KeepingHistory(evaluate, history)
    progress.report(f"trim iteration 0: max residual {np.max(np.abs(r)):.2e}")
    J = None if J0 is None else np.asarray(J0, dtype=float).copy()
    since_full = 0

    def full_jacobian(x, r, pay):
        nonlocal n_eval
        Jn = np.empty((r.size, x.size))
        for j in range(x.size):
            xp = x.copy()
            # a backward difference where the forward one would leave the range
            h = settings.fd_step if x[j] + settings.fd_step <= upper[j] else -settings.fd_step
            xp[j] += h
            rp, _ = evaluate(xp, pay)
            n_eval += 1
            Jn[:, j] = (rp - r) / h
        return Jn

    def done(x, r, J, pay, it):
        return x, r, J, pay, it, n_eval, history

    rescue = False
    for it in range(settings.max_iterations + 1):
        if np.max(np.abs(r)) < settings.tolerance:
            return done(x, r, J, pay, it)
        if it == settings.max_iterations:
            break
        if J is None or since_full >= settings.jacobian_every:
            J = full_jacobian(x, r, pay)
            since_full = 0
        try:
            dx = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            J = full_jacobian(x, r, pay)
            since_full = 0
            dx = np.linalg.lstsq(J, -r, rcond=None)[0]
        big = np.max(np.abs(dx))
        if big > settings.max_step:
            dx *= settings.max_step / big
        # backtracking line search on |r|
        lam, accepted = 1.0, False
        n0 = np.linalg.norm(r)
        for _ in range(6):
            xt = clip(x + lam * dx)
            try:
                rt, payt = evaluate.trial(xt, pay)
            except ConvergenceError:
                rt, payt = None, None
            n_eval += 1
            if rt is not None and np.linalg.norm(rt) < n0 * (1 - 1e-4 * lam):
                accepted = True
                break
            lam *= 0.5
        if not accepted and since_full == 0:
            rescue = True  # the Newton direction failed with a fresh Jacobian
            break
        elif not accepted:
            J = full_jacobian(x, r, pay)
            since_full = 0
            J0 = None
            continue
        # Broyden rank-one update of J
        s_ = xt - x
        y = rt - r
        if float(s_ @ s_) > 0:
            J = J + np.outer(y - J @ s_, s_) / float(s_ @ s_)
        since_full += 1
        x, r, pay = xt, rt, payt
        history.append(r.copy())
        progress.report(
            f"trim iteration {len(history) - 1}: max residual {np.max(np.abs(r)):.2e} "
            f"({n_eval} response solves)"
        )
        if np.max(np.abs(r)) < settings.tolerance:
            continue  # converged: returned at the top (before any stagnation test)
        # stagnation: the residual norm fell by less than 5 % over the last 4 iterations
        norms = [float(np.linalg.norm(h)) for h in history[-5:]]
        if len(norms) == 5 and norms[-1] > 0.95 * norms[0]:
            rescue = True
            break
    if rescue and len(history) - 1 < settings.max_iterations:
        out = _dogleg(evaluate, x, r, pay, settings, clip, history, n_eval)
        n_eval = out[-1]
        if out[0] is not None:
            x, r, J, pay = out[:4]
            return done(x, r, J, pay, len(history) - 1)
        x, r, J = out[4], out[1], out[2]
    held = [
        j
        for j in range(x.size)
        if np.isfinite(lower[j])
        and (x[j] <= lower[j] + settings.fd_step or x[j] >= upper[j] - settings.fd_step)
    ]
    if held:
        raise ConvergenceError(
            "trim held at its physical control range ("
            + ", ".join(
                _bound_text(x, j, lower, upper).replace(" not in", " at the edge of") for j in held
            )
            + f"): no trim to {settings.tolerance:g} inside the range; target residuals "
            f"({', '.join(TARGET_NAMES)})",
            history,
        )
    raise ConvergenceError(
        f"trim did not converge to {settings.tolerance:g} in {len(history) - 1} Newton "
        f"iterations{_minimum_text(J, r)}; target residuals ({', '.join(TARGET_NAMES)})",
        history,
    )


class _KeepingHistory:
    """``evaluate`` of a Newton trim whose failure carries the trim's residual history.

    A :class:`ConvergenceError` of an evaluation (a periodic response that does not
    converge, with its own change history) is raised again with the trim's rows so far
    (one residual vector per accepted iterate, the last the residual it stopped at) and
    the response's message and history in its own message; the response's history is
    kept in ``response_history``.  :meth:`trial` evaluates a trial step whose failure
    the caller handles (a rejected step), unchanged.
    """

    def __init__(self, evaluate, history):
        self.evaluate = evaluate
        self.history = history

    def trial(self, x, warm):
        return self.evaluate(x, warm)

    def __call__(self, x, warm):
        try:
            return self.evaluate(x, warm)
        except ConvergenceError as exc:
            if getattr(exc, "trim_rows", False):
                raise  # a nested trim's error already carries its rows
            r = self.history[-1]
            err = ConvergenceError(
                f"trim stopped after {len(self.history) - 1} Newton iterations at max "
                f"residual {np.max(np.abs(r)):.2e}: an evaluation it needs did not converge "
                f"({exc}); target residuals ({', '.join(TARGET_NAMES)})",
                list(self.history),
            )
            err.response_history = list(exc.history)
            err.trim_rows = True
            raise err from exc


def _minimum_text(J, r) -> str:
    """', at a local minimum of |r| ...' where the gradient J^T r of |r|^2 / 2 nearly vanishes.

    The cosine |J^T r| / (|J| |r|) is 1 for r along J's strongest direction and 0 at a
    stationary point of |r| that is not a root (no root nearby: beyond a fold, or none).
    """
    if J is None or not np.all(np.isfinite(J)):
        return ""
    c = float(np.linalg.norm(J.T @ r) / (np.linalg.norm(J, 2) * np.linalg.norm(r) + 1e-300))
    if c < 0.05:
        return f" (at a local minimum of |r|: |J^T r| / (|J| |r|) = {c:.1e}, no root nearby)"
    return ""


def central_jacobian(evaluate, x, pay, h, clip):
    """Central-difference Jacobian (n_r, n_x) of evaluate at x (2 n_x evaluations).

    Where x +- h leaves the control range (``clip``), the difference is taken over
    the part of the interval inside it.
    """
    cols = []
    for j in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        xp, xm = clip(xp), clip(xm)
        rp, _ = evaluate(xp, pay)
        rm, _ = evaluate(xm, pay)
        cols.append((rp - rm) / (xp[j] - xm[j]))
    return np.array(cols).T


def dogleg_step(J, r, radius):
    """Powell's dogleg step (n,) minimising |r + J p| within |p| <= radius.

    The Gauss-Newton step where it fits; otherwise the point on the path from the
    Cauchy point (the minimum along the steepest descent -J^T r) to the Gauss-Newton
    step where it meets the trust radius (Nocedal and Wright 2006, sec. 4.1).
    """
    gn = np.linalg.lstsq(J, -r, rcond=None)[0]
    if np.linalg.norm(gn) <= radius:
        return gn
    g = J.T @ r
    Jg = J @ g
    gg = float(g @ g)
    if gg == 0.0:
        return gn * (radius / np.linalg.norm(gn))
    sd = -(gg / float(Jg @ Jg)) * g  # Cauchy point
    nsd = np.linalg.norm(sd)
    if nsd >= radius:
        return sd * (radius / nsd)
    d = gn - sd
    a, b, c = float(d @ d), 2.0 * float(sd @ d), float(sd @ sd) - radius**2
    t = (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)
    return sd + t * d


def _dogleg(evaluate, x, r, pay, settings, clip, history, n_eval):
    """Trust-region (Powell dogleg) phase of :func:`newton_trim` from (x, r).

    Central-difference Jacobian (step ``settings.fd_step``) at the start and whenever
    two trial steps in a row are rejected; Broyden updates after accepted steps; the
    radius doubles after a step whose actual reduction of |r|^2 is at least 3/4 of
    the predicted one and is quartered after one below 1/4.  Gives up when the radius
    falls below a hundredth of the FD step (the trim has then reached the scale on
    which its residual is not smooth), when |r| falls by less than 1 % over five
    accepted steps, or when the iteration budget is spent.

    Returns
    -------
    (x, r, J, payload, best_x, n_eval) with x None when not converged.
    """
    from rotorcore import progress

    tol, h = settings.tolerance, settings.fd_step
    counted = {"n": 0}

    def ev(xx, w):
        counted["n"] += 1
        return evaluate(xx, w)

    J = central_jacobian(ev, x, pay, h, clip)
    radius = min(
        settings.max_step, max(4.0 * h, 0.5 * np.linalg.norm(np.linalg.lstsq(J, -r, rcond=None)[0]))
    )
    progress.report(
        f"trim: Newton stalled at max residual {np.max(np.abs(r)):.2e}; trust-region steps "
        f"from its best state (radius {np.degrees(radius):.3f} deg)"
    )
    rejected = 0
    n_start = len(history)
    while len(history) - 1 < settings.max_iterations:
        if np.max(np.abs(r)) < tol:
            return x, r, J, pay, x, n_eval + counted["n"]
        p = dogleg_step(J, r, radius)
        xt = clip(x + p)
        p = xt - x
        try:
            rt, payt = ev(xt, pay)
        except ConvergenceError:
            rt = None
        pred = float(r @ r) - float(np.sum((r + J @ p) ** 2))
        if rt is None:
            ratio = -1.0
        else:
            ratio = (float(r @ r) - float(rt @ rt)) / pred if pred > 0 else -1.0
        if ratio > 1e-4:
            s_ = p
            J = J + np.outer(rt - r - J @ s_, s_) / float(s_ @ s_)
            x, r, pay = xt, rt, payt
            history.append(r.copy())
            rejected = 0
            if ratio > 0.75 and np.linalg.norm(p) > 0.99 * radius:
                radius = min(2.0 * radius, settings.max_step)
            elif ratio < 0.25:
                radius *= 0.25
            progress.report(
                f"trim iteration {len(history) - 1}: max residual {np.max(np.abs(r)):.2e} "
                f"(trust region {np.degrees(radius):.3f} deg, "
                f"{n_eval + counted['n']} response solves)"
            )
        else:
            radius = 0.25 * min(radius, np.linalg.norm(p)) if np.linalg.norm(p) > 0 else 0.0
            rejected += 1
            if rejected == 2:
                J = central_jacobian(ev, x, pay, min(h, max(radius, 1e-3 * h)), clip)
        if radius < 1e-2 * h:
            break
        # stagnation: |r| fell by less than 1 % over the last 5 accepted steps (a minimum of
        # |r| that is not a root, or the scale on which r is not smooth)
        n_acc = len(history) - n_start
        if (
            rejected == 0
            and n_acc >= 5
            and np.linalg.norm(history[-1]) > 0.99 * np.linalg.norm(history[-6])
        ):
            break
    if np.max(np.abs(r)) < tol:
        return x, r, J, pay, x, n_eval + counted["n"]
    return None, r, J, pay, x, n_eval + counted["n"]


#: Smallest step of the continuation parameter before :func:`continuation_trim` gives up.
MIN_CONTINUATION_STEP = 1.0 / 16.0


def continuation_trim(evaluate, x0, settings: TrimSettings, J0=None, failed=None):
    """:func:`newton_trim`, continued from its start along the Newton homotopy when it fails.

    Where the direct trim stalls in a local minimum of |r| that is not a root (a fold of
    the residual between the start and the trim: the lift capacity near the top of the
    lift curve, a stall branch), the trim follows the path of roots of

        h(x, t) = r(x) - (1 - t) r(x0),    t = 0 -> 1

    from the start (the root of h at t = 0), each step a :func:`newton_trim` warm-started
    from the previous point and its Jacobian; a step that does not converge is halved,
    down to :data:`MIN_CONTINUATION_STEP`, within twice the direct trim's iterations.
    The result is a root of r itself (t = 1), converged to the same tolerance; a trim
    whose path folds back raises with the history of the direct attempt and the
    continuation.  Every history row is the residual r(x) of the target equations (not
    h(x, t)), so a failed continuation's history never ends below the tolerance unless r
    itself does.

    ``failed`` (a :class:`ConvergenceError` of a direct trim from x0 already made)
    skips the direct attempt.

    Returns
    -------
    (x, r, J, payload, iterations, n_evals, history), as :func:`newton_trim`.
    """
    from rotorcore import progress

    first = failed
    if first is None:
        try:
            return newton_trim(evaluate, x0, settings, J0)
        except ConvergenceError as exc:
            first = exc
    if "physical control range" in first.message:
        raise first  # held at the edge of the range: the path of roots leaves it too
    x = np.asarray(x0, dtype=float).copy()
    try:
        r0, pay0 = evaluate(x, None)
    except ConvergenceError:
        raise first from None  # no start to continue from: the direct attempt's record
    if np.max(np.abs(r0)) < 10.0 * settings.tolerance:
        raise first  # the start is already near the trim: nothing to continue
    history = residual_rows(first.history)
    n_eval, its, J = 1, len(history) - 1, None if J0 is None else np.asarray(J0, dtype=float)
    t, dt = 0.0, 0.25
    budget = 2 * settings.max_iterations  # Newton iterations of the whole continuation
    while t < 1.0:
        if budget <= 0:
            raise ConvergenceError(
                f"{first.message}; continued from its start along r(x) - (1 - t) r(x0): "
                f"stopped at t = {t:.3f} after {2 * settings.max_iterations} iterations",
                history,
            ) from first
        tn = min(1.0, t + dt)

        def ev(y, w, tn=tn):
            r, p = evaluate(y, w)
            return r - (1.0 - tn) * r0, p

        progress.report(f"trim continuation: t = {tn:.3f}")
        st = dataclasses.replace(settings, max_iterations=min(budget, 15))
        try:
            x, r, J, pay, k, n, hist = newton_trim(ev, x, st, J)
        except ConvergenceError as exc:
            # the sub-solve's rows are h(x, tn); the history holds r(x) = h + (1 - tn) r0
            rows = [h + (1.0 - tn) * r0 for h in residual_rows(exc.history)]
            n_eval += len(rows)
            history += rows
            budget -= max(len(rows) - 1, 1)
            dt *= 0.5
            if dt < MIN_CONTINUATION_STEP:
                raise ConvergenceError(
                    f"{first.message}; continued from its start along r(x) - (1 - t) r(x0): "
                    f"stopped at t = {t:.3f} (the path of roots folds back or leaves the "
                    "control range)",
                    history,
                ) from first
            continue
        n_eval += n
        its += k
        budget -= max(k, 1)
        history += [h + (1.0 - tn) * r0 for h in residual_rows(hist)]
        t = tn
        dt = min(2.0 * dt, 1.0 - t) if t < 1.0 else dt
    r_true = r  # at t = 1 the homotopy is r itself
    return x, r_true, J, pay, its, n_eval, history
