"""The compiled separated-flow pass against its array form (rotorcore.kernels.dynamic_stall).

``DynamicStall._separated`` (one numba pass: section data and time constants at
each sample's Mach number, the large-angle fade, the march of the states, the
load increments) and ``DynamicStall._separated_numpy`` (the same equations as
numpy array code, Leishman & Beddoes 1989) must give the same outputs to
round-off, on a rotor-like case that stalls, reverses and crosses the Mach grid
of the section data, periodic and marched, with several sections.  The physics
of the model is checked against measured loops in tests/test_aero_dynamic_stall.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorcore.aero.dynamic_stall import (
    LB89_NACA0012,
    DynamicStall,
    StallConstants,
    separation_data,
)
from rotorcore.aero.stall_validation import lb89_naca0012_table
from rotorcore.airfoil import read_c81
from rotorcore.kernels.dynamic_stall import _interp_grid

FIELDS = ("dcn", "dcc", "dcm", "dcl", "dcd", "f_sep", "f_static", "f_prime", "cn_prime", "cn1",
          "cn_vortex", "tau_v", "x_vortex", "weight")  # fmt: skip


def _rotor_case(n_r=6, n_psi=48, mu=0.45):
    """Stations (n_r) over a revolution: U_T = Omega r + mu Omega R sin psi, stall aft."""
    psi = np.arange(n_psi) * 2 * math.pi / n_psi
    r = np.linspace(0.25, 0.97, n_r)[:, None]
    om, rad, a_sound = 36.0, 5.5, 340.0
    ut = om * rad * (r + mu * np.sin(psi))
    up = om * rad * (0.03 + 0.02 * np.cos(psi)) + 0.0 * r
    theta = np.radians(9.0 - 7.5 * np.sin(psi) + 2.0 * np.cos(psi)) + 0.0 * r
    thd = om * np.gradient(theta, psi, axis=-1)
    a34 = theta - np.arctan2(up - 0.5 * 0.4 * thd, ut)
    alpha = theta - np.arctan2(up, ut)
    u2 = ut**2 + up**2
    return dict(
        u=ut, chord=np.full((n_r, 1), 0.4), mach=np.sqrt(u2) / a_sound, alpha_34=a34,
        pitch_rate=thd, dt=2 * math.pi / (n_psi * om), alpha=alpha,
    )  # fmt: skip


@pytest.fixture(scope="module")
def rotor_sep():
    t = read_c81("config/airfoils/naca0012.c81")
    return separation_data(lambda a, m: t.coefficients(a, m), 1)


def _compare(model, kw, sep, periodic, sections=None):
    att = (model.attached.periodic if periodic else model.attached.march)(
        **{k: kw[k] for k in ("u", "chord", "mach", "alpha_34", "pitch_rate", "dt")}
    )
    args = (att, kw["u"], kw["chord"], kw["mach"], kw["alpha_34"], kw["dt"], sep, kw["alpha"],
            periodic, sections)  # fmt: skip
    got = model._separated(*args)
    ref = model._separated_numpy(*args)
    assert got.periods == ref.periods
    for key in FIELDS:
        g, r = getattr(got, key), getattr(ref, key)
        assert g.shape == r.shape, key
        np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-13, err_msg=key)
    return got


@pytest.mark.parametrize("periodic", [True, False])
def test_rotor_case_matches_array_form(rotor_sep, periodic):
    kw = _rotor_case()
    got = _compare(DynamicStall(), kw, rotor_sep, periodic)
    # the case exercises the model: leading-edge separation, reversed flow, faded samples
    assert np.any(got.tau_v > 0.0)
    assert np.any(got.weight == 0.0)
    assert np.any((got.weight > 0.0) & (got.weight < 1.0))


def test_several_sections_and_a_three_axis_history():
    """Per-channel sections (the shape of the response linearization, (n_r, k, n_psi))."""
    t0 = read_c81("config/airfoils/naca0012.c81")
    t1 = lb89_naca0012_table()

    def coeffs(a, m):
        c0, c1 = t0.coefficients(a[:1], m[:1]), t1.coefficients(a[1:], m[1:])
        return tuple(np.concatenate([x, y]) for x, y in zip(c0, c1, strict=True))

    sep = separation_data(coeffs, 2)
    kw = _rotor_case(n_r=4, n_psi=24)
    k = 3
    kw3 = {}
    for key, v in kw.items():
        v = np.asarray(v)
        kw3[key] = np.broadcast_to(v[:, None, :], (v.shape[0], k, v.shape[-1])) if v.ndim else v
    kw3["chord"] = np.full((4, 1, 1), 0.4)
    kw3["alpha_34"] = kw3["alpha_34"] + np.radians(0.5) * np.arange(k)[None, :, None]
    sections = np.broadcast_to(np.array([0, 1, 1, 0])[:, None], (4, k))
    _compare(DynamicStall(), kw3, sep, True, sections)


def test_single_mach_row_and_other_constants(rotor_sep):
    """Section data on one Mach number; a moment exponent other than 2."""
    t = lb89_naca0012_table()
    sep = separation_data(lambda a, m: t.coefficients(a, m), 1, mach=np.array([0.3]),
                          m_moment=1.5)  # fmt: skip
    c = LB89_NACA0012
    k = StallConstants(mach=c.mach, t_p=c.t_p, t_f=c.t_f, t_v=c.t_v, t_vl=c.t_vl, d_f=c.d_f,
                       m_moment=1.5)  # fmt: skip
    _compare(DynamicStall(constants=k), _rotor_case(n_r=3), sep, True)


def test_interp_grid_is_numpy_interp():
    """The compiled one-value interpolation against numpy.interp, inside, on and off the grid."""
    xp = np.array([0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8])
    fp = np.array([1.7, 1.8, 2.0, 2.5, 3.0, 3.3, 4.3])
    x = np.concatenate([np.linspace(0.0, 1.0, 1001), xp, [np.nextafter(0.8, 0.0)]])
    got = np.array([_interp_grid(v, xp, fp) for v in x])
    np.testing.assert_array_equal(got, np.interp(x, xp, fp))
