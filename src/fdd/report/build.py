"""``fdd report``: an experiment (or several side by side) as one offline HTML page.

The page is self-contained (figures inline); each figure is also a PNG file beside it, for
reuse in a paper. Everything shown is read from the experiment folder (and, for the run
timelines, the run files it names); detection delays are recomputed from the stored test
predictions, so experiments trained by older versions use the current definition.
"""

from __future__ import annotations

from collections.abc import Callable
from html import escape
from pathlib import Path
from urllib.parse import quote

import numpy as np
import pandas as pd

from fdd.atomic import check_writable, write_text
from fdd.dataset.schema import EARLY_ENDS
from fdd.errors import ConfigError
from fdd.faults.catalog import CLASSES
from fdd.learn.artifacts import Experiment, evaluations, read_column, read_experiment, resolve
from fdd.learn.evaluate import alarm_rate
from fdd.learn.models import MODELS, display_name
from fdd.report import html
from fdd.report.paper import TABLE_III, TABLE_III_MACRO, TABLE_IV, TABLE_V

FIG_DIR = "figures"


def _f(x: float | None, digits: int = 2) -> str:
    return "-" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.{digits}f}"


def _percent(x: float | None) -> str:
    """A paper's score as it printed it: a percentage with up to two decimals."""
    return "-" if x is None else f"{round(x * 100, 2):g}"


class _Figures:
    """Writes figures under ``out/figures`` and returns their <figure> html (inline PNG)."""

    def __init__(self, out: Path, on_figure: Callable[[str], None]):
        self.out, self.on_figure = out, on_figure

    def add(self, name: str, fig, caption: str) -> str:
        from fdd.report.plots import save

        rel = f"{FIG_DIR}/{name}.png"
        path = save(fig, self.out / rel)
        self.on_figure(rel)
        return html.figure(path.read_bytes(), rel, caption, name.replace("_", " "))


def build_report(
    exp_dir: Path, out_dir: Path, on_figure: Callable[[str], None] | None = None
) -> Path:
    """Write ``out_dir/index.html`` for the experiment in ``exp_dir``; return its path."""
    exp = read_experiment(exp_dir)
    out = Path(out_dir)
    for old in (out / FIG_DIR).glob("*.png"):
        old.unlink()  # figures of an earlier report that this one may not draw
    figs = _Figures(out, on_figure or (lambda _: None))
    primary = exp.primary
    sections = [
        ("dataset", "Dataset", _dataset(exp)),
        ("protocol", "Protocol", _protocol(exp)),
        ("per-class", "Per-class scores (Table III)", _per_class(exp, primary)),
        ("models", "Classifiers (Table IV)", _models(exp)),
        ("evaluations", "On other datasets (fdd evaluate)", _evaluations(exp)),
        ("confusion", "Confusion matrix", _confusion(exp, primary, figs)),
        ("roc", "ROC curves", _roc(exp, primary, figs)),
        ("shap", "SHAP explanations", _shap(exp, figs)),
        ("alarms", "Calibration and alarms", _decision(exp, primary, figs)),
        ("delays", "Detection delay and false alarms", _delays(exp, primary, figs)),
        ("detectability", "Detectability against size", _detectability(exp, primary, figs)),
        ("sizes", "Size and time since onset", _sizes(exp)),
        ("timelines", "Run timelines", _timelines(exp, primary, figs)),
        ("provenance", "Provenance", _provenance(exp)),
    ]
    m = exp.metrics
    subtitle = (
        f"<p>{html.badge(m['leaky'])} {m['protocol']} protocol; {m['n_runs']} runs, "
        f"{m['n_windows']:,} windows; test: {m['n_test_runs']} runs, "
        f"{m['n_test_windows']:,} windows. Detailed model: {display_name(primary)}.</p>"
    )
    page = html.page(f"fdd report: {exp.name}", subtitle, sections)
    return write_text(out / "index.html", page)


