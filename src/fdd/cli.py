"""The ``fdd`` command line. Each command parses, calls one library function, and prints.

Exit codes: 0 success; 1 the work failed; 2 a usage or configuration error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from fdd.errors import FddError

app = typer.Typer(
    help="Fault detection and diagnosis for a simulated Stretch base.\n\n"
    "Exit codes: 0 ok, 1 work failed, 2 usage or configuration error.",
    no_args_is_help=True,
    pretty_exceptions_show_locals=False,
    add_completion=False,
)
err = Console(stderr=True)

# Options shared by several commands, declared once.
SimConfigOption = Annotated[
    Path | None,
    typer.Option(
        "--config", exists=True, dir_okay=False, help="Simulation config (configs/sim.yaml)."
    ),
]
ProfileOption = Annotated[
    str | None,
    typer.Option(
        help="Simulation profile: ideal (the paper's world), stretch (a real Stretch's "
        "sensors, odometry and rooms), randomised (stretch's uncertain parameters drawn per "
        "run), unseen_lidar, unseen_base (docs/realism.md), or a profile YAML; default: the "
        "campaign's, else ideal."
    ),
]
DataOption = Annotated[Path, typer.Option(help="Folder of run files.")]
ArtifactsOption = Annotated[Path, typer.Option(help="Folder of experiments.")]
WorkersOption = Annotated[
    int | None,
    typer.Option(min=1, help="Parallel workers (default: FDD_WORKERS, else one per core)."),
]
JsonOption = Annotated[
    bool, typer.Option("--json", help="Print the table as JSON (values, not display text).")
]
CampaignOption = Annotated[
    Path | None,
    typer.Option(
        exists=True, dir_okay=False, help="Campaign file, e.g. configs/campaigns/paper.yaml."
    ),
]


def _policy(value: str | None) -> str | None:
    from fdd.config.features import POLICIES

    if value is not None and value not in POLICIES:
        raise typer.BadParameter(f"must be one of {set(POLICIES)}; got {value!r}")
    return value


PolicyOption = Annotated[
    str | None,
    typer.Option(
        callback=_policy,
        help="Window labels: pure (drop windows that mix labels), last (every window, its last "
        "sample's label), majority or fault_active (docs/protocol.md); default: "
        "configs/features.yaml's, for fdd evaluate the experiment's.",
    ),
]
StrideOption = Annotated[
    int | None,
    typer.Option(
        min=1,
        help="Samples from one window's start to the next (default: configs/features.yaml's, "
        "30: half-overlapping windows); the decision layer decides once a stride.",
    ),
]
DATA = Path("data/raw")
ARTIFACTS = Path("artifacts")


def _classes(value: str | None, option: str) -> str | None:
    """A comma-separated list of fault classes, each checked against the catalog."""
    if value is None:
        return None
    from fdd.faults.catalog import CLASSES, NORMAL

    faults = [c for c in CLASSES if c != NORMAL]
    bad = [c for c in value.split(",") if c not in faults]
    if bad:
        raise typer.BadParameter(
            f"unknown class {bad[0]!r}; the fault classes are {', '.join(faults)}",
            param_hint=option,
        )
    return value


def _version(value: bool) -> None:
    if value:
        from fdd import __version__

        print(__version__)
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print version.")
    ] = False,
) -> None:
    """Fault detection and diagnosis for a simulated Stretch base."""


def _fail(exc: FddError) -> typer.Exit:
    err.print(f"[red]error:[/red] {exc}", highlight=False, soft_wrap=True)
    return typer.Exit(code=2)


def _progress(label: str, *columns):
    """A progress bar on stderr that disappears when done: the summary line that follows says
    what happened, and an error stays one line."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    return Progress(
        TextColumn(label), BarColumn(), MofNCompleteColumn(), *columns, console=err, transient=True
    )


