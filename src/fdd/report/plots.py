"""The report's figures. Each function returns a matplotlib Figure; ``save`` writes one as
PNG. The backend is the caller's: ``fdd report`` selects Agg, a notebook keeps its inline one."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from fdd.atomic import atomic_path
from fdd.faults.catalog import CLASSES
from fdd.learn.detectability import FOUND
from fdd.learn.explain import Explanation
from fdd.learn.magnitude import SPEC

COLORS = dict(zip(CLASSES, plt.get_cmap("tab10").colors, strict=False))


def save(fig: Figure, path: Path) -> Path:
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", dpi=100)
    finally:
        plt.close(fig)
    return Path(path)


def confusion(matrix: np.ndarray, classes: list[str], title: str) -> Figure:
    """Counts beside the row-normalised matrix (recall on the diagonal)."""
    counts = np.asarray(matrix, dtype=float)
    rows = counts.sum(axis=1, keepdims=True)
    norm = np.divide(counts, rows, out=np.zeros_like(counts), where=rows > 0)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    for ax, m, fmt, name in (
        (axes[0], counts, "{:.0f}", "counts"),
        (axes[1], norm, "{:.2f}", "share of the true class"),
    ):
        ax.imshow(m / max(m.max(), 1e-12), cmap="Blues", vmin=0, vmax=1)
        for i in range(len(classes)):
            for j in range(len(classes)):
                dark = m[i, j] > 0.6 * m.max()
                ax.text(
                    j,
                    i,
                    fmt.format(m[i, j]),
                    ha="center",
                    va="center",
                    fontsize=9,
                    color="white" if dark else "black",
                )
        ax.set_xticks(range(len(classes)), classes, rotation=35, ha="right")
        ax.set_yticks(range(len(classes)), classes)
        ax.set_xlabel("predicted")
        ax.set_ylabel("true")
        ax.set_title(name)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def roc(test: pd.DataFrame, classes: list[str], title: str) -> Figure:
    """One-vs-rest ROC curve of every class with both positives and negatives."""
    from sklearn.metrics import auc, roc_curve

    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    truth = test["label"].to_numpy(dtype=object)
    for c in classes:
        positive = truth == c
        if positive.all() or not positive.any():
            continue
        fpr, tpr, _ = roc_curve(positive, test[f"score_{c}"].to_numpy())
        ax.plot(fpr, tpr, color=COLORS[c], lw=1.6, label=f"{c} (AUC {auc(fpr, tpr):.3f})")
    ax.plot([0, 1], [0, 1], color="0.6", ls="--", lw=1)
    ax.set_xlabel("false positive rate")
    ax.set_ylabel("true positive rate")
    ax.set_xlim(-0.01, 1.01)
    ax.set_ylim(-0.01, 1.01)
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


def shap_bar(exp: Explanation, top: int = 20) -> Figure:
    """Mean |SHAP| over the windows and class outputs per feature (the paper's Fig. 2), the
    top ``top`` features; each bar split into its class outputs' shares."""
    per = exp.per_class()
    outputs = per.columns[per.to_numpy().any(axis=0)]
    per = per[outputs] / len(outputs)
    order = exp.global_ranking().index[:top][::-1]
    fig, ax = plt.subplots(figsize=(9, 0.32 * len(order) + 1.6))
    left = np.zeros(len(order))
    for c in outputs:
        v = per.loc[order, c].to_numpy()
        ax.barh(range(len(order)), v, left=left, color=COLORS[c], label=c)
        left += v
    ax.set_yticks(range(len(order)), order, fontsize=8)
    ax.set_xlabel(f"mean |SHAP| (log-odds) over windows and the {len(outputs)} class outputs")
    ax.set_title(f"global SHAP importance, {len(exp.labels)} stratified test windows")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


def shap_beeswarm(exp: Explanation, cls: str, top: int = 15) -> Figure:
    """SHAP values of class ``cls``'s output per window, coloured by the feature's value."""
    import shap

    k = exp.classes.index(cls)
    values = shap.Explanation(
        values=exp.values[:, :, k],
        base_values=np.full(len(exp.labels), exp.base_values[k]),
        data=exp.data,
        feature_names=exp.features,
    )
    fig = plt.figure(figsize=(9, 0.36 * top + 1.8))
    shap.plots.beeswarm(values, max_display=top, show=False, plot_size=None)
    fig.axes[0].set_title(f"SHAP of the {cls} output ({len(exp.labels)} test windows)")
    fig.tight_layout()
    return fig


def detection_delays(records: list[dict], classes: list[str], title: str) -> Figure:
    """Seconds from each fault episode's start to its first correct window, per class, with
    the share of the scored episodes (those some test window overlaps) detected at all."""
    every = pd.DataFrame(records)
    df = every[every["scored"]]
    shown = [c for c in classes if c in set(every["class"])]
    fig, ax = plt.subplots(figsize=(9.5, 0.6 * max(len(shown), 1) + 1.6))
    rng = np.random.default_rng(0)
    for i, c in enumerate(shown):
        d = df.loc[df["class"] == c, "delay_s"]
        hit = d.dropna().to_numpy(dtype=float)
        if len(hit):
            ax.boxplot(hit, positions=[i], orientation="horizontal", widths=0.5, showfliers=False)
            ax.scatter(
                hit,
                i + rng.uniform(-0.18, 0.18, len(hit)),
                s=10,
                color=COLORS[c],
                alpha=0.6,
                zorder=3,
            )
        med = f"median {np.median(hit):.1f} s" if len(hit) else "never detected"
        unscored = int(((every["class"] == c) & ~every["scored"]).sum())
        if unscored:
            med += f"; {unscored} without a window"
        ax.annotate(
            f"{len(hit)}/{len(d)} detected, {med}",
            (1.0, i),
            xycoords=("axes fraction", "data"),
            xytext=(6, 0),
            textcoords="offset points",
            va="center",
            fontsize=8,
        )
    ax.set_yticks(range(len(shown)), shown)
    ax.set_ylim(len(shown) - 0.4, -0.6)  # first class on top, as in the tables
    ax.set_xlabel("detection delay (s): episode start to the end of the first correct window")
    ax.set_title(title)
    fig.tight_layout()
    return fig


def false_alarms(rates: dict[str, float | None], title: str) -> Figure:
    """False alarms per hour of Normal test runs, per model."""
    names = [m for m, r in rates.items() if r is not None]
    values = [rates[m] for m in names]
    fig, ax = plt.subplots(figsize=(6.4, 0.5 * len(names) + 1.6))
    bars = ax.barh(range(len(names)), values, color="tab:red")
    ax.bar_label(bars, labels=[f"{v:.0f}/h" for v in values], padding=3, fontsize=8)
    ax.set_yticks(range(len(names)), names)
    ax.set_xlim(0, max(values + [1.0]) * 1.25)
    ax.invert_yaxis()  # first model on top, as in the tables
    ax.set_xlabel("windows of Normal runs predicted as a fault, per hour")
    ax.set_title(title)
    fig.tight_layout()
    return fig


def reliability(summary: dict, title: str) -> Figure:
    """The reliability diagram (``fdd.learn.calibration.calibration_summary``): accuracy
    against mean top-class confidence per confidence bin, before and after the temperature;
    the diagonal is perfect calibration."""
    fig, ax = plt.subplots(figsize=(4.8, 4.4))
    ax.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--")
    for key, name in (("before", "as the model gives them"), ("after", "after the temperature")):
        bins = [b for b in summary[f"reliability_{key}"] if b["windows"]]
        ece = summary[f"ece_{key}"]
        ax.plot([b["confidence"] for b in bins], [b["accuracy"] for b in bins], marker="o",
                ms=3, label=f"{name} (ECE {ece:.3f})")  # fmt: skip
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("mean confidence of the top class, per bin")
    ax.set_ylabel("share of its windows right")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def timeline(
    t: np.ndarray,
    ranges: np.ndarray,
    labels: np.ndarray,
    windows: pd.DataFrame,
    classes: list[str],
    range_max: float,
    stride_s: float,
    title: str,
) -> Figure:
    """A run's ranges over time (beam x time heatmap), its sample labels and the prediction
    of every scored window, drawn for one stride from the window's end (when an online
    detector decides); white where no window was scored (mixed-label windows are dropped)."""
    fig, axes = plt.subplots(
        3, 1, figsize=(11, 4.6), sharex=True, gridspec_kw={"height_ratios": [6, 0.6, 0.6]}
    )
    shown = np.where(np.isfinite(ranges) & (ranges <= range_max), ranges, np.nan)
    cmap = plt.get_cmap("viridis").with_extremes(bad="white")
    im = axes[0].imshow(
        shown.T,
        aspect="auto",
        origin="lower",
        cmap=cmap,
        vmin=0,
        vmax=range_max,
        extent=(t[0], t[-1], 0, ranges.shape[1]),
        interpolation="nearest",
    )
    axes[0].set_ylabel("beam")
    axes[0].set_title(title)
    fig.subplots_adjust(left=0.07, right=0.88, top=0.92, bottom=0.2, hspace=0.25)
    box = axes[0].get_position()
    cax = fig.add_axes((0.895, box.y0, 0.014, box.height))
    fig.colorbar(im, cax=cax, label="range (m); white: no return")
    palette = ListedColormap([COLORS[c] for c in classes])
    codes = np.array([classes.index(c) if c in classes else -1 for c in labels], dtype=float)
    codes[codes < 0] = np.nan
    axes[1].imshow(
        codes[None, :],
        aspect="auto",
        cmap=palette,
        vmin=-0.5,
        vmax=len(classes) - 0.5,
        extent=(t[0], t[-1], 0, 1),
        interpolation="nearest",
    )
    axes[1].set_yticks([0.5], ["label"])
    for end, predicted in windows[["t_end", "predicted"]].itertuples(index=False):
        axes[2].axvspan(end, min(end + stride_s, t[-1]), color=COLORS[predicted], lw=0)
    axes[2].set_yticks([0.5], ["predicted"])
    axes[2].set_ylim(0, 1)
    axes[2].set_xlabel("time (s)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=COLORS[c]) for c in classes]
    handles.append(plt.Rectangle((0, 0), 1, 1, facecolor="white", edgecolor="0.5"))
    fig.legend(handles, [*classes, "no scored window"], ncol=len(handles), fontsize=8,
               loc="lower center", frameon=False)  # fmt: skip
    return fig


def detectability(t: pd.DataFrame, title: str) -> Figure:
    """F1 against size per fault class (``fdd.learn.detectability``), onsets and from-start
    runs apart, with run-bootstrap intervals; rows undetectable in principle circled."""
    classes = list(dict.fromkeys(t["class"]))
    fig, axes = plt.subplots(1, len(classes), figsize=(3.6 * len(classes), 3.2), squeeze=False)
    for ax, cls in zip(axes[0], classes, strict=True):
        for timing, style in (("onset", "-o"), ("from start", "--s")):
            g = t[(t["class"] == cls) & (t["timing"] == timing)].sort_values("size")
            if g.empty:
                continue
            err = [g["f1"] - g["low"], g["high"] - g["f1"]]
            ax.errorbar(g["size"], g["f1"], yerr=err, fmt=style, capsize=3, label=timing)
            hidden = g[g["undetectable"]]
            ax.scatter(hidden["size"], hidden["f1"], s=120, facecolors="none",
                       edgecolors="grey", zorder=3)  # fmt: skip
        ax.axhline(FOUND, color="grey", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_ylim(-0.02, 1.02)
        unit = t[t["class"] == cls]["unit"].iloc[0]
        ax.set_xlabel("size (x the sensor's spec)" if unit == SPEC else f"size ({unit})")
        ax.set_title(cls)
        ax.legend(fontsize=7, loc="lower right")
    axes[0][0].set_ylabel("F1, runs the model never saw")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig
