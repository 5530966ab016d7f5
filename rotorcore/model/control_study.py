"""Settings of the control study: the ``sweep`` and ``control`` sections of the configuration.

:func:`load_control_study` turns the validated sections into a frozen
:class:`ControlStudy` (radians inside), applies the per-profile overrides
(``control.profile_overrides.<profile>``: each key given there replaces that
key of its section) and makes the checks a schema cannot express:

* at least one sweep amplitude is > 0 deg (0 deg is the baseline trim);
* every harmonic combination is non-empty and names only harmonics that
  the sweep identifies;
* every step size is > 0 and the closed loop's ``max_steps >= 1``;
* no sweep amplitude or authority exceeds the analysis' IBC authority
  (``analysis.ibc_authority_deg``), so that every trim of the study is
  admissible.

The Snakefile (through :func:`rotorcore.model.load_study`) and every
``rotorcore`` verb read the same object, so both refuse the same input
before any computation.

Step sizes (seed eq. 12) are given either as an absolute ``alpha``
(rad^2 per unit of the nondimensional cost J) or as ``alpha_over_bound``,
a fraction of the gradient rule's stability bound ``2 / lambda_max`` of
``T^T W_z T + W_theta`` (:func:`rotorcore.control.stability_bound`), which
is known only once ``T`` is identified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from rotorcore.errors import InputError
from rotorcore.model.harmonics import check_harmonics, format_combination, parse_combination

#: Diagonal of W_z, seed paper eq. 18 (F_y, M_x, M_z weighted zero: they
#: cancel between the counter-rotating rotors).
W_Z_EQ18_DIAG: tuple[float, ...] = (0.5, 0.0, 1.0, 0.0, 1.0, 0.0, 0.5, 0.0, 1.0, 0.0, 1.0, 0.0)

#: Overridable sections of ``control`` (see ``profile_overrides``).
_OVERRIDABLE = ("open_loop", "closed_loop", "combinations")


@dataclass(frozen=True)
class StepSize:
    """A closed-loop step size: absolute (rad^2) or a fraction of the stability bound.

    Attributes
    ----------
    value : float
        ``alpha`` (rad^2 per unit J) when ``relative`` is False, else
        ``alpha / alpha_max``.
    relative : bool
    """

    value: float
    relative: bool

    @property
    def label(self) -> str:
        """File-name label: ``b0.7`` (fraction of the bound) or ``a0.01`` (absolute)."""
        return f"{'b' if self.relative else 'a'}{self.value:g}"

    @classmethod
    def from_label(cls, label: str) -> StepSize:
        """Inverse of :attr:`label`."""
        try:
            kind, value = label[0], float(label[1:])
        except (IndexError, ValueError):
            kind, value = "", float("nan")
        if kind not in "ab" or not (math.isfinite(value) and value > 0):
            raise InputError(
                f"expected a step-size label like 'b0.7' or 'a0.01' with a value > 0, "
                f"got {label!r}",
                key="alpha",
            )
        return cls(value, kind == "b")

    def resolve(self, alpha_max: float) -> float:
        """The step size in rad^2 given the bound ``alpha_max`` (rad^2)."""
        return self.value * alpha_max if self.relative else self.value


@dataclass(frozen=True)
class ModelSpec:
    """A model of the study (the ``{model}`` wildcard): which aerodynamics trims its cases.

    Attributes
    ----------
    name : str
    aerodynamics : str
        ``"ca"``: the comprehensive analysis alone; ``"lc"``: loosely coupled with the
        hifi solver (delta airloads iterated between the two).
    inflow : str or None
        Inflow model of this model's trims (None: ``analysis.inflow``).
    delta_airloads : str or None
        Frozen delta-airloads file added to every trim (``ca`` only; absolute path).
    hifi : dict
        ``solver`` (registered airloads-model name) and its ``options`` (``lc`` only).
    coupling : dict
        The ``coupling`` entry of an ``lc`` model (iterations, revolutions, tolerances;
        :class:`rotorcore.coupling.CouplingSettings` reads it).
    step_size_study : dict of tuple to tuple of StepSize, or None
        This model's step-size study, in place of ``control.closed_loop.step_size_study``
        (None: that one).
    """

    name: str
    aerodynamics: str = "ca"
    inflow: str | None = None
    delta_airloads: str | None = None
    hifi: dict = field(default_factory=dict)
    coupling: dict = field(default_factory=dict)
    step_size_study: dict | None = None

    @property
    def inputs(self) -> tuple[str, ...]:
        """Files the model's trims read (so that the workflow tracks them)."""
        return (self.delta_airloads,) if self.delta_airloads else ()

    def as_dict(self) -> dict:
        """JSON-ready view (the configuration's keys)."""
        out = {"aerodynamics": self.aerodynamics}
        if self.inflow:
            out["inflow"] = self.inflow
        if self.delta_airloads:
            out["delta_airloads"] = self.delta_airloads
        if self.aerodynamics == "lc":
            out["hifi"] = dict(self.hifi)
            out["coupling"] = dict(self.coupling)
        # step_size_study is not here: it chooses chains, not what a trim computes (a rule
        # param of the model's trims must not change with it); ControlStudy.as_dict has it.
        return out