@app.command()
def preview(
    out: Annotated[Path, typer.Option(help="PNG to write.")] = Path("demo/preview.png"),
    duration: Annotated[
        float, typer.Option(min=0.1, max=3600.0, help="Simulated seconds to run.")
    ] = 60.0,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the run's random streams.")] = 0,
    fault: Annotated[
        str,
        typer.Option(help="Scenario name in configs/scenarios/, or a scenario YAML file."),
    ] = "normal",
    layout_seed: Annotated[
        int | None,
        typer.Option(min=0, help="Draw obstacle poses from this seed (default: the config's)."),
    ] = None,
    config: SimConfigOption = None,
    profile: ProfileOption = None,
) -> None:
    """Run one navigated episode of a fault scenario and plot its paths, goals and last scan."""
    from fdd.report.figures import preview_run

    try:
        with err.status(f"simulating {duration:g} s of {fault} ..."):
            summary = preview_run(
                out,
                fault=fault,
                duration=duration,
                seed=seed,
                layout_seed=layout_seed,
                sim_config=config,
                profile=profile or "ideal",
            )
    except FddError as exc:
        raise _fail(exc) from None
    err.print(summary, highlight=False)
    print(out)


@app.command()
def faults(as_json: JsonOption = False) -> None:
    """List the fault scenarios: class, default runs and duration, faults and parameters."""
    from fdd.config.scenario import describe_faults, load_scenario, scenario_names
    from fdd.tables import Table, show

    try:
        rows = []
        for name in scenario_names():
            s = load_scenario(name)
            rows.append((name, s.class_, s.runs, s.duration, describe_faults(s)))
    except FddError as exc:
        raise _fail(exc) from None
    cols = ("scenario", "class", "runs", "duration s", "faults")
    show(Table("fault scenarios (configs/scenarios)", cols, rows,
               formats={"duration s": "{:g}".format}, right=frozenset({"runs", "duration s"})),
         as_json=as_json)  # fmt: skip


@app.command()
def simulate(
    fault: Annotated[
        list[str] | None,
        typer.Option("--fault", help="Scenario to simulate (repeatable); see `fdd faults`."),
    ] = None,
    campaign: CampaignOption = None,
    runs: Annotated[
        int | None, typer.Option(min=1, help="Runs per scenario (default: the scenario's).")
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option(min=1.0, help="Seconds per run (default: campaign's, scenario's)."),
    ] = None,
    seed: Annotated[
        int | None, typer.Option(min=0, help="Campaign seed (default: the campaign's, else 0).")
    ] = None,
    workers: WorkersOption = None,
    out: Annotated[Path, typer.Option(help="Dataset folder.")] = DATA,
    backend: Annotated[
        str, typer.Option(help="pool (local processes) or dask (LocalCluster).")
    ] = "pool",
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a dask.distributed scheduler, tcp://HOST:PORT.")
    ] = None,
    overwrite: Annotated[
        bool, typer.Option(help="Replace stored runs whose configuration changed.")
    ] = False,
    config: SimConfigOption = None,
    profile: ProfileOption = None,
    id_prefix: Annotated[
        str,
        typer.Option(
            help="Put before every run id, so a campaign simulated under two profiles can "
            "share one folder (e.g. 'ideal-')."
        ),
    ] = "",
) -> None:
    """Simulate runs into Parquet files, in parallel; finished runs are skipped on a rerun.

    Exit code 1 when a run failed (the others are kept), 2 on bad input, 130 when interrupted.
    """
    from rich.progress import TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from fdd.atomic import check_writable
    from fdd.dataset.batch import check_backend, plan_request, run_campaign
    from fdd.threads import default_workers

    progress = _progress(
        "simulating",
        TextColumn("runs  {task.fields[samples]:,} samples  {task.fields[rate]} samples/s"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )

    def on_progress(outcome, report):
        elapsed = max(progress.tasks[0].elapsed or 1e-9, 1e-9)
        done = report.skipped + report.finished + len(report.failed)
        rate = f"{report.samples / elapsed:,.0f}"
        progress.update(0, completed=done, samples=report.samples, rate=rate)

    try:
        specs = plan_request(
            faults=fault, campaign=campaign, runs=runs, duration=duration, seed=seed,
            sim_config=config, profile=profile, prefix=id_prefix,
        )  # fmt: skip
        check_backend(backend)
        workers = workers or default_workers()
        check_writable(out, "--out")
        with progress:
            progress.add_task("runs", total=len(specs), samples=0, rate="-")
            report = run_campaign(
                specs, out, workers=workers, backend=backend, scheduler=scheduler,
                overwrite=overwrite, on_progress=on_progress,
            )  # fmt: skip
    except FddError as exc:
        raise _fail(exc) from None
    err.print(
        f"{report.finished} runs simulated, {report.skipped} already done and skipped, "
        f"{len(report.failed)} failed; {report.samples:,} samples, "
        f"{report.sim_seconds / 3600:.2f} simulated h in {report.wall_time:.1f} s -> {out}",
        highlight=False,
    )
    if report.interrupted:
        err.print("interrupted: finished runs are kept; rerun the command to resume")
        raise typer.Exit(code=130)
    if report.failed:
        err.print(
            f"[red]failed runs[/red] (errors in {out}/runs.parquet): {', '.join(report.failed)}"
        )
        raise typer.Exit(code=1)


@app.command()
def features(
    data: DataOption = DATA,
    out: Annotated[Path, typer.Option(help="Windows file to write.")] = Path(
        "data/features/windows.parquet"
    ),
    policy: PolicyOption = None,
    stride: StrideOption = None,
    workers: WorkersOption = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            help="Address of a dask.distributed scheduler, tcp://HOST:PORT: runs go "
            "to its workers as bytes (no shared file system needed)."
        ),
    ] = None,
) -> None:
    """Extract sliding-window features of every run (windows as in configs/features.yaml)."""
    from rich.progress import TimeRemainingColumn

    from fdd.config.features import load_features_config
    from fdd.features.extract import extract_features
    from fdd.features.table import META

    progress = _progress("features", TimeRemainingColumn())
    try:
        given = {"policy": policy, "stride": stride}
        overrides = {"window": {k: v for k, v in given.items() if v is not None}}
        window = load_features_config(overrides=overrides).window
        with progress:
            task = progress.add_task("runs", total=None)
            table = extract_features(
                data,
                out,
                window,
                workers=workers,
                scheduler=scheduler,
                on_run=lambda k, n: progress.update(task, completed=k, total=n),
            )
    except FddError as exc:
        raise _fail(exc) from None
    n_features = table.num_columns - len(META)
    err.print(f"{table.num_rows:,} windows x {n_features} features -> {out}", highlight=False)
    print(out)


