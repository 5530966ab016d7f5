"""Closed-loop updates (seed eqs. 8, 12) on synthetic linear plants z = z0 + T theta.

Known answers: with the exact T the deterministic controller reaches
theta_opt = C z0 (eq. 9) in one step (Johnson 1982, NASA TP-1996; seed text
after eq. 9); gradient descent on a quadratic converges iff
0 < alpha < 2 / lambda_max(T^T W_z T + W_theta) (Patt et al. 2005), here
checked by simulation at 0.9 and 1.1 of the bound; with W_dtheta = b I the
Jury conditions of the two-step recursion give 2 / (lambda_max + 2 b).
"""

import numpy as np
import pytest

from rotorcore.control import (
    ControlWeights,
    ConvergenceTest,
    deterministic_iteration_matrix,
    deterministic_update,
    fixed_point_residual,
    get_update_rule,
    gradient_update,
    linear_plant,
    open_loop_optimum,
    run_closed_loop,
    spectral_radius,
    stability_bound,
    step_size_report,
)
from rotorcore.errors import ConvergenceError, InputError


def plant(seed=1, scale=0.1):
    rng = np.random.default_rng(seed)
    return rng.normal(scale=scale, size=(12, 6)), rng.normal(scale=0.01, size=12)


def theta_opt(t, z0, w):
    return -np.linalg.solve(t.T @ w.w_z @ t + w.w_theta, t.T @ w.w_z @ z0)


def test_deterministic_controller_converges_in_one_step():
    t, z0 = plant()
    w = ControlWeights.build(6, w_theta=1e-4)
    opt = theta_opt(t, z0, w)
    theta0 = np.radians([0.5, -1.0, 0.2, 0.3, -0.4, 0.8])
    z = linear_plant(t, z0)(theta0)
    th1 = deterministic_update(t, z, theta0, weights=w)
    np.testing.assert_allclose(th1, opt, rtol=1e-10, atol=1e-15)
    hist = run_closed_loop(linear_plant(t, z0), t, theta0, weights=w, rule="deterministic")
    np.testing.assert_allclose(hist.theta[1], opt, rtol=1e-10, atol=1e-15)
    assert hist.converged and hist.n_steps == 2  # step 2 only confirms no change
    assert np.max(np.abs(deterministic_iteration_matrix(t, w))) < 1e-12


@pytest.mark.parametrize("s", [1.5, 0.8, 0.4])
def test_deterministic_with_a_gain_error(s):
    """Model T_hat = s T, W_theta = 0: theta_{k+1} - theta* = (1 - 1/s) (theta_k - theta*),
    so the error ratio is |1 - 1/s| every step; converges iff s > 1/2 (Johnson 1982)."""
    t, z0 = plant(2)
    w = ControlWeights.build(6)
    opt = theta_opt(t, z0, w)
    ratio = abs(1 - 1 / s)
    assert spectral_radius(None, s * t, w, rule="deterministic", T_plant=t) == pytest.approx(
        ratio, rel=1e-9
    )
    th = np.zeros(6)
    e_prev = np.linalg.norm(th - opt)
    for _ in range(8):
        th = deterministic_update(s * t, z0 + t @ th, th, weights=w)
        e = np.linalg.norm(th - opt)
        assert e / e_prev == pytest.approx(ratio, rel=1e-7)
        e_prev = e


@pytest.mark.parametrize("d", [1e-4, 0.0])
def test_gradient_descent_converges_below_and_diverges_above_the_bound(d):
    t, z0 = plant(4)
    w = ControlWeights.build(6, w_theta=d)
    lam = np.linalg.eigvalsh(t.T @ w.w_z @ t + w.w_theta)
    sb = stability_bound(t, w)
    assert sb.alpha_max == pytest.approx(2.0 / lam[-1], rel=1e-12)
    assert sb.method == "closed-form"
    opt = theta_opt(t, z0, w)
    p = linear_plant(t, z0)

    def run(alpha, n):
        th, prev = np.zeros(6), None
        err = []
        for _ in range(n):
            nxt = gradient_update(t, p(th), th, prev, weights=w, alpha=alpha)
            prev, th = th, nxt
            err.append(np.linalg.norm(th - opt))
        return np.array(err)

    lo = run(0.9 * sb.alpha_max, 4000)
    hi = run(1.1 * sb.alpha_max, 300)
    assert lo[-1] < 1e-6 * lo[0]
    assert hi[-1] > 1e3 * hi[0]
    # asymptotic growth per step |1 - 1.1 * 2| = 1.2 in the stiffest mode
    assert hi[-1] / hi[-2] == pytest.approx(1.2, rel=1e-3)
    # rho = max |1 - alpha lambda_i| = max(0.8, 1 - 1.8 lambda_min / lambda_max)
    rho = max(0.8, 1 - 1.8 * lam[0] / lam[-1])
    assert spectral_radius(0.9 * sb.alpha_max, t, w) == pytest.approx(rho, rel=1e-12)
    rep = step_size_report(0.9 * sb.alpha_max, t, w)
    assert rep.stable and rep.ratio == pytest.approx(0.9)


