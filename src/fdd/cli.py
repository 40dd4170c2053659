"""The ``fdd`` command line. Commands only parse, load config, call one library function, print.

Exit codes: 0 success; 1 the work failed; 2 a usage or configuration error.
"""

from __future__ import annotations

import math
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

ConfigOption = Annotated[
    Path | None,
    typer.Option(
        "--config",
        exists=True,
        dir_okay=False,
        help="Simulation config (default: configs/sim.yaml).",
    ),
]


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
    config: ConfigOption = None,
) -> None:
    """Run one navigated episode of a fault scenario and plot its paths, goals and last scan."""
    from fdd.config import load_scenario, load_sim_config
    from fdd.episode import run_episode
    from fdd.report.figures import plot_episode
    from fdd.sim.world import make_world

    try:
        scenario = load_scenario(fault)
        world = make_world(load_sim_config(config), layout_seed)
        with err.status(f"simulating {duration:g} s of {scenario.name} ..."):
            result = run_episode(world, duration, seed, scenario)
    except FddError as exc:
        raise _fail(exc) from None
    plot_episode(world, result, out, scenario.name)
    c = result.columns
    err_m = math.dist((c["map_x"][-1], c["map_y"][-1]), (c["gt_x"][-1], c["gt_y"][-1]))
    err.print(
        f"simulated {c['t'][-1]:.1f} s: {result.goals_reached} goals reached, "
        f"{result.goals_abandoned} abandoned, {int(c['collision'].sum())} scans in contact, "
        f"final AMCL error {err_m:.3f} m; end: {result.end_reason}",
        highlight=False,
    )
    print(out)


@app.command()
def faults() -> None:
    """List the fault scenarios: class, default runs and duration, faults and parameters."""
    from rich.table import Table

    from fdd.config import load_scenario, scenario_names

    table = Table(title="fault scenarios (configs/scenarios)")
    for col in ("scenario", "class", "runs", "duration s", "faults"):
        table.add_column(col)
    try:
        for name in scenario_names():
            s = load_scenario(name)
            table.add_row(
                name, s.class_, str(s.runs), f"{s.duration:g}", _describe_faults(s) or "none"
            )
    except FddError as exc:
        raise _fail(exc) from None
    Console().print(table)


def _describe_faults(scenario) -> str:
    from fdd.config import MAGNITUDE_FIELD

    parts = []
    for f in scenario.faults:
        field, unit = MAGNITUDE_FIELD[f.type]
        value = getattr(f, field)
        shown = f"U{list(value.uniform)}" if hasattr(value, "uniform") else f"{value:g}"
        text = f"{f.type} {field}={shown}{(' ' + unit) if unit else ''}"
        if f.schedule.mode == "periodic":
            text += f", OFF {f.schedule.interval:g} s / ON {f.schedule.duration:g} s"
        if f.onset:
            text += f", onset {f.onset:g} s"
        if f.duration is not None:
            text += f", for {f.duration:g} s"
        parts.append(text)
    return "; ".join(parts)


@app.command()
def simulate(
    fault: Annotated[
        list[str] | None,
        typer.Option("--fault", help="Scenario to simulate (repeatable); see `fdd faults`."),
    ] = None,
    campaign: Annotated[
        Path | None,
        typer.Option(
            exists=True, dir_okay=False, help="Campaign file, e.g. configs/campaigns/paper.yaml."
        ),
    ] = None,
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
    workers: Annotated[
        int | None, typer.Option(min=1, help="Parallel workers (default: one per core).")
    ] = None,
    out: Annotated[Path, typer.Option(help="Dataset folder.")] = Path("data/raw"),
    backend: Annotated[
        str, typer.Option(help="pool (local processes) or dask (LocalCluster).")
    ] = "pool",
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a dask.distributed scheduler, tcp://HOST:PORT.")
    ] = None,
    overwrite: Annotated[
        bool, typer.Option(help="Replace stored runs whose configuration changed.")
    ] = False,
    config: ConfigOption = None,
) -> None:
    """Simulate runs into Parquet files, in parallel; finished runs are skipped on a rerun.

    Exit code 1 when a run failed (the others are kept), 2 on bad input, 130 when interrupted.
    """
    from fdd.config import load_campaign, load_scenario, load_sim_config
    from fdd.dataset.batch import BACKENDS, plan, plan_campaign

    if (campaign is None) == (not fault):
        raise typer.BadParameter(
            "give either --fault (one or more) or --campaign", param_hint="--fault"
        )
    if backend not in BACKENDS:
        raise typer.BadParameter(
            f"must be one of {set(BACKENDS)}; got {backend!r}", param_hint="--backend"
        )
    try:
        sim = load_sim_config(config)
        if campaign is not None:
            specs = plan_campaign(
                load_campaign(campaign), sim, runs=runs, duration=duration, seed=seed
            )
        else:
            scenarios = [load_scenario(name) for name in fault]
            entries = [(s, runs or s.runs, duration or s.duration) for s in scenarios]
            specs = plan(entries, sim, seed=seed or 0)
        _check_writable(out)
        report = _run_with_progress(specs, out, workers, backend, scheduler, overwrite)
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