@app.command()
def train(
    data: DataOption = DATA,
    features_file: Annotated[
        Path | None,
        typer.Option(
            "--features",
            help="Windows file (default: <data>/../features/windows.parquet, or beside it one "
            "named for windows other than configs/features.yaml's: windows-stride10.parquet).",
        ),
    ] = None,
    protocol: Annotated[
        str | None, typer.Option(help="grouped (by run, the default) or paper (leaky).")
    ] = None,
    folds: Annotated[int | None, typer.Option(min=2, help="Outer folds.")] = None,
    trials: Annotated[int | None, typer.Option(min=1, help="Optuna trials per study.")] = None,
    models: Annotated[
        str | None, typer.Option(help="Comma-separated: xgboost,adaboost,svm,mlp.")
    ] = None,
    families: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated feature families selection may use (default: the train "
            "config's, all of lidar,pose,residual,temporal,map,redundancy); drop one for an "
            "ablation."
        ),
    ] = None,
    exclude: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated feature names or fnmatch patterns ('tf_speed_*') left out of "
            "every family (an ablation)."
        ),
    ] = None,
    exp: Annotated[
        str | None, typer.Option(help="Experiment name (default: protocol + a config hash).")
    ] = None,
    storage: Annotated[
        str | None, typer.Option(help="Optuna RDB URL (default: a journal file in the experiment).")
    ] = None,
    seed: Annotated[
        int | None, typer.Option(min=0, help="Seed of splits, sampler and models.")
    ] = None,
    artifacts: ArtifactsOption = ARTIFACTS,
    campaign: CampaignOption = None,
    config: Annotated[
        Path | None,
        typer.Option(exists=True, dir_okay=False, help="Train config (configs/train.yaml)."),
    ] = None,
    as_json: JsonOption = False,
    workers: WorkersOption = None,
    policy: PolicyOption = None,
    stride: StrideOption = None,
    without: Annotated[
        str | None,
        typer.Option(
            callback=lambda v: _classes(v, "--without"),
            help="Comma-separated fault classes whose runs are left out (a diagnoser that "
            "never saw them: score them with `fdd evaluate --unknown-classes`).",
        ),
    ] = None,
    alarm_data: Annotated[
        Path | None,
        typer.Option(
            exists=True,
            file_okay=False,
            help="Folder of Normal runs from another campaign seed (normal_calibration.yaml) "
            "whose hours set the alarm thresholds (default: the folds' held-out Normal runs).",
        ),
    ] = None,
) -> None:
    """Nested cross-validation of Optuna-tuned classifiers, then one score on held-out runs.

    Features are computed first when missing or stale (with --policy or --stride other than
    the config's, into a table named for them beside the default one, windows-pure.parquet or
    windows-stride10.parquet). With --campaign, only that
    campaign's runs are used, each checked to be simulated as the campaign plans it.
    Exit code 2 on unusable data.
    """
    from rich.progress import TextColumn, TimeElapsedColumn

    from fdd.learn.models import load_train_config
    from fdd.learn.train import total_steps, train_dataset
    from fdd.tables import Table, show

    overrides = {
        k: v
        for k, v in {
            "protocol": protocol,
            "folds": folds,
            "trials": trials,
            "seed": seed,
            "models": models.split(",") if models else None,
            "families": families.split(",") if families else None,
            "exclude": exclude.split(",") if exclude else None,
        }.items()
        if v is not None
    }
    progress = _progress("training", TextColumn("{task.description}"), TimeElapsedColumn())
    try:
        steps = total_steps(load_train_config(config, overrides))
        with progress:
            feats = progress.add_task("features", total=None)
            task = progress.add_task("", total=steps)
            result = train_dataset(
                data,
                artifacts=artifacts,
                features=features_file,
                exp=exp,
                campaign=campaign,
                config=config,
                overrides=overrides,
                storage_url=storage,
                workers=workers,
                policy=policy,
                stride=stride,
                without=without.split(",") if without else None,
                alarm_data=alarm_data,
                on_features=lambda k, n: progress.update(feats, completed=k, total=n),
                on_step=lambda s: progress.update(task, advance=1, description=s),
            )
    except FddError as exc:
        raise _fail(exc) from None
    m = result.metrics
    leak = " (LEAKY: windows of one run on both sides)" if result.leaky else ""
    rows = [
        (name, (m["folds"][name]["macro_f1_mean"], m["folds"][name]["macro_f1_std"]),
         m["test"][name]["macro_f1"], m["test"][name]["accuracy"], m["test"][name]["roc_auc_macro"])
        for name in result.models
    ]  # fmt: skip
    three = "{:.3f}".format
    cols = ("model", "CV macro-F1", "test macro-F1", "test accuracy", "test ROC AUC")
    formats = {c: three for c in cols[2:]} | {"CV macro-F1": lambda v: f"{v[0]:.3f} +- {v[1]:.3f}"}
    show(Table(f"{m['protocol']} protocol{leak}", cols, rows, formats=formats),
         as_json=as_json, extra={"path": str(result.path)})  # fmt: skip
    err.print(f"{m['n_windows']} windows of {m['n_runs']} runs; test: {m['n_test_runs']} runs")
    if not as_json:
        print(result.path)