def build_comparison(exps: list[Experiment], out_dir: Path) -> Path:
    """Experiments (or evaluations, ``exp@label``) side by side: per-class F1 of each one's
    detailed model, with the paper's Table V column for an experiment whose only offset
    scenario is one of the paper's."""
    names = [e.name for e in exps]
    if len(set(names)) != len(names):
        raise ConfigError(f"--compare: an experiment is named twice in {names}")
    offsets = [e.offset_cm() for e in exps]
    header, paper_cols = ["class"], set()
    for e, off in zip(exps, offsets, strict=True):
        header.append(f"{e.name} ({e.primary}{', LEAKY' if e.metrics['leaky'] else ''})")
        if off in TABLE_V:
            header.append(f"paper {off:g} cm")
            paper_cols.add(len(header) - 1)
    classes = [c for c in CLASSES if any(c in e.metrics["classes"] for e in exps)]
    rows = []
    for c in [*classes, "macro"]:
        row = [c if c != "macro" else "Macro F1"]
        for e, off in zip(exps, offsets, strict=True):
            t = e.metrics["test"][e.primary]
            ours = t["macro_f1"] if c == "macro" else t["per_class"].get(c, {}).get("f1")
            row.append(_f(ours))
            if off in TABLE_V:
                row.append(_f(TABLE_V[off].get(c)))
        rows.append(row)
    about = [
        [
            e.name,
            e.metrics["protocol"],
            ", ".join(_profiles(e)),
            "yes" if e.metrics["leaky"] else "no",
            _f(off, 1) if off is not None else "-",
            e.metrics["n_runs"],
            e.metrics["n_windows"],
            ", ".join(e.models),
        ]
        for e, off in zip(exps, offsets, strict=True)
    ]
    order = list(MODELS)
    models = sorted({m for e in exps for m in e.models}, key=lambda m: (m not in MODELS,
                    order.index(m) if m in MODELS else 0, m))  # fmt: skip
    by_model = [
        [display_name(m)]
        + [_f(e.metrics["test"][m]["macro_f1"]) if m in e.models else "-" for e in exps]
        for m in models
    ]
    items = []
    for e in exps:
        own = e.name.partition("@")[0]  # an evaluation's page is its experiment's
        page = Path(out_dir).parent / own / "index.html"
        if page.exists():
            link = f'<a href="../{escape(quote(own))}/index.html">{escape(own)}</a>'
            items.append(link if own == e.name else f"{escape(e.name)}: on {link}")
        else:
            items.append(f"{escape(e.name)}: <code>fdd report --exp {escape(own)}</code> "
                         "builds its page")  # fmt: skip
    links = "".join(f"<li>{i}</li>" for i in items)
    sections = [
        (
            "experiments",
            "Experiments",
            html.table(
                [
                    "experiment",
                    "protocol",
                    "profile",
                    "leaky",
                    "offset cm",
                    "runs with windows",
                    "windows",
                    "models",
                ],
                about,
            )
            + f"<ul>{links}</ul>",
        ),
        (
            "table-v",
            "Test F1 per class (Table V)",
            html.table(header, rows, paper_cols=paper_cols, total_last=True)
            + html.para(
                "Shaded columns are the paper's Table V (XGBoost on a random window split, "
                "so leaky). Ours are each experiment's detailed model on its test set.",
                "note",
            ),
        ),
        ("models", "Test macro-F1 by model", html.table(["model", *names], by_model)),
    ]
    leaky = [e.name for e in exps if e.metrics["leaky"]]
    subtitle = html.para(
        f"{len(exps)} experiments. "
        + (f"Leaky (paper protocol): {', '.join(leaky)}." if leaky else "All grouped by run.")
    )
    page = html.page("fdd comparison: " + ", ".join(names), subtitle, sections)
    return write_text(Path(out_dir) / "index.html", page)


