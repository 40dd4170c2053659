"""fdd evaluate: an experiment's final models on another dataset, never refitted."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from fdd.cli import app
from fdd.learn.apply import per_scenario
from fdd.learn.artifacts import evaluations, read_experiment

runner = CliRunner()


@pytest.fixture
def exp_copy(demo_experiment, tmp_path):
    """The demo experiment copied, so its evaluations do not reach other tests' reports."""
    return shutil.copytree(demo_experiment, tmp_path / "artifacts" / demo_experiment.name)


def evaluate(exp, data, *extra):
    return runner.invoke(
        app,
        ["evaluate", "--exp", str(exp), "--data", str(data), "--features",
         str(data.parent / "w.parquet"), *extra],
    )  # fmt: skip


def test_the_final_models_give_the_experiments_own_test_predictions(exp_copy, demo_raw):
    result = evaluate(exp_copy, demo_raw, "--name", "self")
    assert result.exit_code == 0, result.output
    exp = read_experiment(exp_copy)
    (ev,) = [e for e in evaluations(exp) if e.label == "self"]
    assert ev.name == f"{exp.name}@self"
    # Its own data: every run outside the test split trained the final models.
    tested = set(exp.predictions.loc[exp.predictions["split"] == "test", "run_id"])
    trained = {r["run_id"] for r in exp.dataset["runs"]} - tested
    assert ev.leaky and set(ev.dataset["seen_runs"]) == trained
    assert ev.dataset["provenance"]["git_commit"]  # which code scored it
    assert "LEAKY" in result.output
    key = ["run_id", "window_start"]
    for model in exp.models:
        ours = ev.predictions[ev.predictions["model"] == model]
        theirs = exp.test_predictions(model)
        both = theirs.merge(ours, on=key, suffixes=("_exp", "_eval"))
        assert len(both) == len(theirs)  # every test window is scored again ...
        assert (both["predicted_exp"] == both["predicted_eval"]).all()  # ... identically
        for c in exp.metrics["classes"]:
            np.testing.assert_allclose(both[f"score_{c}_exp"], both[f"score_{c}_eval"])
        m = ev.metrics["models"][model]
        assert m["per_class"].keys() == set(exp.metrics["classes"])
        assert sum(p["windows"] for p in m["per_scenario"]) == len(ours)


def test_a_dataset_of_unknown_classes_is_refused_in_one_line(exp_copy, tmp_path):
    raw = tmp_path / "raw"
    sim = runner.invoke(app, ["simulate", "--fault", "accel_bias", "--runs", "1",
                              "--duration", "12", "--out", str(raw)])  # fmt: skip
    assert sim.exit_code == 0, sim.output
    result = evaluate(exp_copy, raw)
    assert result.exit_code == 2
    line = result.output.strip()
    assert "\n" not in line and "Accel_Bias" in line and "was not trained on" in line


def test_without_names_fault_classes(demo_raw):
    from tests.helpers import run_train

    result = run_train(demo_raw.parent, "--without", "Noise")
    assert result.exit_code == 2 and "G_Noise" in result.output


def test_a_bad_label_is_refused(exp_copy, demo_raw):
    result = evaluate(exp_copy, demo_raw, "--name", "a/b")
    assert result.exit_code == 2 and "--name" in result.output


