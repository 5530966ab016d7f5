"""Loose coupling of the CA with a higher-fidelity airloads model by delta airloads.

The iteration (Tung, Caradonna and Johnson 1986; Potsdam, Yeo and Johnson 2004;
docs/coupling.md):

* iteration 0: the CA trim with its own aerodynamics (:func:`ca_step` without a
  hifi file);
* iteration k >= 1: the hifi model runs with the CA's blade motion, controls and
  inflow of iteration k-1 (:func:`hifi_step`; the first run from rest for the
  start-up revolutions, the later ones one revolution restarted from the
  previous state), the delta is ``delta_k = F_hifi(k) - F_CA(k-1)`` in normal
  force, chord force and quarter-chord moment per unit span on the CA's grid,
  and the CA re-trims with ``F_CA + delta_k`` warm-started from iteration k-1
  (:func:`ca_step` with the hifi file).

Every step reads and writes files (HDF5 with provenance): ``ca_<k>.h5`` (a trim
result file with a ``coupling`` group) and ``hifi_<k>.h5`` (kind
``coupling_hifi``, with ``hifi_<k>_state.h5`` for a time-marching model).  The
in-process driver :func:`couple` calls the same steps and skips the iterations
whose files exist, so a killed coupling resumes at the last finished iteration
and gives what an uninterrupted one gives.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rotorcore.errors import ConvergenceError, InputError
from rotorcore.seam import (
    Airloads,
    BladeMotion,
    RotorAirloads,
    airloads_model,
)

ROTORS = ("upper", "lower")
KIND_HIFI = "coupling_hifi"
#: Kinds of a step file that records a failure of a chain that may fail (a Fig. 9 point)
#: instead of a result: the CA trim of an iteration did not converge, or the coupling did
#: not converge in its iterations.  Such a file holds no trim dataset and says
#: ``converged = False``; the later steps of the chain carry it forward.
KIND_TRIM_FAILED = "trim_failed"
KIND_COUPLING_FAILED = "coupling_failed"
FAILED_KINDS = (KIND_TRIM_FAILED, KIND_COUPLING_FAILED)
LOAD_FIELDS = ("normal", "chord_force", "moment")


# --------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class CouplingSettings:
    """Iterations and tolerances of a loose coupling (SI, radians).

    Attributes
    ----------
    max_iterations : int
        Hifi/CA iterations after iteration 0.
    startup_revolutions : int
        Revolutions of the first hifi run, from rest.
    revolutions : int
        Revolutions of every later hifi run, restarted from the previous state.
    control_tolerance : float (rad)
        Largest change of a trim control between iterations.
    airloads_tolerance : float (-)
        Relative RMS change of the coupled normal force and pitching moment over the disc.
    delta_tolerance : float (-)
        Relative RMS change of the delta normal force and pitching moment (on the RMS of
        the coupled airload).
    tip_tolerance_over_r : float (-)
        Largest change of a blade-tip position over one revolution, on the radius R.
    relaxation : float (-)
        omega in (0, 1]: delta_k = delta_(k-1) + omega (F_hifi(k) - F_CA(k-1) - delta_(k-1));
        1 is the plain rule delta_k = F_hifi(k) - F_CA(k-1). The fixed point (F_CA + delta
        = F_hifi) does not depend on it.
    """

    max_iterations: int = 8
    startup_revolutions: int = 3
    revolutions: int = 1
    control_tolerance: float = math.radians(0.05)
    airloads_tolerance: float = 0.01
    delta_tolerance: float = 0.01
    tip_tolerance_over_r: float = 1.0e-3
    relaxation: float = 1.0

    def __post_init__(self):
        if not 0.0 < self.relaxation <= 1.0:
            raise InputError(
                f"must lie in (0, 1], got {self.relaxation:g}", key="coupling.relaxation"
            )

    @classmethod
    def from_spec(cls, spec) -> CouplingSettings:
        """The settings of a ``control.models`` entry (:class:`ModelSpec`) with ``lc``."""
        c = dict(getattr(spec, "coupling", None) or {})
        return cls(
            max_iterations=int(c.get("max_iterations", cls.max_iterations)),
            startup_revolutions=int(c.get("startup_revolutions", cls.startup_revolutions)),
            revolutions=int(c.get("revolutions", cls.revolutions)),
            control_tolerance=math.radians(float(c.get("control_tolerance_deg", 0.05))),
            airloads_tolerance=float(c.get("airloads_tolerance", cls.airloads_tolerance)),
            delta_tolerance=float(c.get("delta_tolerance", cls.delta_tolerance)),
            tip_tolerance_over_r=float(c.get("tip_tolerance_over_R", cls.tip_tolerance_over_r)),
            relaxation=float(c.get("relaxation", cls.relaxation)),
        )

    def as_dict(self) -> dict:
        """JSON-ready view (angles in degrees, as the configuration gives them)."""
        d = dataclasses.asdict(self)
        d["control_tolerance_deg"] = math.degrees(d.pop("control_tolerance"))
        return d


class CouplingNotConverged(ConvergenceError):
    """The coupling did not converge in its iterations; ``records`` holds its history."""

    def __init__(self, message: str, records: list):
        self.records = list(records)
        super().__init__(message, [r.get("worst_ratio", float("nan")) for r in self.records])

    @classmethod
    def after(cls, records: list, note: str = "") -> CouplingNotConverged:
        """The error after the last of ``records``: its iteration and worst measure."""
        last = records[-1]
        k = int(last.get("iteration", len(records) - 1))
        ratios = last.get("ratios") or {}
        worst = max(ratios, key=ratios.get) if ratios else "all"
        msg = (
            f"loose coupling not converged in {k} iteration{'s' if k != 1 else ''}: the "
            f"{worst} change of the last is {last.get('worst_ratio', float('nan')):.3g} times "
            f"its tolerance{note}; worst measure / tolerance per iteration"
        )
        return cls(msg, records)


# --------------------------------------------------------------------------- file names
def ca_file(workdir, k: int) -> Path:
    """``<workdir>/ca_<k>.h5``: the CA trim of iteration k."""
    return Path(workdir) / f"ca_{k}.h5"


def hifi_file(workdir, k: int) -> Path:
    """``<workdir>/hifi_<k>.h5``: the hifi run and delta of iteration k."""
    return Path(workdir) / f"hifi_{k}.h5"


def state_file(workdir, k: int) -> Path:
    """``<workdir>/hifi_<k>_state.h5``: the hifi restart state after iteration k."""
    return Path(workdir) / f"hifi_{k}_state.h5"


# --------------------------------------------------------------------------- seam data
def airloads_data(a: Airloads) -> dict:
    """HDF5 groups of seam airloads: per rotor r, psi, chord, normal, chord_force, moment, mach
    (and span_force where the model has one)."""
    out = {}
    for name, rot in zip(ROTORS, a, strict=True):
        g = {
            "r": rot.r,
            "psi": rot.psi,
            "chord": rot.chord,
            "density": float(rot.density),
            "speed_of_sound": float(rot.speed_of_sound),
        }
        for f in LOAD_FIELDS + ("mach",):
            g[f] = getattr(rot, f)
        if rot.span_force is not None:
            g["span_force"] = rot.span_force
        out[name] = g
    return out


def airloads_from_data(d: dict, file: str = "<file>", key: str = "") -> Airloads:
    """Seam airloads of an :func:`airloads_data` group."""
    rotors = []
    for name in ROTORS:
        try:
            g = d[name]
            rotors.append(
                RotorAirloads(
                    r=np.asarray(g["r"], float),
                    psi=np.asarray(g["psi"], float),
                    chord=np.asarray(g["chord"], float),
                    density=float(g["density"]),
                    speed_of_sound=float(g["speed_of_sound"]),
                    **{f: np.asarray(g[f], float) for f in LOAD_FIELDS + ("mach",)},
                    span_force=np.asarray(g["span_force"], float) if "span_force" in g else None,
                )
            )
        except (KeyError, TypeError, ValueError) as exc:
            msg = f"unreadable airloads: {exc}"
            raise InputError(msg, file=file, key=f"{key}/{name}") from None
    return Airloads(tuple(rotors))


def ca_airloads(res) -> Airloads:
    """F_CA: the CA's own airloads (airloads model only, no delta) of a trim, reference blade.

    From the converged periodic solution of a :class:`rotorcore.ca.TrimCaseResult`, on the
    CA's stations and azimuths, in the deformed section frame.
    """
    return Airloads(tuple(a.airloads for a in res.trim.solution.aero))


def station_motion(res) -> BladeMotion:
    """The CA's blade motion at its aerodynamic stations, every blade (what the CA's own
    airloads model sees; :func:`rotorcore.response.motion.rotor_motion`)."""
    return BladeMotion(
        tuple(a.seam_motion.all_blades() for a in res.trim.solution.aero), res.ca.omega
    )


def difference(a: Airloads, b: Airloads) -> Airloads:
    """a - b in normal force, chord force and moment, on b's grid (a blade-mean and interpolated
    onto it first); the Mach number of a."""
    out = []
    for ra, rb in zip(a, b, strict=True):
        ra = ra.blade_mean().interpolate_to(rb.r, rb.psi)
        rb = rb.blade_mean()
        out.append(
            dataclasses.replace(
                rb,
                **{f: getattr(ra, f) - getattr(rb, f) for f in LOAD_FIELDS},
                mach=ra.mach,
                span_force=None,
            )
        )
    return Airloads(tuple(out))


def zero_like(a: Airloads) -> Airloads:
    """Zero airloads on a's grid (the delta of iteration 0)."""
    return Airloads(
        tuple(
            dataclasses.replace(
                r, **{f: np.zeros_like(getattr(r, f)) for f in LOAD_FIELDS}, span_force=None
            )
            for r in a
        )
    )