def _dataset(exp: Experiment) -> str:
    d = exp.dataset
    runs = pd.DataFrame(d["runs"])
    runs["stopped"] = runs["end_reason"].isin(EARLY_ENDS)
    windows = pd.DataFrame(d["windows"])
    per_scenario = windows.pivot_table(
        index="scenario", columns="label", values="windows", aggfunc="sum", fill_value=0
    )
    labels = [c for c in exp.metrics["classes"] if c in per_scenario.columns]
    by = runs.groupby("scenario").agg(
        cls=("class", "first"), runs=("run_id", "size"), samples=("rows", "sum"),
        contact=("contact_rows", "sum"), stopped=("stopped", "sum"),
    )  # fmt: skip
    rows = []
    for s, r in by.sort_values(["cls"]).iterrows():
        w = per_scenario.loc[s] if s in per_scenario.index else pd.Series(dtype=int)
        rows.append(
            [s, r.cls, r.runs, f"{r.samples:,}", _share(r.contact, r.samples), r.stopped]
            + [int(w.get(c, 0)) for c in labels]
            + [int(w.sum())]
        )
    total = ["all", "", int(by.runs.sum()), f"{by.samples.sum():,}",
             _share(by.contact.sum(), by.samples.sum()), int(by.stopped.sum())]  # fmt: skip
    total += [int(per_scenario[c].sum()) for c in labels] + [int(per_scenario.values.sum())]
    rows.append(total)
    header = ["scenario", "class", "runs", "samples", "contact %", "stopped runs",
              *[f"{c} windows" for c in labels], "windows"]  # fmt: skip
    w = exp.window
    note = (
        f"Windows are {w['size']} samples with stride {w['stride']}, labelled by the "
        f"{w['policy']} policy; "
        "a dropout run's OFF phases give Normal windows, and a run whose ON phases are shorter "
        "than a window gives none of its class. Contact %: the share of samples at which the "
        "robot touches a wall or obstacle; stopped runs: runs that ended stuck or in a "
        "collision before their time limit. A class that alone collides can be learnt as "
        "'pressed against a wall' rather than as its fault."
    )
    ends = runs["end_reason"].value_counts().to_dict()
    end_text = ", ".join(f"{v} {k}" for k, v in ends.items())
    src = f"Runs from {d['data']}" if d.get("data") else "Run folder not recorded"
    src += f", simulated under the {' and '.join(_profiles(exp))} profile"
    return (
        html.table(header, rows, total_last=True)
        + html.para(note, "note")
        + html.para(f"{src}. Run endings: {end_text}.", "note")
    )


def _profiles(exp: Experiment) -> list[str]:
    """The simulation profiles of an experiment's runs ("?" for runs made before profiles)."""
    return sorted({r.get("profile", "?") for r in exp.dataset["runs"]})


def _share(part: float, whole: float) -> str:
    return f"{100.0 * part / whole:.1f}" if whole else "-"


def _protocol(exp: Experiment) -> str:
    c, m = exp.config, exp.metrics
    if m["leaky"]:
        text = (
            f"The paper's protocol: a random stratified {1 - c['test_fraction']:.0%}/"
            f"{c['test_fraction']:.0%} split of windows, and random window folds. Half-overlapping "
            "windows of one run land on both sides, so these scores are optimistic (leaky); "
            "they are for comparison with the paper only."
        )
    else:
        text = (
            f"Grouped by run: {c['test_fraction']:.0%} of the runs of each scenario are held out "
            f"as the test set; {c['folds']}-fold StratifiedGroupKFold by run on the rest. Per "
            "outer fold, feature selection and Optuna see only that fold's training runs; "
            "early stopping uses a grouped hold-out. No run reaches both train and test."
        )
    details = [
        ["outer folds", c["folds"]],
        ["Optuna trials per study", c["trials"]],
        ["models", ", ".join(c["models"])],
        ["seed", c["seed"]],
        ["Normal class weight", f"x{c['normal_weight']:g} on balanced weights"],
        ["window", f"{exp.window['size']} samples, stride {exp.window['stride']}, "
                   f"{exp.window['policy']} labels"],
        ["selection", f"|Pearson| > {c['selection']['threshold']:g} dropped, top "
                      f"{c['selection']['k']} by XGBoost importance"],
        ["test set", f"{m['n_test_runs']} runs, {m['n_test_windows']:,} windows"],
    ]  # fmt: skip
    return html.para(text) + html.table(["setting", "value"], details)


