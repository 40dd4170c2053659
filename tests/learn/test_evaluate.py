import numpy as np
import pytest
from sklearn.metrics import f1_score

from fdd.learn.evaluate import (
    classification_metrics,
    detection_delays,
    false_alarms_per_hour,
    run_bootstrap,
)
from fdd.learn.models import sample_weights


def test_metrics_match_counts_by_hand():
    """Six windows: Normal recalls 2 of 3 (P 1, R 2/3, F1 0.8), Dropout 1 of 2 with one false
    (P 1/2, R 1/2, F1 1/2), G_Noise 1 of 1 with one false (P 1/2, R 1, F1 2/3); Dropout's
    scores rank its two positives above 7 of the 8 (positive, negative) pairs: AUC 7/8."""
    classes = ["Normal", "Dropout", "G_Noise"]
    y = np.array(["Normal", "Normal", "Normal", "Dropout", "Dropout", "G_Noise"])
    pred = np.array(["Normal", "Normal", "Dropout", "Dropout", "G_Noise", "G_Noise"])
    dropout = np.array([0.1, 0.5, 0.3, 0.9, 0.4, 0.2])
    scores = np.column_stack([(1 - dropout) / 2, dropout, (1 - dropout) / 2])
    m = classification_metrics(y, pred, scores, classes)
    assert m["confusion"] == [[2, 1, 0], [0, 1, 1], [0, 0, 1]]
    f1 = {c: m["per_class"][c]["f1"] for c in classes}
    assert f1 == pytest.approx({"Normal": 0.8, "Dropout": 0.5, "G_Noise": 2 / 3})
    assert m["per_class"]["Normal"]["precision"] == 1.0
    assert m["per_class"]["G_Noise"]["recall"] == 1.0
    assert m["macro_f1"] == pytest.approx((0.8 + 0.5 + 2 / 3) / 3)
    assert m["accuracy"] == pytest.approx(4 / 6)
    assert m["roc_auc"]["Dropout"] == pytest.approx(7 / 8)


def test_detection_delay_and_false_alarms():
    run = np.array(["a"] * 5 + ["b"] * 3)
    t_end = np.array([5.9, 8.9, 11.9, 14.9, 17.9, 5.9, 8.9, 11.9])
    pred = np.array(
        ["Normal", "Normal", "Normal", "ACC_Fault", "ACC_Fault", "Normal", "Normal", "Normal"]
    )
    t_start = t_end - 5.9
    episodes = {"a": ("ACC_Fault", [(10.0, 18.0)]), "b": ("Dropout", [(6.0, 12.0)])}
    delays = detection_delays(run, t_start, t_end, pred, episodes)
    assert [d["delay_s"] for d in delays] == [pytest.approx(4.9), None]
    assert [d["scored"] for d in delays] == [True, True]
    # A window that starts after its episode ended holds none of it: it does not count.
    late = detection_delays(run, t_start, t_end, pred, {"a": ("ACC_Fault", [(2.0, 8.5)])})
    assert late[0]["delay_s"] is None and late[0]["scored"]
    # No window overlaps an episode between windows: not scored, rather than missed.
    gap = detection_delays(run, t_start, t_end, pred, {"a": ("ACC_Fault", [(30.0, 31.0)])})
    assert gap[0] == gap[0] | {"delay_s": None, "scored": False}
    scenario = np.array(["normal"] * 4 + ["imu_drift"] * 4)
    alarms = np.array(["Normal", "Dropout", "Normal", "Normal"] + ["ACC_Fault"] * 4)
    # One false alarm in 4 windows x 3 s of Normal data = 1 per 12 s = 300 per hour.
    assert false_alarms_per_hour(alarms, scenario, 3.0) == pytest.approx(300.0)


def test_normal_weight_doubles_the_balanced_weight():
    y = np.array(["Normal"] * 10 + ["Dropout"] * 30)
    w = sample_weights(y, 2.0)
    assert w[0] == pytest.approx(2 * 40 / (2 * 10)) and w[-1] == pytest.approx(40 / (2 * 30))


def _runs_of_windows(seed: int = 0):
    """Eight runs of two classes, 20 windows each, each run with its own error rate."""
    rng = np.random.default_rng(seed)
    truth, pred, runs = [], [], []
    for r in range(8):
        cls = "A" if r % 2 else "B"
        wrong = rng.random(20) < r / 10
        truth += [cls] * 20
        pred += [("B" if cls == "A" else "A") if w else cls for w in wrong]
        runs += [f"run{r}"] * 20
    return np.array(truth, dtype=object), np.array(pred, dtype=object), np.array(runs)


def test_the_bootstrap_resamples_runs_not_windows():
    truth, pred, runs = _runs_of_windows()
    once = run_bootstrap(truth, pred, runs, ["A", "B"], n_boot=500, seed=3)
    # Every window twice: a window bootstrap would narrow; a run bootstrap cannot tell.
    twice = run_bootstrap(np.repeat(truth, 2), np.repeat(pred, 2), np.repeat(runs, 2),
                          ["A", "B"], n_boot=500, seed=3)  # fmt: skip
    assert once["macro_f1"] == pytest.approx(twice["macro_f1"])
    for c in ("A", "B"):
        assert once["per_class"][c] == pytest.approx(twice["per_class"][c])
    point = f1_score(truth, pred, average="macro")
    lo, hi = once["macro_f1"]
    assert lo < point < hi and once["runs"] == 8


def test_a_perfect_diagnoser_has_a_point_interval_and_an_absent_class_none():
    truth = np.array(["A"] * 10 + ["B"] * 10, dtype=object)
    runs = np.repeat(["r0", "r1", "r2", "r3"], 5)
    out = run_bootstrap(truth, truth, runs, ["A", "B", "C"], n_boot=200)
    assert out["macro_f1"] == [1.0, 1.0]
    assert out["per_class"]["A"] == [1.0, 1.0] and out["per_class"]["C"] is None