def add(a: Airloads, b: Airloads) -> Airloads:
    """a + b in normal force, chord force and moment, on a's grid (blade-mean)."""
    return Airloads(
        tuple(
            dataclasses.replace(
                ra.blade_mean(),
                **{
                    f: getattr(ra.blade_mean(), f)
                    + getattr(rb.blade_mean().interpolate_to(ra.r, ra.psi), f)
                    for f in LOAD_FIELDS
                },
                span_force=None,
            )
            for ra, rb in zip(a, b, strict=True)
        )
    )


# --------------------------------------------------------------------------- measures
def _weights(a: Airloads) -> list:
    """Span weights of each rotor's stations (trapezoidal in r, uniform in psi), (n_r,)."""
    out = []
    for rot in a:
        r = np.asarray(rot.r, float)
        w = np.gradient(r) if r.size > 1 else np.ones(1)
        out.append(w)
    return out


def disc_rms(a: Airloads, name: str) -> float:
    """RMS of a load field over the disc of both rotors (span-weighted, uniform in azimuth)."""
    num = den = 0.0
    for rot, w in zip(a, _weights(a), strict=True):
        v = getattr(rot.blade_mean(), name)[0]
        num += float(np.sum(v**2 * w[None, :]))
        den += float(np.sum(np.broadcast_to(w[None, :], v.shape)))
    return math.sqrt(num / den)


def relative_rms_change(new: Airloads, old: Airloads, ref: Airloads) -> dict:
    """RMS over the disc of (new - old) / RMS of ref, for the normal force and the moment."""
    d = difference(new, old)
    return {f: disc_rms(d, f) / max(disc_rms(ref, f), 1e-300) for f in ("normal", "moment")}


def tip_positions(data: dict) -> list:
    """Blade-tip positions (n_b, n_psi, 3) (m) of each rotor of a trim result's motion groups."""
    return [np.asarray(data[name]["motion"]["position"], float)[:, :, -1, :] for name in ROTORS]


