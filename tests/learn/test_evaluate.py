import numpy as np
import pytest
from sklearn.metrics import f1_score, roc_auc_score

from fdd.learn.evaluate import classification_metrics, detection_delays, false_alarms_per_hour
from fdd.learn.models import sample_weights


def test_metrics_match_sklearn():
    rng = np.random.default_rng(0)
    classes = ["Normal", "Dropout", "G_Noise"]
    y = rng.choice(classes, 300)
    scores = rng.dirichlet(np.ones(3), 300)
    pred = np.array(classes)[scores.argmax(axis=1)]
    m = classification_metrics(y, pred, scores, classes)
    assert m["macro_f1"] == pytest.approx(f1_score(y, pred, average="macro"))
    assert m["roc_auc"]["Dropout"] == pytest.approx(roc_auc_score(y == "Dropout", scores[:, 1]))
    assert sum(map(sum, m["confusion"])) == 300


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
