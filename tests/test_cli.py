from typer.testing import CliRunner

from fdd.cli import app

runner = CliRunner()


def test_preview_writes_png(tmp_path):
    out = tmp_path / "sub" / "preview.png"
    result = runner.invoke(app, ["preview", "--duration", "5", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 20_000
    assert str(out) in result.stdout
    assert not list(out.parent.glob(".*.tmp*"))


def test_preview_bad_config_exits_2(tmp_path):
    bad = tmp_path / "sim.yaml"
    bad.write_text("physics: {timestep: -1}\n")
    result = runner.invoke(app, ["preview", "--config", str(bad), "--out", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert "physics.timestep" in result.output
    assert not (tmp_path / "x").exists()


def test_preview_rejects_bad_duration(tmp_path):
    result = runner.invoke(app, ["preview", "--duration", "-3"])
    assert result.exit_code == 2
    assert "--duration" in result.output
