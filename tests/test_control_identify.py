"""Least-squares identification of z = z0 + T theta (seed eq. 4) and the Fig.-11 checks.

Synthetic plants with known T and z0; the sweep is the seed paper's 144-case
grid (n = 2, 3, 4; A = 0.5 .. 2.0 deg by 0.5; Phi = 0 .. 330 deg by 30).
"""

import math

import numpy as np
import pytest

from rotorcore.control import (
    complex_gain_decomposition,
    identify_t_matrix,
    load_amplitudes,
    sweep_cases,
)
from rotorcore.errors import InputError


def complex_gain_t(rng, g_scale=0.1, h=None, zero_channels=(1, 3, 5)):
    """T (12, 6) whose (c, s) block per load and harmonic is Z = g U + h conj(U).

    Block [[a, b], [c, d]] with a = gr + hr, b = -gi + hi, c = gi + hi, d = gr - hr.
    """
    t = np.zeros((12, 6))
    for k in range(3):
        for j in range(6):
            if j in zero_channels:
                continue
            g = g_scale * complex(*rng.normal(size=2))
            hh = 0.0 if h is None else h[k][j]
            t[j, 2 * k] = g.real + hh.real
            t[j, 2 * k + 1] = -g.imag + hh.imag
            t[j + 6, 2 * k] = g.imag + hh.imag
            t[j + 6, 2 * k + 1] = g.real - hh.real
    return t


def test_sweep_grid_is_the_seed_144_cases():
    cases, thetas = sweep_cases()
    assert len(cases) == 144 and thetas.shape == (144, 6)
    amps = sorted({round(math.degrees(c.amplitude), 9) for c in cases})
    phases = sorted({round(math.degrees(c.phase), 9) for c in cases})
    assert amps == [0.5, 1.0, 1.5, 2.0]
    assert phases == [30.0 * i for i in range(12)]
    assert cases[0].label == "2P_a0.5_p0"
    # each case excites exactly one harmonic with A cos Phi, A sin Phi
    c = cases[50]
    j = 2 * (c.harmonic - 2)
    np.testing.assert_allclose(
        thetas[50, j : j + 2], c.amplitude * np.array([math.cos(c.phase), math.sin(c.phase)])
    )
    assert np.count_nonzero(np.delete(thetas[50], [j, j + 1])) == 0


def test_identification_recovers_known_T_and_z0_exactly():
    """Noise-free linear plant over the 144-case grid: T and z0 come back to round-off."""
    rng = np.random.default_rng(11)
    t_true = rng.normal(scale=0.1, size=(12, 6))
    z0 = rng.normal(scale=0.01, size=12)
    _, thetas = sweep_cases()
    zs = z0 + thetas @ t_true.T
    ident = identify_t_matrix(thetas, zs, z_baseline=z0)
    np.testing.assert_allclose(ident.T, t_true, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ident.z0, z0, rtol=0, atol=1e-15)
    assert ident.rank == 7 and ident.case_used.all() and ident.includes_baseline
    assert ident.residual.shape == (145, 12)
    assert np.max(ident.residual_norm) < 1e-15
    assert np.isnan(ident.relative_residual[0])  # baseline: theta = 0
    assert np.nanmax(ident.relative_residual) < 1e-11
    assert ident.fit_relative_residual < 1e-12
    # without the baseline the intercept still comes back
    ident2 = identify_t_matrix(thetas, zs)
    np.testing.assert_allclose(ident2.z0, z0, atol=1e-14)
    np.testing.assert_allclose(ident2.predict(thetas[7]), zs[7], atol=1e-15)
    arrays = ident.as_arrays()
    assert arrays["T"] is ident.T and arrays["diagnostics/3/r2"].shape == (12, 6)
    # linear plant: proportional responses, R^2 = 1 and no ratio spread, 12 phases x 4 amps
    for n in (2, 3, 4):
        d = ident.diagnostics[n]
        assert d.n_cases == 48 and d.phases.size == 12
        assert d.min_r2 == pytest.approx(1.0, abs=1e-10)
        assert d.max_slope_spread < 1e-10