def hifi_targets(airloads: Airloads, motion: BladeMotion, dr, weight, radius, lift_offset):
    """The hifi loads' own trim targets (aerodynamic hub loads, mean over a revolution).

    Section force f = N e_normal + C e_chord (+ S e_span) of every blade at its deformed
    position, summed over the stations with their widths ``dr``: forces on W0, moments on
    W0 R, as the CA's targets (rotorcore.trim.coaxial): lift, torque balance
    (Q_u - Q_l), total roll and pitch moments about the system origin, the lift offset
    LO = (s_u M_x,u + s_l M_x,l) / (L R) with each rotor's roll moment about its hub, and
    the differential pitch moment.

    Parameters
    ----------
    airloads : Airloads
        Every blade (or the reference blade, taken for each blade at its azimuth) on the
        motion's (r, psi) grid.
    motion : BladeMotion
        Every blade.
    dr : sequence of ndarray, shape (n_r,) (m)
    weight : float (N)
    radius : float (m)
    lift_offset : float
        The trim target of LO.

    Returns
    -------
    dict
        ``lift_over_w0``, ``torque_balance``, ``roll_moment``, ``pitch_moment``,
        ``lift_offset``, ``differential_pitch_moment``, and ``residuals`` (the CA's six
        target residuals of these loads).
    """
    per = []
    for rot, mo, w in zip(airloads, motion, dr, strict=True):
        mo = mo.all_blades()
        nb = mo.n_blades
        if rot.n_blades != nb:
            step = np.size(rot.psi) // nb
            base = rot.blade_mean()
            fields = {
                f: np.stack([np.roll(getattr(base, f)[0], -m * step, axis=0) for m in range(nb)])
                for f in LOAD_FIELDS
            }
            span = None
        else:
            fields = {f: getattr(rot, f) for f in LOAD_FIELDS}
            span = rot.span_force
        if not np.allclose(rot.r, mo.r) or np.size(rot.psi) != np.size(mo.psi):
            raise InputError("hifi airloads are not on the motion's grid", key="airloads")
        fr = np.asarray(mo.frame, float)  # (n_b, n_psi, n_r, 3 rows, 3)
        f = (
            fields["normal"][..., None] * fr[..., 2, :]
            + fields["chord_force"][..., None] * fr[..., 1, :]
        )
        if span is not None:
            f = f + span[..., None] * fr[..., 0, :]
        f = f * np.asarray(w, float)[None, None, :, None]
        p = np.asarray(mo.position, float)
        hub = np.asarray(mo.hub_position, float)
        F = f.sum(axis=(0, 2))  # (n_psi, 3)
        M_hub = np.cross(p - hub, f).sum(axis=(0, 2))
        M_o = np.cross(p, f).sum(axis=(0, 2))
        per.append(
            dict(
                F=F.mean(axis=0),
                M_hub=M_hub.mean(axis=0),
                M_o=M_o.mean(axis=0),
                Q=float(-mo.rotation_sign * M_hub[:, 2].mean()),
                s=mo.rotation_sign,
            )
        )
    W, R = float(weight), float(radius)
    lift = float(per[0]["F"][2] + per[1]["F"][2])
    total = per[0]["M_o"] + per[1]["M_o"]
    diff_roll = per[0]["s"] * per[0]["M_hub"][0] + per[1]["s"] * per[1]["M_hub"][0]
    out = {
        "lift_over_w0": lift / W,
        "torque_balance": (per[0]["Q"] - per[1]["Q"]) / (W * R),
        "roll_moment": float(total[0]) / (W * R),
        "pitch_moment": float(total[1]) / (W * R),
        "lift_offset": float(diff_roll / (lift * R)) if lift != 0 else float("nan"),
        "differential_pitch_moment": float(per[0]["M_hub"][1] - per[1]["M_hub"][1]) / (W * R),
        "thrust_n": [float(p["F"][2]) for p in per],
        "torque_nm": [p["Q"] for p in per],
    }
    out["residuals"] = [
        out["lift_over_w0"] - 1.0,
        out["torque_balance"],
        out["roll_moment"],
        out["pitch_moment"],
        float(diff_roll - lift_offset * lift * R) / (W * R),
        out["differential_pitch_moment"],
    ]
    return out


# --------------------------------------------------------------------------- the hifi model
def build_hifi(study, ca, name: str, options: dict | None = None):
    """The hifi airloads model ``name`` for a coupling with the CA ``ca``.

    A registered model class with a ``from_study(study, ca, **options)`` constructor is
    built with it; any other with the CA's airloads-model signature
    ``factory(sections, unsteady)`` on the CA's stations and tables.
    """
    import rotorcore.aero.lifting_line  # noqa: F401  (registers lifting_line)
    import rotorcore.hifi  # noqa: F401  (registers vortex_particle)

    try:
        factory = airloads_model(name)
    except InputError as exc:
        raise InputError(exc.detail, key="hifi.solver") from None
    opts = dict(options or {})
    if hasattr(factory, "from_study"):
        return factory.from_study(study, ca, **opts)
    return factory([(m.stations, m.airfoils) for m in ca.models], ca.unsteady, **opts)


def is_restartable(model) -> bool:
    """True for a time-marching hifi model (revolutions, state, write_state, read_state)."""
    return bool(getattr(model, "restartable", False))


# --------------------------------------------------------------------------- the steps
#: Coupling keys that decide only when the iteration stops, not what an iteration computes.
STOPPING_KEYS = (
    "max_iterations",
    "control_tolerance_deg",
    "airloads_tolerance",
    "delta_tolerance",
    "tip_tolerance_over_R",
)