def _check_writable(out: Path) -> None:
    import tempfile

    from fdd.errors import ConfigError

    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise ConfigError(f"--out: cannot write to {out} ({exc.strerror or exc})") from None


def _run_with_progress(specs, out, workers, backend, scheduler, overwrite):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from fdd.dataset.batch import run_campaign

    progress = Progress(
        TextColumn("simulating"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("runs  {task.fields[samples]:,} samples  {task.fields[rate]} samples/s"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=err,
    )
    with progress:
        task = progress.add_task("runs", total=len(specs), samples=0, rate="-")

        def on_progress(outcome, report):
            elapsed = max(progress.tasks[task].elapsed or 1e-9, 1e-9)
            progress.update(
                task,
                completed=report.skipped + report.finished + len(report.failed),
                samples=report.samples,
                rate=f"{report.samples / elapsed:,.0f}",
            )

        report = run_campaign(
            specs,
            out,
            workers=workers,
            backend=backend,
            scheduler=scheduler,
            overwrite=overwrite,
            on_progress=on_progress,
        )
    return report


@app.command()
def features(
    data: Annotated[Path, typer.Option(help="Folder of run files.")] = Path("data/raw"),
    out: Annotated[Path, typer.Option(help="Windows file to write.")] = Path(
        "data/features/windows.parquet"
    ),
    policy: Annotated[
        str, typer.Option(help="pure (drop mixed-label windows, the paper's) or majority.")
    ] = "pure",
    workers: Annotated[
        int | None, typer.Option(min=1, help="Parallel workers (default: one per core).")
    ] = None,
) -> None:
    """Extract sliding-window features (60 samples, stride 30) of every run."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from fdd.features.extract import extract_features
    from fdd.features.windows import POLICIES

    if policy not in POLICIES:
        raise typer.BadParameter(
            f"must be one of {set(POLICIES)}; got {policy!r}", param_hint="--policy"
        )
    progress = Progress(
        TextColumn("features"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("runs"),
        TimeRemainingColumn(),
        console=err,
    )
    try:
        with progress:
            task = progress.add_task("runs", total=None)
            table = extract_features(
                data,
                out,
                policy=policy,
                workers=workers,
                on_run=lambda k, n: progress.update(task, completed=k, total=n),
            )
    except FddError as exc:
        raise _fail(exc) from None
    n_features = table.num_columns - 7
    err.print(f"{table.num_rows:,} windows x {n_features} features -> {out}", highlight=False)
    print(out)


@app.command()
def train(
    data: Annotated[Path, typer.Option(help="Folder of run files.")] = Path("data/raw"),
    features_file: Annotated[
        Path | None,
        typer.Option(
            "--features", help="Windows file (default: <data>/../features/windows.parquet)."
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
    exp: Annotated[
        str | None, typer.Option(help="Experiment name (default: protocol + a config hash).")
    ] = None,
    storage: Annotated[
        str | None, typer.Option(help="Optuna RDB URL (default: a journal file in the experiment).")
    ] = None,
    seed: Annotated[
        int | None, typer.Option(min=0, help="Seed of splits, sampler and models.")
    ] = None,
    artifacts: Annotated[Path, typer.Option(help="Folder of experiments.")] = Path("artifacts"),
    campaign: Annotated[
        Path | None,
        typer.Option(
            exists=True,
            dir_okay=False,
            help="Train on this campaign's runs only (the data folder may hold several).",
        ),
    ] = None,
    config: Annotated[
        Path | None,
        typer.Option(exists=True, dir_okay=False, help="Train config (configs/train.yaml)."),
    ] = None,
) -> None:
    """Nested cross-validation of Optuna-tuned classifiers, then one score on held-out runs.

    Features are computed first when missing or stale. Exit code 2 on unusable data.
    """
    import hashlib

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
    from rich.table import Table

    from fdd.config import load_campaign, load_sim_config, load_train_config
    from fdd.dataset.batch import plan_campaign
    from fdd.learn.train import ensure_features, require_finished, restrict_to_runs
    from fdd.learn.train import train as run_training

    overrides = {
        k: v
        for k, v in {
            "protocol": protocol,
            "folds": folds,
            "trials": trials,
            "seed": seed,
            "models": models.split(",") if models else None,
        }.items()
        if v is not None
    }
    try:
        cfg = load_train_config(config, overrides)
        features_path = features_file or data.parent / "features" / "windows.parquet"
        run_ids = None
        if campaign is not None:
            run_ids = [s.run_id for s in plan_campaign(load_campaign(campaign), load_sim_config())]
            require_finished(run_ids, str(campaign), data)
        with err.status("features ..."):
            df = ensure_features(data, features_path, cfg)
        if run_ids is not None:
            df = restrict_to_runs(df, run_ids)
        digest = hashlib.sha256(
            (cfg.model_dump_json() + ",".join(sorted(df["run_id"].unique()))).encode()
        ).hexdigest()[:8]
        exp_dir = artifacts / (exp or f"{cfg.protocol}-{digest}")
        total = (cfg.folds + 1) * len(cfg.models) * (cfg.trials + 1) + ("xgboost" in cfg.models)
        progress = Progress(
            TextColumn("training"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.description}"),
            TimeElapsedColumn(),
            console=err,
        )
        with progress:
            task = progress.add_task("", total=total)
            result = run_training(
                df,
                cfg,
                exp_dir,
                storage_url=storage,
                data_dir=data,
                run_ids=run_ids,
                on_step=lambda s: progress.update(task, advance=1, description=s),
            )
    except FddError as exc:
        raise _fail(exc) from None
    m = result.metrics
    leak = " (LEAKY: windows of one run on both sides)" if result.leaky else ""
    title = f"{m['protocol']} protocol{leak}"
    table = Table(title=title)
    for col in ("model", "CV macro-F1", "test macro-F1", "test accuracy", "test ROC AUC"):
        table.add_column(col)
    for name in cfg.models:
        f, t = m["folds"][name], m["test"][name]
        table.add_row(
            name,
            f"{f['macro_f1_mean']:.3f} +- {f['macro_f1_std']:.3f}",
            f"{t['macro_f1']:.3f}",
            f"{t['accuracy']:.3f}",
            f"{t['roc_auc_macro']:.3f}",
        )
    Console().print(table)
    err.print(f"{m['n_windows']} windows of {m['n_runs']} runs; test: {m['n_test_runs']} runs")
    print(result.path)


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
    artifacts: Annotated[Path, typer.Option(help="Folder of experiments.")] = Path("artifacts"),
    out: Annotated[
        Path | None,
        typer.Option(help="Report folder (default: reports/<exp>, or reports/compare-<names>)."),
    ] = None,
) -> None:
    """Write an experiment's HTML report (tables beside the paper's, figures, provenance).

    `fdd report --compare A B C` puts experiments side by side (the paper's Table V).
    """
    import matplotlib

    from fdd.errors import ConfigError
    from fdd.report.build import build_comparison, build_report
    from fdd.report.experiment import latest

    matplotlib.use("Agg")  # figures go to files; no display needed

    def resolve(name: str) -> Path:
        p = Path(name)
        return p if p.is_dir() and (p / "metrics.json").exists() else artifacts / name

    if experiments and not compare:
        raise typer.BadParameter(
            "give experiment names only with --compare, e.g. fdd report --compare A B",
            param_hint="--compare",
        )
    try:
        if compare:
            if len(experiments or []) < 2 or exp is not None:
                raise typer.BadParameter(
                    "--compare takes two or more experiment names and no --exp",
                    param_hint="--compare",
                )
            dirs = [resolve(e) for e in experiments]
            target = out or Path("reports") / ("compare-" + "-vs-".join(d.name for d in dirs))
            with err.status(f"comparing {len(dirs)} experiments ..."):
                path = build_comparison(dirs, target)
        else:
            exp_dir = resolve(exp) if exp else latest(artifacts)
            target = out or Path("reports") / exp_dir.name
            with err.status(f"report of {exp_dir} ...") as status:
                path = build_report(exp_dir, target, lambda f: status.update(f"drew {f}"))
    except FddError as exc:
        raise _fail(exc) from None
    except OSError as exc:  # the experiment loaded; writing the report failed
        msg = f"--out: cannot write to {target} ({exc.strerror or exc})"
        raise _fail(ConfigError(msg)) from None
    err.print(f"report -> {path}", highlight=False)
    print(path)


@app.command()
def info(
    data: Annotated[Path, typer.Argument(help="Dataset folder.")] = Path("data/raw"),
) -> None:
    """Summarise a dataset: runs, samples, simulated hours, disk size and failures."""
    from rich.table import Table

    from fdd.dataset.info import summarize

    try:
        rows = summarize(data)
    except FddError as exc:
        raise _fail(exc) from None
    table = Table(title=f"dataset {data}")
    for col in ("class", "scenario", "runs", "samples", "sim h", "MB", "failed"):
        table.add_column(col, justify="left" if col in ("class", "scenario") else "right")
    for r in rows:
        table.add_row(
            r.cls,
            r.scenario,
            str(r.runs),
            f"{r.samples:,}",
            f"{r.sim_hours:.2f}",
            f"{r.bytes / 1e6:.1f}",
            str(r.failed),
        )
    table.add_row(
        "all",
        "",
        str(sum(r.runs for r in rows)),
        f"{sum(r.samples for r in rows):,}",
        f"{sum(r.sim_hours for r in rows):.2f}",
        f"{sum(r.bytes for r in rows) / 1e6:.1f}",
        str(sum(r.failed for r in rows)),
        style="bold",
    )
    Console().print(table)


if __name__ == "__main__":
    app()
