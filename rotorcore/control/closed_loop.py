"""Closed-loop multicyclic control: update rules, step-size stability, convergence.

Two update rules, picked by name from :data:`UPDATE_RULES`, share one
protocol (:class:`UpdateRule`): ``theta_next = rule(T, z, theta, theta_prev,
*, weights, ...)`` where ``z`` is the response measured with ``theta``
applied and ``theta_prev`` the control before it.

* ``"gradient"`` -- steepest descent on the cost of seed eq. 5 (eqs. 10-12):
  ``theta_{k+1} = theta_k - alpha (T^T W_z z_k + W_theta theta_k +
  W_dtheta (theta_k - theta_{k-1}))``, optionally followed by the Euclidean
  projection of each harmonic's (cos, sin) pair onto its authority disc
  (projected gradient descent).
* ``"deterministic"`` -- the deterministic controller of Johnson (1982,
  NASA TP-1996), seed eq. 8: ``theta_{k+1} = C z_k + (C_dtheta - C T)
  theta_k``, i.e. eq. 7 with ``z0`` estimated as ``z_k - T theta_k``.  With
  an authority limit the same estimate feeds the exact constrained solve of
  :func:`~rotorcore.control.optimal.constrained_optimum`.

Step-size bound (gradient rule, linear plant ``z = z0 + T_p theta``, model
``T``).  With ``G = T^T W_z T_p + W_theta`` and ``B = W_dtheta`` the error
``e_k = theta_k - theta*`` obeys ``e_{k+1} = (I - alpha G - alpha B) e_k +
alpha B e_{k-1}``:

* ``B = 0``: convergence iff ``|1 - alpha lambda_i| < 1`` for every
  eigenvalue of ``G``, i.e. ``0 < alpha < 2 / lambda_max`` for ``T_p = T``
  (``G = T^T W_z T + W_theta`` symmetric), ``alpha < min 2 Re(lambda) /
  |lambda|^2`` in general (Patt et al. 2005, JGCD 28(5)).
* ``B = b I`` and real ``lambda``: each mode has ``r^2 - (1 - alpha lambda -
  alpha b) r - alpha b = 0``; the Jury conditions give ``0 < alpha < 2 /
  (lambda_max + 2 b)`` (the rate term of eq. 12 lowers the bound).
* otherwise: the spectral radius of the 2p x 2p companion matrix
  ``[[I - alpha (G + B), alpha B], [I, 0]]`` is computed and the bound found
  by bisection.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from rotorcore.control.optimal import (
    check_t,
    constrained_optimum,
    gain_matrices,
    project_authority,
)
from rotorcore.control.weights import ControlWeights, vibration_index
from rotorcore.errors import ConvergenceError, InputError

# ---------------------------------------------------------------------------
# Update rules
# ---------------------------------------------------------------------------


class UpdateRule(Protocol):
    """Contract of a closed-loop update rule.

    Parameters
    ----------
    T : ndarray, shape (m, p) (1/rad)
        Model transfer matrix (the actuated harmonics' columns).
    z : ndarray, shape (m,)
        Response measured with ``theta`` applied.
    theta : ndarray, shape (p,) (rad)
        Current control.
    theta_prev : ndarray, shape (p,) or None (rad)
        Control of the previous step (``None`` on the first step).
    weights : ControlWeights
        ``p x p`` control weights.
    **options
        Rule-specific (``alpha``, ``a_max``).

    Returns
    -------
    ndarray, shape (p,) (rad)
        Next control.  A rule never modifies its arguments.
    """

    def __call__(
        self,
        T: np.ndarray,
        z: np.ndarray,
        theta: np.ndarray,
        theta_prev: np.ndarray | None = None,
        *,
        weights: ControlWeights,
        **options,
    ) -> np.ndarray: ...


def _check_step(T, z, theta, theta_prev, weights):
    t = check_t(T, weights)
    z = np.asarray(z, dtype=float)
    th = np.asarray(theta, dtype=float)
    if z.shape != (t.shape[0],):
        raise InputError(f"expected z of shape ({t.shape[0]},), got {z.shape}", key="z")
    if th.shape != (t.shape[1],):
        raise InputError(f"expected theta of shape ({t.shape[1]},), got {th.shape}", key="theta")
    tp = th if theta_prev is None else np.asarray(theta_prev, dtype=float)
    if tp.shape != th.shape:
        raise InputError(
            f"expected theta_prev of shape {th.shape}, got {tp.shape}", key="theta_prev"
        )
    return t, z, th, tp


def gradient_update(
    T: np.ndarray,
    z: np.ndarray,
    theta: np.ndarray,
    theta_prev: np.ndarray | None = None,
    *,
    weights: ControlWeights,
    alpha: float,
    a_max=None,
) -> np.ndarray:
    """Gradient-descent update of seed eq. 12 (optionally projected).

    ``theta_{k+1} = theta_k - alpha (T^T W_z z_k + W_theta theta_k +
    W_dtheta (theta_k - theta_{k-1}))``.

    Parameters
    ----------
    T, z, theta, theta_prev, weights : see :class:`UpdateRule`.
    alpha : float (rad^2 per unit of J)
        Step size, ``> 0``; stable below :func:`stability_bound`.
    a_max : float or array_like (p / 2,), optional (rad)
        Authority per harmonic; the step is projected onto it.

    Returns
    -------
    ndarray, shape (p,) (rad)
    """
    t, z, th, tp = _check_step(T, z, theta, theta_prev, weights)
    alpha = float(alpha)
    if not np.isfinite(alpha) or alpha <= 0:
        raise InputError(f"expected a finite step size alpha > 0, got {alpha}", key="alpha")
    grad = t.T @ weights.w_z @ z + weights.w_theta @ th + weights.w_dtheta @ (th - tp)
    nxt = th - alpha * grad
    return nxt if a_max is None else project_authority(nxt, a_max)


def deterministic_update(
    T: np.ndarray,
    z: np.ndarray,
    theta: np.ndarray,
    theta_prev: np.ndarray | None = None,
    *,
    weights: ControlWeights,
    a_max=None,
) -> np.ndarray:
    """Deterministic controller of seed eq. 8 (Johnson 1982).

    ``theta_{k+1} = C z_k + (C_dtheta - C T) theta_k``; with an exact ``T``
    on a linear plant and ``W_dtheta = 0`` it reaches ``theta_opt`` in one
    step.  ``theta_prev`` is not used.

    Parameters
    ----------
    T, z, theta, theta_prev, weights : see :class:`UpdateRule`.
    a_max : float or array_like (p / 2,), optional (rad)
        Authority per harmonic, enforced exactly on the eq.-7 problem with
        ``z0`` estimated as ``z_k - T theta_k``.

    Returns
    -------
    ndarray, shape (p,) (rad)
    """
    t, z, th, _ = _check_step(T, z, theta, theta_prev, weights)
    if a_max is None:
        g = gain_matrices(t, weights)
        return g.C @ z + (g.C_dtheta - g.C @ t) @ th
    theta_next, _ = constrained_optimum(t, z - t @ th, weights, a_max=a_max, theta_prev=th)
    return theta_next


#: Update rules by name.
UPDATE_RULES: dict[str, UpdateRule] = {
    "gradient": gradient_update,
    "deterministic": deterministic_update,
}


def get_update_rule(name: str) -> UpdateRule:
    """The update rule called ``name`` (see :data:`UPDATE_RULES`)."""
    try:
        return UPDATE_RULES[name]
    except (KeyError, TypeError):
        raise InputError(
            f"unknown update rule {name!r}; expected one of {sorted(UPDATE_RULES)}", key="rule"
        ) from None


# ---------------------------------------------------------------------------
# Stability
# ---------------------------------------------------------------------------


def _plant_matrix(T, weights, T_plant):
    t = check_t(T, weights)
    tp = t if T_plant is None else np.asarray(T_plant, dtype=float)
    if tp.shape != t.shape:
        raise InputError(f"expected T_plant of shape {t.shape}, got {tp.shape}", key="T_plant")
    return t, tp, t.T @ weights.w_z @ tp + weights.w_theta


def gradient_iteration_matrix(
    alpha: float, T: np.ndarray, weights: ControlWeights, T_plant: np.ndarray | None = None
) -> np.ndarray:
    """Error-propagation matrix of the gradient rule on a linear plant.

    Parameters
    ----------
    alpha : float (rad^2)
    T : array_like, shape (m, p)
        Model used by the controller.
    weights : ControlWeights
    T_plant : array_like, shape (m, p), optional
        True plant (default: ``T``).

    Returns
    -------
    ndarray, shape (p, p) when ``W_dtheta = 0``, else (2p, 2p)
        ``I - alpha G`` or the companion matrix (see the module docstring).
    """
    _, _, g = _plant_matrix(T, weights, T_plant)
    p = g.shape[0]
    b = weights.w_dtheta
    if not np.any(b):
        return np.eye(p) - alpha * g
    top = np.hstack([np.eye(p) - alpha * (g + b), alpha * b])
    bottom = np.hstack([np.eye(p), np.zeros((p, p))])
    return np.vstack([top, bottom])


def deterministic_iteration_matrix(
    T: np.ndarray, weights: ControlWeights, T_plant: np.ndarray | None = None
) -> np.ndarray:
    """``C_dtheta + C (T_plant - T)``: the deterministic rule's error propagation.

    Zero for an exact model with ``W_dtheta = 0`` (one-step convergence);
    the controller converges iff its spectral radius is below one.
    """
    t, tp, _ = _plant_matrix(T, weights, T_plant)
    gains = gain_matrices(t, weights)
    return gains.C_dtheta + gains.C @ (tp - t)


def spectral_radius(
    alpha: float | None,
    T: np.ndarray,
    weights: ControlWeights,
    *,
    rule: str = "gradient",
    T_plant: np.ndarray | None = None,
) -> float:
    """Spectral radius of a rule's iteration on the linear plant (``< 1``: converges).

    ``alpha`` is ignored by the ``"deterministic"`` rule.
    """
    if rule == "gradient":
        if alpha is None:
            raise InputError("the gradient rule needs a step size alpha", key="alpha")
        m = gradient_iteration_matrix(float(alpha), T, weights, T_plant)
    elif rule == "deterministic":
        m = deterministic_iteration_matrix(T, weights, T_plant)
    else:
        get_update_rule(rule)
        raise InputError(f"no linear stability analysis for rule {rule!r}", key="rule")
    return float(np.max(np.abs(np.linalg.eigvals(m))))


@dataclass(frozen=True, eq=False)
class StabilityBound:
    """Step-size bound of the gradient rule.

    Attributes
    ----------
    alpha_max : float (rad^2)
        Converges for ``0 < alpha < alpha_max``.
    eigenvalues : ndarray, shape (p,)
        Of ``G = T^T W_z T_p + W_theta`` (real and ascending when symmetric).
    lambda_max, lambda_min : float (1/rad^2)
        Largest and smallest (real part of) those eigenvalues.
    alpha_optimal : float (rad^2)
        Step giving the smallest spectral radius (``2 / (lambda_min +
        lambda_max)``, symmetric case without rate weight; NaN otherwise).
    rho_optimal : float
        That spectral radius, ``(kappa - 1) / (kappa + 1)``.
    method : str
        ``"closed-form"``, ``"closed-form-rate"`` or ``"numerical"``.
    """

    alpha_max: float
    eigenvalues: np.ndarray
    lambda_max: float
    lambda_min: float
    alpha_optimal: float
    rho_optimal: float
    method: str


def stability_bound(
    T: np.ndarray, weights: ControlWeights, T_plant: np.ndarray | None = None
) -> StabilityBound:
    """Largest stable step size of the gradient rule (see the module docstring).

    Parameters
    ----------
    T : array_like, shape (m, p) (1/rad)
    weights : ControlWeights
    T_plant : array_like, shape (m, p), optional
        True plant when it differs from the model ``T``.

    Returns
    -------
    StabilityBound

    Raises
    ------
    InputError
        ``G`` has an eigenvalue with non-positive real part: no step size
        converges.
    """
    t, tp, g = _plant_matrix(T, weights, T_plant)
    b = weights.w_dtheta
    symmetric = np.allclose(g, g.T, rtol=1e-12, atol=1e-15 * max(1.0, np.abs(g).max()))
    ev = np.linalg.eigvalsh(0.5 * (g + g.T)) if symmetric else np.linalg.eigvals(g)
    lam_re = np.real(ev)
    if np.min(lam_re) <= 0:
        raise InputError(
            "T^T W_z T + W_theta has an eigenvalue with non-positive real part "
            f"({np.min(lam_re):.3e}): no step size converges (give W_theta = d I, d > 0)",
            key="w_theta",
        )
    lmax, lmin = float(np.max(lam_re)), float(np.min(lam_re))
    a_opt = rho_opt = float("nan")
    scalar_b = np.allclose(b, b[0, 0] * np.eye(b.shape[0]))
    if symmetric and not np.any(b):
        a_max = 2.0 / lmax
        a_opt = 2.0 / (lmin + lmax)
        rho_opt = (lmax - lmin) / (lmax + lmin)
        method = "closed-form"
    elif symmetric and scalar_b:
        a_max = 2.0 / (lmax + 2.0 * float(b[0, 0]))
        method = "closed-form-rate"
    elif not np.any(b):
        a_max = float(np.min(2.0 * lam_re / np.abs(ev) ** 2))
        method = "closed-form"
    else:
        a_max = _bisect_bound(lambda a: spectral_radius(a, t, weights, T_plant=tp), 2.0 / lmax)
        method = "numerical"
    return StabilityBound(
        alpha_max=float(a_max),
        eigenvalues=np.asarray(ev),
        lambda_max=lmax,
        lambda_min=lmin,
        alpha_optimal=a_opt,
        rho_optimal=rho_opt,
        method=method,
    )


def _bisect_bound(rho: Callable[[float], float], a_ref: float) -> float:
    """Smallest alpha with ``rho(alpha) >= 1`` (first crossing on a log grid)."""
    grid = a_ref * np.logspace(-6, 3, 451)
    lo = 0.0
    hi = None
    for a in grid:
        if rho(a) >= 1.0:
            hi = a
            break
        lo = a
    if hi is None:
        return float("inf")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if rho(mid) >= 1.0:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-13 * hi:
            break
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class StepSizeReport:
    """A chosen step size beside its stability bound.

    Attributes
    ----------
    alpha : float (rad^2)
    alpha_max : float (rad^2)
    ratio : float
        ``alpha / alpha_max``.
    spectral_radius : float
        Of the iteration at ``alpha`` on the linear plant.
    stable : bool
        ``spectral_radius < 1``.
    lambda_max : float (1/rad^2)
    method : str
    """

    alpha: float
    alpha_max: float
    ratio: float
    spectral_radius: float
    stable: bool
    lambda_max: float
    method: str

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def step_size_report(
    alpha: float, T: np.ndarray, weights: ControlWeights, T_plant: np.ndarray | None = None
) -> StepSizeReport:
    """Report ``alpha`` beside ``alpha_max`` and the iteration's spectral radius."""
    sb = stability_bound(T, weights, T_plant)
    rho = spectral_radius(alpha, T, weights, T_plant=T_plant)
    return StepSizeReport(
        alpha=float(alpha),
        alpha_max=sb.alpha_max,
        ratio=float(alpha) / sb.alpha_max,
        spectral_radius=rho,
        stable=rho < 1.0,
        lambda_max=sb.lambda_max,
        method=sb.method,
    )


# ---------------------------------------------------------------------------
# Convergence of closed-loop chains
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ConvergenceTest:
    """Convergence of a closed-loop chain.

    Two tests, chosen by which tolerances are given:

    * **Stationarity** (``stationarity_tol`` set): converged when the step the
      update rule would take next from the last measurement, at its stability
      bound (:func:`fixed_point_residual`), is shorter than ``stationarity_tol``
      *and* (if ``vi_rtol`` is set) ``|VI_k - VI_{k-1}| / VI_0 < vi_rtol``.  The
      chain is then at the fixed point of its controller on the measured plant,
      whatever its step size: a small step size or a VI plateau along the path
      does not pass it.
    * **Change between steps** (``stationarity_tol`` None): converged when
      ``|VI_k - VI_{k-1}| / VI_0 < vi_rtol`` or ``||theta_k - theta_{k-1}|| <
      dtheta_tol``; either criterion may be switched off with ``None``.  A
      chain with a small step size, or one crossing a VI plateau, passes it
      away from the fixed point (docs/study.md).

    Attributes
    ----------
    vi_rtol : float or None
        Change of VI between steps relative to the first VI of the chain.
    dtheta_tol : float or None (rad)
        Euclidean norm of the control change between steps.
    stationarity_tol : float or None (rad)
        Euclidean norm of the rule's next step at its bound.
    """

    vi_rtol: float | None = 1e-3
    dtheta_tol: float | None = 1e-5
    stationarity_tol: float | None = None

    def __post_init__(self):
        if self.vi_rtol is None and self.dtheta_tol is None and self.stationarity_tol is None:
            raise InputError("give vi_rtol, dtheta_tol or stationarity_tol", key="convergence")
        if self.stationarity_tol is not None and self.dtheta_tol is not None:
            raise InputError(
                "give dtheta_tol (change between steps) or stationarity_tol, not both",
                key="convergence",
            )
        for key in ("vi_rtol", "dtheta_tol", "stationarity_tol"):
            v = getattr(self, key)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise InputError(f"expected a tolerance > 0, got {v!r}", key=f"convergence.{key}")

    def reason(self, vi_history, theta_history, stationarity=None) -> str | None:
        """Which criterion holds at the last step (``None`` if none).

        Parameters
        ----------
        vi_history : array_like, shape (n,)
        theta_history : array_like, shape (n, p) (rad)
        stationarity : float, optional (rad)
            :func:`fixed_point_residual` at the last step; needed by the
            stationarity test.
        """
        vi = np.asarray(vi_history, dtype=float)
        th = np.asarray(theta_history, dtype=float)
        if self.stationarity_tol is not None:
            if stationarity is None:
                raise ValueError("the stationarity test needs the fixed-point residual")
            if th.shape[0] < 2 or not float(stationarity) < self.stationarity_tol:
                return None
            if self.vi_rtol is not None and not (
                vi.size >= 2 and vi[0] > 0 and abs(vi[-1] - vi[-2]) / vi[0] < self.vi_rtol
            ):
                return None
            return "stationary"
        if self.vi_rtol is not None and vi.size >= 2 and vi[0] > 0:
            if abs(vi[-1] - vi[-2]) / vi[0] < self.vi_rtol:
                return "vi"
        if self.dtheta_tol is not None and th.shape[0] >= 2:
            if np.linalg.norm(th[-1] - th[-2]) < self.dtheta_tol:
                return "dtheta"
        return None

    def __call__(self, vi_history, theta_history, stationarity=None) -> bool:
        return self.reason(vi_history, theta_history, stationarity) is not None


def fixed_point_residual(
    rule: str,
    T: np.ndarray,
    z: np.ndarray,
    theta: np.ndarray,
    *,
    weights: ControlWeights,
    alpha_max: float | None = None,
    a_max=None,
) -> float:
    """Length of the step the update rule would take next from ``(theta, z)`` (rad).

    The gradient rule's step is taken at its stability bound ``alpha_max``
    (``P[theta - alpha_max g] - theta``, the rate term off), so that the measure
    does not shrink with the chain's own step size; the deterministic rule's
    is its eq.-8 step.  Zero exactly at a fixed point of the rule (with the
    authority projection: a stationary point of the constrained cost of seed
    eq. 6 on the linear model ``T`` about the measurement).

    Parameters
    ----------
    rule : str
        ``"gradient"`` or ``"deterministic"``.
    T : array_like, shape (m, p) (1/rad)
    z : array_like, shape (m,)
        The last measured response.
    theta : array_like, shape (p,) (rad)
        The control it was measured at.
    weights : ControlWeights
    alpha_max : float, optional (rad^2)
        Stability bound of the gradient rule (:func:`stability_bound`);
        computed from ``T`` when not given.
    a_max : float or array_like (p / 2,), optional (rad)
        Authority per harmonic.

    Returns
    -------
    float (rad)
    """
    fn = get_update_rule(rule)
    th = np.asarray(theta, dtype=float)
    opts = {"a_max": a_max}
    if rule == "gradient":
        if alpha_max is None:
            alpha_max = stability_bound(T, weights).alpha_max
        opts["alpha"] = float(alpha_max)
    nxt = np.asarray(fn(T, z, th, th, weights=weights, **opts), dtype=float)
    return float(np.linalg.norm(nxt - th))


@dataclass(frozen=True, eq=False)
class ClosedLoopHistory:
    """History of a closed-loop chain.

    Attributes
    ----------
    theta : ndarray, shape (n_steps + 1, p) (rad)
        ``theta_0`` (the initial control) first.
    z : ndarray, shape (n_steps + 1, m)
        Response measured with each ``theta_k``.
    vi : ndarray, shape (n_steps + 1,)
        Vibration index (seed eq. 2) of each ``z_k`` (``sqrt(z^T W_z z)`` when
        ``m != 12``).
    converged : bool
    reason : str or None
        Criterion that stopped the chain (``"vi"`` or ``"dtheta"``).
    rule : str
    options : dict
    """

    theta: np.ndarray
    z: np.ndarray
    vi: np.ndarray
    converged: bool
    reason: str | None
    rule: str
    options: dict = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        return self.theta.shape[0] - 1


def linear_plant(T_plant: np.ndarray, z0: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """The global linear model ``theta -> z0 + T theta`` (seed eq. 4) as a plant."""
    t = np.array(T_plant, dtype=float)
    z0 = np.array(z0, dtype=float)

    def plant(theta):
        return z0 + t @ np.asarray(theta, dtype=float)

    return plant


def run_closed_loop(
    plant: Callable[[np.ndarray], np.ndarray],
    T: np.ndarray,
    theta_init: np.ndarray,
    *,
    weights: ControlWeights,
    rule: str = "gradient",
    max_steps: int = 50,
    convergence: ConvergenceTest | None = None,
    beta1: float = 1.0,
    beta2: float = 1.0,
    raise_on_failure: bool = True,
    **options,
) -> ClosedLoopHistory:
    """Iterate ``theta_{k+1} = rule(T, plant(theta_k), theta_k, theta_{k-1})``.

    Parameters
    ----------
    plant : callable
        ``theta (p,) -> z (m,)``: the analysis that measures the response
        (e.g. :func:`linear_plant`, or a trimmed aeroelastic evaluation).
    T : array_like, shape (m, p) (1/rad)
        Controller model.
    theta_init : array_like, shape (p,) (rad)
    weights : ControlWeights
    rule : str
        Name in :data:`UPDATE_RULES`.
    max_steps : int
    convergence : ConvergenceTest, optional
        Default ``ConvergenceTest()``.
    beta1, beta2 : float
        VI weights (seed eq. 2).
    raise_on_failure : bool
        Raise :class:`~rotorcore.errors.ConvergenceError` (with the VI history)
        when not converged in ``max_steps``; otherwise return the history.
    **options
        Passed to the rule (``alpha``, ``a_max``).

    Returns
    -------
    ClosedLoopHistory
    """
    fn = get_update_rule(rule)
    test = convergence if convergence is not None else ConvergenceTest()
    if int(max_steps) < 1:
        raise InputError(f"expected max_steps >= 1, got {max_steps}", key="max_steps")

    def index(z):
        if z.size == 12:
            return float(vibration_index(z, beta1, beta2))
        return float(np.sqrt(max(z @ weights.w_z @ z, 0.0)))

    a_bound = None
    if test.stationarity_tol is not None and rule == "gradient":
        a_bound = stability_bound(T, weights).alpha_max
    th = np.array(theta_init, dtype=float)
    z = np.asarray(plant(th), dtype=float)
    thetas, zs, vis = [th], [z], [index(z)]
    prev = None
    reason = None
    for _ in range(int(max_steps)):
        nxt = np.asarray(fn(T, z, th, prev, weights=weights, **options), dtype=float)
        z_n = np.asarray(plant(nxt), dtype=float)
        if not (np.all(np.isfinite(nxt)) and np.all(np.isfinite(z_n))):
            raise ConvergenceError("closed loop produced a non-finite control or response", vis)
        prev, th, z = th, nxt, z_n
        thetas.append(th)
        zs.append(z)
        vis.append(index(z))
        r = None
        if test.stationarity_tol is not None:
            r = fixed_point_residual(
                rule, T, z, th, weights=weights, alpha_max=a_bound, a_max=options.get("a_max")
            )
        reason = test.reason(vis, thetas, r)
        if reason is not None:
            break
    hist = ClosedLoopHistory(
        theta=np.array(thetas),
        z=np.array(zs),
        vi=np.array(vis),
        converged=reason is not None,
        reason=reason,
        rule=rule,
        options=dict(options),
    )
    if not hist.converged and raise_on_failure:
        raise ConvergenceError(
            f"closed loop ({rule}) did not converge in {max_steps} steps; VI history", vis
        )
    return hist


# =========================================================================== chains of steps
# The closed-loop chain of the study (docs/study.md): step 0 is the baseline; each step k >= 1
# updates the control from step k-1's measured z (seed eq. 12 or eq. 8) and trims at the new
# control (the trim service, in process); a chain that has stopped (converged, or a trim that
# did not converge) copies its state forward without a trim.  Each step is one trim result
# file with a ``closed_loop`` group holding the chain's history.


@dataclass(frozen=True)
class ChainSetup:
    """Everything a chain step needs from the study, the identification and the combination."""

    control: object
    harmonics: tuple
    combination: tuple
    indices: np.ndarray
    t_sub: np.ndarray
    weights: ControlWeights
    info: dict


def chain_setup(study, identification, combination: str, alpha: str) -> ChainSetup:
    """The chain's update rule, step size (with its stability report) and sub-model.

    Parameters
    ----------
    study : rotorcore.model.Study
    identification : path
        Identification file (``z = z0 + T theta``).
    combination : str
        e.g. ``"3P"``.
    alpha : str
        Step-size label: ``b<fraction of the bound>``, ``a<rad^2>`` or ``det``.
    """
    from rotorcore.control.results import read_identification, study_combination
    from rotorcore.control.vector import control_indices
    from rotorcore.control.weights import study_weights
    from rotorcore.model.control_study import StepSize

    cs = study.control
    ident, hs = read_identification(identification)
    if hs != cs.harmonics:
        raise InputError(
            "identification and configuration disagree on the harmonics",
            file=str(identification),
        )
    combo = study_combination(study, combination)
    idx = control_indices(hs, combo)
    t_sub = np.asarray(ident["T"])[:, idx]
    w = study_weights(cs, combo)
    info = {"rule": cs.rule, "alpha_label": alpha}
    if cs.rule == "gradient":
        if alpha == "det":
            raise InputError("the gradient rule needs a step size label", key="--alpha")
        step = StepSize.from_label(alpha)
        sb = stability_bound(t_sub, w)
        a = step.resolve(sb.alpha_max)
        rep = step_size_report(a, t_sub, w)
        info.update(
            alpha=a,
            alpha_max=rep.alpha_max,
            alpha_over_bound=rep.ratio,
            spectral_radius=rep.spectral_radius,
            linear_stable=rep.stable,
            lambda_max=rep.lambda_max,
        )
    else:
        info.update(alpha=float("nan"), alpha_max=float("nan"), alpha_over_bound=float("nan"))
    return ChainSetup(cs, hs, combo, idx, t_sub, w, info)


def chain_payload(setup: ChainSetup, hist: dict) -> dict:
    """The ``closed_loop`` group of a step file."""
    from rotorcore.control.vector import format_combination

    info = setup.info
    p = {
        "combination": format_combination(setup.combination),
        "harmonics": np.asarray(setup.harmonics),
        "use": np.asarray(setup.combination),
        "rule": info["rule"],
        "alpha_label": info["alpha_label"],
    }
    for k in ("alpha", "alpha_max", "alpha_over_bound", "spectral_radius", "lambda_max"):
        if k in info:
            p[k] = float(info[k])
    p.update(hist)
    return p


def read_chain(path) -> tuple[dict, dict]:
    """(data, closed_loop group) of a step file."""
    from rotorcore.control.results import read_kind

    data, _ = read_kind(path, "trim")
    if "closed_loop" not in data:
        raise InputError("not a closed-loop step (no 'closed_loop' group)", file=str(path))
    return data, data["closed_loop"]


def record_step(target, source, payload, k):
    """Copy ``source`` (a trim file) to ``target`` with this step's closed-loop group."""
    import shutil

    import h5py

    from rotorcore.io.hdf5 import write_group

    if source is not None:
        shutil.copyfile(source, target)
    with h5py.File(target, "r+") as f:
        for g in ("closed_loop", "closed_loop_tmp"):
            if g in f:
                del f[g]
        write_group(f.create_group("closed_loop"), payload)
        f.attrs["closed_loop_step"] = k


def chain_test(cs) -> ConvergenceTest:
    """The convergence test of the study's chains (``control.closed_loop.convergence``)."""
    return ConvergenceTest(
        vi_rtol=cs.vi_rtol, dtheta_tol=cs.dtheta_tol, stationarity_tol=cs.stationarity_tol
    )


def chain_stationarity(setup: ChainSetup, z, theta) -> float:
    """:func:`fixed_point_residual` of a chain at a full control vector ``theta`` (rad)."""
    cs = setup.control
    am = setup.info.get("alpha_max")
    am = float(am) if am is not None and np.isfinite(am) else None
    return fixed_point_residual(
        cs.rule,
        setup.t_sub,
        np.asarray(z, dtype=float),
        np.asarray(theta, dtype=float)[setup.indices],
        weights=setup.weights,
        alpha_max=am,
        a_max=cs.closed_loop_authority,
    )


def stationarity_history(cl, n: int) -> np.ndarray:
    """The chain's stationarity history from a step file's group (NaN where not recorded)."""
    if "stationarity_history" in cl:
        return np.asarray(cl["stationarity_history"], dtype=float).reshape(-1)
    return np.full(n, np.nan)


def start_chain(study, setup: ChainSetup, baseline, output) -> dict:
    """Step 0 of a chain: the baseline (theta = 0), no trim.  Returns the setup's info."""
    from rotorcore.control.results import read_kind, theta_of_trim
    from rotorcore.io import atomic_path

    base, _ = read_kind(baseline, "trim")
    th0 = theta_of_trim(base, setup.harmonics)
    hist = {
        "step": 0,
        "theta_history": th0[None, :],
        "z_history": np.asarray(base["z"], dtype=float)[None, :],
        "vi_history": np.array([float(base["vi"])]),
        "lde_history": np.array([float(base["lift_to_drag_e"])]),
        "trimmed": np.array([True]),
        "status": "running",
        "reason": "",
        "converged_at": -1,
    }
    hist["stationarity_history"] = np.array([chain_stationarity(setup, hist["z_history"][0], th0)])
    with atomic_path(output) as tmp:
        record_step(tmp, baseline, chain_payload(setup, hist), 0)
    return dict(setup.info)


def step_chain(study, spec, setup: ChainSetup, previous, output) -> str:
    """Step k >= 1: update from step k-1's measured z, trim at the new control.

    Returns
    -------
    str
        The line the verb prints.
    """
    from rotorcore.control.results import amp_phase_deg, format_ibc
    from rotorcore.control.runs import model_trim
    from rotorcore.control.vector import IbcInput, expand_control
    from rotorcore.io import atomic_path

    cs = setup.control
    info = setup.info
    _, cl = read_chain(previous)
    k = int(cl["step"]) + 1
    hist = {
        "theta_history": np.asarray(cl["theta_history"], dtype=float),
        "z_history": np.asarray(cl["z_history"], dtype=float),
        "vi_history": np.asarray(cl["vi_history"], dtype=float),
        "lde_history": np.asarray(cl["lde_history"], dtype=float),
        "trimmed": np.asarray(cl["trimmed"], dtype=bool),
    }
    hist["stationarity_history"] = stationarity_history(cl, hist["vi_history"].size)
    status, reason, conv_at = str(cl["status"]), str(cl["reason"]), int(cl["converged_at"])

    def append(theta, z, vi, lde, trimmed, r=None):
        hist["theta_history"] = np.vstack([hist["theta_history"], theta])
        hist["z_history"] = np.vstack([hist["z_history"], z])
        hist["vi_history"] = np.append(hist["vi_history"], vi)
        hist["lde_history"] = np.append(hist["lde_history"], lde)
        hist["trimmed"] = np.append(hist["trimmed"], trimmed)
        last = hist["stationarity_history"][-1] if r is None else r
        hist["stationarity_history"] = np.append(hist["stationarity_history"], last)

    def payload(st, why, at):
        return chain_payload(
            setup, {**hist, "step": k, "status": st, "reason": why, "converged_at": at}
        )

    if status != "running":
        # The chain has stopped: carry the state forward (no trim).
        append(
            hist["theta_history"][-1],
            hist["z_history"][-1],
            hist["vi_history"][-1],
            hist["lde_history"][-1],
            False,
        )
        with atomic_path(output) as tmp:
            record_step(tmp, previous, payload(status, reason, conv_at), k)
        return f"step {k}: chain {status} (at step {conv_at}); state copied forward, no trim"

    idx = setup.indices
    th = hist["theta_history"][-1][idx]
    z = hist["z_history"][-1]
    th_prev = hist["theta_history"][-2][idx] if hist["theta_history"].shape[0] > 1 else None
    rule = get_update_rule(cs.rule)
    opts = {"a_max": cs.closed_loop_authority}
    if cs.rule == "gradient":
        opts["alpha"] = info["alpha"]
    nxt = rule(setup.t_sub, z, th, th_prev, weights=setup.weights, **opts)
    theta_k = expand_control(nxt, setup.harmonics, setup.combination)
    ibc = IbcInput(theta_k, setup.harmonics)
    res = model_trim(study, spec, ibc=ibc, start=previous)
    with atomic_path(output) as staging:
        if not res.converged:
            # No converged trim at theta_k: the chain stops; its state stays that of step k-1.
            append(
                hist["theta_history"][-1], z, hist["vi_history"][-1], hist["lde_history"][-1], False
            )
            why = f"trim did not converge at IBC {ibc.to_string(15)}: {res.message}"
            record_step(staging, previous, payload("trim_failed", why, -1), k)
            print(f"step {k}: {why}", file=sys.stderr)
            return f"step {k}: trim did not converge; chain stopped"
        res.write(staging)
        z_k = np.asarray(res.summary["z"], dtype=float)
        vi_k = float(res.summary["vi"])
        lde_k = float(res.summary["lift_to_drag_e"])
        r_k = chain_stationarity(setup, z_k, theta_k)
        append(theta_k, z_k, vi_k, lde_k, True, r_k)
        why = chain_test(cs).reason(hist["vi_history"], hist["theta_history"], r_k)
        st, at = ("converged", k) if why else ("running", -1)
        record_step(staging, None, payload(st, why or "", at), k)
    amp = format_ibc(amp_phase_deg(theta_k, setup.harmonics, setup.combination))
    line = (
        f"step {k}: {amp}; VI {vi_k:.5f} (VI_0 {hist['vi_history'][0]:.5f}); "
        f"next step at the bound {math.degrees(r_k):.4f} deg; {st}"
    )
    if cs.rule == "gradient":
        line += (
            f"; alpha {info['alpha']:.4g} rad^2 = {info['alpha_over_bound']:.3f} x bound "
            f"{info['alpha_max']:.4g} (linear spectral radius {info['spectral_radius']:.3f})"
        )
    return line


def chain_record(path) -> dict:
    """Everything a summary or a figure needs from a chain's last step file."""
    data, cl = read_chain(path)
    hs = tuple(int(h) for h in np.asarray(cl["harmonics"]).reshape(-1))
    use = tuple(int(h) for h in np.asarray(cl["use"]).reshape(-1))
    th = np.asarray(cl["theta_history"], dtype=float)
    return {
        "path": str(path),
        "combination": str(cl["combination"]),
        "harmonics": hs,
        "use": use,
        "rule": str(cl["rule"]),
        "alpha_label": str(cl["alpha_label"]),
        "alpha": float(cl.get("alpha", float("nan"))),
        "alpha_max": float(cl.get("alpha_max", float("nan"))),
        "alpha_over_bound": float(cl.get("alpha_over_bound", float("nan"))),
        "spectral_radius": float(cl.get("spectral_radius", float("nan"))),
        "status": str(cl["status"]),
        "reason": str(cl["reason"]),
        "converged_at": int(cl["converged_at"]),
        "steps": int(cl["step"]),
        "theta_history": th,
        "z_history": np.asarray(cl["z_history"], dtype=float),
        "vi_history": np.asarray(cl["vi_history"], dtype=float),
        "lde_history": np.asarray(cl["lde_history"], dtype=float),
        "trimmed": np.asarray(cl["trimmed"], dtype=bool),
        "stationarity_history": stationarity_history(cl, th.shape[0]),
        "theta": th[-1],
        "data": data,
    }


def chain_summary(last, output, csv_path=None) -> dict:
    """A chain's history (its last step file) as JSON and, optionally, CSV.  Returns the JSON."""
    from rotorcore.control.results import amp_phase_deg, format_ibc, load_amps, write_csv
    from rotorcore.io import write_json_atomic

    rec = chain_record(last)
    hs, use = rec["harmonics"], rec["use"]
    rows = []
    for k in range(rec["theta_history"].shape[0]):
        row = {
            "step": k,
            "vi": rec["vi_history"][k],
            "lift_to_drag_e": rec["lde_history"][k],
            "trimmed": bool(rec["trimmed"][k]),
            "stationarity_deg": math.degrees(rec["stationarity_history"][k]),
        }
        for n, (a, p) in amp_phase_deg(rec["theta_history"][k], hs, use).items():
            row[f"A{n}_deg"] = a
            row[f"Phi{n}_deg"] = p
        row.update({f"abs_{k2}": v for k2, v in load_amps(rec["z_history"][k]).items()})
        rows.append(row)
    vi = rec["vi_history"]
    out = {
        "combination": rec["combination"],
        "rule": rec["rule"],
        "alpha_label": rec["alpha_label"],
        "alpha": rec["alpha"],
        "alpha_max": rec["alpha_max"],
        "alpha_over_bound": rec["alpha_over_bound"],
        "spectral_radius_linear": rec["spectral_radius"],
        "status": rec["status"] if rec["status"] != "running" else "max_steps",
        "reason": rec["reason"],
        "steps_to_converge": rec["converged_at"] if rec["converged_at"] >= 0 else None,
        "steps": rec["steps"],
        "trims": int(np.count_nonzero(rec["trimmed"][1:])),
        "vi_baseline": float(vi[0]),
        "vi_final": float(vi[-1]),
        "vi_reduction": 1.0 - float(vi[-1]) / float(vi[0]),
        "lift_to_drag_e_baseline": float(rec["lde_history"][0]),
        "lift_to_drag_e_final": float(rec["lde_history"][-1]),
        "ibc": format_ibc(amp_phase_deg(rec["theta"], hs, use)),
        "ibc_deg": {str(n): list(v) for n, v in amp_phase_deg(rec["theta"], hs, use).items()},
        "load_reduction": {
            k: 1.0 - b1 / b0 if b0 > 0 else float("nan")
            for (k, b0), b1 in zip(
                load_amps(rec["z_history"][0]).items(),
                load_amps(rec["z_history"][-1]).values(),
                strict=True,
            )
        },
        "vi_history": vi.tolist(),
        "stationarity_deg_history": [
            None if not np.isfinite(v) else math.degrees(v) for v in rec["stationarity_history"]
        ],
    }
    write_json_atomic(output, out)
    if csv_path:
        write_csv(csv_path, rows)
    return out