@app.command()
def evaluate(
    exp: Annotated[str, typer.Option(help="Experiment name in --artifacts, or its folder.")],
    data: Annotated[Path, typer.Option(help="Folder of run files to score.")],
    features_file: Annotated[
        Path | None,
        typer.Option(
            "--features",
            help="Windows file (default: <data>/../features/windows.parquet, or beside it one "
            "named for windows other than configs/features.yaml's: windows-stride10.parquet).",
        ),
    ] = None,
    name: Annotated[
        str | None,
        typer.Option(help="Evaluation label (default: the data folder's last two parts)."),
    ] = None,
    campaign: CampaignOption = None,
    policy: PolicyOption = None,
    unknown_classes: Annotated[
        bool,
        typer.Option(
            "--unknown-classes",
            help="Also score runs of classes the experiment never saw (window metrics on the "
            "known classes' windows; alarms on every run: raised as a fault, as Unknown).",
        ),
    ] = False,
    artifacts: ArtifactsOption = ARTIFACTS,
    as_json: JsonOption = False,
) -> None:
    """Apply an experiment's final models to another dataset; write its metrics, per-scenario
    table and predictions under <artifacts>/<exp>/eval/<name>/ (shown by `fdd report`).

    Features are cut with the experiment's window settings, extracted when missing or stale.
    Exit code 2 when the dataset cannot be scored (for example classes the experiment lacks).
    """
    from fdd.learn.apply import evaluate_dataset
    from fdd.learn.artifacts import resolve
    from fdd.learn.evaluate import alarm_rate
    from fdd.learn.models import display_name
    from fdd.tables import Table, show

    progress = _progress("features")
    try:
        with progress:
            task = progress.add_task("runs", total=None)
            ev = evaluate_dataset(
                resolve(exp, artifacts), data, features=features_file, label=name,
                campaign=campaign, policy=policy, unknown_classes=unknown_classes,
                on_run=lambda k, n: progress.update(task, completed=k, total=n),
            )  # fmt: skip
    except FddError as exc:
        raise _fail(exc) from None
    rows = [
        (display_name(model), m["macro_f1"], m["accuracy"], m["false_alarms_per_hour"], a,
         a["delay_median_s"], (a["missed"], a["episodes"]))
        for model, m in ev.metrics["models"].items()
        for a in [m["alarms"]]
    ]  # fmt: skip
    cols = ("model", "macro-F1", "accuracy", "flagged windows / h", "alarms / h",
            "median delay", "missed")  # fmt: skip
    formats = {
        "macro-F1": "{:.3f}".format,
        "accuracy": "{:.3f}".format,
        "flagged windows / h": lambda v: "-" if v is None else f"{v:.0f}",
        "alarms / h": alarm_rate,
        "median delay": lambda v: "-" if v is None else f"{v:.0f} s",
        "missed": lambda v: f"{v[0]} of {v[1]}",
    }
    title = (
        f"{ev.name}: {ev.dataset['n_windows']:,} windows of {ev.dataset['n_runs']} runs in {data}"
    )
    show(Table(title, cols, rows, formats=formats), as_json=as_json,
         extra={"path": str(ev.path), "leaky": bool(ev.leaky)})  # fmt: skip
    if ev.leaky:
        err.print(
            f"[red]LEAKY[/red]: {len(ev.dataset['seen_runs'])} of these runs trained the final "
            "models (listed in dataset.json, seen_runs); their scores are not a test",
        )
    if not as_json:
        print(ev.path)


