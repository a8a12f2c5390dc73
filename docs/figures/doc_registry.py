"""Every generated figure of the pages: its name, the source that computes it, how it is
printed, and whether it is rechecked.

Kinds: ``checked`` (deterministic: a fresh run must print the same digits, tests/python/
test_doc_figures.py), ``timing`` and ``size`` (not rechecked; the page must carry the source's
stamp: machine, commit, date). A source in ``SLOW`` is rechecked only when
``OMNISMC_DOC_FIGURES=all`` (its stamp says so).
"""

from __future__ import annotations

import datetime
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List

import doc_sources
import numpy as np

SLOW_ENV = "OMNISMC_DOC_FIGURES"


@dataclass(frozen=True)
class Figure:
    source: Callable[[], Dict[str, Any]]
    text: Callable[[Dict[str, Any]], str]
    kind: str = "checked"


def minus(s: str) -> str:
    """A printed number with the typographic minus the pages use."""
    return s.replace("-", "−")


def sci(x: float, digits: int = 2) -> str:
    """A number in the pages' scientific notation: 4.25e-5 → "4.2e-5" (two figures), 2.7e6."""
    mantissa, _, exponent = f"{x:.{digits - 1}e}".partition("e")
    return f"{mantissa}e{int(exponent)}"


def mm(x: float, spec: str) -> str:
    return f"{1e3 * x:{spec}} mm"


def _r2f_errors(v: Dict[str, Any]) -> str:
    spec = {"mass": "+.1f", "body_inertia": "+.1f", "wheel_friction": "+.2f", "wheel_inertia": "+.1f"}
    words = {n: n.replace("_", " ") for n in spec}
    parts = [f"{words[n]} {minus(format(v[f'error.{n}'], s))} %" for n, s in spec.items()]
    widths = [f"{v[f'halfwidth.{n}']:.2g}" for n in spec]
    return (
        ", ".join(parts)
        + f" (95 % half-widths {', '.join(widths[:-1])} and {widths[-1]} %), held-out fit "
        + f"{v['fit.min']:.1f}–{v['fit.max']:.1f} %"
    )


def _switching_table(v: Dict[str, Any]) -> str:
    rows = v["rows"]
    out = [
        "| switching | width | SMC chattering /s | SMC steady-state error | "
        "normalised ASMC-RBF chattering /s | its steady-state error |",
        "|---|---|---|---|---|---|",
    ]
    for smc, norm in zip(rows[0::2], rows[1::2]):
        width = "—" if smc["width"] is None else f"{smc['width']:g} m/s"
        out.append(
            f"| {smc['switching']} | {width} | {_chatter(smc['chattering'])} | {sci(smc['steady_state_error'])} m | "
            f"{_chatter(norm['chattering'])} | {sci(norm['steady_state_error'])} m |"
        )
    return "\n".join(out)


def _chatter(x: float) -> str:
    return f"{x:.0f}" if x < 1e4 else sci(x)


def _mismatch_table(v: Dict[str, Any]) -> str:
    labels = {
        "asmc_rbf": "`asmc_rbf` (the paper)",
        "smc_no_model": "`smc_no_model`",
        "smc": "`smc` (nominal model)",
        "asmc_rbf_normalized": "`asmc_rbf_normalized`",
    }
    out = ["| controller | steady-state error | settling |", "|---|---|---|"]
    for c, label in labels.items():
        m = v["mismatch"][c].metrics
        settling = "never" if not np.isfinite(m.settling_time) else f"{m.settling_time:.2f} s"
        out.append(f"| {label} | {sci(m.steady_state_error)} m | {settling} |")
    return "\n".join(out)


