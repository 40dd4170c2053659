"""What ``fdd diagnose`` writes for one run: the window verdicts (Parquet and CSV), the
alarms, a timeline figure and a page in the report's style."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.atomic import write_text
from fdd.dataset.schema import RunMetadata
from fdd.dataset.store import parquet_bytes, write_bytes
from fdd.report import html, plots


def write_diagnosis(
    out: Path,
    frame: pd.DataFrame,
    alarms: list[dict],
    agreement: dict | None,
    cols: dict[str, np.ndarray],
    meta: RunMetadata,
    *,
    source: Path,
    experiment: str,
    model: str,
    classes: list[str],
    stride_s: float,
    undefined: list[str],
) -> Path:
    """Write the files into ``out`` (created) and return the page's path."""
    import pyarrow as pa

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_bytes(out / "predictions.parquet", parquet_bytes(pa.Table.from_pandas(frame)))
    write_text(out / "predictions.csv", frame.to_csv(index=False))
    summary = {
        "source": str(source),
        "run_id": meta.run_id,
        "experiment": experiment,
        "model": model,
        "alarms": alarms,
        "agreement": agreement,
        "missing_columns": meta.missing,
        "undefined_features": undefined,
    }
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    labels = (
        np.asarray(cols["label"], dtype=object)
        if "label" in frame
        else np.full(len(cols["t"]), None, dtype=object)
    )
    fig = plots.timeline(
        cols["t"],
        cols["ranges"],
        labels,
        frame,
        classes,
        meta.range_max,
        stride_s,
        f"{meta.run_id}: {experiment} ({model})",
    )
    png = plots.save(fig, out / "timeline.png").read_bytes()
    return write_text(out / "index.html", _page(summary, frame, png, meta))


def alarm_line(a: dict) -> str:
    """One line per alarm, as the command prints it."""
    size = "" if a["magnitude"] is None else f", size {a['magnitude']:.3g} {a['unit']}".rstrip()
    cleared = "active at the end" if a["cleared_s"] is None else f"cleared {a['cleared_s']:.1f} s"
    return (
        f"{a['class']}: raised {a['raised_s']:.1f} s, {cleared} "
        f"(peak p {a['peak_probability']:.2f}{size})"
    )


def _page(summary: dict, frame: pd.DataFrame, png: bytes, meta: RunMetadata) -> str:
    found, agree = summary["alarms"], summary["agreement"]
    rows = [
        [
            a["class"],
            f"{a['raised_s']:.1f}",
            "-" if a["cleared_s"] is None else f"{a['cleared_s']:.1f}",
            f"{a['peak_probability']:.2f}",
            "-" if a["magnitude"] is None else f"{a['magnitude']:.3g} {a['unit']}",
        ]
        for a in found
    ]
    alarms = (
        html.table(["class", "raised (s)", "cleared (s)", "peak p", "size"], rows)
        if rows
        else html.para("No alarm: the decision layer kept Normal throughout.")
    )
    body = [("alarms", "Alarms", alarms)]
    body.append(
        (
            "timeline",
            "Timeline",
            html.figure(
                png,
                "timeline.png",
                "Scan ranges over time, the labels (when the run has them) and each window's "
                "verdict, drawn for one stride from the window's end.",
                "timeline",
            ),
        )
    )
    if agree is not None:
        per = [[c, f"{v:.2f}"] for c, v in sorted(agree["per_class"].items())]
        text = (
            f"{agree['accuracy']:.1%} of {agree['windows']} windows agree with the label "
            f"at their end; {agree['episodes_found']} of {agree['fault_episodes']} labelled "
            "fault episodes (ON phases) overlap an alarm of their class."
        )
        body.append(
            (
                "labels",
                "Agreement with the labels",
                html.para(text) + html.table(["label", "windows agreeing"], per),
            )
        )
    notes = []
    if summary["missing_columns"]:
        notes.append(f"The source lacks {', '.join(summary['missing_columns'])}.")
    if summary["undefined_features"]:
        notes.append(
            f"Undefined on it (NaN, read by the trees as missing): "
            f"{', '.join(summary['undefined_features'])}."
        )
    source = html.para(f"{summary['source']}: run {meta.run_id}, {len(frame)} windows.")
    body.append(("source", "Source", source + "".join(html.para(n, "note") for n in notes)))
    subtitle = html.para(f"Experiment {summary['experiment']}, model {summary['model']}.")
    return html.page(f"fdd diagnose: {meta.run_id}", subtitle, body)