@app.command()
def report(
    experiments: Annotated[
        list[str] | None,
        typer.Argument(help="With --compare: two or more experiment names (or folders)."),
    ] = None,
    exp: Annotated[
        str | None,
        typer.Option(help="Experiment name in --artifacts, or a folder (default: the latest)."),
    ] = None,
    compare: Annotated[
        bool, typer.Option("--compare", help="Put the EXPERIMENTS side by side.")
    ] = False,
    artifacts: ArtifactsOption = ARTIFACTS,
    out: Annotated[
        Path | None,
        typer.Option(help="Report folder (default: reports/<exp>, or reports/compare-<names>)."),
    ] = None,
) -> None:
    """Write an experiment's HTML report (tables beside the paper's, figures, provenance).

    `fdd report --compare A B C` puts experiments side by side (the paper's Table V).
    """
    import matplotlib

    from fdd.report.build import write_comparison, write_report

    matplotlib.use("Agg")  # figures go to files; no display needed
    if experiments and not compare:
        raise typer.BadParameter(
            "give experiment names only with --compare, e.g. fdd report --compare A B",
            param_hint="--compare",
        )
    if compare and exp is not None:
        raise typer.BadParameter("--compare takes experiment names, not --exp", "--compare")
    try:
        if compare:
            with err.status(f"comparing {len(experiments or [])} experiments ..."):
                path = write_comparison(experiments or [], artifacts=artifacts, out=out)
        else:
            with err.status(f"report of {exp or 'the latest experiment'} ...") as status:
                path = write_report(
                    exp,
                    artifacts=artifacts,
                    out=out,
                    on_figure=lambda f: status.update(f"drew {f}"),
                )
    except FddError as exc:
        raise _fail(exc) from None
    err.print(f"report -> {path}", highlight=False)
    print(path)


@app.command()
def info(
    data: Annotated[Path, typer.Argument(help="Dataset folder.")] = DATA,
    as_json: JsonOption = False,
    card: Annotated[
        bool,
        typer.Option(
            "--card",
            help="Also write the dataset's card into DIR: croissant.json (MLCommons Croissant, "
            "validated by mlcroissant) and a README.md datasheet.",
        ),
    ] = False,
    license_: Annotated[
        str | None,
        typer.Option(
            "--license", help="The card's license, a URL or SPDX id (default: configs/card.yaml's)."
        ),
    ] = None,
) -> None:
    """Summarise a dataset: runs, samples, contact with walls, runs stopped early (stuck or in a
    collision), simulated hours, disk size and failures."""
    from fdd.dataset.info import drawn_ranges, profiles, summarize, total
    from fdd.tables import Table, show

    try:
        summary = summarize(data)
        names = profiles(data)
        if card:
            from fdd.report.card import write_card

            for path in write_card(data, license=license_):
                err.print(f"card -> {path}", highlight=False)
    except FddError as exc:
        raise _fail(exc) from None
    rows = [(r.cls, r.scenario, r.runs, r.samples, r.contact_percent, r.stopped, r.sim_hours,
             r.bytes / 1e6, r.failed) for r in [*summary, total(summary)]]  # fmt: skip
    cols = ("class", "scenario", "runs", "samples", "contact%", "stop", "sim h", "MB", "fail")
    formats = {
        "samples": "{:,}".format,
        "contact%": lambda v: "-" if v is None else f"{v:.1f}",
        "sim h": "{:.2f}".format,
        "MB": "{:.1f}".format,
    }
    # Compact on a terminal, so that nine columns fit 80 characters without cutting a cell.
    table = Table(f"dataset {data} (profile {', '.join(names)})", cols, rows, formats=formats,
                  right=frozenset(cols[2:]), compact=True, bold_last=True)  # fmt: skip
    drawn = drawn_ranges(data)
    show(table, as_json=as_json, extra={"profiles": names} | (
        {"drawn": {p: {"runs": n, "min": lo, "median": mid, "max": hi}
                   for p, n, lo, mid, hi in drawn}} if drawn else {}))  # fmt: skip
    if drawn and not as_json:
        show(Table("drawn per run (randomised profile)", ("parameter", "runs", "min", "median",
                   "max"), drawn, formats=dict.fromkeys(("min", "median", "max"), "{:.4g}".format),
                   right=frozenset(("runs", "min", "median", "max")), compact=True))  # fmt: skip
    err.print(
        "contact%: share of samples in contact with a wall or obstacle; stop: runs that "
        "ended stuck or in a collision before their time limit; fail: runs that failed",
        highlight=False,
    )