def coupling_sha256(study) -> str:
    """SHA-256 of the configuration an iteration's files depend on.

    The whole configuration less the sweep and the control study, but with every model
    spec, each without its coupling's stopping keys (:data:`STOPPING_KEYS`): a changed
    tolerance or iteration count keeps the finished iterations valid (what they computed
    does not depend on it), while a changed physics, inflow, hifi solver or relaxation
    does not.
    """
    import hashlib

    import yaml

    raw = {k: v for k, v in study.raw.items() if k not in ("sweep", "control")}
    models = {}
    for name, m in ((study.raw.get("control") or {}).get("models") or {}).items():
        m = dict(m)
        m.pop("step_size_study", None)  # chooses closed-loop chains, not what a coupling computes
        if "coupling" in m:
            m["coupling"] = {
                k: v for k, v in dict(m["coupling"] or {}).items() if k not in STOPPING_KEYS
            }
        models[name] = m
    raw["models"] = models
    return hashlib.sha256(yaml.safe_dump(raw, sort_keys=True).encode()).hexdigest()


def study_provenance(study) -> dict:
    return {"config_sha256": study.config_sha256, "inputs_sha256": study.inputs_sha256}


def check_provenance(study, attrs: dict, path, rerun: str = "rerun the coupling") -> None:
    """Refuse a file made with another configuration than ``study``'s.

    A file is of this configuration when its ``config_sha256`` is the study's, or, for a
    coupling step's file, when its ``coupling_sha256`` is (:func:`coupling_sha256`: the
    keys that only say when a chain stops or what else the study runs left out).

    Raises
    ------
    InputError
        Naming the file and what to do (``rerun``).
    """
    if attrs.get("config_sha256") == study.config_sha256:
        return
    if attrs.get("coupling_sha256") != coupling_sha256(study):
        raise InputError(
            "made with another configuration (config_sha256 and coupling_sha256 differ from "
            f"this configuration's); {rerun}",
            file=str(path),
        )


_check_prov = check_provenance


def _read_ca(study, path):
    from rotorcore.io import read_result

    data, attrs = read_result(path)
    if attrs.get("kind") != "trim" or "coupling" not in data:
        raise InputError("not a coupling CA iteration file (ca_<k>.h5)", file=str(path))
    _check_prov(study, attrs, path)
    return data, attrs


def _read_hifi(study, path):
    from rotorcore.io import read_result

    data, attrs = read_result(path)
    if attrs.get("kind") != KIND_HIFI:
        raise InputError(f"not a coupling hifi file (kind {attrs.get('kind')!r})", file=str(path))
    _check_prov(study, attrs, path)
    return data, attrs


def _records(attrs) -> list:
    return json.loads(attrs.get("coupling_history_json", "[]"))


def _motion_of(group: dict, omega: float) -> BladeMotion:
    from rotorcore.ca.files import motion_from_data

    return BladeMotion(tuple(motion_from_data(group[n]) for n in ROTORS), omega)


def is_failed_record(attrs: dict) -> bool:
    """True for the attributes of a chain step that records a failure (:data:`FAILED_KINDS`)."""
    return attrs.get("kind") in FAILED_KINDS and "coupling_iteration" in attrs


def read_failed_record(path) -> dict | None:
    """The attributes of ``path`` when it is a failure record of a chain step, else None."""
    from rotorcore.io import read_attrs

    attrs = read_attrs(path)
    return attrs if is_failed_record(attrs) else None


def record_failure(study, out, k: int, kind: str, *, reason: str, message: str, records: list,
                   residual_history=()) -> dict:  # fmt: skip
    """Write ``out`` as the failure record of coupling iteration k (a point the study goes on
    without): kind ``trim_failed`` (the CA trim of iteration k did not converge;
    ``residual_history`` is the trim's, a row of target residuals per Newton iteration) or
    ``coupling_failed`` (iteration k is the last and the coupling has not converged;
    the history is the worst convergence measure / tolerance per iteration).

    The file holds the message, the reason and the residual history, the coupling's records
    (``coupling_history_json``: the iterations before k, and k itself for
    ``coupling_failed``), attributes ``converged = False``,
    ``coupling_converged = False``, ``coupling_failed_at = k``, and none of a trim result's
    datasets (no controls, ``z``, VI or airloads), so nothing reads it as a trim.

    Returns
    -------
    dict
        The record of iteration k: ``iteration``, ``converged`` (False), ``failed`` (the
        kind), ``reason``, ``message``.
    """
    from rotorcore.control.results import history_array
    from rotorcore.io import write_result

    if kind not in FAILED_KINDS:
        raise ValueError(f"not a failure kind: {kind!r}")
    if kind == KIND_COUPLING_FAILED and not residual_history:
        residual_history = [float(r.get("worst_ratio", math.nan)) for r in records]
    rec = {"iteration": int(k), "converged": False, "failed": kind, "reason": reason,
           "message": message}  # fmt: skip
    write_result(
        out,
        {
            "message": message,
            "reason": reason,
            "residual_history": history_array(list(residual_history)),
        },
        attrs={
            "converged": False,
            "coupling_converged": False,
            "coupling_iteration": int(k),
            "coupling_failed_at": int(k),
            "coupling_sha256": coupling_sha256(study),
            "coupling_history_json": json.dumps(records, default=float),
            "message": message,
            "reason": reason,
            "summary_json": json.dumps({"converged": False, "reason": reason}),
        },
        kind=kind,
        **study_provenance(study),
    )
    return rec


def carry_failure(src, dst, k: int) -> dict:
    """Copy the failure record ``src`` forward as the file of iteration k (atomically; it
    keeps its kind, reason and ``coupling_failed_at``).

    Returns
    -------
    dict
        The record of iteration k (as :func:`record_failure` gives it).
    """
    import shutil

    import h5py

    from rotorcore.io.hdf5 import atomic_path

    with atomic_path(dst) as tmp:
        shutil.copyfile(src, tmp)
        with h5py.File(tmp, "r+") as f:
            f.attrs["coupling_iteration"] = int(k)
            f.attrs["coupling_copied_from"] = Path(src).name
            attrs = {n: (v.decode() if isinstance(v, bytes) else v) for n, v in f.attrs.items()}
    return {
        "iteration": int(k),
        "converged": False,
        "failed": attrs["kind"],
        "reason": str(attrs.get("reason", "")),
        "message": str(attrs.get("message", "")),
    }