def _monte_carlo(v: Dict[str, Any]) -> str:
    mcs = v["monte_carlo"]
    e = {c: mc.metrics["steady_state_error"] for c, mc in mcs.items()}
    u = {c: float(np.nanmedian(mc.metrics["control_energy"])) for c, mc in mcs.items()}
    med_max = {c: f"{sci(np.nanmedian(x))} / {sci(np.nanmax(x))}" for c, x in e.items()}
    return (
        f"SMC {med_max['smc']} m, the paper's ASMC-RBF {med_max['asmc_rbf']} m, the normalised one "
        f"{med_max['asmc_rbf_normalized']} m; control energy medians "
        + ", ".join(sci(u[c]) for c in ("smc", "asmc_rbf", "asmc_rbf_normalized"))
        + f". {'None' if not any(mc.diverged.any() for mc in mcs.values()) else 'Some'} diverged"
    )


def _accuracy_table(v: Dict[str, Any]) -> str:
    cells = v["cells"]
    keys = sorted(cells)
    out = [
        "| | " + " | ".join(f"{n * 1e3:g} mm, {r:g} Hz" for n, r in keys) + " |",
        "|---" * (len(keys) + 1) + "|",
    ]

    def median_max(errors: List[List[float]]) -> str:
        return f"{max(np.median(e) for e in errors):.2f} / {max(np.max(e) for e in errors):.2f}"

    for name in v["params"]:
        out.append(
            f"| {name.replace('_', ' ')} | " + " | ".join(median_max([cells[k]["error"][name]]) for k in keys) + " |"
        )
    worst = [median_max([cells[k]["error"][c] for c in v["coefficients"]]) for k in keys]
    out.append(f"| {', '.join(v['coefficients'])} (worst) | " + " | ".join(worst) + " |")
    return "\n".join(out)


def _coverage(v: Dict[str, Any]) -> str:
    cells = v["cells"].values()
    return f"{sum(c['covered'] for c in cells)} times in {sum(c['of'] for c in cells)}"


#: Table 4 of the paper as printed (not measured: the paper's columns beside ours).
PAPER_PRINTED = {
    "asmc_rbf": ("6.25e-5 m", "0.3 s", "0.0399e-4 %"),
    "smc": ("6.66e-5 m", "0.3 s", "0.0401e-4 %"),
}


def _paper_table(v: Dict[str, Any]) -> str:
    def ours(c: str) -> tuple:
        m = v[c]
        return (f"{sci(m.steady_state_error, 3)} m", f"{m.settling_time:.3g} s", f"{m.overshoot_percent:.3g} %*")

    cols = [PAPER_PRINTED["asmc_rbf"], ours("asmc_rbf"), PAPER_PRINTED["smc"], ours("smc"), ours("smc_no_model")]
    rows = ["steady-state error (max \\|e_x\\|, \\|e_y\\| for t ≥ 2 s)", "settling time (6 mm band)", "overshoot"]
    out = [
        "| | paper ASMC-RBF | ours ASMC-RBF | paper SMC | ours SMC (nominal model) | ours SMC (no model) |",
        "|---|---|---|---|---|---|",
    ]
    for i, label in enumerate(rows):
        out.append(f"| {label} | " + " | ".join(col[i] for col in cols) + " |")
    return "\n".join(out)


def _sil_table(v: Dict[str, Any]) -> str:
    labels = {
        "smc": "SMC",
        "asmc_rbf_normalized": "ASMC-RBF, normalised",
        "asmc_rbf": "ASMC-RBF, paper",
        "smc_no_model": "SMC, no model",
    }
    out = [
        "| controller | ideal 1 kHz loop | firmware operating point | + PWM 1000 steps, 1 % samples lost |",
        "|---|---|---|---|",
    ]
    for c, label in labels.items():
        p = v["point"][c]
        cells = [f"{sci(p[k][0])} ({sci(p[k][1])})" for k in ("ideal", "firmware", "harsh")]
        if p["firmware"][0] <= 1e-3 and p["firmware"][1] <= 1e-2:  # the bounds it holds: in bold
            cells[1] = f"**{cells[1]}**"
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def _exact_velocities(v: Dict[str, Any]) -> str:
    sweep = v["sweeps"]["encoder_resolution"]
    i = sweep.values.index(None)
    smc, norm = sweep.position["smc"][i], sweep.position["asmc_rbf_normalized"][i]
    return f"SMC reaches {sci(smc)} m and the normalised ASMC-RBF {sci(norm)} m"