def model_spec(name: str, m: dict, base_dir, file: str = "") -> ModelSpec:
    """A :class:`ModelSpec` from its validated configuration entry ``control.models.<name>``.

    Raises
    ------
    InputError
        An ``lc`` model without ``hifi``, or a ``ca`` model with ``hifi``/``coupling``, or
        delta airloads on an ``lc`` model (it computes its own).
    """
    from pathlib import Path

    key = f"control.models.{name}"
    aero = m["aerodynamics"]
    if aero == "lc" and "hifi" not in m:
        raise InputError("an lc model needs its hifi solver", file=file, key=f"{key}.hifi")
    if aero == "ca":
        for k in ("hifi", "coupling"):
            if k in m:
                raise InputError(f"'{k}' is for lc models only", file=file, key=f"{key}.{k}")
    if aero == "lc" and "delta_airloads" in m:
        raise InputError(
            "an lc model computes its delta airloads; give them to a ca model",
            file=file,
            key=f"{key}.delta_airloads",
        )
    delta = m.get("delta_airloads")
    if delta is not None:
        delta = str((Path(base_dir) / delta).resolve())
    c = m.get("coupling", {})
    return ModelSpec(
        name=name,
        aerodynamics=aero,
        inflow=m.get("inflow"),
        delta_airloads=delta,
        hifi=dict(m.get("hifi", {})),
        coupling=dict(c),
    )