def ca_step(
    study,
    k: int,
    out,
    *,
    previous=None,
    hifi=None,
    settings: CouplingSettings | None = None,
    ca_settings=None,
    condition=None,
    final: bool = False,
    record_failed: bool = False,
):
    """CA trim of coupling iteration k: writes ``out`` (a trim result with a ``coupling`` group).

    Parameters
    ----------
    study : rotorcore.model.Study
    k : int
        Iteration (0: the CA alone).
    out : path
        ``ca_<k>.h5``.
    previous : path, optional
        ``ca_<k-1>.h5`` (k >= 1): warm start, and the reference of the convergence measures.
    hifi : path, optional
        ``hifi_<k>.h5`` (k >= 1): its delta is added to the CA's airloads.
    settings : CouplingSettings
    ca_settings : rotorcore.ca.CASettings, optional
    condition : rotorcore.model.FlightCondition, optional
    final : bool
        The last iteration of the coupling: not converged raises (nothing is written).
    record_failed : bool
        A chain the study can go on without (a Fig. 9 point): a CA trim that does not
        converge writes ``out`` as a ``trim_failed`` record, and ``final`` with the
        coupling not converged as a ``coupling_failed`` record (:func:`record_failure`),
        instead of raising; a failure record as ``previous`` is carried forward.

    A previous iteration that had converged is copied forward (the file of iteration
    k-1 renumbered k), so that a chain of a fixed number of steps ends on the
    converged iteration.

    Returns
    -------
    dict
        The history record of iteration k (``converged`` says whether the coupling has;
        a recorded failure has ``failed``, its kind).

    Raises
    ------
    ConvergenceError
        When the CA trim does not converge (nothing is written), unless ``record_failed``.
    CouplingNotConverged
        ``final`` and the coupling has not converged: the history (nothing is written),
        unless ``record_failed``.
    InputError
        A missing or foreign previous or hifi file; a failure record as ``previous``
        without ``record_failed``.
    """
    from rotorcore.ca.service import trim_case
    from rotorcore.response.periodic import psi_grid

    settings = settings or CouplingSettings()
    if k < 0:
        raise InputError(f"iteration must be >= 0, got {k}", key="--iteration")
    for flag, path in (("--previous", previous), ("--hifi", hifi)):
        if k >= 1 and path is None:
            what = f"ca_{k - 1}.h5" if flag == "--previous" else f"hifi_{k}.h5"
            raise InputError(f"iteration {k} needs {what}, got none", key=flag)
    records, delta, hdata = [], None, None
    if k >= 1:
        failed = _failed_previous(study, previous, hifi, k, record_failed)
        if failed is not None:
            return carry_failure(previous, out, k)
        pdata, pattrs = _read_ca(study, previous)
        hdata, hattrs = _read_hifi(study, hifi)
        if int(pattrs.get("coupling_iteration", -1)) != k - 1:
            raise InputError(f"expected iteration {k - 1}", file=str(previous))
        if int(hattrs.get("coupling_iteration", -1)) != k:
            raise InputError(f"expected iteration {k}", file=str(hifi))
        records = _records(pattrs)
        if pattrs.get("coupling_converged"):
            _copy_forward(previous, out, k)
            return records[-1]
        delta = airloads_from_data(hdata["delta"], file=str(hifi), key="delta")
    t0 = time.perf_counter()
    res = trim_case(
        study,
        condition,
        delta=delta,
        start=Path(previous) if previous is not None else None,
        settings=ca_settings,
    )
    if not res.converged and record_failed:
        return record_failure(
            study, out, k, KIND_TRIM_FAILED,
            reason=f"the CA trim of coupling iteration {k} did not converge",
            message=res.message, records=records, residual_history=res.residual_history,
        )  # fmt: skip
    res.raise_for_status()
    f_ca = ca_airloads(res)
    if delta is None:
        delta = zero_like(f_ca)
    coupled = add(f_ca, delta)
    motion = station_motion(res)
    x = np.asarray(res.trim.x, float)
    tips = tip_positions(res.data)
    radius = float(res.ca.radius)
    rec = {
        "iteration": k,
        "controls_deg": [math.degrees(v) for v in x],
        "ca_message": res.message,
        "ca_seconds": time.perf_counter() - t0,
    }
    if k >= 1:
        px = np.asarray(pdata["controls"]["values_rad"], float)
        pf = airloads_from_data(pdata["coupling"]["ca_airloads"], str(previous), "ca_airloads")
        pd = airloads_from_data(pdata["coupling"]["delta"], str(previous), "delta")
        ptips = tip_positions(pdata)
        d_ctrl = float(np.max(np.abs(x - px)))
        d_load = relative_rms_change(coupled, add(pf, pd), coupled)
        d_delta = relative_rms_change(delta, pd, coupled)
        d_tip = max(
            float(np.max(np.linalg.norm(a - b, axis=-1))) for a, b in zip(tips, ptips, strict=True)
        )
        ratios = {
            "controls": d_ctrl / settings.control_tolerance,
            "airloads": max(d_load.values()) / settings.airloads_tolerance,
            "delta": max(d_delta.values()) / settings.delta_tolerance,
            "tip": d_tip / radius / settings.tip_tolerance_over_r,
        }
        rec.update(
            control_change_deg=math.degrees(d_ctrl),
            airloads_change=d_load,
            delta_change=d_delta,
            tip_change_over_r=d_tip / radius,
            ratios=ratios,
            worst_ratio=max(ratios.values()),
            converged=bool(all(v < 1.0 for v in ratios.values())),
            hifi=json.loads(hattrs.get("coupling_hifi_json", "{}")),
        )
    else:
        rec.update(converged=False, worst_ratio=float("inf"))
    records = records + [rec]
    if final and not rec["converged"]:
        exc = CouplingNotConverged.after(records)
        if not record_failed:
            raise exc
        return record_failure(
            study, out, k, KIND_COUPLING_FAILED,
            reason=f"the coupling did not converge in {k} iterations",
            message=exc.message, records=records,
        )  # fmt: skip
    psi = psi_grid(res.ca.settings.n_psi)
    group = {
        "iteration": int(k),
        "ca_airloads": airloads_data(f_ca),
        "delta": airloads_data(delta),
        "station_motion": {n: _motion_group(m) for n, m in zip(ROTORS, motion, strict=True)},
        # the inflow the CA's airloads were computed with (total, per reference blade)
        "inflow": {
            n: np.asarray(a.lam, float) for n, a in zip(ROTORS, res.trim.solution.aero, strict=True)
        },
        "dr": {
            n: np.asarray(m.stations.dr, float) for n, m in zip(ROTORS, res.ca.models, strict=True)
        },
        "psi": psi,
        "settings_json": json.dumps(settings.as_dict()),
    }
    res.write(
        out,
        groups={"coupling": group},
        attrs={
            "coupling_iteration": int(k),
            "coupling_sha256": coupling_sha256(study),
            "coupling_converged": bool(rec["converged"]),
            "coupling_history_json": json.dumps(records, default=float),
            "omega_rad_s": float(res.ca.omega),
            "weight_n": float(study.weight),
            "radius_m": radius,
        },
    )
    return rec