def _paper_reference(exp: Experiment) -> tuple[dict, tuple, dict, str]:
    """The paper's per-class (P, R, F1), macro (P, R, F1), per-model macro-F1 and their source
    for this experiment's offset: Tables III-IV at 20 cm, Table V's F1 at 10, 5 or 2.5 cm."""
    off = exp.offset_cm()
    if off not in TABLE_V:
        return {}, (None, None, None), {}, "no table of the paper has this experiment's offset"
    if off != 20.0:
        col = TABLE_V[off]
        per_class = {c: (None, None, col[c]) for c in TABLE_III}
        return (
            per_class,
            (None, None, col["macro"]),
            {"xgboost": col["macro"]},
            f"Table V, {off:g} cm",
        )
    return TABLE_III, TABLE_III_MACRO, TABLE_IV, "Tables III-IV, 20 cm"


def _per_class(exp: Experiment, model: str) -> str:
    t = exp.metrics["test"][model]
    per_class, macro, _, source = _paper_reference(exp)
    confusion = np.array(t["confusion"])
    seen = (confusion.sum(axis=0) + confusion.sum(axis=1)) > 0  # in the truth or predicted
    present = [c for c, s in zip(t["classes"], seen, strict=True) if s]
    ci = exp.test_intervals(model)
    rows = []
    for c in exp.metrics["classes"]:
        s = t["per_class"][c]
        ours = [_f(s[k]) for k in ("precision", "recall", "f1")] if c in present else ["-"] * 3
        paper = per_class.get(c, (None, None, None))
        band = _interval(ci["per_class"].get(c)) if ci else "-"
        rows.append([c, *ours, band, s["support"], *map(_f, paper)])
    p, r = (np.mean([t["per_class"][c][k] for c in present]) for k in ("precision", "recall"))
    rows.append(["Macro avg", _f(p), _f(r), _f(t["macro_f1"]),
                 _interval(ci["macro_f1"]) if ci else "-", sum(x[5] for x in rows),
                 *map(_f, macro)])  # fmt: skip
    header = ["class", "precision", "recall", "F1", "F1 95 % interval (runs)", "test windows",
              "paper precision", "paper recall", "paper F1"]  # fmt: skip
    runs = f" over {ci['runs']} test runs" if ci else ""
    return (
        html.para(f"{display_name(model)} on the test set, beside the paper ({source}).")
        + html.table(header, rows, paper_cols={6, 7, 8}, total_last=True)
        + html.para(
            f"Shaded: the paper's XGBoost ({source}; a random window split, so leaky). Macro "
            "averages are over the classes present in the test truth or predictions; '-' marks "
            "a class that is neither. Intervals: 95 % percentile bootstrap resampling whole "
            f"runs{runs}, not windows; with two test runs of a class they are wide.",
            "note",
        )
    )


def _interval(band: list[float] | None) -> str:
    return "-" if band is None else f"[{band[0]:.2f}, {band[1]:.2f}]"


def _models(exp: Experiment) -> str:
    m = exp.metrics
    _, _, paper, source = _paper_reference(exp)
    rows = []
    for name in exp.models:
        f, t = m["folds"][name], m["test"][name]
        fa = t.get("false_alarms_per_hour")
        rows.append([
            display_name(name), f"{f['macro_f1_mean']:.3f} ± {f['macro_f1_std']:.3f}",
            _f(t["macro_f1"], 3), _f(t["accuracy"], 3), _f(t["roc_auc_macro"], 3),
            _f(fa, 0), _percent(paper.get(name)),
        ])  # fmt: skip
    header = ["model", "CV macro-F1 (outer folds)", "test macro-F1", "test accuracy",
              "test ROC AUC (OvR)", "false alarms / h", "paper test macro-F1 (%)"]  # fmt: skip
    return html.table(header, rows, paper_cols={6}) + html.para(
        f"All models see the same selected features per fold; shaded: the paper ({source}).",
        "note",
    )


