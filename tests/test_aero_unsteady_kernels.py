"""Indicial recurrence kernels against plain-numpy references.

References (not produced by the kernels): an explicit Python loop for the
march, and for the periodic solution the cyclic linear system
``y_j - E_j y_{j-1} = F_j`` (indices mod N) solved densely with
``numpy.linalg.solve``.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotorcore.kernels.indicial import linear_recurrence, periodic_linear_recurrence


def march_reference(decay, forcing, y_init):
    y = np.empty_like(decay)
    for i in range(decay.shape[0]):
        prev = y_init[i]
        for j in range(decay.shape[1]):
            prev = decay[i, j] * prev + forcing[i, j]
            y[i, j] = prev
    return y


def periodic_reference(decay, forcing):
    n_ch, n = decay.shape
    out = np.empty_like(decay)
    for i in range(n_ch):
        a = np.eye(n)
        for j in range(n):
            a[j, (j - 1) % n] -= decay[i, j]
        out[i] = np.linalg.solve(a, forcing[i])
    return out


@pytest.fixture
def coefficients():
    rng = np.random.default_rng(7)
    decay = rng.uniform(0.0, 1.0, size=(5, 37))
    decay[2] = 0.999  # slow channel
    decay[3, 11] = 0.0  # reset inside the period
    forcing = rng.normal(size=(5, 37))
    return decay, forcing


def test_march_matches_loop(coefficients):
    decay, forcing = coefficients
    y0 = np.array([0.0, 1.0, -2.0, 0.5, 3.0])
    np.testing.assert_allclose(
        linear_recurrence(decay, forcing, y0), march_reference(decay, forcing, y0), rtol=1e-13
    )


def test_periodic_matches_dense_cyclic_solve(coefficients):
    decay, forcing = coefficients
    np.testing.assert_allclose(
        periodic_linear_recurrence(decay, forcing),
        periodic_reference(decay, forcing),
        rtol=1e-10,
        atol=1e-12,
    )


def test_periodic_is_a_fixed_point_of_one_period(coefficients):
    """Marching one more period from the periodic end state reproduces it."""
    decay, forcing = coefficients
    y = periodic_linear_recurrence(decay, forcing)
    np.testing.assert_allclose(linear_recurrence(decay, forcing, y[:, -1]), y, rtol=1e-12)


@pytest.mark.parametrize("constants", ["leishman_beddoes", "jones"])
def test_fused_leishman_beddoes_periodic_matches_array_implementation(constants):
    """The fused periodic kernel against the plain-numpy array implementation.

    Reference: ``LeishmanBeddoes._solve_numpy`` (whole-array numpy, the same
    equations written with shifted arrays and a dense recurrence), on a rotor-like
    history with reversed flow inboard, an onset speed crossing the quasi-steady
    threshold, a wrapped angle jump and pitch-rate forcing.
    """
    from rotorcore.aero.unsteady import LeishmanBeddoes, _prepare

    rng = np.random.default_rng(3)
    n_ch, n_t = 15, 48
    psi = 2 * np.pi * np.arange(n_t) / n_t
    r = np.linspace(0.05, 1.0, n_ch)[:, None]
    u = 230.0 * (r + 0.53 * np.sin(psi))  # negative (reversed) inboard on the retreating side
    alpha = 0.1 + 0.05 * np.sin(psi) + 0.02 * rng.standard_normal((n_ch, n_t))
    alpha[3, 5], alpha[3, 6] = 3.1, -3.1  # a jump across +-pi
    rate = 0.3 * np.cos(psi) + 0.1 * rng.standard_normal((n_ch, n_t))
    inp = _prepare(u, 0.3 + 0.05 * r, np.abs(u) / 340.0, alpha, rate, 2 * np.pi / 48 / 35, 3)
    lb = LeishmanBeddoes(constants)
    ref = lb._solve_numpy(inp, True)
    out = lb._solve_periodic_kernel(inp)
    assert np.any(u < lb.u_min) and np.any(u > 2 * lb.u_min)
    for key in ("alpha_e", "cn_nc", "cm_nc", "cm_q", "weight"):
        a, b = getattr(out, key), getattr(ref, key)
        assert np.allclose(a, b, rtol=1e-12, atol=1e-14 * np.max(np.abs(b))), key


def test_fused_periodic_kernel_with_shared_channel_inputs():
    """Channels that share speeds and Mach numbers (the impulse columns of the response
    linearization) against the array implementation ``LeishmanBeddoes._solve_numpy``: the
    kernel keeps the step factors of the previous channel where its inputs repeat, and
    recomputes them at the samples where they differ."""
    from rotorcore.aero.unsteady import LeishmanBeddoes, _prepare

    rng = np.random.default_rng(5)
    n_r, n_t = 4, 24
    psi = 2 * np.pi * np.arange(n_t) / n_t
    r = np.linspace(0.1, 1.0, n_r)[:, None, None]
    u = np.broadcast_to(230.0 * (r + 0.5 * np.sin(psi)), (n_r, n_t, n_t)).copy()
    alpha = 0.1 + 0.05 * np.sin(psi) + 0.01 * rng.standard_normal((n_r, 1, n_t))
    alpha = alpha + 1e-6 * np.eye(n_t)[None]  # an impulse in alpha: u, Mach shared
    u[2] += 1e-3 * np.eye(n_t)  # an impulse in the speed at one sample per channel
    rate = np.broadcast_to(0.3 * np.cos(psi), (n_r, n_t, n_t))
    inp = _prepare(u, 0.3 + 0.05 * r[..., 0], np.abs(u) / 340.0, alpha, rate,
                   2 * np.pi / n_t / 35, 3)  # fmt: skip
    lb = LeishmanBeddoes()
    ref = lb._solve_numpy(inp, True)
    out = lb._solve_periodic_kernel(inp)
    for key in ("alpha_e", "cn_nc", "cm_nc", "cm_q", "weight"):
        a, b = getattr(out, key), getattr(ref, key)
        assert np.allclose(a, b, rtol=1e-12, atol=1e-14 * np.max(np.abs(b))), key