def _delay_cost(v: Dict[str, Any]) -> str:
    sweep = v["sweeps"]["compute_delay"]
    cost = {c: 100 * (sweep.position[c][-1] / sweep.position[c][0] - 1) for c in ("smc", "asmc_rbf_normalized")}
    return f"{cost['smc']:.0f} % (SMC) and {cost['asmc_rbf_normalized']:.0f} % (normalised ASMC-RBF)"


def _tuning_table(v: Dict[str, Any]) -> str:
    out = [
        "| controller | gains | median | p95 | max | chattering /s | energy |",
        "|---|---|---|---|---|---|---|",
    ]
    paper_p95: Dict[str, float] = {}
    rows = [(r, "") for r in v["rows"]] + [(v["worst_case"], "tuned for the **max** over **32** plants")]
    for i, (row, label) in enumerate(rows):
        c, kind, median, p95, worst, _, chattering, energy, _, settings = row
        unit = " m" if i == 0 else ""
        if settings is None:
            gains = "paper (Λ 25/25/58, η 20)" if c == "smc" else "paper"
            paper_p95[c] = p95
        else:
            lam, eta = (float(np.ravel(settings[k])[0]) for k in ("surface.lambda", "surface.eta"))
            gains = f"{label or 'tuned'} (Λ {lam:.4g}, η {eta:.1f})"
        p95_cell = f"{sci(p95)}{unit}"
        if settings is not None and p95 > paper_p95[c]:  # worse on held-out plants than the paper's gains
            p95_cell = f"**{p95_cell}**"
        out.append(
            f"| `{c}` | {gains} | {sci(median)}{unit} | {p95_cell} | {sci(worst)}{unit} | "
            f"{sci(chattering)} | {sci(energy)} |"
        )
    return "\n".join(out)


def _tuning_seconds(v: Dict[str, Any]) -> str:
    secs = [f"{r[8]:.0f}" for r in v["rows"] if r[8] is not None] + [f"{v['worst_case'][8]:.0f}"]
    return f"{', '.join(secs[:-1])} and {secs[-1]} s"


def size(n: int) -> str:
    """Bytes as the pages print them: 101 KB, 3.5 MB (SI units, as ls -h --si)."""
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.0f} KB"


def _sizes(key: str) -> Callable[[Dict[str, Any]], str]:
    return lambda v: size(v[key])


def _far_start_table(v: Dict[str, Any]) -> str:
    out = [
        "| start offset | `smc` | `asmc_rbf` (paper) | `asmc_rbf_normalized` |",
        "|---|---|---|---|",
    ]
    for i, (d, yaw) in enumerate(doc_sources.FAR_STARTS):
        label = ", ".join(([f"{d:g} m"] if d else ["0"]) + ([f"{yaw:g} rad"] if yaw else []))
        m_, s_ = (" m", " s") if i == 0 else ("", "")
        cells = []
        for c in ("smc", "asmc_rbf", "asmc_rbf_normalized"):
            m = v["runs"][(d, yaw, c)]
            cells.append(f"{sci(m.steady_state_error)}{m_} / {m.settling_time:.2f}{s_}")
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def _far_reaching(v: Dict[str, Any]) -> str:
    return f"{max(m.settling_time for m in v['runs'].values()):.1f} s"