def _failed_previous(study, previous, hifi, k: int, record_failed: bool):
    """The attributes of ``previous`` when it is a failure record (checked: this
    configuration, iteration k-1, and a hifi file of iteration k carried with it); None when
    it is a CA iteration file."""
    from rotorcore.io import read_attrs

    attrs = read_failed_record(previous)
    if attrs is None:
        return None
    if not record_failed:
        raise InputError(
            f"the coupling stopped there (kind {attrs['kind']}: {attrs.get('reason', '')})",
            file=str(previous),
        )
    _check_prov(study, attrs, previous)
    if int(attrs.get("coupling_iteration", -1)) != k - 1:
        raise InputError(f"expected iteration {k - 1}", file=str(previous))
    hattrs = read_attrs(hifi)
    if not is_failed_record(hattrs) or int(hattrs.get("coupling_iteration", -1)) != k:
        raise InputError(
            f"expected the failure record of iteration {k} carried from {Path(previous).name}",
            file=str(hifi),
        )
    return attrs


def _copy_forward(src, dst, k: int) -> None:
    """Copy a converged iteration file to iteration k (atomically; content unchanged)."""
    import shutil

    import h5py

    from rotorcore.io.hdf5 import atomic_path

    with atomic_path(dst) as tmp:
        shutil.copyfile(src, tmp)
        with h5py.File(tmp, "r+") as f:
            f.attrs["coupling_iteration"] = int(k)
            f.attrs["coupling_copied_from"] = Path(src).name


def _motion_group(m):
    from rotorcore.ca.files import motion_data

    return motion_data(m)


def hifi_step(
    study,
    model,
    k: int,
    ca_previous,
    out,
    *,
    state_in=None,
    state_out=None,
    settings: CouplingSettings | None = None,
    condition=None,
):
    """Hifi run of coupling iteration k on the CA of iteration k-1; writes ``out``.

    The model runs with the CA's blade motion at its stations (every blade), its
    operating condition and its inflow of iteration k-1; a time-marching model
    (``restartable``) marches the start-up revolutions from rest at k = 1 and one
    revolution (``settings.revolutions``) from ``state_in`` later, and its state goes to
    ``state_out``.  ``out`` holds the hifi airloads, the delta
    ``F_hifi(k) - F_CA(k-1)`` on the CA's grid, and the hifi loads' trim targets.

    Returns
    -------
    dict
        The hifi summary of the iteration (targets, revolutions).
    """
    from rotorcore.io import write_result

    settings = settings or CouplingSettings()
    if k < 1:
        raise InputError(f"hifi iterations start at 1, got {k}", key="--iteration")
    failed = read_failed_record(ca_previous)
    if failed is not None:
        return _hifi_carry_failure(study, failed, k, ca_previous, out, state_out)
    data, attrs = _read_ca(study, ca_previous)
    if int(attrs.get("coupling_iteration", -1)) != k - 1:
        raise InputError(f"expected the CA of iteration {k - 1}", file=str(ca_previous))
    if attrs.get("coupling_converged"):
        return _hifi_copy_forward(study, data, attrs, k, out, state_in, state_out)
    cond = condition if condition is not None else study.study_condition
    omega = float(attrs["omega_rad_s"])
    g = data["coupling"]
    motion = _motion_of(g["station_motion"], omega)
    inflow = [np.asarray(g["inflow"][n], float) for n in ROTORS]
    f_ca = airloads_from_data(g["ca_airloads"], str(ca_previous), "ca_airloads")
    op = operating_condition(study, cond, omega)
    opts = {}
    revs = None
    if is_restartable(model):
        if k > 1 and state_in is None:
            raise InputError(f"iteration {k} restarts from the state of {k - 1}", key="--restart")
        if state_out is None:
            raise InputError("a time-marching hifi model needs a state file", key="--state-out")
        revs = settings.startup_revolutions if k == 1 else settings.revolutions
        opts["revolutions"] = revs
        opts["state"] = model.read_state(state_in) if k > 1 else None
    t0 = time.perf_counter()
    f_hifi = model.evaluate(motion, op, inflow, **opts)
    seconds = time.perf_counter() - t0
    raw = difference(f_hifi, f_ca)
    delta = raw
    if settings.relaxation != 1.0:
        prev = airloads_from_data(g["delta"], str(ca_previous), "delta")
        w = settings.relaxation
        delta = Airloads(
            tuple(
                dataclasses.replace(
                    a, **{f: (1 - w) * getattr(p, f) + w * getattr(a, f) for f in LOAD_FIELDS}
                )
                for a, p in zip(raw, prev, strict=True)
            )
        )
    dr = [np.asarray(g["dr"][n], float) for n in ROTORS]
    tg = hifi_targets(f_hifi, motion, dr, attrs["weight_n"], attrs["radius_m"], cond.lift_offset)
    summary = {
        "iteration": k,
        "revolutions": revs,
        "model": getattr(model, "name", ""),
        "seconds": seconds,
        **tg,
    }
    prov = study_provenance(study)
    if is_restartable(model):
        model.write_state(state_out, **prov)
    elif state_out is not None:
        # a model without a state (lifting line, external code): a record saying so, so that
        # a workflow rule has the same files whatever the model
        write_result(
            state_out, {"model": str(getattr(model, "name", ""))},
            attrs={"restartable": False}, kind="hifi_state_none", **prov,
        )  # fmt: skip
    write_result(
        out,
        {
            "airloads": airloads_data(f_hifi),
            "delta": airloads_data(delta),
            "delta_unrelaxed": airloads_data(raw),
        },
        attrs={
            "coupling_iteration": int(k),
            "coupling_sha256": coupling_sha256(study),
            "coupling_hifi_json": json.dumps(summary, default=float),
        },
        kind=KIND_HIFI,
        **prov,
    )
    return summary