@dataclass(frozen=True)
class ControlStudy:
    """The control study's settings (angles in radians).

    Attributes
    ----------
    harmonics : tuple of int
        Layout of the control vector (seed eq. 15).
    amplitudes_deg, phases_deg : tuple of float (deg)
        Sweep grid (degrees: they name the sweep's files); zero amplitudes
        are dropped (the baseline is the zero case).
    models : dict of str to ModelSpec
    w_z_diag : tuple of float, length 12
        Diagonal of ``W_z`` (seed eq. 18).
    w_theta, w_dtheta : float (per rad^2)
        ``W_theta = w_theta I`` (eq. 17), ``W_dtheta = w_dtheta I``.
    combinations : tuple of tuple of int
        Open-loop combinations.
    open_loop_authority, sweep_check_authority : float (rad)
    rule : str
        ``"gradient"`` or ``"deterministic"``.
    closed_loop_authority : float (rad)
    max_steps : int
    vi_rtol : float
    dtheta_tol : float or None (rad)
    stationarity_tol : float or None (rad)
        The chains' convergence test (:class:`rotorcore.control.closed_loop.ConvergenceTest`).
    chains : dict of tuple to StepSize
        The chosen step size of each closed-loop combination.
    step_size_study : dict of tuple to tuple of StepSize
    parametric_combination : tuple of int or None
    phase_offsets_deg, amplitude_factors : tuple of float
    disk_combination : tuple of int or None
    """

    harmonics: tuple[int, ...]
    amplitudes_deg: tuple[float, ...]
    phases_deg: tuple[float, ...]
    models: dict = field(default_factory=dict)
    w_z_diag: tuple[float, ...] = W_Z_EQ18_DIAG
    w_theta: float = 1e-4
    w_dtheta: float = 0.0
    combinations: tuple[tuple[int, ...], ...] = ()
    open_loop_authority: float = math.radians(3.0)
    sweep_check_authority: float = math.radians(2.0)
    rule: str = "gradient"
    closed_loop_authority: float = math.radians(3.0)
    max_steps: int = 20
    vi_rtol: float | None = 2e-3
    dtheta_tol: float | None = math.radians(0.005)
    stationarity_tol: float | None = None
    chains: dict = field(default_factory=dict)
    step_size_study: dict = field(default_factory=dict)
    parametric_combination: tuple[int, ...] | None = None
    phase_offsets_deg: tuple[float, ...] = ()
    amplitude_factors: tuple[float, ...] = ()
    disk_combination: tuple[int, ...] | None = None

    # ---- derived -------------------------------------------------------------
    def sweep_labels(self) -> list[str]:
        """Case names ``{n}P_a{A}_p{Phi}`` (deg), harmonic, then phase, then amplitude."""
        return [
            f"{n}P_a{a:g}_p{p:g}"
            for n in self.harmonics
            for p in self.phases_deg
            for a in self.amplitudes_deg
        ]

    def chain_label(self, step: StepSize | None) -> str:
        """Directory label of a chain: the step size, or ``det`` for the deterministic rule."""
        return "det" if self.rule == "deterministic" or step is None else step.label

    def chain_runs(self) -> list[tuple[str, str]]:
        """Every (combination, step label) chain of the study, chosen and step-size study."""
        out = []
        for combo, step in self.chains.items():
            out.append((format_combination(combo), self.chain_label(step)))
        if self.rule == "gradient":
            for combo, steps in self.step_size_study.items():
                for s in steps:
                    out.append((format_combination(combo), s.label))
        seen, uniq = set(), []
        for item in out:
            if item not in seen:
                seen.add(item)
                uniq.append(item)
        return uniq

    def step_sizes(self, model: str | None = None) -> dict:
        """The step-size study of ``model`` (its own, else ``closed_loop.step_size_study``)."""
        spec = self.models.get(model) if model is not None else None
        if spec is not None and spec.step_size_study is not None:
            return spec.step_size_study
        return self.step_size_study

    def chosen_chains(self) -> list[tuple[str, str]]:
        """(combination, step label) of the chosen chain of each closed-loop combination."""
        return [(format_combination(c), self.chain_label(s)) for c, s in self.chains.items()]

    def parametric_labels(self) -> list[str]:
        """Trims of the parametric check: ``phase{offset}`` and ``amp{factor}``."""
        if self.parametric_combination is None:
            return []
        out = ["amp1"]
        out += [f"phase{d:+g}" for d in self.phase_offsets_deg if d != 0]
        out += [f"amp{f:g}" for f in self.amplitude_factors if f != 1]
        return out

    def as_dict(self) -> dict:
        """JSON-ready view (degrees where the configuration has degrees)."""
        return {
            "harmonics": list(self.harmonics),
            "amplitudes_deg": list(self.amplitudes_deg),
            "phases_deg": list(self.phases_deg),
            "models": {k: m.as_dict() for k, m in self.models.items()},
            "w_z_diag": list(self.w_z_diag),
            "w_theta": self.w_theta,
            "w_dtheta": self.w_dtheta,
            "combinations": [format_combination(c) for c in self.combinations],
            "open_loop_authority_deg": math.degrees(self.open_loop_authority),
            "sweep_check_authority_deg": math.degrees(self.sweep_check_authority),
            "rule": self.rule,
            "closed_loop_authority_deg": math.degrees(self.closed_loop_authority),
            "max_steps": self.max_steps,
            "vi_rtol": self.vi_rtol,
            "dtheta_tol_deg": None if self.dtheta_tol is None else math.degrees(self.dtheta_tol),
            "stationarity_deg": (
                None if self.stationarity_tol is None else math.degrees(self.stationarity_tol)
            ),
            "chains": {format_combination(c): s.label for c, s in self.chains.items()},
            "step_size_study": {
                format_combination(c): [s.label for s in v] for c, v in self.step_size_study.items()
            },
            "model_step_size_study": {
                name: {
                    format_combination(c): [s.label for s in v]
                    for c, v in m.step_size_study.items()
                }
                for name, m in self.models.items()
                if m.step_size_study is not None
            },
        }


