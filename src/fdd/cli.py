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
        float, typer.Option(min=0.1, max=3600.0, help="Simulated seconds to drive.")
    ] = 30.0,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the sensor noise.")] = 0,
    layout_seed: Annotated[
        int | None,
        typer.Option(min=0, help="Draw obstacle poses from this seed (default: the config's)."),
    ] = None,
    config: ConfigOption = None,
) -> None:
    """Drive the robot around its room with a reactive wander and plot path and scan."""
    from fdd.config import load_sim_config
    from fdd.preview import drive_preview
    from fdd.report.figures import plot_drive
    from fdd.sim.world import make_world

    try:
        world = make_world(load_sim_config(config), layout_seed)
    except FddError as exc:
        raise _fail(exc) from None
    with err.status(f"driving {duration:g} s ..."):
        trace = drive_preview(world, duration, seed)
    plot_drive(world, trace, out)
    err.print(
        f"drove {trace.t[-1]:.1f} s, path {trace.path_length:.2f} m, "
        f"max tilt {math.degrees(trace.max_tilt):.2f} deg",
        highlight=False,
    )
    print(out)