def test_optimal_step_and_rate():
    """alpha = 2 / (lambda_min + lambda_max) gives rho = (kappa - 1) / (kappa + 1)."""
    t, z0 = plant(5)
    w = ControlWeights.build(6, w_theta=1e-4)
    lam = np.linalg.eigvalsh(t.T @ w.w_z @ t + w.w_theta)
    sb = stability_bound(t, w)
    k = lam[-1] / lam[0]
    assert sb.alpha_optimal == pytest.approx(2 / (lam[0] + lam[-1]), rel=1e-12)
    assert sb.rho_optimal == pytest.approx((k - 1) / (k + 1), rel=1e-12)
    assert spectral_radius(sb.alpha_optimal, t, w) == pytest.approx(sb.rho_optimal, rel=1e-9)


def test_rate_weight_bound_jury():
    """W_dtheta = b I: stable iff alpha < 2 / (lambda_max + 2 b), by simulation of eq. 12."""
    t, z0 = plant(6)
    b = 0.01
    w = ControlWeights.build(6, w_theta=5e-3, w_dtheta=b)
    lam = np.linalg.eigvalsh(t.T @ w.w_z @ t + w.w_theta)
    sb = stability_bound(t, w)
    assert sb.method == "closed-form-rate"
    assert sb.alpha_max == pytest.approx(2 / (lam[-1] + 2 * b), rel=1e-12)
    opt = theta_opt(t, z0, w)  # eq. 12's fixed point has dtheta = 0
    p = linear_plant(t, z0)
    for frac, converge in ((0.95, True), (1.05, False)):
        alpha = frac * sb.alpha_max
        th, prev = np.zeros(6), None
        e0 = np.linalg.norm(opt)
        for _ in range(3000):
            nxt = gradient_update(t, p(th), th, prev, weights=w, alpha=alpha)
            prev, th = th, nxt
        e = np.linalg.norm(th - opt)
        assert (e < 1e-6 * e0) if converge else (e > 1e3 * e0)
    # a non-scalar rate weight: bisection bound brackets the spectral-radius crossing
    w2 = ControlWeights.build(6, w_theta=1e-4, w_dtheta=np.linspace(0.0, 0.02, 6))
    sb2 = stability_bound(t, w2)
    assert sb2.method == "numerical"
    assert (
        spectral_radius(0.999 * sb2.alpha_max, t, w2)
        < 1
        < spectral_radius(1.001 * sb2.alpha_max, t, w2)
    )


def test_model_error_bound_from_complex_eigenvalues():
    """T_hat != T, W_dtheta = 0: |1 - alpha lambda| < 1 for every eigenvalue of
    T_hat^T W_z T + W_theta, i.e. alpha_max = min 2 Re(lambda) / |lambda|^2."""
    t, z0 = plant(7)
    rng = np.random.default_rng(8)
    t_hat = t * (1 + 0.1 * rng.normal(size=t.shape))
    w = ControlWeights.build(6, w_theta=1e-4)
    sb = stability_bound(t_hat, w, T_plant=t)
    ev = np.linalg.eigvals(t_hat.T @ w.w_z @ t + w.w_theta)
    assert sb.alpha_max == pytest.approx(np.min(2 * ev.real / np.abs(ev) ** 2), rel=1e-10)
    assert spectral_radius(0.99 * sb.alpha_max, t_hat, w, T_plant=t) < 1
    assert spectral_radius(1.01 * sb.alpha_max, t_hat, w, T_plant=t) > 1


def test_projected_gradient_reaches_the_constrained_optimum():
    """Projected eq. 12 below the bound converges to the exact constrained optimum."""
    t, z0 = plant(9)
    w = ControlWeights.build(2, w_theta=1e-5)
    t3 = t[:, 2:4]
    free = open_loop_optimum(t3, z0, w, harmonics=(3,))
    a_max = 0.5 * free.amplitude[0]
    con = open_loop_optimum(t3, z0, w, harmonics=(3,), a_max=a_max)
    alpha = 0.9 * stability_bound(t3, w).alpha_max
    hist = run_closed_loop(
        linear_plant(t3, z0), t3, np.zeros(2), weights=w, rule="gradient", alpha=alpha,
        a_max=a_max, max_steps=5000, convergence=ConvergenceTest(vi_rtol=None, dtheta_tol=1e-14),
    )  # fmt: skip
    assert hist.converged and hist.reason == "dtheta"
    np.testing.assert_allclose(hist.theta[-1], con.theta, atol=1e-10 * a_max)
    assert np.all(np.hypot(hist.theta[:, 0], hist.theta[:, 1]) <= a_max)
    # the deterministic rule with the authority lands on it in one step
    th1 = get_update_rule("deterministic")(t3, z0, np.zeros(2), weights=w, a_max=a_max)
    np.testing.assert_allclose(th1, con.theta, rtol=1e-10)