def _steps(d: dict, key: str, many: bool):
    ((kind, value),) = d.items()
    rel = kind == "alpha_over_bound"
    values = value if many else [value]
    out = []
    for v in values:
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError(f"step size must be a number > 0, got {v!r}", key=f"{key}.{kind}")
        out.append(StepSize(float(v), rel))
    return tuple(out) if many else out[0]


def _combo(text, key: str, harmonics: tuple[int, ...], file: str) -> tuple[int, ...]:
    if isinstance(text, str) and not text.strip():
        raise InputError(
            "empty harmonic combination (expected e.g. '3P' or '2P+4P')", file=file, key=key
        )
    try:
        combo = parse_combination(text, key=key)
    except InputError as exc:
        raise InputError(exc.detail, file=file, key=key) from None
    missing = [n for n in combo if n not in harmonics]
    if missing:
        raise InputError(
            f"combination {text!r} names harmonic(s) {', '.join(f'{n}P' for n in missing)} "
            f"that the sweep does not identify (sweep.harmonics = {list(harmonics)})",
            file=file,
            key=key,
        )
    return combo


def merged_control_section(data: dict, profile: str) -> dict:
    """``data['control']`` with ``profile_overrides[profile]`` applied (a plain dict)."""
    ctrl = dict(data.get("control", {}))
    over = ctrl.pop("profile_overrides", {}).get(profile, {})
    for section, value in over.items():
        if isinstance(value, dict) and isinstance(ctrl.get(section), dict):
            ctrl[section] = {**ctrl[section], **value}
        else:
            ctrl[section] = value
    return ctrl