def test_identification_with_a_subset_of_harmonics():
    """use=(3,) keeps the 48 3P cases (plus the baseline) and returns the 3P columns of T."""
    rng = np.random.default_rng(2)
    t_true = rng.normal(scale=0.1, size=(12, 6))
    z0 = rng.normal(scale=0.01, size=12)
    _, thetas = sweep_cases()
    zs = z0 + thetas @ t_true.T
    ident = identify_t_matrix(thetas, zs, z_baseline=z0, use=(3,))
    assert ident.harmonics == (3,)
    assert ident.T.shape == (12, 2)
    assert ident.case_used.sum() == 48
    np.testing.assert_allclose(ident.T, t_true[:, 2:4], atol=1e-12)
    np.testing.assert_allclose(ident.z0, z0, atol=1e-15)
    assert set(ident.diagnostics) == {3}
    ident24 = identify_t_matrix(thetas, zs, use=(2, 4))
    np.testing.assert_allclose(ident24.T, t_true[:, [0, 1, 4, 5]], atol=1e-12)


def test_orthogonality_of_a_complex_gain_plant_and_of_a_known_anti_gain():
    """Complex gain (T_s = R(90 deg) T_c): deviation 0.  Adding h = 0.02 to the 3P Fz
    block of gain g gives deviation |h| / |g| and a response amplitude that varies
    with the input phase between (|g| - |h|) A and (|g| + |h|) A, read here directly
    from the sweep responses.  F_y, M_x, M_z rows are zero (cancelled): NaN.
    """
    rng = np.random.default_rng(5)
    h = [[0.0] * 6 for _ in range(3)]
    h[1][2] = 0.02 + 0.0j  # harmonic 3 (index 1), channel Fz (2)
    t_true = complex_gain_t(rng, h=h)
    z0 = rng.normal(scale=0.01, size=12)
    cases, thetas = sweep_cases()
    zs = z0 + thetas @ t_true.T
    ident = identify_t_matrix(thetas, zs, z_baseline=z0)
    g_fz = complex(t_true[2, 2] + t_true[8, 3], t_true[8, 2] - t_true[2, 3]) / 2
    for n in (2, 4):
        dev = ident.diagnostics[n].orthogonality_deviation
        assert np.nanmax(dev) < 1e-10
    d3 = ident.diagnostics[3]
    assert d3.orthogonality_deviation[2] == pytest.approx(0.02 / abs(g_fz), rel=1e-9)
    assert d3.gain[2] == pytest.approx(g_fz, rel=1e-10)
    assert d3.anti_gain[2] == pytest.approx(0.02, rel=1e-9)
    assert np.all(np.isnan(d3.orthogonality_deviation[[1, 3, 5]]))
    # phase ripple of |Fz| at A = 2 deg over the 12 phases, straight from the data
    sel = [
        i
        for i, c in enumerate(cases)
        if c.harmonic == 3 and abs(math.degrees(c.amplitude) - 2) < 1e-9
    ]
    a_fz = load_amplitudes(zs[sel] - z0)[:, 2] / math.radians(2.0)
    assert a_fz.max() <= abs(g_fz) + 0.02 + 1e-12
    assert a_fz.min() >= abs(g_fz) - 0.02 - 1e-12
    # ... and the extremes are reached (to the 30-deg phase grid)
    assert a_fz.max() - a_fz.min() > 0.9 * 2 * 0.02 * math.cos(math.radians(30.0))


def test_complex_gain_decomposition_hand_value():
    """T_c = (1, 0), T_s = (0, 0.5): g = (1 + 0.5)/2 = 0.75, h = (1 - 0.5)/2 = 0.25;
    |T_s - R(90) T_c| = |(0, 0.5) - (0, 1)| = 0.5 = 2 |h|."""
    g, hh = complex_gain_decomposition([[1.0, 0.0], [0.0, 0.5]])
    assert g == pytest.approx(0.75) and hh == pytest.approx(0.25)
    # a pure rotation by +30 deg is a complex gain e^{i 30 deg}
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    g, hh = complex_gain_decomposition([[c, -s], [s, c]])
    assert g == pytest.approx(complex(c, s)) and abs(hh) < 1e-16


