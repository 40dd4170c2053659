import base64
import io
import re
from html.parser import HTMLParser

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from fdd.cli import app
from tests.helpers import run_train

runner = CliRunner()
SECTIONS = (
    "dataset",
    "protocol",
    "per-class",
    "models",
    "confusion",
    "roc",
    "shap",
    "delays",
    "sizes",
    "timelines",
    "provenance",
)


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.images, self.links = set(), [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.images.append(a)
        if tag == "a":
            self.links.append(a.get("href", ""))


def parse(path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def report(artifacts, *args):
    return runner.invoke(app, ["report", "--artifacts", str(artifacts), *args])


@pytest.fixture(scope="module")
def built(demo_experiment, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    result = report(demo_experiment.parent, "--exp", demo_experiment.name, "--out", str(out))
    assert result.exit_code == 0, result.output
    return out / "index.html"


def test_every_section_and_figure_is_there(built):
    page = parse(built)
    assert set(SECTIONS) <= page.ids
    assert set(page.links) >= {f"#{s}" for s in SECTIONS}
    files = [f for f in page.links if f.endswith(".png")]
    # confusion, ROC, SHAP bar, a beeswarm per class, delays, false alarms, a timeline per class
    assert {"figures/confusion.png", "figures/roc.png", "figures/shap_global.png"} <= set(files)
    assert sum(f.startswith("figures/shap_beeswarm_") for f in files) == 6
    assert sum(f.startswith("figures/timeline_") for f in files) == 6
    assert {"figures/detection_delay.png", "figures/false_alarms.png"} <= set(files)
    assert len(page.images) == len(files)
    for img, file in zip(page.images, files, strict=True):
        assert img.get("alt")
        head, data = img["src"].split(",", 1)
        assert head == "data:image/png;base64", "every image is inline: the page stands alone"
        inline = base64.b64decode(data)
        assert inline == (built.parent / file).read_bytes(), f"broken link to {file}"
        pixels = np.asarray(Image.open(io.BytesIO(inline)).convert("L"), dtype=float)
        assert pixels.shape[0] > 100 and pixels.std() > 5, f"{file} looks empty"


def test_tables_sit_beside_the_papers(built):
    text = built.read_text(encoding="utf-8")
    assert "grouped by run: no run in both train and test" in text and "LEAKY" not in text
    # Table III's Normal row (0.69, 0.81, 0.74) and Table IV's XGBoost 89 % are shown.
    assert re.search(r"Normal</td>.*?0\.69</td>.*?0\.81</td>.*?0\.74</td>", text, re.S)
    assert '<td class="paper n">89</td>' in text
    for needle in ("git_commit", "train config hash", "config hash (scenario, seed", "xgboost"):
        assert needle in text
    # Nobody trains on crashes unknowingly: contact share and stopped runs per scenario.
    assert "<th>contact %</th>" in text and "<th>stopped runs</th>" in text


def test_compare_puts_experiments_side_by_side(demo_experiment, tmp_path):
    campaign = demo_experiment.parent.parent
    result = run_train(campaign, "--protocol", "paper", "--models", "xgboost", "--exp", "leaky")
    assert result.exit_code == 0, result.output
    out = tmp_path / "cmp"
    result = report(
        demo_experiment.parent, "--compare", demo_experiment.name, "leaky", "--out", str(out)
    )
    assert result.exit_code == 0, result.output
    text = (out / "index.html").read_text(encoding="utf-8")
    assert f"{demo_experiment.name} (xgboost)" in text and "leaky (xgboost, LEAKY)" in text
    # The demo's only offset is 20 cm: the paper's Table V column is beside each experiment.
    assert text.count('<th class="paper">paper 20 cm</th>') == 2
    assert "Leaky (paper protocol): leaky." in text
    assert set(parse(out / "index.html").ids) >= {"experiments", "table-v", "models"}


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--exp", "nope"], "no such experiment folder"),
        (["--compare", "one"], "two or more"),
        (["extra"], "only with --compare"),
    ],
)
def test_bad_report_arguments_exit_2(demo_experiment, args, needle):
    result = report(demo_experiment.parent, *args)
    assert result.exit_code == 2
    assert needle in result.output


def test_a_model_absent_from_the_papers_tables_is_shown_without_a_value(
    demo_experiment, tmp_path, monkeypatch
):
    import fdd.report.build as build

    monkeypatch.setattr(build, "TABLE_IV", {"xgboost": 0.89})  # the paper has no SVM row now
    out = tmp_path / "r"
    result = report(demo_experiment.parent, "--exp", demo_experiment.name, "--out", str(out))
    assert result.exit_code == 0, result.output
    text = (out / "index.html").read_text(encoding="utf-8")
    assert (
        re.search(r"SVM \(cubic\)</td>(.*?)</tr>", text, re.S)
        .group(1)
        .rstrip()
        .endswith('<td class="paper n">-</td>')
    )


def test_the_report_reads_no_config(demo_experiment, tmp_path, monkeypatch):
    """Everything shown comes from the experiment: editing configs/ afterwards changes no
    number (here: no scenario or sim config can even be loaded)."""
    import fdd.config.scenario as scenario
    import fdd.config.sim as sim

    def refuse(*args, **kwargs):
        raise AssertionError("the report read a config")

    monkeypatch.setattr(scenario, "load_scenario", refuse)
    monkeypatch.setattr(sim, "load_sim_config", refuse)
    out = tmp_path / "r"
    result = report(demo_experiment.parent, "--exp", demo_experiment.name, "--out", str(out))
    assert result.exit_code == 0, result.output


def test_the_reliability_diagram_draws_only_bins_with_windows():
    from fdd.learn.calibration import calibration_summary
    from fdd.report import plots

    scores = np.array([[0.95, 0.05], [0.94, 0.06], [0.3, 0.7]])
    summary = calibration_summary(scores, np.array([0, 1, 1]), 2.0)
    fig = plots.reliability(summary, "t")
    _, before, _ = fig.axes[0].get_lines()
    assert len(before.get_xdata()) == 2  # two of the 15 bins hold windows
    assert "ECE" in fig.axes[0].get_legend().get_texts()[0].get_text()