def test_convergence_test_and_registry():
    ct = ConvergenceTest(vi_rtol=1e-2, dtheta_tol=1e-6)
    assert ct([1.0, 0.5, 0.495], [[0.0], [1.0], [2.0]])  # |dVI| / VI0 = 0.005
    assert ct.reason([1.0, 0.5, 0.3], [[0.0], [1.0], [1.0 + 1e-7]]) == "dtheta"
    assert not ct([1.0, 0.5, 0.3], [[0.0], [1.0], [2.0]])
    assert not ct([1.0], [[0.0]])
    with pytest.raises(InputError):
        ConvergenceTest(vi_rtol=None, dtheta_tol=None)
    with pytest.raises(InputError):
        ConvergenceTest(vi_rtol=-1.0)
    with pytest.raises(InputError, match="unknown update rule"):
        get_update_rule("kalman")
    assert get_update_rule("gradient") is gradient_update


def test_non_converging_chain_raises_with_history():
    t, z0 = plant(10)
    w = ControlWeights.build(6, w_theta=1e-4)
    alpha = 1.5 * stability_bound(t, w).alpha_max
    with pytest.raises(ConvergenceError) as err:
        run_closed_loop(
            linear_plant(t, z0), t, np.zeros(6), weights=w, alpha=alpha, max_steps=20,
            convergence=ConvergenceTest(vi_rtol=1e-12, dtheta_tol=1e-14),
        )  # fmt: skip
    assert len(err.value.history) == 21
    with pytest.raises(InputError):
        gradient_update(t, z0, np.zeros(6), weights=w, alpha=-1.0)


def test_fixed_point_residual_is_the_step_at_the_bound():
    """On z = z0 + T theta the gradient of J/2 is H (theta - theta*), H = T^T W_z T + W_theta
    (seed eqs. 6, 7), so the rule's next step at alpha_max = 2 / lambda_max(H) is
    -alpha_max H (theta - theta*): zero at theta* and |alpha_max H e| at theta* + e."""
    t, z0 = plant(11)
    w = ControlWeights.build(6, w_theta=1e-4)
    opt = theta_opt(t, z0, w)
    h = t.T @ w.w_z @ t + w.w_theta
    a_max = 2.0 / np.linalg.eigvalsh(h).max()
    e = np.radians([0.1, -0.2, 0.05, 0.3, 0.0, -0.1])
    for th, expected in ((opt, 0.0), (opt + e, np.linalg.norm(a_max * h @ e))):
        z = z0 + t @ th
        r = fixed_point_residual("gradient", t, z, th, weights=w)
        assert r == pytest.approx(expected, abs=1e-14)
        # the deterministic rule's step is the distance to theta* (one-step convergence)
        r_det = fixed_point_residual("deterministic", t, z, th, weights=w)
        assert r_det == pytest.approx(np.linalg.norm(th - opt), abs=1e-14)


def test_stationarity_test_does_not_stop_a_small_step_chain():
    """At 0.1 of the bound the control moves little per step while far from theta*: the
    change-between-steps test stops such a chain early, the stationarity test only once the
    step at the bound (|alpha_max H e| >= 2 lambda_min / lambda_max |e|) is below tolerance."""
    t, z0 = plant(12)
    w = ControlWeights.build(6, w_theta=1e-4)
    opt = theta_opt(t, z0, w)
    sb = stability_bound(t, w)
    alpha = 0.1 * sb.alpha_max
    tol = np.radians(0.005)
    common = dict(weights=w, rule="gradient", alpha=alpha, raise_on_failure=False)
    early = run_closed_loop(
        linear_plant(t, z0), t, np.zeros(6), max_steps=2000,
        convergence=ConvergenceTest(vi_rtol=2e-3, dtheta_tol=tol), **common,
    )  # fmt: skip
    late = run_closed_loop(
        linear_plant(t, z0), t, np.zeros(6), max_steps=2000,
        convergence=ConvergenceTest(vi_rtol=2e-3, dtheta_tol=None, stationarity_tol=tol),
        **common,
    )  # fmt: skip
    assert early.converged and late.converged and late.reason == "stationary"
    err_early = np.linalg.norm(early.theta[-1] - opt)
    err_late = np.linalg.norm(late.theta[-1] - opt)
    bound = tol * sb.lambda_max / (2.0 * sb.lambda_min)
    assert err_late <= bound
    assert err_early > 10 * err_late and late.n_steps > early.n_steps


def test_stationarity_test_needs_its_residual_and_excludes_dtheta():
    ct = ConvergenceTest(vi_rtol=1e-2, dtheta_tol=None, stationarity_tol=1e-4)
    assert ct.reason([1.0, 0.5, 0.499], [[0.0], [1.0], [2.0]], 5e-5) == "stationary"
    assert not ct([1.0, 0.5, 0.499], [[0.0], [1.0], [2.0]], 2e-4)  # not at the fixed point
    assert not ct([1.0, 0.5, 0.3], [[0.0], [1.0], [2.0]], 5e-5)  # VI not settled
    with pytest.raises(ValueError):
        ct([1.0, 0.5], [[0.0], [1.0]])
    with pytest.raises(InputError, match="not both"):
        ConvergenceTest(vi_rtol=None, dtheta_tol=1e-6, stationarity_tol=1e-4)
