"""Vortex-particle and vortex-lattice kernels against plain-numpy references.

References: the regularised Biot-Savart law of the Winckelmans-Leonard
high-order algebraic core (Winckelmans & Leonard, J. Comput. Phys. 109, 1993)
and the Biot-Savart law of a straight segment (Katz & Plotkin, Low-Speed
Aerodynamics, 2001, eq. 10.115), written out here pair by pair.
"""

import numpy as np
import pytest

from rotorcore.kernels.vortex_lattice import ring_influence, segment_velocity
from rotorcore.kernels.vortex_particles import particle_interaction, particle_velocity

RNG = np.random.default_rng(12)


def _particles(n):
    x = RNG.normal(size=(n, 3))
    a = RNG.normal(size=(n, 3))
    s = 0.2 + 0.3 * RNG.random(n)
    return x, a, s


def _g(s, sig2):
    return (s + 2.5 * sig2) / (s + sig2) ** 2.5


def test_particle_velocity_matches_numpy():
    x, a, s = _particles(40)
    t = RNG.normal(size=(25, 3))
    ref = np.zeros((25, 3))
    for i in range(25):
        for q in range(40):
            r = t[i] - x[q]
            ref[i] += _g(r @ r, s[q] ** 2) * np.cross(a[q], r) / (4 * np.pi)
    np.testing.assert_allclose(particle_velocity(t, x, a, s), ref, rtol=1e-11, atol=1e-13)


def test_particle_far_field_is_biot_savart():
    # far from the core the regularised law tends to the singular one: u = alpha x r / (4 pi r^3)
    x = np.zeros((1, 3))
    a = np.array([[0.0, 0.0, 1.0]])
    t = np.array([[100.0, 0.0, 0.0]])
    u = particle_velocity(t, x, a, np.array([0.1]))
    assert u[0, 1] == pytest.approx(1.0 / (4 * np.pi * 100.0**2), rel=1e-5)


