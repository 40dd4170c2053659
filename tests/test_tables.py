import io
import json

from typer.testing import CliRunner

from fdd.cli import app
from fdd.tables import Table, show

runner = CliRunner()


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _table() -> Table:
    long = "a fault whose description is far wider than eighty columns " * 3
    return Table(
        "t", ("name", "n", "text"), [("radial_offset_2p5cm", 12, long), ("x", None, "two\nlines")],
        formats={"n": lambda v: "-" if v is None else f"{v:,}"}, right=frozenset({"n"}),
    )  # fmt: skip


def test_a_pipe_gets_every_cell_whole_and_aligned():
    out = io.StringIO()
    show(_table(), out=out)
    lines = out.getvalue().splitlines()
    assert lines[0] == "t" and lines[1].split() == ["name", "n", "text"]
    assert lines[2].startswith("radial_offset_2p5cm  12  a fault whose")
    assert lines[2].endswith("columns")  # nothing cut at 80 columns
    assert lines[3] == "x" + " " * 18 + "   -  two lines"


def test_json_carries_values_not_display_text():
    out = io.StringIO()
    show(_table(), as_json=True, extra={"path": "p"}, out=out)
    doc = json.loads(out.getvalue())
    assert doc["rows"][0]["n"] == 12 and doc["rows"][1]["n"] is None and doc["path"] == "p"
    assert doc["columns"] == ["name", "n", "text"]


def test_a_terminal_gets_the_rich_table():
    out = Terminal()
    show(_table(), out=out)
    assert "┃" in out.getvalue() or "│" in out.getvalue()


def test_fdd_faults_in_a_pipe_can_be_grepped_and_read_as_json():
    result = runner.invoke(app, ["faults"])
    assert result.exit_code == 0, result.output
    row = next(line for line in result.stdout.splitlines() if "radial_offset_2p5cm" in line)
    assert row.split()[:2] == ["radial_offset_2p5cm", "Lidar_Offset"]
    assert "offset=0.025 m" in row
    doc = json.loads(runner.invoke(app, ["faults", "--json"]).stdout)
    names = {r["scenario"]: r for r in doc["rows"]}
    assert names["radial_offset_2p5cm"]["class"] == "Lidar_Offset"
    assert isinstance(names["radial_offset_2p5cm"]["runs"], int)