def _hifi_copy_forward(study, data, attrs, k, out, state_in, state_out) -> dict:
    """The hifi file of iteration k after a converged CA: the converged delta, no run."""
    import shutil

    from rotorcore.io import write_result
    from rotorcore.io.hdf5 import atomic_path

    g = data["coupling"]
    delta = airloads_from_data(g["delta"], key="delta")
    f_hifi = add(airloads_from_data(g["ca_airloads"], key="ca_airloads"), delta)
    summary = dict(_records(attrs)[-1].get("hifi", {}))
    summary.update(iteration=k, copied_forward=True, revolutions=0)
    if state_in is not None and state_out is not None:
        with atomic_path(state_out) as tmp:
            shutil.copyfile(state_in, tmp)
    write_result(
        out,
        {"airloads": airloads_data(f_hifi), "delta": airloads_data(delta)},
        attrs={
            "coupling_iteration": int(k),
            "coupling_sha256": coupling_sha256(study),
            "coupling_hifi_json": json.dumps(summary, default=float),
        },
        kind=KIND_HIFI,
        **study_provenance(study),
    )
    return summary


def _hifi_carry_failure(study, attrs, k, ca_previous, out, state_out) -> dict:
    """After a failure record of iteration k-1 (a chain that may fail): no run; ``out`` and
    ``state_out`` are the record carried forward to iteration k (nothing that reads as
    airloads or a state)."""
    _check_prov(study, attrs, ca_previous)
    if int(attrs.get("coupling_iteration", -1)) != k - 1:
        raise InputError(f"expected the CA of iteration {k - 1}", file=str(ca_previous))
    rec = carry_failure(ca_previous, out, k)
    if state_out is not None:
        carry_failure(ca_previous, state_out, k)
    return {"iteration": k, "failed": rec["failed"], "reason": rec["reason"], "revolutions": 0}


def operating_condition(study, cond, omega):
    from rotorcore.seam import OperatingCondition

    atm = study.atmosphere
    return OperatingCondition(
        speed=float(cond.speed),
        shaft_angle=float(cond.shaft_tilt),
        density=float(atm.density),
        speed_of_sound=float(atm.speed_of_sound),
        omega=float(omega),
    )


# --------------------------------------------------------------------------- the driver
@dataclass
class CouplingResult:
    """A converged coupling: its iteration count, history and last files."""

    iterations: int
    records: list
    ca_file: Path
    hifi_file: Path | None
    computed: list = field(default_factory=list)

    @property
    def delta(self) -> Airloads:
        """The converged delta airloads (on the CA's grid)."""
        from rotorcore.io import read_result

        data, _ = read_result(self.ca_file)
        return airloads_from_data(data["coupling"]["delta"], str(self.ca_file), "delta")


def _done(study, path, k) -> bool:
    """True when ``path`` is a finished step of iteration k of this configuration."""
    from rotorcore.io import read_attrs

    if not Path(path).is_file():
        return False
    try:
        attrs = read_attrs(path)
    except InputError:
        return False
    return (
        attrs.get("config_sha256") == study.config_sha256
        and int(attrs.get("coupling_iteration", -1)) == k
    )