def test_reports_show_evaluations_and_compare_them_as_columns(exp_copy, demo_raw, tmp_path):
    assert evaluate(exp_copy, demo_raw, "--name", "again").exit_code == 0
    assert evaluate(exp_copy, demo_raw, "--name", "again").exit_code == 0  # replaced whole
    assert sorted(p.name for p in (exp_copy / "eval").iterdir()) == ["again"]
    artifacts, name = exp_copy.parent, exp_copy.name
    out = tmp_path / "rep"
    result = runner.invoke(app, ["report", "--exp", name, "--artifacts", str(artifacts),
                                 "--out", str(out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    page = (out / "index.html").read_text()
    assert "On other datasets" in page and f"{name}@again" in page
    assert (out / "figures" / "reliability.png").is_file() and "Calibration and alarms" in page
    assert "alarms per episode" in page  # the evaluation's alarm-level metrics
    cmp_out = tmp_path / "cmp"
    result = runner.invoke(app, ["report", "--compare", name, f"{name}@again", "--artifacts",
                                 str(artifacts), "--out", str(cmp_out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert f"{name}@again" in (cmp_out / "index.html").read_text()
    stored = json.loads((exp_copy / "eval" / "again" / "metrics.json").read_text())
    macro = stored["models"]["xgboost"]["macro_f1"]
    assert f"{macro:.2f}" in (cmp_out / "index.html").read_text()


def test_per_scenario_counts_what_each_scenario_is_mistaken_for():
    frame = pd.DataFrame({"scenario": ["a", "a", "a", "b"], "label": ["X", "X", "X", "Y"]})
    rows = per_scenario(frame, np.array(["X", "Y", "Y", "Y"], dtype=object))
    assert rows == [
        {"scenario": "a", "windows": 3, "labels": ["X"], "correct": pytest.approx(1 / 3),
         "mistaken_for": "Y"},
        {"scenario": "b", "windows": 1, "labels": ["Y"], "correct": 1.0, "mistaken_for": None},
    ]  # fmt: skip


def test_an_evaluation_takes_another_label_policy(exp_copy, demo_raw):
    own_table = demo_raw.parent / "w.parquet"
    before = own_table.read_bytes()
    result = runner.invoke(app, ["evaluate", "--exp", str(exp_copy), "--data", str(demo_raw),
                                 "--policy", "pure", "--name", "all"])  # fmt: skip
    assert result.exit_code == 0, result.output
    (ev,) = [e for e in evaluations(read_experiment(exp_copy)) if e.label == "all"]
    assert ev.dataset["window"]["policy"] == "pure"
    assert (demo_raw.parent / "features" / "windows-pure.parquet").exists()
    assert own_table.read_bytes() == before  # the experiment's own table is untouched
    every = read_experiment(exp_copy).metrics["n_windows"]  # fault_active: every window
    assert ev.dataset["n_windows"] < every  # pure drops the windows where a label changes
    m = ev.metrics["models"]["xgboost"]["alarms"]
    episodes = sum(1 for r in ev.dataset["runs"] if r["faults"])
    assert m["episodes"] == episodes and "alarms" in result.output
    p = ev.predictions
    assert set(p["alarm"]) <= {*ev.metrics["classes"], "Unknown"}
    assert p["p_fault"].between(0, 1).all() and (p["novelty"] >= 0).all()


def test_the_generalisation_table_puts_evaluations_beside_the_own_test(demo_experiment, demo_raw,
                                                                        tmp_path):  # fmt: skip
    """scripts/generalisation.py on an experiment named as make generalisation names it, with
    one evaluation per set label: a column per set, with the evaluation's own macro-F1."""
    import subprocess
    import sys

    from fdd.paths import REPO_ROOT

    exp = shutil.copytree(demo_experiment, tmp_path / "artifacts" / "paper-grouped")
    assert evaluate(exp, demo_raw, "--name", "layouts").exit_code == 0
    assert evaluate(exp, demo_raw, "--name", "onsets", "--policy", "last").exit_code == 0
    out = tmp_path / "gen.md"
    done = subprocess.run(
        [sys.executable, str(REPO_ROOT / "scripts" / "generalisation.py"), "--artifacts",
         str(tmp_path / "artifacts"), "--out", str(out)],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    text = out.read_text()
    assert text == done.stdout
    header = next(line for line in text.splitlines() if line.startswith("| | own test"))
    assert "unseen layouts" in header and "mid-run onsets" in header and "every window" in header
    macro = json.loads((exp / "eval" / "layouts" / "metrics.json").read_text())
    assert f"{macro['models']['xgboost']['macro_f1']:.2f}" in next(
        line for line in text.splitlines() if line.startswith("| **macro F1**")
    )
    alarms = macro["models"]["xgboost"]["alarms"]
    missed = next(line for line in text.splitlines() if line.startswith("| missed episodes"))
    assert f"{alarms['missed']} of {alarms['episodes']}" in missed


def test_the_transfer_matrix_scores_each_world_trained_diagnoser_in_every_world(
    demo_experiment, demo_raw, tmp_path
):
    """scripts/generalisation.py's transfer section: a row per training world, a column per
    evaluation named world-<profile>, each cell that evaluation's macro-F1; the randomised
    diagnoser's classes per world below it."""
    import subprocess
    import sys

    from fdd.paths import REPO_ROOT

    arts = tmp_path / "artifacts"
    for name, worlds in (("ideal-worlds-grouped", ["ideal"]),
                         ("randomised-grouped", ["ideal", "unseen_lidar"])):  # fmt: skip
        exp = shutil.copytree(demo_experiment, arts / name)
        for w in worlds:
            assert evaluate(exp, demo_raw, "--name", f"world-{w}").exit_code == 0
    out = tmp_path / "gen.md"
    subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "generalisation.py"),
                    "--artifacts", str(arts), "--out", str(out)], check=True,
                   capture_output=True)  # fmt: skip
    lines = out.read_text().splitlines()
    assert "## Transfer across worlds (make transfer)" in lines
    row = next(line for line in lines if line.startswith("| randomised (`randomised-grouped`)"))
    cells = [c.strip() for c in row.split("|")[2:-1]]
    metrics = json.loads((arts / "randomised-grouped/eval/world-ideal/metrics.json").read_text())
    assert cells[0].startswith(f"{metrics['models']['xgboost']['macro_f1']:.2f} [")
    assert cells[1] == "-" and cells[3] != "-"  # stretch not evaluated; the unseen LiDAR is
    ideal = next(line for line in lines if line.startswith("| ideal (`ideal-worlds-grouped`)"))
    assert [c.strip() for c in ideal.split("|")[2:-1]][1:] == ["-"] * 4
    per_class = lines.index("The randomised diagnoser per class, F1 [95 % interval]:")
    assert "unseen LiDAR (UST-10LX)" in lines[per_class + 2]


def test_the_envelope_splits_an_evaluations_runs_by_what_their_worlds_drew(
    demo_experiment, tmp_path
):
    """scripts/envelope.py: a row per drawn parameter, its runs in thirds by the drawn value,
    each third's range of values and macro F1; runs of a fixed world are refused."""
    import subprocess
    import sys

    import yaml

    from fdd.dataset.batch import plan_request, simulate_run
    from fdd.dataset.store import run_path, write_bytes
    from fdd.paths import REPO_ROOT

    campaign = tmp_path / "c.yaml"
    campaign.write_text(yaml.safe_dump({
        "description": "six randomised runs", "seed": 3, "layout": "per_run",
        "profile": "randomised", "duration": 20.0,
        "scenarios": [{"scenario": "normal", "runs": 3}, {"scenario": "gaussian_noise", "runs": 3}],
    }))  # fmt: skip
    specs = plan_request(campaign=campaign)
    raw = tmp_path / "raw"
    for spec in specs:  # in this process: a pool's start would cost more than the runs
        outcome = simulate_run(spec)
        assert outcome.ok, outcome.error
        write_bytes(run_path(raw, spec.scenario.name, spec.run_id), outcome.data)
    exp = shutil.copytree(demo_experiment, tmp_path / "exp")
    assert evaluate(exp, raw, "--name", "drawn").exit_code == 0
    script = [sys.executable, str(REPO_ROOT / "scripts" / "envelope.py"), "--exp", str(exp)]
    done = subprocess.run([*script, "--name", "drawn"], capture_output=True, text=True, check=True)
    rows = {line.split("|")[1].strip(" `"): line for line in done.stdout.splitlines()
            if line.startswith("| `")}  # fmt: skip
    assert set(rows) == set(specs[0].sim.randomise)
    noise = sorted(s.sim.drawn["lidar.noise_std"] for s in specs)
    cells = rows["lidar.noise_std"].split("|")[2:-1]
    assert cells[0].strip().startswith(f"{noise[0]:.3g}-{noise[1]:.3g}: ")
    assert cells[2].strip().startswith(f"{noise[4]:.3g}-{noise[5]:.3g}: ")
    dataset = exp / "eval" / "drawn" / "dataset.json"  # the same runs, of a fixed world
    doc = json.loads(dataset.read_text())
    for r in doc["runs"]:
        del r["drawn"]
    dataset.write_text(json.dumps(doc))
    refused = subprocess.run([*script, "--name", "drawn"], capture_output=True, text=True)
    assert refused.returncode == 1 and "its runs drew nothing" in refused.stderr
