"""Identification of the global linear model ``z = z0 + T theta`` from a sweep.

Least squares over the sweep cases (Johnson 1982, NASA TP-1996, sec. on
identification; seed paper eq. 4 and its 144-case sweep): stacking the cases

.. math::

    [z_0 \\; T] \\begin{bmatrix} 1 & 1 & \\cdots \\\\ \\theta_1 & \\theta_2 & \\cdots
    \\end{bmatrix} = [z_1 \\; z_2 \\; \\cdots]

and solving in the least-squares sense (``numpy.linalg.lstsq``), with the
uncontrolled baseline ``(theta = 0, z0)`` as one more case when given.

Diagnostics (the linearity checks of the seed paper's Fig. 11):

* residual of the linear fit, per case and overall, and broken down
  (:class:`ResidualBreakdown`) per input harmonic, per component of ``z``
  and per input amplitude.  The amplitude dependence separates the causes:
  a response term of order ``p`` in the input leaves an absolute residual
  growing as ``A^p`` (``p = 2`` for a quadratic term), an error that does
  not depend on the input (e.g. a trim converged only to its tolerance)
  one that does not grow (``p = 0``);
* amplitude proportionality: for each harmonic and each phase of the single-
  harmonic cases, the amplitude of each load's response ``|z - z0|`` against
  the input amplitude ``A`` should be a straight line through the origin
  (``R^2`` of that proportional fit, spread of the ratios ``|z - z0| / A``);
* cos/sin orthogonality: for each harmonic and load channel the 2 x 2 block
  of ``T`` mapping ``(theta_nc, theta_ns)`` to ``(z_c, z_s)`` is decomposed
  as ``Z = g U + h conj(U)`` with ``U = theta_nc + i theta_ns`` and
  ``Z = z_c + i z_s``.  A response that is a complex gain (``h = 0``) has the
  sine column equal to the cosine column rotated by +90 deg,
  ``T_s = R(90 deg) T_c``; ``|T_s - R(90 deg) T_c| = 2 |h|``.  The reported
  deviation is ``|h| / |g|``: the response amplitude then varies with the
  input phase between ``(|g| - |h|) A`` and ``(|g| + |h|) A``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from rotorcore.control.vector import (
    DEFAULT_HARMONICS,
    check_harmonics,
    control_indices,
    harmonic_amplitudes,
)
from rotorcore.control.weights import LOAD_NAMES, load_amplitudes
from rotorcore.errors import InputError

#: Amplitudes of the seed paper's sweep, deg (0 is the baseline case).
SWEEP_AMPLITUDES_DEG: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0)
#: Phases of the seed paper's sweep, deg.
SWEEP_PHASES_DEG: tuple[float, ...] = tuple(float(p) for p in range(0, 360, 30))

# An input entry below this (rad) counts as zero when grouping sweep cases.
_ZERO_RAD = 1e-12


@dataclass(frozen=True)
class SweepCase:
    """One single-harmonic sweep case ``A cos(n psi_m - Phi)``.

    Attributes
    ----------
    harmonic : int
    amplitude : float (rad)
    phase : float (rad)
    """

    harmonic: int
    amplitude: float
    phase: float

    @property
    def label(self) -> str:
        """Case name in degrees, e.g. ``"3P_a1.5_p240"``."""
        return f"{self.harmonic}P_a{math.degrees(self.amplitude):g}_p{math.degrees(self.phase):g}"

    def theta(self, harmonics: Iterable[int] = DEFAULT_HARMONICS) -> np.ndarray:
        """The control vector of this case, shape (2 * n_h,) (rad)."""
        th = np.zeros(2 * len(check_harmonics(harmonics)))
        j = control_indices(harmonics, (self.harmonic,))
        th[j] = self.amplitude * np.array([math.cos(self.phase), math.sin(self.phase)])
        return th


def sweep_cases(
    harmonics: Iterable[int] = DEFAULT_HARMONICS,
    amplitudes_deg: Iterable[float] = SWEEP_AMPLITUDES_DEG,
    phases_deg: Iterable[float] = SWEEP_PHASES_DEG,
) -> tuple[list[SweepCase], np.ndarray]:
    """The single-harmonic sweep grid (default: the seed's 144 cases).

    Parameters
    ----------
    harmonics : iterable of int
    amplitudes_deg, phases_deg : iterable of float (deg)

    Returns
    -------
    cases : list of SweepCase
        Ordered harmonic, then phase, then amplitude.
    thetas : ndarray, shape (n_cases, 2 * n_h) (rad)
    """
    hs = check_harmonics(harmonics)
    amps = [float(a) for a in amplitudes_deg]
    if any(a <= 0 or not math.isfinite(a) for a in amps):
        raise InputError(
            f"sweep amplitudes must be finite and > 0 deg, got {amps}", key="amplitudes_deg"
        )
    cases = [
        SweepCase(n, math.radians(a), math.radians(float(p)))
        for n in hs
        for p in phases_deg
        for a in amps
    ]
    thetas = np.array([c.theta(hs) for c in cases]).reshape(len(cases), 2 * len(hs))
    return cases, thetas


@dataclass(frozen=True, eq=False)
class HarmonicDiagnostics:
    """Linearity diagnostics of one input harmonic (seed Fig. 11).

    Channels are the six loads of :data:`LOAD_NAMES`; entries are NaN for a
    channel the harmonic does not excite (e.g. ``F_y, M_x, M_z`` cancelled
    between counter-rotating rotors) or where a fit is undefined (one
    amplitude only).

    Attributes
    ----------
    harmonic : int
    phases : ndarray, shape (n_phase,) (rad)
        Distinct input phases among the single-harmonic cases.
    n_cases : int
        Single-harmonic cases of this harmonic.
    slope : ndarray, shape (n_phase, 6) (1/rad)
        Least-squares slope of ``|z - z0|`` against ``A`` through the origin.
    r2 : ndarray, shape (n_phase, 6)
        ``1 - SS_res / SS_tot`` of that proportional fit (1 when exact).
    slope_spread : ndarray, shape (n_phase, 6)
        ``(max - min) / mean`` of the ratios ``|z - z0| / A`` (0 when exact).
    gain, anti_gain : ndarray of complex, shape (6,) (1/rad)
        ``g`` and ``h`` of ``Z = g U + h conj(U)`` from the columns of ``T``.
    orthogonality_deviation : ndarray, shape (6,)
        ``|h| / |g|`` (0 for a complex-gain response).
    """

    harmonic: int
    phases: np.ndarray
    n_cases: int
    slope: np.ndarray
    r2: np.ndarray
    slope_spread: np.ndarray
    gain: np.ndarray
    anti_gain: np.ndarray
    orthogonality_deviation: np.ndarray

    @staticmethod
    def _nan_reduce(fn, a) -> float:
        a = np.asarray(a, dtype=float)
        return float(fn(a[np.isfinite(a)])) if np.any(np.isfinite(a)) else float("nan")

    @property
    def min_r2(self) -> float:
        """Worst proportional-fit ``R^2`` over phases and excited channels."""
        return self._nan_reduce(np.min, self.r2)

    @property
    def max_slope_spread(self) -> float:
        """Worst ratio spread over phases and excited channels."""
        return self._nan_reduce(np.max, self.slope_spread)

    @property
    def max_orthogonality_deviation(self) -> float:
        """Worst ``|h| / |g|`` over excited channels."""
        return self._nan_reduce(np.max, self.orthogonality_deviation)


@dataclass(frozen=True, eq=False)
class ResidualBreakdown:
    """Relative residuals of the least-squares fit by harmonic, channel and amplitude.

    Every relative residual is ``||R_G||_F / ||Y_G - z0||_F`` over a group ``G``
    of fitted rows (and components): the part of the response increment the
    linear model leaves unexplained, as :attr:`Identification.fit_relative_residual`
    is over all rows.  Rows of single-harmonic cases are grouped by their
    harmonic; the baseline row belongs to no harmonic.  Entries are NaN where
    a group is empty or its response increment is below ``excitation_floor``
    times the largest one.

    Attributes
    ----------
    harmonics : tuple of int
        The identified harmonics (rows of the per-harmonic arrays).
    row_harmonic : ndarray of int, shape (n_fit,)
        Harmonic of each fitted row (0: baseline, -1: several harmonics).
    row_amplitude : ndarray, shape (n_fit,) (rad)
        Input amplitude of each fitted row in its harmonic (0 for the baseline).
    harmonic : ndarray, shape (n_h,)
        Relative residual over each harmonic's cases and all 12 components.
    channel : ndarray, shape (m,)
        Relative residual of each component of ``z`` over all fitted rows.
    harmonic_channel : ndarray, shape (n_h, m)
        Each component over each harmonic's cases.
    harmonic_load : ndarray, shape (n_h, m // 2)
        Each load (components ``j`` and ``j + m/2``, its cos and sin) over
        each harmonic's cases.
    amplitudes : ndarray, shape (n_a,) (rad)
        Distinct input amplitudes of the single-harmonic cases.
    amplitude : ndarray, shape (n_h, n_a)
        Relative residual of each harmonic's cases at each amplitude (the
        linearity check: grows as ``A^(p-1)`` for a term of order ``p``).
    amplitude_rms : ndarray, shape (n_h, n_a)
        RMS over those cases of the residual norm ``|r_k|`` (absolute).
    amplitude_load : ndarray, shape (n_h, n_a, m // 2)
        Relative residual of each load (its cos and sin components together)
        of each harmonic at each amplitude.
    growth_exponent : ndarray, shape (n_h,)
        Least-squares slope of ``log amplitude_rms`` against ``log A``: 2 for
        a quadratic response term, 0 for an input-independent error.
    """

    harmonics: tuple[int, ...]
    row_harmonic: np.ndarray
    row_amplitude: np.ndarray
    harmonic: np.ndarray
    channel: np.ndarray
    harmonic_channel: np.ndarray
    harmonic_load: np.ndarray
    amplitudes: np.ndarray
    amplitude: np.ndarray
    amplitude_rms: np.ndarray
    amplitude_load: np.ndarray
    growth_exponent: np.ndarray

    def as_arrays(self, prefix: str = "residual_breakdown/") -> dict[str, np.ndarray]:
        """``{prefix + field: array}`` for archiving."""
        return {
            prefix + "harmonics": np.asarray(self.harmonics, dtype=int),
            prefix + "row_harmonic": self.row_harmonic,
            prefix + "row_amplitude": self.row_amplitude,
            prefix + "harmonic": self.harmonic,
            prefix + "channel": self.channel,
            prefix + "harmonic_channel": self.harmonic_channel,
            prefix + "harmonic_load": self.harmonic_load,
            prefix + "amplitudes": self.amplitudes,
            prefix + "amplitude": self.amplitude,
            prefix + "amplitude_rms": self.amplitude_rms,
            prefix + "amplitude_load": self.amplitude_load,
            prefix + "growth_exponent": self.growth_exponent,
        }


@dataclass(frozen=True, eq=False)
class Identification:
    """Identified global model ``z = z0 + T theta`` (seed eq. 4) and diagnostics.

    Attributes
    ----------
    T : ndarray, shape (m, 2 * n_h) (1/rad)
        Transfer matrix; columns in the order of :attr:`harmonics` (cos, sin).
    z0 : ndarray, shape (m,)
        Uncontrolled response (least-squares intercept).
    harmonics : tuple of int
        Harmonics of the columns of ``T``.
    residual : ndarray, shape (n_fit, m)
        ``z_k - (z0 + T theta_k)`` for the fitted cases (baseline first when given).
    residual_norm : ndarray, shape (n_fit,)
    relative_residual : ndarray, shape (n_fit,)
        ``|residual_k| / |T theta_k|`` (NaN for the baseline, ``theta = 0``).
    fit_relative_residual : float
        ``||residual||_F / ||z_k - z0||_F`` over all fitted cases.
    rank : int
        Rank of the regression matrix ``[1, theta_k]``.
    condition_number : float
        Its 2-norm condition number.
    case_used : ndarray of bool, shape (n_cases,)
        Sweep cases entering the fit (cases exciting a harmonic outside
        :attr:`harmonics` are left out).
    includes_baseline : bool
    diagnostics : dict of int to HarmonicDiagnostics
    residuals : ResidualBreakdown or None
        The fit residual per harmonic, component and amplitude.
    """

    T: np.ndarray
    z0: np.ndarray
    harmonics: tuple[int, ...]
    residual: np.ndarray
    residual_norm: np.ndarray
    relative_residual: np.ndarray
    fit_relative_residual: float
    rank: int
    condition_number: float
    case_used: np.ndarray
    includes_baseline: bool
    diagnostics: dict[int, HarmonicDiagnostics] = field(default_factory=dict)
    residuals: ResidualBreakdown | None = None

    def predict(self, theta: np.ndarray) -> np.ndarray:
        """``z0 + T theta``; ``theta`` shape (..., 2 * n_h) (rad)."""
        return self.z0 + np.asarray(theta, dtype=float) @ self.T.T

    def as_arrays(self) -> dict[str, np.ndarray]:
        """Flat ``{name: array}`` view for archiving (HDF5 datasets).

        Per-harmonic diagnostics are named ``diagnostics/<n>/<field>``; complex
        gains are split into ``..._re`` and ``..._im``; the residual breakdown
        is ``residual_breakdown/<field>`` (:meth:`ResidualBreakdown.as_arrays`).
        """
        out = {
            "T": self.T,
            "z0": self.z0,
            "harmonics": np.asarray(self.harmonics, dtype=int),
            "residual": self.residual,
            "residual_norm": self.residual_norm,
            "relative_residual": self.relative_residual,
            "fit_relative_residual": np.asarray(self.fit_relative_residual),
            "rank": np.asarray(self.rank),
            "condition_number": np.asarray(self.condition_number),
            "case_used": self.case_used,
            "includes_baseline": np.asarray(self.includes_baseline),
        }
        for n, d in self.diagnostics.items():
            pre = f"diagnostics/{n}/"
            out[pre + "phases"] = d.phases
            out[pre + "n_cases"] = np.asarray(d.n_cases)
            out[pre + "slope"] = d.slope
            out[pre + "r2"] = d.r2
            out[pre + "slope_spread"] = d.slope_spread
            out[pre + "gain_re"] = d.gain.real
            out[pre + "gain_im"] = d.gain.imag
            out[pre + "anti_gain_re"] = d.anti_gain.real
            out[pre + "anti_gain_im"] = d.anti_gain.imag
            out[pre + "orthogonality_deviation"] = d.orthogonality_deviation
        if self.residuals is not None:
            out.update(self.residuals.as_arrays())
        return out

    def summary_rows(self) -> list[dict]:
        """One row per (harmonic, load channel) of the diagnostics, for tables.

        The columns of the earlier versions come first; the fit residuals follow
        (``fit_residual_cos``, ``fit_residual_sin``: the load's cosine and sine
        component of ``z`` over the harmonic's cases; ``fit_residual_load``: both;
        ``fit_residual_harmonic``: all 12 components; ``fit_residual_a<A>deg``: the
        load at input amplitude A; ``residual_growth_exponent``: of the harmonic).
        """
        rows = []
        rb = self.residuals
        for n, d in self.diagnostics.items():
            for j, name in enumerate(LOAD_NAMES):
                r2 = d.r2[:, j]
                sp = d.slope_spread[:, j]
                row = {
                    "harmonic": n,
                    "load": name,
                    "gain_abs_per_rad": float(abs(d.gain[j])),
                    "gain_phase_deg": float(np.degrees(np.angle(d.gain[j]))),
                    "orthogonality_deviation": float(d.orthogonality_deviation[j]),
                    "min_r2": HarmonicDiagnostics._nan_reduce(np.min, r2),
                    "max_slope_spread": HarmonicDiagnostics._nan_reduce(np.max, sp),
                }
                if rb is not None and n in rb.harmonics:
                    i = rb.harmonics.index(n)
                    row["fit_residual_cos"] = float(rb.harmonic_channel[i, j])
                    row["fit_residual_sin"] = float(rb.harmonic_channel[i, j + 6])
                    row["fit_residual_load"] = float(rb.harmonic_load[i, j])
                    row["fit_residual_harmonic"] = float(rb.harmonic[i])
                    for k, a in enumerate(rb.amplitudes):
                        row[f"fit_residual_a{math.degrees(a):g}deg"] = float(
                            rb.amplitude_load[i, k, j]
                        )
                    row["residual_growth_exponent"] = float(rb.growth_exponent[i])
                rows.append(row)
        return rows


def complex_gain_decomposition(block: np.ndarray) -> tuple[complex, complex]:
    """Split a real 2 x 2 map into complex gain and anti-gain.

    For ``[z_c, z_s]^T = [[a, b], [c, d]] [theta_c, theta_s]^T``, with
    ``U = theta_c + i theta_s`` and ``Z = z_c + i z_s``,
    ``Z = g U + h conj(U)`` where ``g = ((a + d) + i (c - b)) / 2`` and
    ``h = ((a - d) + i (b + c)) / 2``.

    Parameters
    ----------
    block : array_like, shape (2, 2)

    Returns
    -------
    g, h : complex
    """
    (a, b), (c, d) = np.asarray(block, dtype=float)
    return complex(0.5 * (a + d), 0.5 * (c - b)), complex(0.5 * (a - d), 0.5 * (b + c))


def _as_cases(thetas, zs, p_full: int) -> tuple[np.ndarray, np.ndarray]:
    th = np.asarray(thetas, dtype=float)
    z = np.asarray(zs, dtype=float)
    if th.ndim != 2 or th.shape[1] != p_full:
        raise InputError(
            f"expected sweep controls of shape (n_cases, {p_full}), got {th.shape}", key="thetas"
        )
    if z.ndim != 2 or z.shape[0] != th.shape[0]:
        raise InputError(
            f"expected sweep responses of shape ({th.shape[0]}, m), got {z.shape}", key="zs"
        )
    if not (np.all(np.isfinite(th)) and np.all(np.isfinite(z))):
        raise InputError("sweep controls and responses must be finite", key="zs")
    return th, z


def identify_t_matrix(
    thetas: np.ndarray,
    zs: np.ndarray,
    *,
    z_baseline: np.ndarray | None = None,
    harmonics: Iterable[int] = DEFAULT_HARMONICS,
    use: Iterable[int] | None = None,
    excitation_floor: float = 1e-9,
) -> Identification:
    """Least-squares identification of ``z0`` and ``T`` (global model, seed eq. 4).

    Parameters
    ----------
    thetas : array_like, shape (n_cases, 2 * len(harmonics)) (rad)
        Control vector of each sweep case, in the layout of ``harmonics``.
    zs : array_like, shape (n_cases, m) (nondimensional)
        Measured response of each case (``m = 12`` for seed eq. 14).
    z_baseline : array_like, shape (m,), optional
        Uncontrolled response (``theta = 0``); fitted as one more case and
        used as ``z0`` in the amplitude-proportionality diagnostic (the
        fitted ``z0`` is used otherwise).
    harmonics : iterable of int
        Layout of ``thetas``.
    use : iterable of int, optional
        Harmonics to identify (default: all).  Cases exciting any other
        harmonic are left out of the fit.
    excitation_floor : float
        A load channel whose response is below this fraction of the largest
        channel's is treated as not excited (diagnostics NaN).

    Returns
    -------
    Identification

    Raises
    ------
    InputError
        Bad shapes, too few cases or a harmonic of ``use`` not excited by
        the cases (rank-deficient regression).
    """
    hs = check_harmonics(harmonics)
    us = hs if use is None else check_harmonics(use, key="use")
    idx = control_indices(hs, us)
    th, z = _as_cases(thetas, zs, 2 * len(hs))
    m = z.shape[1]
    others = np.setdiff1d(np.arange(2 * len(hs)), idx)
    case_used = np.all(np.abs(th[:, others]) <= _ZERO_RAD, axis=1)

    x_theta = th[case_used][:, idx]
    y = z[case_used]
    if z_baseline is not None:
        zb = np.asarray(z_baseline, dtype=float)
        if zb.shape != (m,) or not np.all(np.isfinite(zb)):
            raise InputError(
                f"expected a finite baseline of shape ({m},), got {zb.shape}", key="z_baseline"
            )
        x_theta = np.vstack([np.zeros(idx.size), x_theta])
        y = np.vstack([zb, y])
    x = np.hstack([np.ones((x_theta.shape[0], 1)), x_theta])
    n_par = x.shape[1]
    if x.shape[0] < n_par:
        raise InputError(
            f"{x.shape[0]} cases cannot determine z0 and {idx.size} columns of T "
            f"(need at least {n_par})",
            key="thetas",
        )
    rank = int(np.linalg.matrix_rank(x))
    if rank < n_par:
        weak = [n for j, n in enumerate(us) if np.allclose(x_theta[:, 2 * j : 2 * j + 2], 0.0)]
        what = (
            f"harmonics {weak} are not excited"
            if weak
            else "cos and sin inputs are not independent"
        )
        raise InputError(
            f"the sweep does not determine T ({what}; regression rank {rank} < {n_par})",
            key="thetas",
        )
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    z0 = coef[0].copy()
    t_mat = coef[1:].T.copy()

    resid = y - x @ coef
    rnorm = np.linalg.norm(resid, axis=1)
    incr = np.linalg.norm(x_theta @ t_mat.T, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(incr > 0, rnorm / np.where(incr > 0, incr, 1.0), np.nan)
    den = np.linalg.norm(y - z0)
    fit_rel = float(np.linalg.norm(resid) / den) if den > 0 else float("nan")
    cond = float(np.linalg.cond(x))

    z_ref = z0 if z_baseline is None else np.asarray(z_baseline, dtype=float)
    diags = {}
    if m == 12:
        for j, n in enumerate(us):
            diags[n] = _harmonic_diagnostics(
                n,
                th[case_used],
                z[case_used],
                z_ref,
                hs,
                t_mat[:, 2 * j : 2 * j + 2],
                excitation_floor,
            )
    residuals = residual_breakdown(resid, y - z0, x_theta, us, excitation_floor=excitation_floor)
    return Identification(
        T=t_mat,
        z0=z0,
        harmonics=us,
        residual=resid,
        residual_norm=rnorm,
        relative_residual=rel,
        fit_relative_residual=fit_rel,
        rank=rank,
        condition_number=cond,
        case_used=case_used,
        includes_baseline=z_baseline is not None,
        diagnostics=diags,
        residuals=residuals,
    )


def _cluster(values, tol) -> np.ndarray:
    """Means of the groups of sorted ``values`` whose neighbours differ by at most ``tol``."""
    v = np.sort(np.asarray(values, dtype=float))
    if v.size == 0:
        return v
    cut = np.nonzero(np.diff(v) > tol)[0] + 1
    return np.array([g.mean() for g in np.split(v, cut)])


def _relative(r, dy, floor_ref, floor):
    """``||r||_F / ||dy||_F``, NaN when ``dy`` is empty or below ``floor * floor_ref``."""
    den = float(np.linalg.norm(dy))
    if dy.size == 0 or not den > floor * floor_ref:
        return float("nan")
    return float(np.linalg.norm(r)) / den


def residual_breakdown(
    resid, increment, x_theta, harmonics, *, excitation_floor=1e-9
) -> ResidualBreakdown:
    """Relative fit residuals per harmonic, component and amplitude (see ResidualBreakdown).

    Parameters
    ----------
    resid : ndarray, shape (n_fit, m)
        ``Y - [1, theta] coef`` of the fitted rows.
    increment : ndarray, shape (n_fit, m)
        ``Y - z0`` of the same rows (``z0`` the fitted intercept).
    x_theta : ndarray, shape (n_fit, 2 * n_h) (rad)
        Inputs of the fitted rows in the layout of ``harmonics``.
    harmonics : tuple of int
    excitation_floor : float
        A group whose increment is below this fraction of the largest
        component's over all rows is not excited (NaN).

    Returns
    -------
    ResidualBreakdown
    """
    resid = np.asarray(resid, dtype=float)
    inc = np.asarray(increment, dtype=float)
    n_fit, m = resid.shape
    nh = len(harmonics)
    amp = np.hypot(x_theta[:, 0::2], x_theta[:, 1::2])  # (n_fit, n_h)
    on = amp > _ZERO_RAD
    row_h = np.zeros(n_fit, dtype=int)
    row_a = np.zeros(n_fit)
    for k in range(n_fit):
        js = np.nonzero(on[k])[0]
        if js.size == 1:
            row_h[k] = harmonics[js[0]]
            row_a[k] = amp[k, js[0]]
        elif js.size > 1:
            row_h[k] = -1
    ref = float(np.abs(inc).max()) if inc.size else 0.0
    ref_col = np.sqrt((inc**2).sum(axis=0)).max() if inc.size else 0.0
    f = excitation_floor
    channel = np.array([_relative(resid[:, j], inc[:, j], ref_col, f) for j in range(m)])
    half = m // 2
    h_all = np.full(nh, np.nan)
    h_ch = np.full((nh, m), np.nan)
    h_load = np.full((nh, half), np.nan)
    single = row_h > 0
    amps = _cluster(row_a[single], 1e-9)
    a_rel = np.full((nh, amps.size), np.nan)
    a_rms = np.full((nh, amps.size), np.nan)
    a_load = np.full((nh, amps.size, half), np.nan)
    growth = np.full(nh, np.nan)
    for i, n in enumerate(harmonics):
        sel = row_h == n
        if not sel.any():
            continue
        r, d = resid[sel], inc[sel]
        h_all[i] = _relative(r, d, ref, f)
        for j in range(m):
            h_ch[i, j] = _relative(r[:, j], d[:, j], ref_col, f)
        for j in range(half):
            h_load[i, j] = _relative(r[:, [j, j + half]], d[:, [j, j + half]], ref_col, f)
        for k, a in enumerate(amps):
            sa = sel & (np.abs(row_a - a) <= 1e-9)
            if not sa.any():
                continue
            ra, da = resid[sa], inc[sa]
            a_rel[i, k] = _relative(ra, da, ref, f)
            a_rms[i, k] = float(np.sqrt(np.mean(np.sum(ra**2, axis=1))))
            for j in range(half):
                a_load[i, k, j] = _relative(ra[:, [j, j + half]], da[:, [j, j + half]], ref_col, f)
        ok = np.isfinite(a_rms[i]) & (a_rms[i] > 0)
        if ok.sum() >= 2:
            growth[i] = float(np.polyfit(np.log(amps[ok]), np.log(a_rms[i, ok]), 1)[0])
    return ResidualBreakdown(
        harmonics=tuple(harmonics),
        row_harmonic=row_h,
        row_amplitude=row_a,
        harmonic=h_all,
        channel=channel,
        harmonic_channel=h_ch,
        harmonic_load=h_load,
        amplitudes=amps,
        amplitude=a_rel,
        amplitude_rms=a_rms,
        amplitude_load=a_load,
        growth_exponent=growth,
    )


@dataclass(frozen=True, eq=False)
class PhaseHarmonics:
    """The fit residual of each sweep ring split by its harmonics in the input phase.

    A ring is the set of single-harmonic cases of one harmonic ``n`` and amplitude
    ``A`` at ``N`` equally spaced phases ``Phi_j`` (the seed's grid: ``N = 12``).
    Over a ring the input is ``theta = A (cos Phi, sin Phi)``, and the term of
    order ``p`` of a response analytic in ``theta`` is a homogeneous polynomial
    of degree ``p`` in ``cos Phi`` and ``sin Phi``: it holds only the phase
    harmonics ``|k| <= p`` with ``k = p (mod 2)`` (``cos^p`` reduced by the
    multiple-angle formulas).  The linear model fits ``k = 1`` on each ring and
    one intercept (``k = 0``) common to all rings, so the residual's

    * ``k = 0`` part is the ring's phase-independent even-order response (the
      mean ``A^2`` effect) less the intercept's offset from the baseline, which
      is the same vector on every ring: an absolute residual that does not grow
      with ``A``;
    * ``k = 1`` part is the ring's slope minus the global ``T`` (odd-order
      terms, ``A^3`` and up);
    * ``k = 2`` and ``k = 3`` parts are the second- and third-order response;
    * ``|k| >= 4`` part is reached by no term below the fourth order.

    A scatter of ``z`` that is independent from case to case (white over the
    ring, RMS ``sigma``) spreads evenly over the ``N`` phase harmonics
    (expected power ``sigma^2 / N`` in each DFT bin, Parseval; Bendat & Piersol,
    *Random Data*, 4th ed., 2010, sec. 11.5), and the fit's regressors (the
    intercept, ``cos Phi``, ``sin Phi``) take nothing out of the ``|k| >= 4``
    bins, so ``sqrt(N / (N - 7))`` times the RMS of the ``|k| >= 4`` part is an
    estimate of ``sigma``, and an upper bound on it where higher-order response
    shares those bins (:attr:`white_bound`).

    Attributes
    ----------
    harmonics : tuple of int
    amplitudes : ndarray, shape (n_a,) (rad)
    n_phases : ndarray of int, shape (n_h, n_a)
        Cases of each ring (0 where none).
    rms : ndarray, shape (n_h, n_a)
        RMS over the ring of the residual norm ``|r_j|`` (nondimensional ``z``).
    order : ndarray, shape (n_h, n_a, 5)
        RMS over the ring of the residual's phase harmonics ``|k| = 0, 1, 2, 3``
        and ``|k| >= 4`` (their squares add up to ``rms**2``); NaN where the ring's
        phases are not ``N >= 8`` equally spaced ones.
    white_bound : ndarray, shape (n_h, n_a)
        ``sqrt(N / (N - 7)) * order[..., 4]``: the RMS of a white case-to-case
        scatter that would fill the ``|k| >= 4`` bins (an upper bound on it).
    offset : ndarray, shape (m,)
        The baseline row's residual ``z_b - z0`` (zero when the fit has no
        baseline row): the intercept's offset, part of every ring's ``k = 0``.
    """

    harmonics: tuple[int, ...]
    amplitudes: np.ndarray
    n_phases: np.ndarray
    rms: np.ndarray
    order: np.ndarray
    white_bound: np.ndarray
    offset: np.ndarray


def phase_harmonic_breakdown(resid, x_theta, harmonics) -> PhaseHarmonics:
    """Split the fit residual of each sweep ring by phase harmonic (see :class:`PhaseHarmonics`).

    Parameters
    ----------
    resid : array_like, shape (n_fit, m)
        Residual ``Y - [1, theta] coef`` of the fitted rows (:attr:`Identification.residual`).
    x_theta : array_like, shape (n_fit, 2 * n_h) (rad)
        Inputs of the same rows in the layout of ``harmonics`` (the baseline row zero).
    harmonics : iterable of int

    Returns
    -------
    PhaseHarmonics
    """
    hs = check_harmonics(harmonics)
    r = np.asarray(resid, dtype=float)
    th = np.asarray(x_theta, dtype=float)
    if r.ndim != 2 or th.shape != (r.shape[0], 2 * len(hs)):
        raise InputError(
            f"expected residuals (n, m) and inputs (n, {2 * len(hs)}), got {r.shape} and "
            f"{th.shape}",
            key="x_theta",
        )
    amp, ph = harmonic_amplitudes(th)  # (n_fit, n_h)
    on = amp > _ZERO_RAD
    base = ~on.any(axis=1)
    offset = r[base][0] if base.any() else np.zeros(r.shape[1])
    single = on.sum(axis=1) == 1
    amps = _cluster(amp[on & single[:, None]], 1e-9)
    nh, na = len(hs), amps.size
    n_ph = np.zeros((nh, na), dtype=int)
    rms = np.full((nh, na), np.nan)
    order = np.full((nh, na, 5), np.nan)
    for i in range(nh):
        for k, a in enumerate(amps):
            sel = np.nonzero(single & on[:, i] & (np.abs(amp[:, i] - a) <= 1e-9))[0]
            n = sel.size
            n_ph[i, k] = n
            if n == 0:
                continue
            rr = r[sel]
            rms[i, k] = float(np.sqrt(np.mean(np.sum(rr**2, axis=1))))
            p = np.mod(ph[sel, i], 2.0 * np.pi)
            p[p > 2.0 * np.pi - 1e-9] -= 2.0 * np.pi  # a phase of 0 rounded to 2 pi
            o = np.argsort(p)
            p, rr = p[o], rr[o]
            step = 2.0 * np.pi / n if n else 0.0
            spaced = n >= 8 and np.allclose(np.diff(p), step, atol=1e-6)
            if not spaced:
                continue
            c = np.fft.fft(rr, axis=0) / n  # rr_j = sum_k c_k exp(i k (Phi_j - Phi_0))
            power = np.sum(np.abs(c) ** 2, axis=1)  # (n,): the ring's mean |r|^2 per bin
            kk = np.minimum(np.arange(n), n - np.arange(n))  # |k| of each bin
            for q in range(4):
                order[i, k, q] = float(np.sqrt(power[kk == q].sum()))
            order[i, k, 4] = float(np.sqrt(power[kk >= 4].sum()))
    with np.errstate(invalid="ignore"):
        white = np.sqrt(n_ph / np.maximum(n_ph - 7, 1)) * order[..., 4]
    return PhaseHarmonics(
        harmonics=hs,
        amplitudes=amps,
        n_phases=n_ph,
        rms=rms,
        order=order,
        white_bound=white,
        offset=offset,
    )


def _harmonic_diagnostics(n, th, z, z_ref, hs, t_block, floor) -> HarmonicDiagnostics:
    """Fig.-11 checks for harmonic ``n`` (see the module docstring)."""
    pair = control_indices(hs, (n,))
    others = np.setdiff1d(np.arange(th.shape[1]), pair)
    amp, ph = harmonic_amplitudes(th[:, pair])
    amp, ph = amp[:, 0], ph[:, 0]
    single = (amp > _ZERO_RAD) & np.all(np.abs(th[:, others]) <= _ZERO_RAD, axis=1)
    a_in, ph_in = amp[single], ph[single]
    resp = load_amplitudes(z[single] - z_ref)  # (n_single, 6)

    # Phases grouped to 1e-9 rad.
    keys = np.round(ph_in / 1e-9).astype(np.int64)
    ukeys, inverse = np.unique(keys, return_inverse=True)
    n_ph = ukeys.size
    slope = np.full((n_ph, 6), np.nan)
    r2 = np.full((n_ph, 6), np.nan)
    spread = np.full((n_ph, 6), np.nan)
    phases = np.zeros(n_ph)
    scale = resp.max(axis=0) if resp.size else np.zeros(6)
    excited = scale > floor * (scale.max() if scale.size and scale.max() > 0 else np.inf)
    for k in range(n_ph):
        sel = inverse == k
        a = a_in[sel]
        phases[k] = ph_in[sel].mean()
        for c in np.nonzero(excited)[0]:
            r = resp[sel, c]
            s = float(a @ r / (a @ a))
            slope[k, c] = s
            ratio = r / a
            mean_ratio = ratio.mean()
            if mean_ratio > 0:
                spread[k, c] = (ratio.max() - ratio.min()) / mean_ratio
            ss_tot = float(np.sum((r - r.mean()) ** 2))
            if np.unique(a).size >= 2 and ss_tot > 0:
                r2[k, c] = 1.0 - float(np.sum((r - s * a) ** 2)) / ss_tot

    gain = np.zeros(6, dtype=complex)
    anti = np.zeros(6, dtype=complex)
    for c in range(6):
        gain[c], anti[c] = complex_gain_decomposition(t_block[[c, c + 6], :])
    mag = np.abs(gain) + np.abs(anti)
    t_exc = mag > floor * (mag.max() if mag.max() > 0 else np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        dev = np.where(t_exc, np.abs(anti) / np.abs(gain), np.nan)
    return HarmonicDiagnostics(
        harmonic=n,
        phases=phases,
        n_cases=int(single.sum()),
        slope=slope,
        r2=r2,
        slope_spread=spread,
        gain=gain,
        anti_gain=anti,
        orthogonality_deviation=dev,
    )