def test_amplitude_proportionality_detects_an_amplitude_nonlinearity():
    """Plant z = z0 + T theta (1 + kappa A): every load's |z - z0| / A = |g| (1 + kappa A),
    so the ratio spread over A = 0.5 .. 2 deg is kappa (A_max - A_min) / (1 + kappa mean(A)),
    the same for every phase and channel; the global linear fit then has a residual.
    """
    rng = np.random.default_rng(8)
    t_true = rng.normal(scale=0.1, size=(12, 6))
    z0 = rng.normal(scale=0.01, size=12)
    cases, thetas = sweep_cases()
    kappa = 5.0  # 1/rad
    amp = np.array([c.amplitude for c in cases])
    zs = z0 + (thetas @ t_true.T) * (1.0 + kappa * amp)[:, None]
    ident = identify_t_matrix(thetas, zs, z_baseline=z0)
    a = np.radians([0.5, 1.0, 1.5, 2.0])
    spread = kappa * (a[-1] - a[0]) / (1 + kappa * a.mean())
    # R^2 of the through-origin fit of r = A + kappa A^2 (hand formula, |g| cancels)
    r = a + kappa * a**2
    s = (a @ r) / (a @ a)
    r2 = 1 - np.sum((r - s * a) ** 2) / np.sum((r - r.mean()) ** 2)
    for n in (2, 3, 4):
        d = ident.diagnostics[n]
        np.testing.assert_allclose(d.slope_spread, spread, rtol=1e-9)
        np.testing.assert_allclose(d.r2, r2, rtol=1e-9)
    assert r2 < 1.0
    assert ident.fit_relative_residual > 1e-3
    assert np.nanmin(ident.relative_residual) > 1e-3


def test_residual_breakdown_of_a_known_quadratic_term():
    """Linear plant plus quadratic 3P terms: the residual per harmonic, channel and amplitude.

    z = z0 + T theta + kappa_1 (theta_3c^2 - theta_3s^2) e_Fzc + kappa_2 (theta_3c^2 +
    theta_3s^2) e_Mys, i.e. kappa_1 A^2 cos 2 Phi and kappa_2 A^2 for the 3P cases.  On the
    seed's grid (12 equally spaced phases) cos 2 Phi and the constant are orthogonal to
    cos Phi and sin Phi, and the columns theta are orthogonal to the intercept, so the least
    squares returns T exactly, z0 + kappa_2 mean_k(A_k^2) (mean over all 145 rows) as the
    intercept, and the residual is r_k = kappa_1 A^2 cos 2 Phi e_Fzc + kappa_2 (A_k^2 -
    mean A^2) e_Mys (closed form; normal equations of the regression).  The 2P and 4P rows
    then carry only the -kappa_2 mean(A^2) of the intercept, and the 3P residual at amplitude
    A grows as A^2 (growth exponent 2 when kappa_2 = 0).
    """
    rng = np.random.default_rng(21)
    t_true = rng.normal(scale=0.1, size=(12, 6))
    z0 = rng.normal(scale=0.01, size=12)
    cases, thetas = sweep_cases()
    k1, k2 = 3.0, 1.5  # 1/rad^2
    jc, js = 2, 10  # Fzc and Mys
    th3c, th3s = thetas[:, 2], thetas[:, 3]

    def plant(kappa2):
        z = z0 + thetas @ t_true.T
        z[:, jc] += k1 * (th3c**2 - th3s**2)
        z[:, js] += kappa2 * (th3c**2 + th3s**2)
        return z

    # closed-form residual and increment over the rows (baseline first)
    a2 = np.concatenate([[0.0], th3c**2 + th3s**2])
    cos2 = np.concatenate([[0.0], th3c**2 - th3s**2])
    x_theta = np.vstack([np.zeros(6), thetas])
    r = np.zeros((145, 12))
    r[:, jc] = k1 * cos2
    r[:, js] = k2 * (a2 - a2.mean())
    dy = x_theta @ t_true.T + r  # Y - fitted z0
    ident = identify_t_matrix(thetas, plant(k2), z_baseline=z0)
    np.testing.assert_allclose(ident.T, t_true, atol=1e-12)
    np.testing.assert_allclose(ident.residual, r, atol=1e-14)
    rb = ident.residuals
    h = np.array([c.harmonic for c in cases])
    amp = np.array([c.amplitude for c in cases])
    assert rb.harmonics == (2, 3, 4)
    np.testing.assert_array_equal(rb.row_harmonic, np.concatenate([[0], h]))
    fro = np.linalg.norm
    for i, n in enumerate((2, 3, 4)):
        sel = np.concatenate([[False], h == n])
        assert rb.harmonic[i] == pytest.approx(fro(r[sel]) / fro(dy[sel]), rel=1e-10)
        for j in range(12):
            assert rb.harmonic_channel[i, j] == pytest.approx(
                fro(r[sel, j]) / fro(dy[sel, j]), rel=1e-9, abs=1e-12
            )
        # load Fz: its cos and sin components together
        assert rb.harmonic_load[i, 2] == pytest.approx(
            fro(r[sel][:, [2, 8]]) / fro(dy[sel][:, [2, 8]]), rel=1e-10
        )
    for j in range(12):
        assert rb.channel[j] == pytest.approx(fro(r[:, j]) / fro(dy[:, j]), rel=1e-9, abs=1e-12)
    assert np.all(rb.channel[[j for j in range(12) if j not in (jc, js)]] < 1e-12)
    np.testing.assert_allclose(np.degrees(rb.amplitudes), [0.5, 1.0, 1.5, 2.0], rtol=1e-12)
    for k, a in enumerate(rb.amplitudes):
        sel = np.concatenate([[False], (h == 3) & np.isclose(amp, a)])
        assert rb.amplitude[1, k] == pytest.approx(fro(r[sel]) / fro(dy[sel]), rel=1e-10)
        rms = np.sqrt(np.mean(np.sum(r[sel] ** 2, axis=1)))
        assert rb.amplitude_rms[1, k] == pytest.approx(rms, rel=1e-10)

    # kappa_2 = 0: the 3P residual is k1 A^2 cos 2 Phi alone, sum_Phi cos^2 2 Phi = 6 over the
    # 12 phases, so its RMS over the 12 cases at amplitude A is k1 A^2 / sqrt(2), exponent 2;
    # the 2P and 4P fits are exact
    ident0 = identify_t_matrix(thetas, plant(0.0), z_baseline=z0)
    rb0 = ident0.residuals
    np.testing.assert_allclose(
        rb0.amplitude_rms[1], k1 * rb0.amplitudes**2 / np.sqrt(2), rtol=1e-10
    )
    assert rb0.growth_exponent[1] == pytest.approx(2.0, abs=1e-9)
    assert np.all(rb0.harmonic[[0, 2]] < 1e-12)
    # the relative residual of the 3P cases grows in proportion to A (a quadratic term)
    ratio = rb0.amplitude[1] / rb0.amplitudes
    np.testing.assert_allclose(ratio / ratio[0], 1.0, rtol=0.05)
    # an input-independent error (a fixed offset of every IBC case): exponent 0
    off = z0 + thetas @ t_true.T
    off[:, 4] += 1e-4 * np.where(np.arange(144) % 2, 1.0, -1.0)
    rbo = identify_t_matrix(thetas, off, z_baseline=z0).residuals
    assert np.all(np.abs(rbo.growth_exponent) < 0.05)
    # the archive and the table carry the breakdown
    arrays = ident.as_arrays()
    assert arrays["residual_breakdown/harmonic_channel"].shape == (3, 12)
    assert arrays["residual_breakdown/amplitude_load"].shape == (3, 4, 6)
    rows = ident.summary_rows()
    fz3 = next(row for row in rows if row["harmonic"] == 3 and row["load"] == "Fz")
    assert fz3["fit_residual_cos"] == pytest.approx(rb.harmonic_channel[1, 2])
    assert fz3["fit_residual_a2deg"] == pytest.approx(rb.amplitude_load[1, 3, 2])
    assert list(rows[0])[:7] == [
        "harmonic", "load", "gain_abs_per_rad", "gain_phase_deg",
        "orthogonality_deviation", "min_r2", "max_slope_spread",
    ]  # fmt: skip


