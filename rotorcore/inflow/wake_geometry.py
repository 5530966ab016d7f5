"""Vortex-wake geometry of a coaxial rotor: roll-up rule, node lattices, vortex rings.

The wake of every blade is a lattice of closed quadrilateral vortex rings
(Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., sec. 12.3 and 13.12 on
vortex-ring lattices and time-stepping wakes): a superposition of closed rings
is divergence-free, so Kelvin's and Helmholtz's theorems hold exactly at every
junction, whatever the geometry.  Two lattices per blade:

* the **near wake**, a trailed-and-shed sheet over a short wake age: one ring
  per blade panel (radial strip) and per azimuth step of the CA grid, ring
  (i, a) carrying the bound circulation Gamma_i the blade had a steps ago.
  Its front leg at age 0 is the bound vortex (the lifting line); the
  differences of adjacent rings are the trailed (radial) and shed (spanwise)
  vorticity.
* the **far wake**, the rolled-up wake: filament pairs (root, main) and,
  with the dual peak, (neg_in, neg_out), released at the roll-up radii of
  :func:`rollup` and carried by the free (or prescribed) geometry, each pair
  bounding one row of rings carrying its rolled-up circulation G_q.

Node arrays
-----------
``far`` nodes of one rotor have shape (n_fil, n_wb, n_age + 1, 3): filament
f of the reference blade (blade 0) at geometry time k (the reference blade at
azimuth psi_0 + k Delta) and wake age zeta_j = j Delta, Delta the wake
azimuth step, in the hub frame H (m).  Blade m's wake at time k is the
reference blade's wake at time k + m n_wb / N_b (identical blades, periodic
steady state).

Ring orientation: a ring's nodes are visited (inboard, age j) -> (outboard,
age j) -> (outboard, age j+1) -> (inboard, age j+1); with the rotation sign s
the ring circulation is ``s G``, so that positive lift (Gamma > 0) gives a
bound vortex ``s Gamma`` along the blade's outward axis (Kutta-Joukowski,
F = rho V x Gamma with the air moving at -s Omega r along the azimuth) and
downwash inside the tip vortex.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "FAR_FILAMENTS",
    "WakeGeometry",
    "edges_from_stations",
    "interpolate_time",
    "node_weights",
    "ring_legs",
    "rms_distance",
    "rollup",
    "rollup_derivative",
]

#: Names of the far-wake filaments (with the dual peak; without: the first two).
FAR_FILAMENTS = ("root", "main", "neg_in", "neg_out")


def edges_from_stations(r: np.ndarray) -> np.ndarray:
    """Panel edges (n_r + 1,) from panel mid-point stations (n_r,) (same unit).

    Interior edges are the mid-points between stations; the end edges lie half
    a spacing beyond the end stations.  For panels of any spacing whose
    stations are the panel mid-points of uniform panels, this recovers the
    panel edges exactly (the CA's ``uniform`` spacing).
    """
    r = np.asarray(r, dtype=float)
    if r.size == 1:
        return np.array([0.5 * r[0], min(1.5 * r[0], 1.0 if r[0] <= 1.0 else 1.5 * r[0])])
    mid = 0.5 * (r[1:] + r[:-1])
    first = r[0] - 0.5 * (r[1] - r[0])
    last = r[-1] + 0.5 * (r[-1] - r[-2])
    return np.concatenate([[max(first, 0.0)], mid, [last]])


def _trailed(part):
    """Trailed vorticity Gamma_{e-1} - Gamma_e at the n_r + 1 panel edges, shape (n, n_r + 1)."""
    n = part.shape[0]
    padded = np.concatenate([np.zeros((n, 1)), part, np.zeros((n, 1))], axis=1)
    return padded[:, :-1] - padded[:, 1:]


def _net_sign(gam, edges):
    """Sign (n,) of the net circulation int Gamma dr of each row (the single-pair rule)."""
    return np.where(gam @ np.diff(edges) < 0.0, -1.0, 1.0)


def rollup(gamma, edges, dual_peak: bool = True):
    """Split bound circulation into rolled-up vortex pairs (the dual-peak rule).

    For each blade and azimuth, the bound circulation Gamma of the panels
    (zero beyond the root and tip edges) trails vorticity
    gamma_e = Gamma_{e-1} - Gamma_e at the panel edges e = 0 .. n_r.  In the
    rolled-up far wake (Betz roll-up; the rolled-up wake and its dual-peak
    option in CAMRAD II: Johnson, "Rotorcraft Aerodynamics Models for a
    Comprehensive Analysis", AHS Forum 54, 1998; Johnson, *Rotorcraft
    Aeromechanics*, 2013, ch. 11) it is lumped into filaments at the
    centroids r = sum_e r_e |g_e| / sum_e |g_e| of the trailed vorticity g_e
    each collects:

    * ``dual_peak`` (default): the loading is split into its positive and
      negative parts, Gamma = Gamma+ - Gamma-, Gamma+- = max(+-Gamma, 0),
      and each part rolls up into a pair of opposite vortices:

      - Gamma+: the *root* vortex collects where Gamma+ rises outward, the
        *main* tip vortex where it falls; ring circulation T+ = the sum of
        the falls (= the peak bound circulation for a single-peaked loading);
      - Gamma-: where the loading is negative (the outboard advancing blade at
        high speed, which the XH-59A flight tests showed; or the reverse-flow
        root), the vortex *neg_in* collects where Gamma- rises outward (Gamma
        falling below zero, of the main vortex's sense) and the second tip
        vortex *neg_out* where it falls back to zero (of the opposite sense);
        ring circulation -T-.

      Four filaments (root, main, neg_in, neg_out), two rings
      (G_0, G_1) = (T+, -T-).
    * without the dual peak: one pair, root (all rises of Gamma) and main (all
      falls), ring circulation G_0 = the sum of the falls.

    Each ring is closed, so circulation is conserved exactly, and all
    strengths and radii are continuous functions of Gamma (the positive and
    negative parts are continuous), which the trim/wake iteration needs: a
    rule keyed to the stations of the maximum and the minimum, or to a zero
    crossing, jumps when they move between stations.  Where a pair carries
    nothing its filaments sit at the tip edge.

    Parameters
    ----------
    gamma : array_like, shape (..., n_r)
        Bound circulation (m^2/s) at the panels.
    edges : array_like, shape (n_r + 1,)
        Panel edges (m or r/R); the radii come out in the same unit.
    dual_peak : bool

    Returns
    -------
    G : ndarray, shape (..., n_pairs)
        Ring circulations (m^2/s): (T+, -T-) with the dual peak, else (sum of
        the falls,).
    radius : ndarray, shape (..., 2 n_pairs)
        Filament radii: (root, main, neg_in, neg_out), or (root, main).
    """
    g_in = np.asarray(gamma, dtype=float)
    edges = np.asarray(edges, dtype=float)
    shape = g_in.shape[:-1]
    n_r = g_in.shape[-1]
    gam = g_in.reshape(-1, n_r)

    def pair(part):
        gt = _trailed(part)
        falls = np.maximum(gt, 0.0)
        rises = np.maximum(-gt, 0.0)
        t = falls.sum(axis=1)

        def centroid(w):
            sw = w.sum(axis=1)
            c = (w * edges[None, :]).sum(axis=1) / np.where(sw > 0.0, sw, 1.0)
            return np.where(sw > 0.0, c, edges[-1])

        return t, centroid(rises), centroid(falls)

    if dual_peak:
        tp, r_root, r_main = pair(np.maximum(gam, 0.0))
        tn, r_nin, r_nout = pair(np.maximum(-gam, 0.0))
        G = np.stack([tp, -tn], axis=-1)
        radius = np.stack([r_root, r_main, r_nin, r_nout], axis=-1)
    else:
        # sum of the falls of the signed loading; sign of the net circulation
        sigma = _net_sign(gam, edges)
        t, r_root, r_main = pair(sigma[:, None] * gam)
        G = (sigma * t)[:, None]
        radius = np.stack([r_root, r_main], axis=-1)
    return G.reshape(*shape, G.shape[-1]), radius.reshape(*shape, radius.shape[-1])


def rollup_derivative(gamma, edges, dual_peak: bool = True) -> np.ndarray:
    """Derivative of the ring circulations of :func:`rollup` with respect to Gamma.

    The sums of falls are piecewise linear in Gamma: d T / d Gamma_j =
    [fall at edge j+1] - [fall at edge j] (+1 at a peak, -1 at a dip), times
    the derivative of the positive (negative) part.

    Parameters
    ----------
    gamma : array_like, shape (..., n_r)
    edges : array_like, shape (n_r + 1,)
        Panel edges, as for :func:`rollup` (the single-pair rule's sign).
    dual_peak : bool

    Returns
    -------
    ndarray, shape (..., n_pairs, n_r)
    """
    g = np.asarray(gamma, dtype=float)
    edges = np.asarray(edges, dtype=float)
    shape = g.shape[:-1]
    n_r = g.shape[-1]
    gam = g.reshape(-1, n_r)

    def fall_diff(part):
        fall = _trailed(part) > 0.0  # (n, n_r + 1)
        return fall[:, 1:].astype(float) - fall[:, :-1].astype(float)  # (n, n_r)

    if dual_peak:
        d0 = fall_diff(np.maximum(gam, 0.0)) * (gam > 0.0)
        d1 = fall_diff(np.maximum(-gam, 0.0)) * (gam < 0.0)
        out = np.stack([d0, d1], axis=1)
    else:
        sigma = _net_sign(gam, edges)
        out = fall_diff(sigma[:, None] * gam)[:, None, :]
    return out.reshape(*shape, out.shape[1], n_r)


def ring_legs(nodes: np.ndarray, core: np.ndarray):
    """The four straight legs of every quadrilateral ring of node lattices.

    Parameters
    ----------
    nodes : ndarray, shape (..., n_s, n_a, 3)
        Lattice nodes: n_s spanwise lines (edges or filaments, inboard to
        outboard) by n_a ages (m).
    core : ndarray, shape (..., n_s, n_a)
        Core radius at each node (m); a leg's core is the mean of its two
        end nodes' (shared legs of adjacent rings get the same core).

    Returns
    -------
    start, end : ndarray, shape (..., n_s - 1, n_a - 1, 4, 3)
        Leg end points, in the ring's orientation (front, outer, back, inner).
    rc : ndarray, shape (..., n_s - 1, n_a - 1, 4)
        Leg core radii (m).
    """
    p00 = nodes[..., :-1, :-1, :]
    p10 = nodes[..., 1:, :-1, :]
    p11 = nodes[..., 1:, 1:, :]
    p01 = nodes[..., :-1, 1:, :]
    start = np.stack([p00, p10, p11, p01], axis=-2)
    end = np.stack([p10, p11, p01, p00], axis=-2)
    c00 = core[..., :-1, :-1]
    c10 = core[..., 1:, :-1]
    c11 = core[..., 1:, 1:]
    c01 = core[..., :-1, 1:]
    rc = 0.5 * np.stack([c00 + c10, c10 + c11, c11 + c01, c01 + c00], axis=-1)
    return start, end, rc


def interpolate_time(
    far: np.ndarray,
    convection: np.ndarray,
    ages: np.ndarray,
    omega: float,
    rotation_sign: int,
    hub_z: float,
    factor: int,
) -> np.ndarray:
    """Refine far-wake nodes in time, from n_wb to factor * n_wb samples per revolution.

    The nodes minus the prescribed convection, Y = X - c zeta / Omega, lie
    near circles about the shaft at fixed age; Y is interpolated linearly in
    time in cylindrical coordinates (radius, azimuth, height) about the shaft
    axis, which is exact for an undistorted helix and local (no ringing where
    a roll-up radius jumps between release azimuths).

    Parameters
    ----------
    far : ndarray, shape (n_fil, n_wb, n_a, 3)
        Nodes at the geometry times (m).
    convection : ndarray, shape (3,)
        Convection velocity of the prescribed wake (m/s).
    ages : ndarray, shape (n_a,)
        Wake age of each node column (rad).
    omega : float
        Rotor speed (rad/s).
    rotation_sign : int
    hub_z : float
        Hub height (m).
    factor : int
        Refinement factor (>= 1).

    Returns
    -------
    ndarray, shape (n_fil, factor * n_wb, n_a, 3)
    """
    if factor == 1:
        return far
    shift = convection[None, None, None, :] * (ages / omega)[None, None, :, None]
    y = far - shift
    y = y.copy()
    y[..., 2] -= hub_z
    rho = np.hypot(y[..., 0], y[..., 1])
    phi = np.arctan2(y[..., 1], y[..., 0])  # advances by about s * Delta per time step
    n_wb = far.shape[1]
    # unwrap along time with the periodic closure (+2 pi s per revolution)
    phi_c = np.concatenate([phi, phi[:, :1] + 2.0 * np.pi * rotation_sign], axis=1)
    phi_c = np.unwrap(phi_c, axis=1)
    phi_c[:, -1] = phi_c[:, 0] + 2.0 * np.pi * rotation_sign
    rho_c = np.concatenate([rho, rho[:, :1]], axis=1)
    z_c = np.concatenate([y[..., 2], y[:, :1, :, 2]], axis=1)
    t = np.arange(factor) / factor
    out = np.empty((far.shape[0], n_wb * factor, far.shape[2], 3))
    for p, tp in enumerate(t):
        rr = (1 - tp) * rho_c[:, :-1] + tp * rho_c[:, 1:]
        pp = (1 - tp) * phi_c[:, :-1] + tp * phi_c[:, 1:]
        zz = (1 - tp) * z_c[:, :-1] + tp * z_c[:, 1:]
        out[:, p::factor, :, 0] = rr * np.cos(pp)
        out[:, p::factor, :, 1] = rr * np.sin(pp)
        out[:, p::factor, :, 2] = zz + hub_z
    return out + shift


@dataclass(frozen=True)
class WakeGeometry:
    """A frozen wake geometry of all rotors (the state of the free-wake iteration).

    Attributes
    ----------
    step : float
        Wake azimuth step Delta (rad), the node spacing in blade azimuth and
        in wake age.
    psi0 : float
        Reference azimuth of geometry time 0 (rad).
    n_free : int
        Ages 0 .. n_free * Delta are free nodes (relaxed); beyond, to
        ``far[i].shape[2] - 1``, the prescribed extension.
    far : tuple of ndarray, each shape (n_fil, n_wb, n_age + 1, 3)
        Far-wake filament nodes of each rotor's reference blade (m).
    convection : tuple of ndarray, each shape (3,)
        Convection velocity of each rotor's near wake and prescribed parts
        (free stream plus the momentum induced velocity) (m/s).
    end_velocity : tuple of ndarray, each shape (3,)
        Convection velocity of the prescribed far-wake extension (m/s).
    core : tuple of ndarray, each shape (n_fil, n_age + 1)
        Core radius of each filament at each age (m).
    rotors : tuple of tuple
        (rotation_sign, hub_z, radius, omega, n_blades) of each rotor, to
        check that an input matches the geometry.
    mu, lambda_fs : float
        The free stream the geometry was built for.
    free : bool
        Whether the geometry was relaxed (free wake) or is the undistorted
        helix (rigid wake).
    history : tuple of float
        RMS change of node positions / R per relaxation iteration.
    weight : tuple of ndarray, each shape (n_fil, n_wb)
        |circulation| of each filament of the reference blade at each release
        time, normalised by its maximum over both rotors (the weights of
        :meth:`rms_change`).
    """

    step: float
    psi0: float
    n_free: int
    far: tuple
    convection: tuple
    end_velocity: tuple
    core: tuple
    rotors: tuple
    mu: float
    lambda_fs: float
    free: bool = False
    history: tuple = field(default=())
    weight: tuple = field(default=())

    @property
    def n_wb(self) -> int:
        """Geometry times per revolution."""
        return self.far[0].shape[1]

    @property
    def n_age(self) -> int:
        """Last far-wake age index (ages 0 .. n_age)."""
        return self.far[0].shape[2] - 1

    @property
    def iterations(self) -> int:
        return len(self.history)

    def rms_change(self, other: WakeGeometry) -> float:
        """Weighted RMS distance between the free nodes of two geometries, / R.

        Each node is weighted by the circulation its filament carries at its
        release (:attr:`weight`, of this geometry), so that a filament that
        carries nothing (a vortex pair of a loading part that vanishes) does
        not count, and by its proximity to the rotor (:func:`rms_distance`).
        Returns inf when the layouts differ.
        """
        if len(self.far) != len(other.far) or any(
            a.shape != b.shape for a, b in zip(self.far, other.far, strict=True)
        ):
            return float("inf")
        return rms_distance(
            [a[:, :, : self.n_free + 1] for a in self.far],
            [b[:, :, : self.n_free + 1] for b in other.far],
            self.weight,
            [rot[2] for rot in self.rotors],
        )


def node_weights(weight, n_age: int) -> np.ndarray:
    """Weights (n_fil, n_wb, n_age + 1) of the nodes from their filaments' release weights.

    Node (k, j) was released at geometry time k - j.
    """
    n_wb = weight.shape[1]
    rel = (np.arange(n_wb)[:, None] - np.arange(n_age + 1)[None, :]) % n_wb
    return weight[:, rel]


def rms_distance(a_list, b_list, weight_list, radii) -> float:
    """Weighted RMS distance sqrt(sum w |a - b|^2 / sum w) / R over the nodes of all rotors.

    The weight of a node is the circulation of its filament at its release
    (``weight_list``, per release time) times 1 / (1 + (d / R)^2), d the
    node's distance from the hub-frame origin: a vortex element's induced
    velocity at the rotor, and hence what an error in its position does
    there, falls off with distance, so the wake far downstream, where the
    truncated wake's end and vortex pairs keep moving, does not hold the
    convergence back.
    """
    sq, sw = 0.0, 0.0
    for a, b, w, R in zip(a_list, b_list, weight_list, radii, strict=True):
        wn = node_weights(w, a.shape[2] - 1) / (1.0 + np.sum(b * b, axis=-1) / R**2)
        d = (a - b) / R
        sq += float(np.sum(wn * np.sum(d * d, axis=-1)))
        sw += float(np.sum(wn))
    return float(np.sqrt(sq / sw)) if sw > 0.0 else 0.0