def _evaluations(exp: Experiment) -> str:
    """Every ``fdd evaluate`` of this experiment: the final models on another dataset."""
    evals = evaluations(exp)
    if not evals:
        return html.para(
            "No evaluation yet: `fdd evaluate --exp NAME --data DIR` applies this experiment's "
            "final models to another dataset (another seed, room, fault size or profile).",
            "note",
        )
    rows = []
    for ev in evals:
        d = ev.dataset
        profiles = sorted({r.get("profile", "?") for r in d["runs"]})
        seen = f"{len(d['seen_runs'])} (LEAKY)" if ev.leaky else "0"
        rows.append(
            [ev.label, d["data"], ", ".join(profiles), d["n_runs"], d["n_windows"], seen]
            + [
                f"{_f(ev.metrics['models'][m]['macro_f1'])} "
                f"{_interval(ev.metrics['models'][m].get('intervals', {}).get('macro_f1'))}"
                for m in exp.models
            ]
            + [_f(ev.metrics["models"][exp.primary].get("false_alarms_per_hour"), 0)]
        )
    header = ["evaluation", "data", "profile", "runs", "windows", "runs it trained on",
              *[f"{display_name(m)} macro-F1 [95 % interval, runs]" for m in exp.models],
              f"{display_name(exp.primary)} false alarms / h"]  # fmt: skip
    out = html.table(header, rows)
    for ev in evals:
        per = ev.metrics["models"][exp.primary]["per_scenario"]
        scen = [[p["scenario"], ", ".join(p["labels"]), p["windows"], _f(p["correct"]),
                 p["mistaken_for"] or "-"] for p in per]  # fmt: skip
        out += html.para(f"{ev.name}: {display_name(exp.primary)} per scenario", "note")
        out += html.table(["scenario", "labels", "windows", "correct", "mostly mistaken for"],
                          scen)  # fmt: skip
    out += html.para(f"{display_name(exp.primary)}'s alarms (its decision layer, fitted on "
                     "training runs, unchanged) on each evaluation:", "note")  # fmt: skip
    out += _alarm_table({ev.label: ev.metrics["models"][exp.primary].get("alarms") for ev in evals})
    return out + html.para(
        "Every window of the other dataset (cut with this experiment's window settings) is "
        "scored by the final models, never refitted; `fdd report --compare EXP EXP@LABEL` puts "
        "an evaluation in a column beside experiments.",
        "note",
    )


def _alarm_table(sets: dict[str, dict | None]) -> str:
    """Alarm-level metrics (``fdd.learn.evaluate.alarm_metrics``), one row per set."""
    rows = []
    for name, a in sets.items():
        if a is None:
            continue
        n = a["episodes"]
        rate = alarm_rate(a) if "normal_hours" in a else "-"
        counts = [a[k] if n else "-" for k in ("missed", "isolated", "raised", "unknown")]
        rows.append([name, rate, n, counts[0], _f(a["delay_median_s"], 1),
                     _f(a["delay_p90_s"], 1), *counts[1:], _f(a["alarms_per_episode"], 1),
                     _percent(a["other_fault_share"])])  # fmt: skip
    if not rows:
        return ""
    header = ["set", "false alarms / h of Normal", "fault episodes", "missed",
              "median delay (s)", "90th pct delay (s)", "isolated (first alarm right)",
              "raised (any alarm)", "Unknown", "alarms per episode",
              "windows called another fault"]  # fmt: skip
    return html.table(header, rows)