TopicsOption = Annotated[
    Path | None,
    typer.Option(
        "--topics", exists=True, dir_okay=False,
        help="Topic and frame names (YAML; default configs/ros/topics.yaml, Stretch's).",
    ),
]  # fmt: skip
BagProfileOption = Annotated[
    str | None,
    typer.Option(
        "--profile",
        help="For a bag fdd did not write: the profile whose beam layout and scan rate its "
        "scans are resampled to (ideal or stretch; default: configs/ros/topics.yaml's).",
    ),
]


@app.command("export")
def export_(
    source: Annotated[Path, typer.Argument(help="A run file, or a dataset folder of them.")],
    out: Annotated[Path, typer.Option(help="Folder for the bags (one rosbag2 folder per run).")],
    storage: Annotated[str, typer.Option(help="rosbag2 storage: mcap or sqlite3.")] = "mcap",
    distro: Annotated[
        str,
        typer.Option(
            help="What reads the bag: humble (metadata version 5, as Humble's rosbag2 writes "
            "it) or jazzy (version 9); also the message definitions."
        ),
    ] = "humble",
    start_time: Annotated[
        str | None,
        typer.Option(
            "--start-time",
            help="The bag's clock at the run's start: ISO 8601 (UTC unless it says) or "
            "seconds since 1970 (default: the topics file's start_time); recorded in the bag.",
        ),
    ] = None,
    topics: TopicsOption = None,
) -> None:
    """Write runs as ROS 2 bags: /scan, /odom, /tf, /tf_static, /amcl_pose, the IMU,
    /stretch/cmd_vel, /joint_states, /map and, under /fdd, the truth, labels and fdd's
    internals (docs/ros.md)."""
    from fdd.config.topics import load_topics, start_ns
    from fdd.ros.messages import DISTROS
    from fdd.ros.to_bag import STORAGES, export_run

    if storage not in STORAGES:
        raise typer.BadParameter(
            f"must be one of {sorted(STORAGES)}; got {storage!r}", param_hint="--storage"
        )
    if distro not in DISTROS:
        raise typer.BadParameter(
            f"must be one of {sorted(DISTROS)}; got {distro!r}", param_hint="--distro"
        )
    try:
        start = None if start_time is None else start_ns(start_time)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--start-time") from None
    try:
        runs = _run_files(source)
        cfg = load_topics(topics)
        with _progress("export") as bar:
            task = bar.add_task("export", total=len(runs))
            for run in runs:
                path = export_run(run, out, storage=storage, distro=distro, topics=cfg,
                                  start=start)  # fmt: skip
                bar.advance(task)
                print(path)
    except (FddError, FileExistsError) as exc:
        raise _fail(exc) from None
    err.print(f"{len(runs)} bag(s) -> {out}", highlight=False)


def _run_files(source: Path) -> list[Path]:
    from fdd.dataset.store import run_files
    from fdd.errors import DataContractError

    if not source.exists():
        raise DataContractError(f"{source}: no such run file or dataset folder")
    return [source] if source.is_file() else run_files(source)


@app.command("import")
def import_(
    bags: Annotated[list[Path], typer.Argument(help="Bags: rosbag2 folders or ROS 1 .bag files.")],
    out: Annotated[Path, typer.Option(help="Dataset folder to write the runs into.")],
    topics: TopicsOption = None,
    profile: BagProfileOption = None,
) -> None:
    """Read recorded bags into run files (scans resampled to the logged beams, every topic at
    10 Hz); what a bag cannot give is null and named in the run's metadata."""
    from fdd.config.topics import load_topics
    from fdd.ros.from_bag import import_bag

    try:
        cfg = load_topics(topics)
        for bag in bags:
            with err.status(f"importing {bag} ..."):
                path = import_bag(bag, out, topics=cfg, profile=profile)
            print(path)
    except (FddError, FileExistsError) as exc:
        raise _fail(exc) from None