def test_phase_harmonics_of_known_even_and_third_order_terms():
    """Residual per sweep ring split by phase harmonic: closed form for known terms.

    Plant z = z0 + T theta + q0 A_3^2 e_Fzc + q2 A_3^2 cos 2 Phi e_Mys + c3 A_3^3 cos 3 Phi
    e_Fxs (3P cases only; A_3^2 = theta_3c^2 + theta_3s^2, A_3^2 cos 2 Phi = theta_3c^2 -
    theta_3s^2, A_3^3 cos 3 Phi = theta_3c^3 - 3 theta_3c theta_3s^2).  On 12 equally
    spaced phases cos 2 Phi, cos 3 Phi and the constant are orthogonal to cos Phi and
    sin Phi, so T comes back exactly and the intercept is z0 + q0 mean(A_3^2) over the 145
    rows (normal equations).  Over a ring the RMS of A^p cos(p Phi) is A^p / sqrt(2), so the
    3P ring residual has |k| = 0: |q0| |A^2 - mean|, |k| = 2: |q2| A^2 / sqrt(2), |k| = 3:
    |c3| A^3 / sqrt(2), nothing at |k| = 1 or |k| >= 4; the 2P and 4P rings carry only the
    intercept's offset -q0 mean(A_3^2) at |k| = 0, the same at every amplitude (so their
    relative residual is largest at the smallest amplitude with no scatter at all).
    """
    from rotorcore.control import phase_harmonic_breakdown

    rng = np.random.default_rng(5)
    t_true = rng.normal(scale=0.1, size=(12, 6))
    z0 = rng.normal(scale=0.01, size=12)
    cases, thetas = sweep_cases()
    q0, q2, c3 = 2.0, -1.5, 40.0  # 1/rad^2, 1/rad^2, 1/rad^3
    c, s = thetas[:, 2], thetas[:, 3]
    zs = z0 + thetas @ t_true.T
    zs[:, 2] += q0 * (c**2 + s**2)
    zs[:, 10] += q2 * (c**2 - s**2)
    zs[:, 6] += c3 * (c**3 - 3 * c * s**2)
    ident = identify_t_matrix(thetas, zs, z_baseline=z0)
    np.testing.assert_allclose(ident.T, t_true, atol=1e-12)
    mean_a2 = np.sum(c**2 + s**2) / 145
    np.testing.assert_allclose(ident.z0[2], z0[2] + q0 * mean_a2, rtol=1e-12)
    x_theta = np.vstack([np.zeros(6), thetas])
    ph = phase_harmonic_breakdown(ident.residual, x_theta, (2, 3, 4))
    a = np.radians([0.5, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(ph.amplitudes, a, rtol=1e-12)
    np.testing.assert_array_equal(ph.n_phases, 12)
    np.testing.assert_allclose(ph.offset, -q0 * mean_a2 * np.eye(12)[2], atol=1e-15)
    o3 = ph.order[1]
    np.testing.assert_allclose(o3[:, 0], np.abs(q0) * np.abs(a**2 - mean_a2), rtol=1e-9)
    np.testing.assert_allclose(o3[:, 2], np.abs(q2) * a**2 / np.sqrt(2), rtol=1e-9)
    np.testing.assert_allclose(o3[:, 3], np.abs(c3) * a**3 / np.sqrt(2), rtol=1e-9)
    assert np.all(o3[:, [1, 4]] < 1e-14)
    np.testing.assert_allclose(np.sum(ph.order**2, axis=2), ph.rms**2, rtol=1e-10)
    for i in (0, 2):  # 2P, 4P: the offset alone, at every amplitude
        np.testing.assert_allclose(ph.order[i, :, 0], q0 * mean_a2, rtol=1e-9)
        assert np.all(ph.order[i, :, 1:] < 1e-14)
        rel = ident.residuals.amplitude[i]
        assert np.all(np.diff(rel) < 0)  # largest at 0.5 deg, no scatter in the plant
    assert np.all(ph.white_bound < 1e-13)


def test_phase_harmonics_estimate_a_white_scatter():
    """A linear plant plus a case-to-case scatter independent between cases (RMS sigma):
    the fit removes nothing from the |k| >= 4 bins, each of which holds sigma^2 / 12 in
    expectation (Parseval), so white_bound estimates sigma; over the 12 rings (60 degrees of
    freedom each) its RMS is within a few per cent of sigma."""
    from rotorcore.control import phase_harmonic_breakdown

    rng = np.random.default_rng(9)
    t_true = rng.normal(scale=0.1, size=(12, 6))
    z0 = rng.normal(scale=0.01, size=12)
    _, thetas = sweep_cases()
    sigma = 3e-3
    zs = z0 + thetas @ t_true.T + rng.normal(scale=sigma / np.sqrt(12), size=(144, 12))
    ident = identify_t_matrix(thetas, zs, z_baseline=z0)
    ph = phase_harmonic_breakdown(ident.residual, np.vstack([np.zeros(6), thetas]), (2, 3, 4))
    est = float(np.sqrt(np.mean(ph.white_bound**2)))
    assert est == pytest.approx(sigma, rel=0.08)
    # and an amplitude-independent scatter leaves the relative residual falling with A
    assert np.all(np.diff(ident.residuals.amplitude, axis=1) < 0)


def test_identification_errors():
    _, thetas = sweep_cases(harmonics=(2, 3, 4))
    zs = np.zeros((144, 12))
    only3 = np.abs(thetas[:, [0, 1, 4, 5]]).sum(axis=1) == 0
    with pytest.raises(InputError, match="not excited"):
        identify_t_matrix(thetas[only3], zs[only3], use=(2, 3))
    with pytest.raises(InputError):
        identify_t_matrix(thetas[:, :4], zs)
    with pytest.raises(InputError):
        identify_t_matrix(thetas, zs[:10])
    with pytest.raises(InputError):
        identify_t_matrix(thetas[:3], zs[:3])
    bad = zs.copy()
    bad[0, 0] = np.nan
    with pytest.raises(InputError):
        identify_t_matrix(thetas, bad)