def _decision(exp: Experiment, model: str, figs: _Figures) -> str:
    """The decision layer: calibration before and after its temperature, what it was fitted
    on, and its alarms on the test runs, per class."""
    t = exp.metrics["test"][model]
    if "alarms" not in t:
        return html.para(
            "Trained by an fdd without the decision layer: rerun `fdd train` for its alarms "
            "(`fdd evaluate` fits it from the stored fold predictions).",
            "note",
        )
    from fdd.report import plots

    layer = exp.decision(model)
    fit = layer.fitted
    c = t["calibration"]
    fig = plots.reliability(c, f"{display_name(model)}: test windows")
    driving = (
        f"{fit['normal_runs']} Normal runs of its own (`fdd train --alarm-data`)"
        if fit.get("normal_source") == "alarm data"
        else f"the training part's {fit['normal_runs']} Normal runs"
    )
    budget = (
        f"{fit['alarms_at_raise']} alarm(s) on {driving} ({fit['normal_hours']:.2f} h) at the "
        f"thresholds, for a budget of {fit['budget_per_hour']:g} per hour"
        + ("" if fit["budget_met"] else ", which no candidate threshold kept")
    )
    unknown = (
        ""
        if layer.unknown_at is None
        else f"; Unknown is raised when a CUSUM of novelty p-values less {layer.novelty_drift:g} "
        f"nats a window reaches {layer.unknown_at:g}"
        + (
            ""
            if layer.sustained_at is None
            else f", or one less {layer.sustained_drift:g} nats (sustained moderate novelty) "
            f"reaches {layer.sustained_at:g}"
        )
        + (
            ""
            if not layer.feature_levels
            else f", or a feature's own CUSUM of its evidence reaches its level "
            f"({layer.fitted['features']['factor']:g} times its largest excursion on "
            "the hours of Normal driving; "
            f"{sum(lv is None for lv in layer.feature_levels)} of the "
            f"{len(layer.feature_levels)} features, constant within a run there, are not "
            "summed)"
        )
    )
    text = (
        f"Window probabilities go through a causal filter over the classes (a sticky HMM, "
        f"docs/protocol.md) fitted on the folds' held-out predictions of training runs: "
        f"temperature {layer.temperature:.3g}; an alarm is raised when P(fault) reaches "
        f"{layer.raise_at:.6g} and cleared at {layer.clear_at:g}{unknown}; {budget}. Expected "
        f"calibration error on the test windows {c['ece_before']:.3f} before the temperature, "
        f"{c['ece_after']:.3f} after."
    )
    a = t["alarms"]
    per = {f"test: {k}": v for k, v in a["per_class"].items()}
    caption = "Reliability of the test windows' top-class probabilities, 15 equal-width bins."
    table = _alarm_table({"test runs": a} | per)
    return html.para(text) + figs.add("reliability", fig, caption) + table


def _confusion(exp: Experiment, model: str, figs: _Figures) -> str:
    from fdd.report import plots

    t = exp.metrics["test"][model]
    fig = plots.confusion(
        np.array(t["confusion"]), t["classes"], f"{display_name(model)}, test set"
    )
    return figs.add("confusion", fig, "Rows: true class; columns: predicted.")


def _roc(exp: Experiment, model: str, figs: _Figures) -> str:
    from fdd.report import plots

    fig = plots.roc(exp.test_predictions(model), exp.metrics["classes"], display_name(model))
    return figs.add("roc", fig, "One-vs-rest ROC curves of the test windows' class scores.")


def _shap(exp: Experiment, figs: _Figures) -> str:
    from fdd.report import plots

    explainable = [m for m in exp.models if MODELS.get(m) and MODELS[m].explainable]
    if not explainable:
        return html.para("No model SHAP explains in this experiment (XGBoost).", "note")
    if not exp.has_shap:
        return html.para(
            f"The experiment has {display_name(explainable[0])} but no SHAP values (its "
            "training stopped before them); rerun `fdd train` with this --exp.",
            "note",
        )
    ex = exp.explanation()
    top = ex.global_ranking().head(10)
    rows = [[i + 1, f, f"{v:.3f}"] for i, (f, v) in enumerate(top.items())]
    out = figs.add(
        "shap_global",
        plots.shap_bar(ex),
        f"Mean |SHAP| of the final {display_name(explainable[0])} over the explained windows "
        "and its class outputs, as the paper's Fig. 2 (a mean, not a sum); each bar is split "
        "into the shares of the class outputs.",
    )
    out += html.table(["rank", "feature", "mean |SHAP| (over windows and classes)"], rows)
    for k, c in enumerate(ex.classes):
        if not np.abs(ex.values[:, :, k]).any():
            continue
        body = figs.add(
            f"shap_beeswarm_{c}",
            plots.shap_beeswarm(ex, c),
            f"Each dot is a test window; right of zero pushes towards {c}.",
        )
        opened = " open" if k == 0 else ""
        out += f"<details{opened}><summary>{c}</summary>{body}</details>"
    return out