@app.command()
def diagnose(
    source: Annotated[Path, typer.Argument(help="A run file, a bag, or a folder of them.")],
    exp: Annotated[str, typer.Option(help="Experiment name in --artifacts, or its folder.")],
    model: Annotated[str, typer.Option(help="Which of the experiment's final models.")] = "xgboost",
    out: Annotated[
        Path | None, typer.Option(help="Output folder (default: reports/diagnose/<source name>).")
    ] = None,
    artifacts: ArtifactsOption = ARTIFACTS,
    topics: TopicsOption = None,
    profile: BagProfileOption = None,
    bag_out: Annotated[
        Path | None,
        typer.Option(
            help="Also write each run as a rosbag2 in this folder: the source's topics (a "
            "run file is exported first) and the alarms on /diagnostics, for Foxglove or "
            "rqt_robot_monitor."
        ),
    ] = None,
) -> None:
    """Stream runs through a trained diagnoser window by window, as on the robot: one line per
    alarm its decision layer raises, and per run the verdicts (Parquet, CSV), a timeline
    figure and an HTML page."""
    import matplotlib
    import numpy as np

    from fdd.config.topics import load_topics
    from fdd.learn.artifacts import read_experiment, resolve
    from fdd.learn.verdicts import (
        agreement,
        alarm_records,
        diagnose_columns,
        diagnosed_bag,
        load_diagnoser,
        load_run,
        sources,
    )
    from fdd.report.diagnosis import alarm_line, write_diagnosis

    matplotlib.use("Agg")
    try:
        exp_dir = resolve(exp, artifacts)
        experiment = read_experiment(exp_dir)
        if model not in experiment.models:
            raise typer.BadParameter(
                f"must be one of {experiment.models}; got {model!r}", param_hint="--model"
            )
        found_sources = sources(source)
        cfg = load_topics(topics)
        base = out or Path("reports") / "diagnose" / source.stem
        for src in found_sources:
            with err.status(f"reading {src} ..."):
                cols, meta = load_run(src, topics=cfg, profile=profile)
            diagnoser = load_diagnoser(exp_dir, meta, model)
            with _progress("windows") as bar:
                task = bar.add_task(meta.run_id, total=None)
                frame = diagnose_columns(
                    diagnoser,
                    cols,
                    lambda done, total, task=task: bar.update(task, completed=done, total=total),
                )
            found = alarm_records(diagnoser.alarms)
            agree = agreement(frame, cols, found)
            folder = base if len(found_sources) == 1 else base / meta.run_id
            period = float(np.median(np.diff(cols["t"]))) if len(cols["t"]) > 1 else 0.0
            page = write_diagnosis(
                folder,
                frame,
                found,
                agree,
                cols,
                meta,
                source=src,
                experiment=experiment.name,
                model=model,
                classes=diagnoser.classes,
                stride_s=diagnoser.stride * period,
                undefined=sorted(diagnoser.undefined),
            )
            print(f"{meta.run_id}: {len(frame)} windows, {len(found)} alarm(s)")
            for a in found:
                print(f"  {alarm_line(a)}")
            if agree is not None:
                print(
                    f"  agreement with the labels: {agree['accuracy']:.1%} of windows, "
                    f"{agree['episodes_found']} of {agree['fault_episodes']} fault episodes found"
                )
            if diagnoser.undefined:
                err.print(
                    f"  [yellow]note[/yellow]: {len(diagnoser.undefined)} of the model's "
                    f"{len(diagnoser.features)} features are undefined on this source, which "
                    f"lacks {', '.join(meta.missing)}: {', '.join(sorted(diagnoser.undefined))}",
                    highlight=False,
                )
            err.print(f"  -> {page}", highlight=False)
            if bag_out is not None:
                bag = diagnosed_bag(src, bag_out / meta.run_id, frame, found, cols, cfg)
                err.print(f"  -> {bag} (alarms on {cfg.topics.diagnostics})", highlight=False)
    except (FddError, FileExistsError) as exc:
        raise _fail(exc) from None


if __name__ == "__main__":
    app()