def load_control_study(data: dict, file: str = "", base_dir=".") -> ControlStudy | None:
    """The control study of a validated configuration (``None`` without ``sweep``/``control``).

    Parameters
    ----------
    data : dict
        The configuration after schema validation (``profile`` set).
    file : str
        Named in error messages.
    base_dir : str or Path
        Folder of the configuration file (model files are relative to it).

    Raises
    ------
    InputError
        See the module docstring.
    """
    if "sweep" not in data and "control" not in data:
        return None
    if "sweep" not in data or "control" not in data:
        missing = "sweep" if "sweep" not in data else "control"
        raise InputError(
            "the control study needs both 'sweep' and 'control' sections", file=file, key=missing
        )
    sw = data["sweep"]
    try:
        hs = check_harmonics(sw["harmonics"], key="sweep.harmonics")
    except InputError as exc:
        raise InputError(exc.detail, file=file, key="sweep.harmonics") from None
    amps = [float(a) for a in sw["amplitudes_deg"]]
    if not any(a > 0 for a in amps):
        raise InputError(
            f"the sweep needs at least one amplitude > 0 deg (0 deg is the baseline), got {amps}",
            file=file,
            key="sweep.amplitudes_deg",
        )
    if any(a < 0 or not math.isfinite(a) for a in amps):
        raise InputError(
            f"amplitudes must be finite and >= 0 deg, got {amps}",
            file=file,
            key="sweep.amplitudes_deg",
        )
    phases = [float(p) for p in sw["phases_deg"]]
    if not phases or any(not 0 <= p < 360 for p in phases):
        raise InputError(
            f"phases must lie in [0, 360) deg, got {phases}", file=file, key="sweep.phases_deg"
        )
    authority = float(data.get("analysis", {}).get("ibc_authority_deg", 3.0))

    def within(value_deg, key):
        if value_deg > authority * (1 + 1e-12):
            raise InputError(
                f"{value_deg:g} deg exceeds the analysis' IBC authority "
                f"(analysis.ibc_authority_deg = {authority:g} deg)",
                file=file,
                key=key,
            )
        return math.radians(value_deg)

    within(max(amps), "sweep.amplitudes_deg")
    ctrl = merged_control_section(data, data.get("profile", "default"))
    models = {}
    for name, m in ctrl["models"].items():
        models[name] = model_spec(name, m, base_dir, file)
        if "step_size_study" in m:
            own = {}
            for c, spec in m["step_size_study"].items():
                key = f"control.models.{name}.step_size_study.{c}"
                own[_combo(c, key, hs, file)] = _steps(spec, key, many=True)
            models[name] = replace(models[name], step_size_study=own)
    w = ctrl.get("weights", {})
    combos = tuple(
        _combo(c, f"control.combinations.{i}", hs, file) for i, c in enumerate(ctrl["combinations"])
    )
    if not combos:
        raise InputError(
            "expected at least one harmonic combination", file=file, key="control.combinations"
        )
    ol = ctrl.get("open_loop", {})
    cl = ctrl["closed_loop"]
    max_steps = cl.get("max_steps", 20)
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise InputError(
            f"expected an integer >= 1, got {max_steps!r}",
            file=file,
            key="control.closed_loop.max_steps",
        )
    conv = cl.get("convergence", {})
    chains = {}
    for c, spec in cl.get("chains", {}).items():
        key = f"control.closed_loop.chains.{c}"
        chains[_combo(c, key, hs, file)] = _steps(spec, key, many=False)
    study = {}
    for c, spec in cl.get("step_size_study", {}).items():
        key = f"control.closed_loop.step_size_study.{c}"
        study[_combo(c, key, hs, file)] = _steps(spec, key, many=True)
    pc = ctrl.get("parametric_check")
    p_combo = None
    if pc:
        key = "control.parametric_check.combination"
        p_combo = _combo(pc["combination"], key, hs, file)
        if len(p_combo) != 1:
            raise InputError(
                f"the parametric check varies one harmonic, got {pc['combination']!r}",
                file=file,
                key=key,
            )
        if p_combo not in chains:
            raise InputError(
                f"{pc['combination']!r} has no closed-loop chain (control.closed_loop.chains)",
                file=file,
                key=key,
            )
    d_combo = None
    if ctrl.get("disk_combination"):
        key = "control.disk_combination"
        d_combo = _combo(ctrl["disk_combination"], key, hs, file)
        if d_combo not in chains:
            raise InputError(
                f"{ctrl['disk_combination']!r} has no closed-loop chain "
                "(control.closed_loop.chains)",
                file=file,
                key=key,
            )
    # The chains' convergence test (rotorcore.control.closed_loop.ConvergenceTest): the
    # stationarity test when stationarity_deg is given (the default configuration), else the
    # change between steps (vi_rtol or dtheta_tol_deg).
    if "stationarity_deg" in conv and "dtheta_tol_deg" in conv:
        raise InputError(
            "give stationarity_deg (the controller's fixed point) or dtheta_tol_deg "
            "(the change between steps), not both",
            file=file,
            key="control.closed_loop.convergence",
        )
    if "stationarity_deg" in conv:
        stationarity_tol, dtheta_tol = math.radians(conv["stationarity_deg"]), None
    else:
        stationarity_tol, dtheta_tol = None, math.radians(conv.get("dtheta_tol_deg", 0.005))
    return ControlStudy(
        harmonics=hs,
        amplitudes_deg=tuple(a for a in amps if a > 0),
        phases_deg=tuple(phases),
        models=models,
        w_z_diag=tuple(float(v) for v in w.get("w_z_diag", W_Z_EQ18_DIAG)),
        w_theta=float(w.get("w_theta", 1e-4)),
        w_dtheta=float(w.get("w_dtheta", 0.0)),
        combinations=combos,
        open_loop_authority=within(ol.get("authority_deg", 3.0), "control.open_loop.authority_deg"),
        sweep_check_authority=within(
            ol.get("sweep_check_authority_deg", 2.0), "control.open_loop.sweep_check_authority_deg"
        ),
        rule=cl.get("rule", "gradient"),
        closed_loop_authority=within(
            cl.get("authority_deg", 3.0), "control.closed_loop.authority_deg"
        ),
        max_steps=int(max_steps),
        vi_rtol=conv.get("vi_rtol", 2e-3),
        dtheta_tol=dtheta_tol,
        stationarity_tol=stationarity_tol,
        chains=chains,
        step_size_study=study,
        parametric_combination=p_combo,
        phase_offsets_deg=tuple(float(v) for v in (pc or {}).get("phase_offsets_deg", [])),
        amplitude_factors=tuple(float(v) for v in (pc or {}).get("amplitude_factors", [])),
        disk_combination=d_combo,
    )