def _delays(exp: Experiment, model: str, figs: _Figures) -> str:
    from fdd.learn.evaluate import detection_delays, fault_episodes
    from fdd.report import plots

    t = exp.metrics["test"]
    test = exp.test_predictions(model)
    run_ids, t_end = test["run_id"].to_numpy(dtype=object), test["t_end"].to_numpy()
    records = detection_delays(
        run_ids,
        test["t_start"].to_numpy(),
        t_end,
        test["predicted"].to_numpy(dtype=object),
        fault_episodes(exp.runs, run_ids, t_end),
    )
    if records:
        out = figs.add(
            "detection_delay",
            plots.detection_delays(records, exp.metrics["classes"], display_name(model)),
            "Every fault episode of the test runs: a periodic fault's every ON phase, or the "
            "whole fault from its onset. A window counts if it overlaps the episode; episodes "
            "that no scored window overlaps (short ON phases have no pure window) are left out.",
        )
    else:
        out = html.para("The test runs hold no fault episode.", "note")
    rates = {display_name(m): t[m].get("false_alarms_per_hour") for m in exp.models}
    if any(v is not None for v in rates.values()):
        out += figs.add(
            "false_alarms",
            plots.false_alarms(rates, "false alarms on Normal test runs"),
            f"A false alarm is a window of a Normal-scenario test run predicted as a fault; each "
            f"window adds one stride ({exp.window['stride']} samples, "
            f"{exp.metrics['stride_s']:g} s) of new data.",
        )
    else:
        out += html.para("No Normal-scenario run in the test set: no false-alarm rate.", "note")
    return out


def _detectability(exp: Experiment, model: str, figs: _Figures) -> str:
    from fdd.learn.detectability import FOUND, detectability, smallest_found, smallest_text
    from fdd.report import plots

    p = exp.predictions
    p = p[(p["model"] == model) & p["split"].isin(["cv", "test"])]
    t = detectability(p, exp.runs)
    if t.empty or t.groupby(["class", "timing"]).size().max() < 2:
        return html.para("No fault was run at more than one size: no detectability curve "
                         "(configs/campaigns/physical.yaml runs three).", "note")  # fmt: skip
    out = figs.add(
        "detectability",
        plots.detectability(t, display_name(model)),
        "F1 of each fault class against its size, over its runs and every Normal run, each "
        "window scored by a model that never saw its run (cross-validation folds, and the "
        "final model on test runs); bars: 95 % run bootstrap. Circled: a bias from the start "
        "inside the units' own turn-on spread, undetectable in principle.",
    )
    found = smallest_found(t)
    rows = [[r._1, r.timing, smallest_text(r.smallest, r.unit)] for r in found.itertuples()]
    return out + html.table(["fault", "timing", f"smallest size with F1 >= {FOUND}"], rows)


def _sizes(exp: Experiment) -> str:
    sizes, ages = exp.metrics.get("magnitude") or {}, exp.metrics.get("age") or {}
    if not sizes and not ages:
        return html.para("No class had sizes or onset times to learn (a regressor needs "
                         "three sizes among a class's training runs; an onset time, a fault "
                         "acting on the odometry begun at two times at least).",
                         "note")  # fmt: skip

    def cell(m: dict | None) -> str:
        if not m or "mae" not in m:
            return "-"
        lo, hi = m["scored_on"]
        rel = f" ({100 * m['relative_mae']:.0f} %)" if "relative_mae" in m else ""
        guess = f"; a constant: {m['constant_mae']:.3g}" if "constant_mae" in m else ""
        return f"{m['mae']:.3g}{rel} {m['unit']}{guess}, on {lo:.3g}-{hi:.3g} ({m['runs']} runs)"

    rows = [[c, cell(sizes.get(c)), cell(ages.get(c))] for c in sorted({*sizes, *ages})]
    note = html.para(
        "Per fault class, the regressors' mean absolute error on the test runs' windows of "
        "that class (given the true class, so it measures the estimate and not the "
        "classifier), in brackets relative to the true size, beside the error of the best "
        "constant guess (the true values' median); a physical fault's size in multiples of "
        "its sensor's specification. A drift's error grows with its rate and its age alike: "
        "the time since onset is what can separate them.",
        "note",
    )
    return note + html.table(["class", "size: MAE", "time since onset: MAE"], rows)