def couple(
    study,
    model,
    workdir,
    settings: CouplingSettings | None = None,
    *,
    ca_settings=None,
    condition=None,
    progress=None,
) -> CouplingResult:
    """Loose coupling to convergence, iteration by iteration, through the files of ``workdir``.

    Finished iterations (files of this configuration and iteration) are not redone.

    Parameters
    ----------
    study : rotorcore.model.Study
    model : hifi airloads model (:func:`build_hifi`)
    workdir : path
    settings : CouplingSettings
    ca_settings : rotorcore.ca.CASettings, optional
    condition : rotorcore.model.FlightCondition, optional
    progress : callable, optional
        ``progress(record)`` after every CA step.

    Returns
    -------
    CouplingResult

    Raises
    ------
    CouplingNotConverged
        With the history, when ``settings.max_iterations`` do not converge.
    """
    from rotorcore.io import read_attrs

    settings = settings or CouplingSettings()
    wd = Path(workdir)
    wd.mkdir(parents=True, exist_ok=True)
    computed = []
    kw = dict(settings=settings, ca_settings=ca_settings, condition=condition)
    if not _done(study, ca_file(wd, 0), 0):
        ca_step(study, 0, ca_file(wd, 0), **kw)
        computed.append(("ca", 0))
    for k in range(1, settings.max_iterations + 1):
        prev = ca_file(wd, k - 1)
        attrs = read_attrs(prev)
        if attrs.get("coupling_converged"):
            recs = json.loads(attrs["coupling_history_json"])
            return CouplingResult(k - 1, recs, prev, hifi_file(wd, k - 1), computed)
        if not _done(study, hifi_file(wd, k), k):
            hifi_step(
                study,
                model,
                k,
                prev,
                hifi_file(wd, k),
                state_in=state_file(wd, k - 1) if k > 1 else None,
                state_out=state_file(wd, k),
                settings=settings,
                condition=condition,
            )
            computed.append(("hifi", k))
        if not _done(study, ca_file(wd, k), k):
            final = k == settings.max_iterations
            rec = ca_step(
                study, k, ca_file(wd, k), previous=prev, hifi=hifi_file(wd, k), final=final, **kw
            )
            computed.append(("ca", k))
            if progress is not None:
                progress(rec)
    last = ca_file(wd, settings.max_iterations)
    attrs = read_attrs(last)
    recs = json.loads(attrs["coupling_history_json"])
    k = settings.max_iterations
    if attrs.get("coupling_converged"):
        return CouplingResult(k, recs, last, hifi_file(wd, k), computed)
    raise CouplingNotConverged.after(recs)


# --------------------------------------------------------------------------- results
HISTORY_TARGETS = (
    "lift_over_w0",
    "torque_balance",
    "roll_moment",
    "pitch_moment",
    "lift_offset",
    "differential_pitch_moment",
)


def history_rows(records: list, control_names) -> list[dict]:
    """One flat row per iteration record (the CSV of :func:`write_results`, Fig. 7).

    Columns: iteration, the six trim controls (deg), the control change (deg), the
    relative airloads and delta changes of N' and M', the tip change / R, the worst
    measure / tolerance, converged, and the hifi loads' trim targets (W0, W0 R).
    """
    rows = []
    for rec in records:
        row = {"iteration": int(rec["iteration"])}
        for name, v in zip(control_names, rec["controls_deg"], strict=True):
            row[f"{name}_deg"] = float(v)
        row["control_change_deg"] = rec.get("control_change_deg", math.nan)
        for key in ("airloads_change", "delta_change"):
            for f in ("normal", "moment"):
                row[f"{key}_{f}"] = rec.get(key, {}).get(f, math.nan)
        row["tip_change_over_R"] = rec.get("tip_change_over_r", math.nan)
        row["worst_ratio"] = rec.get("worst_ratio", math.nan)
        row["converged"] = bool(rec.get("converged", False))
        h = rec.get("hifi", {})
        for t in HISTORY_TARGETS:
            row[f"hifi_{t}"] = h.get(t, math.nan)
        row["ca_seconds"] = rec.get("ca_seconds", math.nan)
        row["hifi_seconds"] = h.get("seconds", math.nan)
        rows.append(row)
    return rows


def write_results(study, last_ca, last_state, *, baseline=None, delta=None, state=None,
                  history=None, history_csv=None) -> dict:  # fmt: skip
    """The results of a converged coupling chain from its last files.

    Parameters
    ----------
    study : rotorcore.model.Study
    last_ca : path
        ``ca_<K>.h5``, the chain's last CA file (converged, or copied forward from the
        converged iteration).
    last_state : path or None
        ``hifi_<K>_state.h5``, the hifi state of the converged iteration (copied forward
        with it).
    baseline : path, optional
        The converged CA trim: a copy of ``last_ca`` (a trim result file that warm starts
        and baselines accept; its ``coupling`` group holds the delta).
    delta : path, optional
        The converged delta airloads as a section-frame delta-airloads file
        (:func:`rotorcore.ca.files.write_section_delta_airloads`; ``rotorcore trim
        --delta`` reads it).
    state : path, optional
        A copy of ``last_state``.
    history, history_csv : path, optional
        The iteration records (JSON) and :func:`history_rows` (CSV).

    Returns
    -------
    dict
        ``iterations`` (of the converged iteration), ``converged_at`` and the records.

    Raises
    ------
    InputError
        ``last_ca`` is not a converged coupling file of this configuration.
    """
    import shutil

    from rotorcore.ca.files import write_section_delta_airloads
    from rotorcore.control.results import write_csv
    from rotorcore.io import write_json_atomic
    from rotorcore.io.hdf5 import atomic_path

    data, attrs = _read_ca(study, last_ca)
    if not attrs.get("coupling_converged"):
        raise InputError("the coupling has not converged in this file", file=str(last_ca))
    records = _records(attrs)
    converged_at = int(records[-1]["iteration"])
    if baseline is not None:
        with atomic_path(baseline) as tmp:
            shutil.copyfile(last_ca, tmp)
    if delta is not None:
        d = airloads_from_data(data["coupling"]["delta"], str(last_ca), "delta")
        loads, rr = {}, {}
        for name, rot in zip(ROTORS, d, strict=True):
            b = rot.blade_mean()
            loads[name] = tuple(np.asarray(getattr(b, f)[0], float).T for f in LOAD_FIELDS)
            rr[name] = np.asarray(b.r, float)
        psi = np.asarray(d[0].psi, float)
        write_section_delta_airloads(
            delta,
            study.rotor_system.name,
            float(attrs["radius_m"]),
            rr,
            psi,
            loads,
            **study_provenance(study),
        )
    if state is not None and last_state is not None:
        with atomic_path(state) as tmp:
            shutil.copyfile(last_state, tmp)
    out = {
        "status": "converged",
        "converged_at": converged_at,
        "iterations": int(attrs["coupling_iteration"]),
        "control_names": [str(n) for n in data["controls"]["names"]],
        "records": records,
    }
    if history is not None:
        write_json_atomic(history, out)
    if history_csv is not None:
        write_csv(history_csv, history_rows(records, out["control_names"]))
    return out
