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