def _laws_table(v: Dict[str, Any]) -> str:
    out = ["| law | 1 m, 0.5 rad off | 0.3 m off | mismatch | nominal |", "|---|---|---|---|---|"]
    for i, law in enumerate(doc_sources.LAWS):
        errors = [v["errors"][(law, c)] for c in ("far", "off", "mismatch", "nominal")]
        cells = [f"{sci(e)}{' m' if i == 0 else ''}" for e in errors]
        # In bold: the case a law loses (over 1 mm) although it fixed the far start, and the
        # chosen law's mismatch case (what the others trade away).
        bold = [j for j, e in enumerate(errors) if errors[0] < 1e-3 < e]
        if not doc_sources.LAWS[law]:  # the chosen law: its far start from 3 s too
            cells[0] += f" ({sci(v['far_from_3s'])} from 3 s)"
            bold.append(2)
        cells = [f"**{c}**" if j in bold else c for j, c in enumerate(cells)]
        out.append(f"| {law} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def _mismatch_kept(v: Dict[str, Any]) -> str:
    chosen, before = (v["errors"][(law, "mismatch")] for law in list(doc_sources.LAWS)[::-1][:1] + ["as before"])
    return f"{sci(chosen)} m against {sci(before)} m"


def _short_segments(v: Dict[str, Any]) -> str:
    """The median errors with 0.2 s segments over those with 0.5 s ones (mass, body inertia,
    wheel inertia: the wheel friction's are near zero either way), lowest–highest over cells."""
    cells = v["cells"]
    ratios = [
        np.median(err[n]) / np.median(cells[(noise, rate, m, 0.5)][n])
        for (noise, rate, m, seg), err in cells.items()
        if m == "output_error" and seg == 0.2
        for n in ("mass", "body_inertia", "wheel_inertia")
    ]
    return f"{min(ratios):.1f}–{max(ratios):.1f} times"


def _short_worst(v: Dict[str, Any]) -> str:
    return f"{np.max(v['cells'][(5e-4, 200.0, 'output_error', 0.2)]['body_inertia']):.1f} %"


def _equation_error(v: Dict[str, Any]) -> str:
    ee = [err for (_, _, m, _), err in v["cells"].items() if m == "equation_error"]

    def span(names: Any) -> str:
        medians = [np.median(e[n]) for e in ee for n in names]
        return f"{min(medians):.0f}–{max(medians):.0f} %"

    return f"{span(v['coefficients'])} on the coefficients and {span(('mass', 'body_inertia'))}"


def _compare_rows(v: Dict[str, Any]) -> Any:
    r = v["result"]
    cols = r.to_dict()
    return r, {(str(c), str(s)): i for i, (c, s) in enumerate(zip(cols["controller"], cols["scenario"]))}, cols


def _compare_table(v: Dict[str, Any]) -> str:
    """The p95 over the held-out plants of the steady-state error in each scenario, the best of
    each column in bold."""
    r, at, cols = _compare_rows(v)
    best = r.best("steady_state_error_p95")
    out = [
        "| controller | " + " | ".join(s.replace("_", " ") for s in r.scenarios) + " |",
        "|---" * (len(r.scenarios) + 1) + "|",
    ]
    for k, c in enumerate(r.controllers):
        cells = []
        for s in r.scenarios:
            i = at[(c, s)]
            cell = sci(cols["steady_state_error_p95"][i]) + (" m" if k == 0 else "")
            if cols["diverged"][i]:
                cell += f" ({cols['diverged'][i]} diverged)"
            cells.append(f"**{cell}**" if best.get(s) == c else cell)
        label = f"`{c}`" + (" (preset kept)" if r.kept_preset[c] else "")
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def _compare_nominal(v: Dict[str, Any]) -> str:
    """The nominal scenario's other figures: median and p95 over the held-out plants."""
    r, at, cols = _compare_rows(v)
    out = [
        "| controller | steady-state error | settling time | chattering /s | effort | tuned on the training plants |",
        "|---|---|---|---|---|---|",
    ]
    for k, c in enumerate(r.controllers):
        i = at[(c, "nominal")]
        m, s_ = (" m", " s") if k == 0 else ("", "")
        error, chatter, effort = (f"{sci(cols[n][i])} / {sci(cols[n + '_p95'][i])}" for n in _PAIRS)
        settling = f"{cols['settling_time'][i]:.3f} / {cols['settling_time_p95'][i]:.3f}{s_}"
        train = "preset kept" if r.kept_preset[c] else f"{sci(cols['baseline_train'][i])} → {sci(cols['train'][i])}"
        out.append(f"| `{c}` | {error}{m} | {settling} | {chatter} | {effort} | {train} |")
    return "\n".join(out)


#: The nominal table's figures given as median / p95.
_PAIRS = ("steady_state_error", "chattering", "effort")


def _compare_best(v: Dict[str, Any]) -> str:
    r = v["result"]
    best = r.best("steady_state_error_p95")
    return "; ".join(f"{s.replace('_', ' ')}: `{best[s]}`" for s in r.scenarios if s in best)


def _compare_budget(v: Dict[str, Any]) -> str:
    st = v["result"].settings
    return (
        f"{st['budget']} candidates a controller on {st['n_train']} training plants, scored on {st['n_test']} "
        f"held-out plants a scenario and {st['n_monte_carlo']} in the Monte Carlo"
    )


def _compare_seconds(v: Dict[str, Any]) -> str:
    r = v["result"]
    per_run = [t for c in r.controllers for t in r.seconds_per_run[c].values()]
    return f"{r.seconds / 60:.1f} min in all, {1e3 * min(per_run):.1f}–{1e3 * max(per_run):.1f} ms a held-out run"


FIGURES: Dict[str, Figure] = {
    "compare.table": Figure(doc_sources.compare_default, _compare_table),
    "compare.nominal": Figure(doc_sources.compare_default, _compare_nominal),
    "compare.best": Figure(doc_sources.compare_default, _compare_best),
    "compare.budget": Figure(doc_sources.compare_default, _compare_budget),
    "compare.seconds": Figure(doc_sources.compare_default, _compare_seconds, "timing"),
    "r2f.short_segments": Figure(doc_sources.identification_variants, _short_segments),
    "r2f.short_worst": Figure(doc_sources.identification_variants, _short_worst),
    "r2f.equation_error": Figure(doc_sources.identification_variants, _equation_error),
    "adaptation.laws": Figure(doc_sources.learning_laws, _laws_table),
    "adaptation.mismatch_kept": Figure(doc_sources.learning_laws, _mismatch_kept),
    "beyond.far_start": Figure(doc_sources.far_start, _far_start_table),
    "beyond.far_reaching": Figure(doc_sources.far_start, _far_reaching),
    **{
        f"capi.{key}": Figure(doc_sources.c_library_sizes, _sizes(key), "size")
        for key in (
            "paper_firmware",
            "paper_static",
            "hosted_archive",
            "firmware_archive",
            "firmware_builtins",
            "firmware_code",
            "capi_object",
        )
    },
    "beyond.tuning": Figure(doc_sources.tuning_study, _tuning_table),
    "beyond.tuning_seconds": Figure(doc_sources.tuning_study, _tuning_seconds, "timing"),
    "paper.table4": Figure(doc_sources.paper_nominal, _paper_table),
    "firmware.sil": Figure(doc_sources.firmware_point, _sil_table),
    "firmware.exact_velocities": Figure(doc_sources.firmware_point, _exact_velocities),
    "firmware.delay_cost": Figure(doc_sources.firmware_point, _delay_cost),
    "r2f.accuracy": Figure(doc_sources.identification_accuracy, _accuracy_table),
    "r2f.coverage": Figure(doc_sources.identification_accuracy, _coverage),
    "r2f.identified": Figure(doc_sources.robot_identified, _r2f_errors),
    "r2f.identify_seconds": Figure(doc_sources.robot_identified, lambda v: f"{v['seconds']:.1f} s", "timing"),
    "r2f.tuning_budget": Figure(
        doc_sources.robot_tuned, lambda v: f"{v['n_plants']} plants, {v['candidates']} candidates"
    ),
    "r2f.tune_seconds": Figure(doc_sources.robot_tuned, lambda v: f"{v['seconds']:.0f} s", "timing"),
    "r2f.gains": Figure(doc_sources.robot_tuned, lambda v: f"Λ {v['lambda']:.1f}, η {v['eta']:.1f}"),
    "r2f.p95": Figure(doc_sources.robot_tuned, lambda v: f"{mm(v['p95.before'], '.2g')} → {mm(v['p95.after'], '.2g')}"),
    "r2f.in_loop": Figure(doc_sources.robot_tuned, lambda v: mm(v["in_loop"], ".3g")),
    "r2f.untuned": Figure(doc_sources.robot_tuned, lambda v: mm(v["untuned_table1"], ".2g")),
    "beyond.switching": Figure(doc_sources.switching, _switching_table),
    "beyond.mismatch": Figure(doc_sources.robustness, _mismatch_table),
    "beyond.monte_carlo": Figure(doc_sources.robustness, _monte_carlo),
}
#: Sources too slow for the test run (> ~60 s together): rechecked with OMNISMC_DOC_FIGURES=all.
SLOW: List[Callable[[], Dict[str, Any]]] = [
    doc_sources.compare_default,
    doc_sources.robot_tuned,
    doc_sources.tuning_study,
    doc_sources.identification_variants,
]


@dataclass(frozen=True)
class Image:
    """A figure drawn from a source's values into ``docs/NAME`` by ``python docs/figures --write``
    (a page shows it as ``![...](NAME)``)."""

    source: Callable[[], Dict[str, Any]]
    draw: Callable[[Dict[str, Any], Path], None]


def _draw_compare(v: Dict[str, Any], path: Path) -> None:
    from matplotlib.figure import Figure as MplFigure

    r = v["result"]
    fig = MplFigure(figsize=(8.0, 0.9 + 0.38 * len(r.controllers)), layout="constrained")
    r.plot(ax=fig.add_subplot())
    fig.savefig(path, dpi=100)


#: The images of the pages, by file name in docs/.
IMAGES: Dict[str, Image] = {"compare.png": Image(doc_sources.compare_default, _draw_compare)}


def git(*args: str) -> str:
    try:
        return subprocess.run(
            ["git", *args], cwd=doc_sources.ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def machine() -> str:
    """The CPU model and its logical cores (from /proc/cpuinfo), as benches/benchmarks_page.py does."""
    model, cores = "unknown CPU", 0
    try:
        for line in open("/proc/cpuinfo", encoding="utf-8"):
            key, _, value = line.partition(":")
            if key.strip() == "processor":
                cores += 1
            elif key.strip() == "model name":
                model = value.strip()
    except OSError:
        pass
    return f"{model}, {cores} cores" if cores else model


def stamp(source: Callable[[], Dict[str, Any]]) -> str:
    """Where and when a source's timings or sizes were measured; for a slow source, how to
    recheck its deterministic figures."""
    commit = git("rev-parse", "--short", "HEAD")
    dirty = "+" if git("status", "--porcelain", "--untracked-files=no") else ""
    text = f"measured on {machine()}, commit {commit}{dirty}, {datetime.date.today().isoformat()}"
    if source in SLOW:
        text += f"; rechecked by tests/python/test_doc_figures.py only with {SLOW_ENV}=all"
    return f"({text})"


def source_named(name: str) -> Callable[[], Dict[str, Any]]:
    found = getattr(doc_sources, name, None)
    if found is None or not any(f.source is found for f in FIGURES.values()):
        raise KeyError(f"no figure source named {name!r}")
    return found  # type: ignore[no-any-return]


def source_names() -> List[str]:
    """The names ``--only`` takes: every source a figure is computed by."""
    return sorted({f.source.__name__ for f in FIGURES.values()})