def _timelines(exp: Experiment, model: str, figs: _Figures) -> str:
    from fdd.dataset.store import read_run, run_path
    from fdd.report import plots

    data = exp.dataset.get("data")
    if not data:
        return html.para("The experiment does not record its run folder: no timelines.", "note")
    if not Path(data).is_dir():
        return html.para(f"The run folder {data} is not available here: no timelines.", "note")
    test = exp.test_predictions(model)
    runs = pd.DataFrame(exp.dataset["runs"]).set_index("run_id")
    majority = test.groupby("run_id")["label"].agg(lambda s: s.value_counts().index[0])
    class_of = runs["class"] if "class" in runs else majority
    out = ""
    for c in exp.metrics["classes"]:
        own = [r for r in sorted(majority.index) if class_of.get(r) == c]
        if not own:
            continue
        run = own[0]
        scenario = runs.loc[run, "scenario"]
        path = run_path(Path(data), scenario, run)
        if not path.exists():
            out += html.para(f"{path}: missing, no timeline for {c}.", "note")
            continue
        table = read_run(path, ["t", "ranges", "label"])
        ranges = np.stack(table.column("ranges").to_numpy(zero_copy_only=False))
        w = test[test["run_id"] == run]
        correct = (w["predicted"] == w["label"]).mean()
        t = table.column("t").to_numpy()
        fig = plots.timeline(
            t,
            ranges.astype(float),
            table.column("label").to_numpy(zero_copy_only=False),
            w,
            exp.metrics["classes"],
            float(runs.loc[run, "range_max"]),
            exp.metrics["stride_s"],
            f"{run} ({scenario}): {correct:.0%} of its {len(w)} windows correct",
        )
        out += figs.add(
            f"timeline_{c}",
            fig,
            f"A {c} test run: logged ranges per beam over time, the sample labels, and "
            f"{display_name(model)}'s prediction from each window's end.",
        )
    return out


def _provenance(exp: Experiment) -> str:
    v = exp.versions
    rows = [["experiment folder", str(exp.path)], ["train config hash", exp.config_hash]]
    rows += [[k, v[k]] for k in sorted(v)]
    runs = exp.dataset["runs"]
    hashes = {r["config_hash"] for r in runs if r.get("config_hash")}
    rows.append(["runs", f"{len(runs)}; each run's config hash (scenario, seed, sim config) is "
                         f"in dataset.json ({len(hashes)} distinct)"])  # fmt: skip
    return html.table(["what", "value"], rows)


DEFAULT_REPORTS = Path("reports")


def write_report(
    exp: str | None,
    *,
    artifacts: Path,
    out: Path | None = None,
    on_figure: Callable[[str], None] | None = None,
) -> Path:
    """``fdd report``: the report of experiment ``exp`` (a name in ``artifacts`` or a folder;
    the latest when None) into ``out`` (default ``reports/<exp>``)."""
    exp_dir = resolve(exp, artifacts)
    target = out or DEFAULT_REPORTS / exp_dir.name
    read_experiment(exp_dir)  # a broken experiment is named before the output folder
    check_writable(target, "--out")
    return build_report(exp_dir, target, on_figure)


def write_comparison(names: list[str], *, artifacts: Path, out: Path | None = None) -> Path:
    """``fdd report --compare``: experiments side by side, into ``out`` (default
    ``reports/compare-A-vs-B``)."""
    if len(names) < 2:
        raise ConfigError("--compare takes two or more experiment names")
    exps = [read_column(n, artifacts) for n in names]
    target = out or DEFAULT_REPORTS / ("compare-" + "-vs-".join(e.name for e in exps))
    check_writable(target, "--out")
    return build_comparison(exps, target)