def test_particle_interaction_matches_numpy_and_finite_differences():
    x, a, s = _particles(30)
    u, st, om = particle_interaction(x, a, s)
    uref = np.zeros((30, 3))
    sref = np.zeros((30, 3))
    tref = np.zeros((30, 3))
    oref = np.zeros((30, 3))
    for p in range(30):
        for q in range(30):
            sig2 = 0.5 * (s[p] ** 2 + s[q] ** 2)
            r = x[p] - x[q]
            rr = r @ r
            g = _g(rr, sig2)
            uref[p] += g * np.cross(a[q], r) / (4 * np.pi)
            # velocity gradient by central differences of the pair law
            h = 1e-6
            grad = np.zeros((3, 3))
            for j in range(3):
                e = np.zeros(3)
                e[j] = h
                up = _g((r + e) @ (r + e), sig2) * np.cross(a[q], r + e)
                um = _g((r - e) @ (r - e), sig2) * np.cross(a[q], r - e)
                grad[:, j] = (up - um) / (2 * h) / (4 * np.pi)
            sref[p] += grad @ a[p]
            tref[p] += grad.T @ a[p]
            oref[p] += a[q] * 15 / (8 * np.pi) * sig2**2 / (rr + sig2) ** 3.5
    np.testing.assert_allclose(u, uref, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(st, sref, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(om, oref, rtol=1e-11, atol=1e-13)
    # the transposed scheme (grad u)^T alpha_p (Winckelmans & Leonard 1993)
    _, st_t, _ = particle_interaction(x, a, s, transposed=True)
    np.testing.assert_allclose(st_t, tref, rtol=1e-6, atol=1e-8)


def test_transposed_stretching_conserves_total_vorticity():
    """Winckelmans & Leonard (1993): the pair terms of the transposed scheme are antisymmetric,
    so sum_p (grad u)^T alpha_p = 0 exactly (d/dt of the total vorticity, zero for a field of
    closed vortex lines); the classical scheme's sum is not zero for a discrete field."""
    x, a, s = _particles(50)
    _, st_c, _ = particle_interaction(x, a, s)
    _, st_t, _ = particle_interaction(x, a, s, transposed=True)
    scale = np.abs(st_t).sum()
    assert np.max(np.abs(st_t.sum(axis=0))) < 1e-13 * scale
    assert np.max(np.abs(st_c.sum(axis=0))) > 1e-3 * scale


def test_particle_vorticity_integrates_to_alpha():
    # the smoothing function integrates to one over space: int 4 pi r^2 zeta dr = 1
    sig = 0.5
    r = np.linspace(0.0, 400.0, 400001)
    zeta = 15 / (8 * np.pi) * sig**4 / (r**2 + sig**2) ** 3.5
    assert np.trapezoid(4 * np.pi * r**2 * zeta, r) == pytest.approx(1.0, rel=1e-6)


def _segment_ref(p, a, b, gam, delta):
    r1 = p - a
    r2 = p - b
    n1 = np.linalg.norm(r1)
    n2 = np.linalg.norm(r2)
    c = np.cross(r1, r2)
    den = n1 * n2 * (n1 * n2 + r1 @ r2) + delta**2 * np.sum((b - a) ** 2)
    return gam / (4 * np.pi) * (n1 + n2) * c / den


def test_segment_velocity_matches_numpy_and_classical_law():
    a = RNG.normal(size=(20, 3))
    b = a + RNG.normal(size=(20, 3))
    g = RNG.normal(size=20)
    d = 0.05 + 0.1 * RNG.random(20)
    t = RNG.normal(size=(15, 3)) * 3
    ref = np.array(
        [sum(_segment_ref(t[i], a[j], b[j], g[j], d[j]) for j in range(20)) for i in range(15)]
    )
    np.testing.assert_allclose(segment_velocity(t, a, b, g, d), ref, rtol=1e-11, atol=1e-13)
    # without cut-off: the classical law Gamma/(4 pi h) (cos b1 - cos b2) of a segment
    A = np.array([[0.0, -1.0, 0.0]])
    B = np.array([[0.0, 1.0, 0.0]])
    P = np.array([[0.5, 0.0, 0.0]])
    v = segment_velocity(P, A, B, 1.0, 0.0)
    h = 0.5
    cosb = 1.0 / np.sqrt(1 + h**2)
    assert np.linalg.norm(v) == pytest.approx(2 * cosb / (4 * np.pi * h), rel=1e-12)


def test_ring_influence_is_sum_of_its_segments():
    c = RNG.normal(size=(6, 4, 3))
    pts = RNG.normal(size=(9, 3)) * 2
    nrm = RNG.normal(size=(9, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    d = np.full(6, 0.02)
    A = ring_influence(pts, nrm, c, d)
    ref = np.zeros((9, 6))
    for k in range(6):
        for e in range(4):
            f = (e + 1) % 4
            v = np.array([_segment_ref(p, c[k, e], c[k, f], 1.0, 0.02) for p in pts])
            ref[:, k] += np.sum(v * nrm, axis=1)
    np.testing.assert_allclose(A, ref, rtol=1e-11, atol=1e-13)


def test_parallel_and_serial_kernels_agree():
    # the wrappers pick the single-threaded kernels for small problems; both forms are the
    # same numpy-checked law
    from rotorcore.kernels import vortex_lattice as vl
    from rotorcore.kernels import vortex_particles as vp

    x, a, s = _particles(50)
    t = RNG.normal(size=(30, 3))
    cols = [np.ascontiguousarray(v[:, k]) for v in (x, a) for k in range(3)]
    tc = [np.ascontiguousarray(t[:, k]) for k in range(3)]
    ts = 0.1 * RNG.random(30)
    np.testing.assert_allclose(
        vp.particle_velocity_kernel(*tc, *cols, s, ts),
        vp.particle_velocity_kernel_serial(*tc, *cols, s, ts),
        rtol=1e-13,
        atol=1e-15,
    )
    np.testing.assert_allclose(
        vp.particle_interaction_kernel(*cols, s),
        vp.particle_interaction_kernel_serial(*cols, s),
        rtol=1e-13,
        atol=1e-15,
    )
    b = x + RNG.normal(size=x.shape)
    seg = [np.ascontiguousarray(v[:, k]) for v in (x, b) for k in range(3)]
    g = RNG.normal(size=50)
    d = np.full(50, 0.05)
    np.testing.assert_allclose(
        vl.segment_velocity_kernel(*tc, *seg, g, d, ts),
        vl.segment_velocity_kernel_serial(*tc, *seg, g, d, ts),
        rtol=1e-13,
        atol=1e-15,
    )
    corners = RNG.normal(size=(7, 4, 3))
    dd = np.full((7, 4), 0.02)
    nrm = RNG.normal(size=(30, 3))
    nc = [np.ascontiguousarray(nrm[:, k]) for k in range(3)]
    np.testing.assert_allclose(
        vl.ring_influence_kernel(*tc, *nc, corners, dd),
        vl.ring_influence_kernel_serial(*tc, *nc, corners, dd),
        rtol=1e-13,
        atol=1e-15,
    )


def test_target_cores_add_in_quadrature():
    # a target core tau: particle law with sigma^2 + tau^2; segment law with delta^2 + tau^2
    x, a, s = _particles(20)
    t = RNG.normal(size=(10, 3))
    tau = 0.3
    np.testing.assert_allclose(
        particle_velocity(t, x, a, s, tau),
        particle_velocity(t, x, a, np.sqrt(s**2 + tau**2)),
        rtol=1e-12,
    )
    A = RNG.normal(size=(5, 3))
    B = A + RNG.normal(size=(5, 3))
    g = RNG.normal(size=5)
    np.testing.assert_allclose(
        segment_velocity(t, A, B, g, 0.1, tau),
        segment_velocity(t, A, B, g, np.sqrt(0.1**2 + tau**2)),
        rtol=1e-12,
    )
