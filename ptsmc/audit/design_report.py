"""``ptsmc design`` from a data folder: the design, its gains.toml, and the design beside the paper's.

:func:`design_for` reads what the design needs from a data folder (the arm, the reference, the
scenarios, the error box of ``thresholds.toml``, ``design.toml``) and runs
:func:`ptsmc.analysis.design.design_gains`. :func:`design_comparison` sets the designed gains
beside the data folder's own (gains.toml [proposed], the paper's Remark 3 in the packaged set) on
the same arm: every condition of the design with its margin, the boundary-layer certificate, and
the four paper scenarios and ``digital`` simulated as ``reproduce`` simulates them (RMS error
after the transient, peak torque, the ledger's chattering index through the
``actuator_bandwidth`` of ``thresholds.toml``). :func:`gains_toml` is the written file (each value
with the condition that set it) and :func:`write_design` writes it, with the data folder's other
files beside it where they are missing, so that ``--data`` runs it at once.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import tempfile
import textwrap
import tomllib
from pathlib import Path

import numpy as np

from ptsmc.analysis.design import (
    DESIGN_FILE,
    DesignDefaults,
    GainDesign,
    arm_gain_margin,
    boundary_layer_certificates,
    check_conditions,
    design_gains,
    design_problem,
    load_design_defaults,
)
from ptsmc.audit.ledger import Thresholds
from ptsmc.audit.reproduce import DIGITAL_SCENARIO, DIGITAL_SUBSTEPS
from ptsmc.errors import DataError, InputTypeError, OutputError
from ptsmc.problem.dataset import (
    DATA_FILES,
    Dataset,
    check_dataset,
    check_plausible_overrides,
    load_dataset,
    packaged_data_folder,
)
from ptsmc.problem.plausibility import BOUNDS_FILE
from ptsmc.simulation.rows import Row
from ptsmc.simulation.steps import DEFAULT_DT

__all__ = ["GAINS_NAME", "design_for", "design_comparison", "rate_tradeoff", "gains_toml",
           "companion_files", "companion_plan", "write_design", "format_report", "report_json"]

#: the name ``--data`` reads the gains from: the only name ``--out`` may give
GAINS_NAME = "gains.toml"
#: the most RK4 steps a compared run may take (a rate of some 100 kHz would need more: it is
#: left out of the report with a note, the design stands)
_MAX_REPORT_STEPS = 2e6
#: the comparison's metrics (per joint) and their display: name -> (label, unit, factor)
_METRICS = {"rms": ("RMS e", "mrad", 1e3), "peak_tau": ("peak |tau|", "N m", 1.0),
            "chattering": ("chattering", "N m/s", 1.0)}


def design_for(data: Dataset, *, rate: float | None = None, delay: int | None = None,
               error_box=None, torque_limit=None, defaults: DesignDefaults | None = None,
               certificate: bool = True) -> GainDesign:
    """Design the gains of eq. (8) for a data folder's arm at the stated rate, delay and limits.

    Parameters
    ----------
    data : Dataset
        The arm, reference, scenarios and the gains to start from (``[proposed]``).
    rate : float, optional
        Sample rate [Hz]; None: the continuous-time law.
    delay : {0, 1}, optional
        Computation delay [samples]; required with ``rate``.
    error_box : pair of float, optional
        ``(e_max, de_max)`` [rad, rad/s]; default the data folder's ``thresholds.toml``
        ``[error_box]``.
    torque_limit : pair of float, optional
        Actuator limits [N m]; default none.
    defaults : DesignDefaults, optional
        The criteria, margins and grids; default the data folder's ``design.toml`` (or the
        packaged one, :func:`ptsmc.analysis.design.load_design_defaults`).
    certificate : bool
        Compute the boundary-layer certificate.

    Returns
    -------
    GainDesign

    Raises
    ------
    InputError
        A value out of range (the rate and the limits also meet ``bounds.toml``).
    InfeasibleError
        No gains meet every condition (one line: which, and by how much).
    """
    data = check_dataset(data)
    if defaults is None:
        defaults = load_design_defaults(data.folder)
    elif not isinstance(defaults, DesignDefaults):
        raise InputTypeError(f"defaults must be a DesignDefaults, got {type(defaults).__name__}")
    if error_box is None:
        th = Thresholds.from_data(data.folder)
        error_box = (th.e_max, th.de_max)
    if rate is not None and isinstance(rate, int | float) and not isinstance(rate, bool) \
            and math.isfinite(rate) and rate > 0:
        check_plausible_overrides({"control_period": 1.0 / rate}, data, where="rate (as "
                                  "control_period = 1 / rate)")
    if torque_limit is not None:
        check_plausible_overrides({"torque_limit": list(torque_limit)}, data,
                                  where="torque_limit")
    problem = design_problem(data.plant, data.reference, data.scenarios, error_box=error_box,
                             rate=rate, delay=delay, torque_limit=torque_limit,
                             cover=defaults.cover)
    design = design_gains(problem, data.controller("proposed"), defaults,
                          certificate=certificate)
    law = design.law
    check_plausible_overrides({"kp": list(law.kp), "h": list(law.h), "c": list(law.c),
                               "phi": law.phi}, data, section="gains.proposed",
                              where="the designed gains")
    return design


def _scenarios_compared(data: Dataset, design: GainDesign) -> dict:
    """Return the paper's four, ``digital`` if the folder has it, ``hardware`` if a rate is stated.

    ``hardware`` is the nominal task on the design's rate, delay and torque limits with exact
    measurements: what the conditions cover (``digital`` adds the folder's encoders).
    """
    from ptsmc.analysis.digital import sampled

    out = dict(data.paper_scenarios)
    if DIGITAL_SCENARIO in data.scenarios:
        out[DIGITAL_SCENARIO] = data.scenarios[DIGITAL_SCENARIO]
    p = design.problem
    if p.rate is not None:
        lim = tuple(p.torque_limit)
        nominal = data.scenarios["nominal"]
        limits = "no torque limit" if not all(map(math.isfinite, lim)) else \
            f"torque limits {lim[0]:g}, {lim[1]:g} N m"
        out["hardware"] = dataclasses.replace(
            sampled(nominal, p.period, p.delay, torque_limit=lim), name="hardware",
            description=f"the nominal task on the design's hardware ({p.rate:g} Hz, delay "
                        f"{p.delay}, {limits}) with exact measurements")
    return out


def design_comparison(data: Dataset, design: GainDesign, *, seed: int = 0) -> dict:
    """Set the designed gains beside the data folder's own on the same arm.

    For both laws (``paper``: gains.toml [proposed]; ``design``): every condition of
    :func:`ptsmc.analysis.design.check_conditions` with its margin, the sampled loop's gain margin
    on the arm's own inertias (:func:`ptsmc.analysis.design.arm_gain_margin`, q2 grid) beside
    the box's, the boundary-layer certificate, and per scenario (the paper's four, ``digital``,
    and ``hardware``, the digital scenario on the design's rate, delay and limits when they
    differ from its own) the RMS error after the transient [rad], the peak torque [N m] and the
    chattering index [N m/s] (:func:`ptsmc.audit.evidence.filtered_variation` through the
    ``actuator_bandwidth`` of ``thresholds.toml``), per joint. Continuous scenarios run at
    ``DEFAULT_DT``, sampled ones at ``control_period / DIGITAL_SUBSTEPS`` (as ``reproduce``),
    halved while either law's linear region needs a finer RK4 step.

    Parameters
    ----------
    data : Dataset
    design : GainDesign
        From :func:`design_for` on ``data``.
    seed : int
        Noise seed.

    Returns
    -------
    dict
        JSON-ready: ``design`` (:meth:`GainDesign.to_dict`), ``paper`` (gains, conditions,
        certificates), ``arm_margin`` (law -> the q2-grid gain margin or None),
        ``scenarios`` (name -> description), ``runs`` (scenario -> ``dt``, the RK4 step used,
        and law -> metric -> [j1, j2], and ``failed``), ``bandwidth`` [Hz].
    """
    from ptsmc.audit.evidence import filtered_variation
    from ptsmc.simulation.simulate import simulate

    data = check_dataset(data)
    if not isinstance(design, GainDesign):
        raise InputTypeError(f"design must be a GainDesign, got {type(design).__name__}")
    paper = design.base
    laws = {"paper": paper, "design": design.law}
    p = design.problem
    bw = Thresholds.from_data(data.folder).actuator_bandwidth
    runs = {}
    scenarios = _scenarios_compared(data, design)
    skipped = []
    for name, sc in list(scenarios.items()):
        rows = [Row(sc.true_plant(data.plant), law, sc) for law in laws.values()]
        dt = _step(rows, sc)
        if sc.duration / dt > _MAX_REPORT_STEPS:
            skipped.append(f"{name}: not simulated ({sc.duration / dt:.3g} RK4 steps at dt = "
                           f"{dt:.3g} s, more than the report's {_MAX_REPORT_STEPS:.0e})")
            del scenarios[name]
            continue
        res = simulate(rows, dt=dt, seed=seed, record_every=1, on_failure="nan")
        runs[name] = {"dt": res.dt}
        for i, law_name in enumerate(laws):
            d = {m: res.metric(m)[i].tolist() for m in ("rms", "peak_tau")}
            d["chattering"] = (filtered_variation(res.tau[i], res.dt, bw).tolist()
                               if not res.failed[i] else [math.nan, math.nan])
            d["failed"] = bool(res.failed[i])
            runs[name][law_name] = d
    arm = {n: None if p.rate is None else arm_gain_margin(law, p) for n, law in laws.items()}
    return {"design": design.to_dict(),
            "notes": skipped + _measurement_notes(scenarios, laws),
            "paper": {"gains": {"kp": list(paper.kp), "h": list(paper.h), "c": list(paper.c),
                                "phi": paper.phi},
                      "conditions": [c.to_dict() for c in
                                     check_conditions(paper, p, design.defaults)],
                      "certificates": boundary_layer_certificates(paper, p)
                      if design.certificates else []},
            "arm_margin": arm,
            "scenarios": {n: sc.description for n, sc in scenarios.items()},
            "runs": runs, "bandwidth": bw, "seed": seed}


def _step(rows, sc) -> float:
    """Return the RK4 step of a compared run: ``reproduce``'s, halved while a law needs it.

    ``reproduce`` runs DEFAULT_DT, or control_period / DIGITAL_SUBSTEPS when sampled; the data
    folder's gains on a lighter arm than Table 2's are stiffer, and may need a finer step.
    """
    from ptsmc.simulation.steps import stable_step_limits

    dt = sc.control_period / DIGITAL_SUBSTEPS if sc.sampled else DEFAULT_DT
    limit = float(np.min(stable_step_limits(rows)))
    while dt > limit:
        dt /= 2.0
    return dt


def _measurement_notes(scenarios: dict, laws: dict) -> list[str]:
    """Say what the measurements of each scenario do to s (no condition of the design covers them)."""
    from ptsmc.analysis.digital import velocity_quantum

    notes = []
    for name, sc in scenarios.items():
        if sc.sampled and sc.encoder_counts and sc.velocity_estimate == "difference":
            q = velocity_quantum(sc.encoder_counts, sc.control_period)
            hit = [n for n, law in laws.items() if q >= law.phi]
            if hit:
                notes.append(f"{name}: one count of its {sc.encoder_counts}-count encoder, "
                             f"differenced at {1.0 / sc.control_period:g} Hz, is a velocity step "
                             f"of {q:.3g} rad/s, at least phi of the {' and '.join(hit)} gains: "
                             "it moves s out of the layer (no condition covers measurements)")
        if sc.noise_amplitude > 0:
            hit = [n for n, law in laws.items()
                   if (1.0 + max(law.c)) * sc.noise_amplitude > law.phi]
            if hit:
                ds = max((1.0 + max(laws[n].c)) * sc.noise_amplitude for n in hit)
                notes.append(f"{name}: the feedback noise moves the measured s by up to (1 + c) "
                             f"A = {ds:.3g} rad/s, more than phi of the {' and '.join(hit)} "
                             "gains: the torque jumps towards +-h (no condition covers "
                             "measurements)")
    return notes


def rate_tradeoff(data: Dataset, design: GainDesign, rates, *, scenario: str = "nominal",
                  substeps: int = DIGITAL_SUBSTEPS, seed: int = 0) -> dict:
    """Design at each rate and run the law there: phi, RMS error and chattering against the rate.

    For each rate (the delay and everything else of ``design.problem`` kept, kp fixed at the
    design's: the LMI does not determine it) a full :func:`ptsmc.analysis.design.design_gains`
    (no certificate); the law designed there and the
    data folder's gains then run ``scenario`` sampled at that rate with that delay
    (:func:`ptsmc.analysis.digital.sampled`, exact measurements, RK4 at period / ``substeps``) on
    the data folder's arm (the scenario's true arm).

    Parameters
    ----------
    data : Dataset
    design : GainDesign
        Its problem and defaults are kept; only the rate changes.
    rates : sequence of float
        Sample rates [Hz], > 0.
    scenario : str
        The task (a scenario of ``data``).
    substeps : int
        RK4 steps per sample period, >= 1.
    seed : int
        Noise seed.

    Returns
    -------
    dict
        ``rates`` (R,), ``delay``, ``phi`` (R,) [rad/s] and ``set_by_phi`` (the condition that
        set it), ``h`` (R, 2) [N m], and for ``"design"`` and ``"base"`` (the data folder's
        gains): ``rms`` (R, 2) after the transient [rad], ``worse`` (R,) its worse joint,
        ``chattering`` (R, 2) [N m/s] (the ledger's index through ``actuator_bandwidth``) and
        ``failed`` (R,).
    """
    from ptsmc._util.validate import integer, positive_float
    from ptsmc.analysis.digital import sampled
    from ptsmc.audit.evidence import filtered_variation
    from ptsmc.simulation.simulate import simulate

    data = check_dataset(data)
    if not isinstance(design, GainDesign):
        raise InputTypeError(f"design must be a GainDesign, got {type(design).__name__}")
    rates = [positive_float(r, "rates[]") for r in rates]
    substeps = integer(substeps, "substeps", 1)
    task = data.scenario(scenario)
    bw = Thresholds.from_data(data.folder).actuator_bandwidth
    p = design.problem
    out = {"rates": np.array(rates), "delay": p.delay, "phi": [], "h": [], "set_by_phi": [],
           "design": {k: [] for k in ("rms", "worse", "chattering", "failed")},
           "base": {k: [] for k in ("rms", "worse", "chattering", "failed")}}
    defaults = dataclasses.replace(design.defaults, kp=design.law.kp)
    for r in rates:
        d = design_gains(dataclasses.replace(p, rate=r), design.base, defaults, certificate=False)
        sc = sampled(task, 1.0 / r, p.delay)
        arm = sc.true_plant(data.plant)
        res = simulate([Row(arm, d.law, sc), Row(arm, design.base, sc)], dt=1.0 / (r * substeps),
                       seed=seed, record_every=1, on_failure="nan", check_step=False)
        out["phi"].append(d.law.phi)
        out["h"].append(d.law.h)
        out["set_by_phi"].append(d.set_by["phi"])
        for i, who in enumerate(("design", "base")):
            o = out[who]
            o["rms"].append(res.metric("rms")[i])
            o["worse"].append(res.worse_joint("rms")[i])
            o["failed"].append(bool(res.failed[i]))
            o["chattering"].append(filtered_variation(res.tau[i], res.dt, bw)
                                   if not res.failed[i] else np.full(2, np.nan))
    for who in ("design", "base"):
        out[who] = {k: np.array(v) for k, v in out[who].items()}
    out["phi"], out["h"] = np.array(out["phi"]), np.array(out["h"])
    return out


# --------------------------------------------------------------------------------------------
# The written files
# --------------------------------------------------------------------------------------------


_HEADER = re.compile(r"^\s*\[([A-Za-z0-9_-]+)\]\s*(?:#.*)?$")


def _blocks(text: str) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """Split a TOML file into its preamble and (table, lines) blocks; comments above a table go with it."""
    lines = text.splitlines()
    heads = [i for i, line in enumerate(lines) if _HEADER.match(line)]
    starts = []
    for i in heads:
        j = i
        while j > 0 and lines[j - 1].lstrip().startswith("#"):
            j -= 1
        starts.append(j)
    if not heads:
        return lines, []
    pre = lines[:starts[0]]
    blocks = []
    for k, i in enumerate(heads):
        end = starts[k + 1] if k + 1 < len(heads) else len(lines)
        blocks.append((_HEADER.match(lines[i]).group(1), lines[starts[k]:end]))
    return pre, blocks


def _toml_float(x: float) -> str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def _toml_pair(v) -> str:
    return f"[{_toml_float(v[0])}, {_toml_float(v[1])}]"


def _wrap(text: str, width: int = 98) -> list[str]:
    return textwrap.wrap(text, width=width, initial_indent="# ", subsequent_indent="#   ")


def gains_toml(design: GainDesign, data: Dataset) -> str:
    """Return the gains file of the design: the data folder's gains.toml, ``[proposed]`` designed.

    ``[proposed]`` holds the designed kp, h, c, phi, each under a comment naming the condition or
    criterion that set it, and a ``reason`` saying the same in one string; the other tables are
    the data folder's, line for line.

    Parameters
    ----------
    design : GainDesign
    data : Dataset
        The data folder designed for (its gains.toml is the template).

    Returns
    -------
    str
        A file :func:`ptsmc.problem.dataset.load_controllers` reads.
    """
    data = check_dataset(data)
    src = Path(data.folder) / GAINS_NAME
    pre, blocks = _blocks(src.read_text(encoding="utf-8"))
    law, why, by = design.law, design.reasons, design.set_by
    p = design.problem
    head = ["# Controller gains. [proposed] was designed by `python -m ptsmc design`",
            "# (ptsmc.analysis.design, docs/design_command.md) for the data folder "
            f"{Path(data.folder).name!r}:"]
    head += _wrap(p.describe() + ".")
    head += _wrap(f"Defaults: {_short(design.defaults.source)}. Each value below names the condition or "
                  "criterion that set it; the other tables are the data folder's.")
    units = {"kp": "N m/rad", "h": "N m", "c": "1/s", "phi": "rad/s"}
    body = ["[proposed]"]
    for key in ("kp", "h", "c", "phi"):
        body += _wrap(f"{key} [{units[key]}], set by {by[key]}: {why[key]}.")
        val = law.phi if key == "phi" else getattr(law, key)
        body.append(f"{key} = {_toml_float(val) if key == 'phi' else _toml_pair(val)}")
    held = "; ".join(c.text.split(":")[0] + (" holds" if c.asked else " not asked")
                     for c in design.conditions)
    reason = (f"Designed by ptsmc design for {p.describe()}: "
              + "; ".join(f"{k} set by {by[k]} ({why[k]})" for k in ("c", "kp", "h", "phi"))
              + f". Conditions: {held}.")
    body.append(f"reason = {json.dumps(reason, ensure_ascii=False)}")
    out = head + [""]
    seen = False
    for name, lines in blocks:
        if name == "proposed":
            out += body + [""]
            seen = True
        else:
            out += lines
    if not seen:
        raise DataError(f"{src}: no [proposed] table to design")
    del pre  # the data folder's preamble describes its own gains, not these
    text = "\n".join(out).rstrip("\n") + "\n"
    old = tomllib.loads(src.read_text(encoding="utf-8"))
    new = tomllib.loads(text)
    if {k: v for k, v in new.items() if k != "proposed"} != \
            {k: v for k, v in old.items() if k != "proposed"}:
        raise DataError(f"{src}: its tables could not be carried over unchanged")
    return text


def companion_files(folder) -> list[str]:
    """Return the files ``--data`` needs beside gains.toml (and a folder's own bounds and design files).

    Parameters
    ----------
    folder : str or path-like, optional
        The data folder (None: the packaged one).

    Returns
    -------
    list of str
        File names.
    """
    folder = packaged_data_folder() if folder is None else Path(folder)
    names = [n for n in DATA_FILES if n != GAINS_NAME]
    return names + [n for n in (BOUNDS_FILE, DESIGN_FILE) if (folder / n).is_file()
                    and folder != packaged_data_folder()]


def companion_plan(out, folder) -> dict[str, bytes | None]:
    """Plan the data folder's files beside ``out``: what to copy, and refuse a clash (before work).

    Parameters
    ----------
    out : str or path-like
        The gains file to write.
    folder : str or path-like, optional
        The data folder designed for (None: the packaged one).

    Returns
    -------
    dict
        File name -> its bytes to write, or None where ``out``'s folder already holds the same.

    Raises
    ------
    OutputError
        ``out``'s folder holds one of them with other content (the gains belong to the data
        folder's arm and scenarios).
    """
    out = Path(out)
    folder = packaged_data_folder() if folder is None else Path(folder)
    plan = {}
    for name in companion_files(folder):
        data = (folder / name).read_bytes()
        target = out.parent / name
        if target.is_file():
            if target.read_bytes() != data:
                raise OutputError(f"--out folder {str(out.parent)!r} holds a {name} that differs "
                                  f"from {str(folder / name)!r}: the gains are designed for the "
                                  f"data folder's arm and scenarios; write them to another folder")
            plan[name] = None
        else:
            plan[name] = data
    return plan


def write_design(out, design: GainDesign, data: Dataset) -> list[Path]:
    """Write the designed gains.toml, and the data folder's other files beside it where missing.

    The folder of ``out`` then is a data folder (``--data`` runs the design at once). A file that
    is already there and differs from the data folder's is refused: the gains belong to that arm.
    The files are first written to a temporary folder and loaded with
    :func:`ptsmc.problem.dataset.load_dataset` (the designed law must read back exactly), then
    written together (:func:`ptsmc._util.atomic.staged_outputs`, each atomically).

    Parameters
    ----------
    out : str or path-like
        ``.../gains.toml`` (the name ``--data`` reads); its folder is created if missing.
    design : GainDesign
    data : Dataset

    Returns
    -------
    list of pathlib.Path
        The files written (the companions left as they were are not listed).

    Raises
    ------
    OutputError
        A name other than gains.toml, an unwritable path, a companion that differs.
    DataError
        The written set does not read back as the designed law.
    """
    from ptsmc._util.atomic import staged_outputs, write_bytes_atomic, write_text_atomic

    data = check_dataset(data)
    out = Path(out)
    if out.name != GAINS_NAME:
        raise OutputError(f"--out must name a file called {GAINS_NAME} (the file --data reads), "
                          f"got {str(out)!r}")
    folder = Path(data.folder)
    plan = companion_plan(out, folder)
    text = gains_toml(design, data)
    with tempfile.TemporaryDirectory(prefix="ptsmc-design-") as tmp:
        for name in companion_files(folder):
            (Path(tmp) / name).write_bytes((folder / name).read_bytes())
        (Path(tmp) / GAINS_NAME).write_text(text, encoding="utf-8")
        back = load_dataset(tmp).controller("proposed")
    if back != design.law:
        raise DataError(f"{out}: the written [proposed] reads back as {back}, not {design.law}")
    out.parent.mkdir(parents=True, exist_ok=True)
    with staged_outputs() as written:
        write_text_atomic(out, text)
        for name, blob in plan.items():
            if blob is not None:
                write_bytes_atomic(out.parent / name, blob)
    return list(written)


# --------------------------------------------------------------------------------------------
# The printed report
# --------------------------------------------------------------------------------------------


def _short(path: str) -> str:
    """``folder/file`` of a path (the report names the file, not the machine's layout)."""
    p = Path(path)
    return f"{p.parent.name}/{p.name}" if p.parent.name else p.name


def _g(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return f"{x:.{digits}g}"


def _pair(v, factor=1.0, digits=3) -> str:
    return ", ".join(_g(None if x is None else x * factor, digits) for x in v)


def _cond_cell(c: dict) -> str:
    if not c["asked"]:
        return "not asked"
    v = np.atleast_1d(np.asarray(c["value"], float))
    r = np.atleast_1d(np.asarray(c["required"], float))
    unit = f" {c['unit']}" if c["unit"] else ""
    ok = "holds" if c["holds"] else "FAILS"
    if c["name"] == "torque":
        return f"{ok}: spare {_pair(v)}{unit}"
    if c["name"] == "reaching":
        return f"{ok}: {_pair(v)}{unit} (asked {_pair(r)})"
    if c["name"] == "sampled":
        return f"{ok}: gain margin {_g(float(v[0]))} (asked {_g(float(r[0]))})"
    return f"{ok}: limit / step {_g(float(v[0]))}"


def format_report(report: dict) -> str:
    """Format the report of :func:`design_comparison`: gains, conditions, certificate, runs.

    Parameters
    ----------
    report : dict
        From :func:`design_comparison`.

    Returns
    -------
    str
    """
    d, paper = report["design"], report["paper"]
    lines = [f"ptsmc design: {d['problem']}", f"  defaults: {_short(d['defaults'])}", ""]
    lines.append(f"{'gain':<14}{'paper (gains.toml)':<22}{'design':<22}set by")
    units = {"kp": "N m/rad", "h": "N m", "c": "1/s", "phi": "rad/s"}
    for k in ("kp", "h", "c", "phi"):
        pv, dv = paper["gains"][k], d["gains"][k]
        pv = _g(pv) if k == "phi" else _pair(pv, digits=4)
        dv = _g(dv) if k == "phi" else _pair(dv, digits=4)
        lines.append(f"{k + ' [' + units[k] + ']':<14}{pv:<22}{dv:<22}{d['set_by'][k]}")
    for k in ("c", "kp", "h", "phi"):
        lines += textwrap.wrap(f"{k}: {d['reasons'][k]}", width=100, initial_indent="  ",
                               subsequent_indent="      ")
    lines.append("")
    lines.append(f"{'condition':<12}{'paper':<50}design")
    for pc, dc in zip(paper["conditions"], d["conditions"], strict=True):
        lines.append(f"{pc['name']:<12}{_cond_cell(pc):<50}{_cond_cell(dc)}")
    arm = report["arm_margin"]
    if arm["design"] is not None:
        lines.append(f"{'  (arm)':<12}{'gain margin ' + _g(arm['paper']) + ' on its own inertias':<50}"
                     f"gain margin {_g(arm['design'])} on its own inertias (q2 grid)")
    for law, certs in (("paper", paper["certificates"]), ("design", d["certificates"])):
        for cert in certs:
            what = (f"gamma = {_g(cert['gamma'])} rad/s^2 per unit |x| (ceiling "
                    f"{_g(cert['ceiling'])})" if "gamma" in cert else f"none: {cert['error']}")
            lines.append(f"certificate ({law}, {cert['arm']}): {what}")
    if d["certificates"]:
        lines.append("  (the boundary-layer LMI: the continuous-time loop inside the layer over the "
                     "inertia box; not a condition: it certifies neither reaching, nor the sampled "
                     "loop, nor kp)")
    lines.append("")
    lines.append(f"{'scenario':<13}{'law':<8}" + "".join(
        f"{lab + ' [' + unit + ']':<24}" for lab, unit, _ in _METRICS.values()))
    for name, laws in report["runs"].items():
        laws = {k: v for k, v in laws.items() if k != "dt"}
        for i, (law, m) in enumerate(laws.items()):
            cells = "".join(f"{_pair(m[k], f, 3):<24}" for k, (_, _, f) in _METRICS.items())
            fail = "  (failed: state left the simulator's bounds)" if m["failed"] else ""
            lines.append(f"{name if i == 0 else '':<13}{law:<8}{cells}{fail}")
    lines += [f"note: {n}" for n in report["notes"]]
    lines.append(f"  (per joint; RMS after the transient, chattering through a "
                 f"{_g(report['bandwidth'])} Hz actuator; "
                 + "; ".join(f"{n}: {desc}" for n, desc in report["scenarios"].items()
                             if n in ("digital", "hardware")) + ")")
    return "\n".join(lines)


def _plain(x):
    """JSON-ready copy: NaN -> None, +-inf -> "inf" / "-inf", tuples -> lists."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, float | np.floating):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf") if math.isinf(x) \
            else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def report_json(report: dict) -> str:
    """Return the report of :func:`design_comparison` as one line of strict JSON.

    NaN (a failed run's metrics) is written ``null``, an infinite value (an unstated torque
    limit) ``"inf"``.

    Parameters
    ----------
    report : dict

    Returns
    -------
    str
    """
    return json.dumps(_plain(report), allow_nan=False)
