"""The decision layer and calibration, against hand-computed values."""

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import softmax

from fdd.learn.alarms import (
    Alarm,
    DecisionLayer,
    Driving,
    Hysteresis,
    alarms_by_run,
    fit_layer,
    run_alarms,
    transition_matrix,
)
from fdd.learn.calibration import expected_calibration_error, fit_temperature, tempered
from fdd.learn.evaluate import alarm_metrics, alarm_rate

CLASSES = ("Normal", "Dropout", "G_Noise")


def layer(raise_at=0.9, clear_at=0.5, stay=0.9, temperature=1.0) -> DecisionLayer:
    leave = (1 - stay) / 2
    a = ((stay, leave, leave), (leave, stay, leave), (leave, leave, stay))
    return DecisionLayer(CLASSES, temperature, (1 / 3,) * 3, a, 3.0, raise_at, clear_at)


def test_the_temperature_of_an_overconfident_model_is_recovered():
    rng = np.random.default_rng(0)
    logits = rng.normal(0, 2, size=(20000, 3))
    y = np.array([rng.choice(3, p=p) for p in softmax(logits, axis=1)])
    overconfident = softmax(3.0 * logits, axis=1)  # margins three times too large
    t = fit_temperature(overconfident, y)
    assert t == pytest.approx(3.0, rel=0.05)
    before = expected_calibration_error(overconfident, y)
    after = expected_calibration_error(tempered(overconfident, t), y)
    assert after < 0.02 < before


def test_the_expected_calibration_error_of_hand_made_windows():
    # Ten windows at confidence 0.9, six right: one bin, |0.6 - 0.9| = 0.3.
    scores = np.tile([0.9, 0.1], (10, 1))
    y = np.array([0] * 6 + [1] * 4)
    assert expected_calibration_error(scores, y) == pytest.approx(0.3)


def with_unknown() -> DecisionLayer:
    """``layer()`` with an Unknown channel whose window score never raises on novelty 0."""
    return replace(layer(), novelty_reference=tuple(np.linspace(1.0, 2.0, 999)),
                   novelty_drift=3.0, unknown_at=10.0)  # fmt: skip


def normal_driving(evidence: list[np.ndarray], values=None) -> list[Driving]:
    """Runs of windows every 3 s that the model calls Normal, none novel, with ``evidence``
    per feature (and the features' ``values``) per run."""
    out = []
    for k, e in enumerate(evidence):
        n = len(e)
        v = None if values is None else values[k]
        out.append(Driving(np.arange(1, n + 1) * 3.0, np.tile([0.9, 0.05, 0.05], (n, 1)),
                           np.zeros(n), e, v))  # fmt: skip
    return out


def test_one_step_of_the_forward_filter_is_bayes_rule():
    f = layer().start()
    post, _ = f.push(6.0, np.array([0.2, 0.7, 0.1]))
    # From Normal one stride before: prior (0.9, 0.05, 0.05), times p(x | c) = P(c | x) / (1/3).
    expected = np.array([0.9 * 0.2, 0.05 * 0.7, 0.05 * 0.1])
    np.testing.assert_allclose(post, expected / expected.sum())


def test_a_missing_window_only_propagates_the_prior():
    scores = np.array([0.1, 0.8, 0.1])
    uninformative = np.full(3, 1 / 3)  # the prior itself: no evidence
    a, b = layer().start(), layer().start()
    a.push(6.0, scores), b.push(6.0, scores)
    b.push(9.0, uninformative)
    np.testing.assert_allclose(a.push(12.0, scores)[0], b.push(12.0, scores)[0])


def test_hysteresis_raises_clears_and_switches_class():
    h = Hysteresis(CLASSES, raise_at=0.9, clear_at=0.5)
    steps = [(3, (0.95, 0.03, 0.02)), (6, (0.05, 0.9, 0.05)), (9, (0.4, 0.55, 0.05)),
             (12, (0.05, 0.05, 0.9)), (15, (0.6, 0.2, 0.2)), (18, (0.1, 0.9, 0.0))]  # fmt: skip
    for t, p in steps:
        h.push(float(t), np.array(p), ("Dropout", 7.0, "%") if t == 9 else None)
    assert h.alarms == [
        Alarm("Dropout", 6.0, 12.0, 0.9, 7.0, "%"),  # held at 0.6 (above clear), replaced at 12
        Alarm("G_Noise", 12.0, 15.0, 0.9),  # cleared when P(fault) fell to 0.4
    ]
    assert h.all_alarms()[-1] == Alarm("Dropout", 18.0, None, 0.9) and h.raises == 3


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31), st.integers(2, 40))
def test_online_equals_batch_and_posteriors_are_distributions(seed, n):
    rng = np.random.default_rng(seed)
    scores = rng.dirichlet(np.full(3, 0.3), size=n)
    t = np.cumsum(rng.choice([3.0, 3.0, 6.0], size=n))  # some windows missing
    posteriors, active, alarms = run_alarms(layer(0.8, 0.3), t, scores)
    f = layer(0.8, 0.3).start()
    online = [f.push(float(ti), s) for ti, s in zip(t, scores, strict=True)]
    np.testing.assert_array_equal(posteriors, np.array([p for p, _ in online]))
    assert list(active) == [a for _, a in online] and alarms == f.alarms
    np.testing.assert_allclose(posteriors.sum(axis=1), 1.0)
    # Shuffled runs of a table give the same as each run alone, in time order.
    order = rng.permutation(2 * n)
    both_t, both_s = np.r_[t, t][order], np.r_[scores, scores][order]
    runs = np.array(["a"] * n + ["b"] * n, dtype=object)[order]
    decision, _, by_run = alarms_by_run(layer(0.8, 0.3), both_s, runs, both_t)
    assert by_run == {"a": alarms, "b": alarms}
    expected = np.array([x or "Normal" for x in active], dtype=object)
    np.testing.assert_array_equal(decision[runs == "a"][np.argsort(both_t[runs == "a"])], expected)


def record(run, cls=None, phases=(), duration=100.0):
    faults = [{"class": cls, "phases": [list(p) for p in phases]}] if cls else []
    return {"run_id": run, "duration_s": duration, "faults": faults}


def test_transitions_count_scheduled_onsets_and_ends_per_stride():
    records = [
        record("n", duration=120.0),
        record("d", "Dropout", [(30.0, 35.0), (40.0, 45.0), (50.0, 60.0)]),  # span 30-60
        record("g", "G_Noise", [(0.0, 100.0)]),  # from the start to the end: neither counts
    ]
    ends = {"n": 120.0, "d": 100.0, "g": 100.0}
    a, counts = transition_matrix(records, ends, list(CLASSES), 3.0)
    assert counts["onsets"] == {"Dropout": 1, "G_Noise": 0}
    assert counts["clears"] == {"Dropout": 1, "G_Noise": 0}
    normal_strides = (120.0 + 70.0) / 3.0
    assert a[0, 1] == pytest.approx(1.5 / (normal_strides + 1))
    assert a[0, 2] == pytest.approx(0.5 / (normal_strides + 1))
    assert a[1, 0] == pytest.approx(1.5 / (30.0 / 3.0 + 1))
    np.testing.assert_allclose(a.sum(axis=1), 1.0)


def test_a_periodic_fault_whose_run_ends_in_an_off_phase_has_not_cleared():
    """ON 10 s every 20 s to the run's end: its last ON phase ends 8 s before the run does,
    inside one of its own 10 s OFF phases, so the fault would have come back; had it stopped
    more than an OFF phase before the end, it had cleared."""
    on = [(t, t + 10.0) for t in np.arange(10.0, 90.0, 20.0)]  # the last: 70-80 s
    records = [record("n", duration=100.0), record("on", "Dropout", on, 88.0),
               record("off", "Dropout", on, 100.0)]  # fmt: skip
    ends = {"n": 100.0, "on": 88.0, "off": 100.0}
    _, counts = transition_matrix(records, ends, list(CLASSES), 3.0)
    assert counts["onsets"]["Dropout"] == 2 and counts["clears"]["Dropout"] == 1


def test_the_raise_threshold_keeps_the_training_normal_runs_within_the_budget():
    # Two Normal runs of 40 windows (0.067 h); one has three windows that look like a fault.
    n = 40
    calm = np.tile([0.9, 0.05, 0.05], (n, 1))
    odd = calm.copy()
    odd[20:23] = [0.02, 0.96, 0.02]
    faulty = np.tile([0.02, 0.96, 0.02], (n, 1))
    scores = np.vstack([calm, odd, faulty])
    labels = np.array(["Normal"] * 2 * n + ["Dropout"] * n, dtype=object)
    runs = np.repeat(np.array(["n0", "n1", "d0"], dtype=object), n)
    t = np.tile(np.arange(1, n + 1) * 3.0 + 3.0, 3)
    scenario = np.repeat(np.array(["normal", "normal", "dropout_high"], dtype=object), n)
    records = [record("n0", duration=126.0), record("n1", duration=126.0),
               record("d0", "Dropout", [(0.0, 126.0)], 126.0)]  # fmt: skip
    kw = {
        "stride_s": 3.0,
        "window_s": 6.0,
        "weights": np.ones(3 * n),
        "budget_per_hour": 1.0,
        "clear_at": 0.5,
        "unknown_share": 0.0,
    }
    fitted = fit_layer(scores, labels, runs, t, scenario, records, list(CLASSES), **kw)
    _, _, odd_alarms = run_alarms(fitted, t[runs == "n1"], odd)
    assert odd_alarms == [] and fitted.fitted["budget_met"]
    assert fitted.fitted["normal_hours"] == pytest.approx(2 * n * 3.0 / 3600)
    assert 0.5 < fitted.raise_at and fitted.clear_at == 0.5
    _, _, found = run_alarms(fitted, t[runs == "d0"], faulty)
    assert [a.cls for a in found] == ["Dropout"]  # the fault is still raised
    lenient = fit_layer(scores, labels, runs, t, scenario, records, list(CLASSES),
                        **kw | {"budget_per_hour": 100.0})  # fmt: skip
    assert lenient.raise_at < fitted.raise_at  # a larger budget, a more sensitive threshold
    # An hour of calm driving besides the odd run: the budget now allows its one alarm.
    hour = np.arange(1, 1201) * 3.0 + 3.0
    driving = [Driving(hour, np.tile(calm[0], (1200, 1))), Driving(t[runs == "n1"], odd)]
    resolved = fit_layer(scores, labels, runs, t, scenario, records, list(CLASSES),
                         **kw | {"driving": driving})  # fmt: skip
    assert resolved.fitted["normal_source"] == "alarm data"
    assert resolved.fitted["normal_hours"] == pytest.approx((1200 + n) * 3.0 / 3600)
    assert resolved.fitted["alarms_at_raise"] == 1 and resolved.fitted["budget_met"]
    assert resolved.raise_at < fitted.raise_at
    assert fitted.fitted["normal_source"] == "held-out folds"
    # With an Unknown channel, a quarter of the budget (rounded down: floor(0.75 x 1) = 0) is
    # kept from the known classes: the odd run's alarm no longer fits, the threshold is the
    # strict one again. Without a channel nothing is kept.
    quiet = [Driving(d.t_end, d.scores, np.zeros(len(d.t_end))) for d in driving]
    kept = fit_layer(scores, labels, runs, t, scenario, records, list(CLASSES),
                     **kw | {"driving": quiet, "novelty": np.zeros(3 * n),
                             "unknown_share": 0.25})  # fmt: skip
    assert kept.fitted["known_budget"] == 0 and kept.raise_at == fitted.raise_at
    spent = fit_layer(scores, labels, runs, t, scenario, records, list(CLASSES),
                      **kw | {"driving": driving, "unknown_share": 0.25})  # fmt: skip
    assert spent.fitted["known_budget"] == 1 and spent.raise_at == resolved.raise_at


def test_alarm_metrics_of_hand_made_alarms():
    t = np.arange(6.0, 100.0, 3.0)
    # Run "s" ended stuck before its offset's onset: Normal driving throughout.
    runs = np.repeat(np.array(["n", "d", "g", "s"], dtype=object), len(t))
    t_end = np.tile(t, 4)
    scenario = np.repeat(
        np.array(["normal", "dropout_high", "gaussian_noise", "radial_offset_onset"]), len(t)
    )
    decision = np.full(len(runs), "Normal", dtype=object)
    decision[(runs == "d") & (t_end >= 60)] = "Dropout"
    decision[(runs == "d") & (t_end >= 51) & (t_end < 60)] = "G_Noise"
    alarms = {
        "n": [Alarm("Dropout", 30.0, 36.0, 0.99)],
        "d": [
            Alarm("Dropout", 20.0, 24.0, 0.99),
            Alarm("G_Noise", 51.0, 60.0, 0.99),
            Alarm("Dropout", 60.0, None, 0.99),
        ],
        "g": [],
        "s": [Alarm("Unknown", 30.0, 40.0, 0.99)],
    }
    episodes = {"d": ("Dropout", [(50.0, 55.0), (70.0, 99.0)]), "g": ("G_Noise", [(0.0, 99.0)]),
                "s": ("Lidar_Offset", [])}  # fmt: skip
    m = alarm_metrics(alarms, decision, run_id=runs, t_end=t_end, scenario=scenario,
                      episodes=episodes, stride_s=3.0, window_s=6.0)  # fmt: skip
    # False alarms: one in the Normal run, one before the dropout's onset at 50 s, and the
    # stuck run's.
    hours = (2 * len(t) + int((t < 50).sum())) * 3.0 / 3600
    assert m["false_alarms"] == 3 and m["normal_hours"] == pytest.approx(hours)
    assert m["false_alarms_per_hour"] == pytest.approx(3 / hours)
    assert m["episodes"] == 2  # the stuck run had no episode
    lo, hi = m["false_alarms_interval"]
    assert lo <= m["false_alarms_per_hour"] <= hi
    d = m["per_class"]["Dropout"]
    assert d["delay_median_s"] == 10.0 and d["isolated"] == 0  # G_Noise came first
    assert d["alarms_per_episode"] == 2
    assert d["other_fault_share"] == pytest.approx(3 / int(((t > 50) & (t <= 105)).sum()))
    assert m["per_class"]["G_Noise"]["missed"] == 1 and m["missed"] == 1
    assert "(3 in" in alarm_rate(m)


def test_no_false_alarm_reports_the_rule_of_three_bound():
    t = np.arange(6.0, 3606.0, 3.0)
    m = alarm_metrics({"n": []}, np.full(len(t), "Normal", dtype=object),
                      run_id=np.full(len(t), "n", dtype=object), t_end=t,
                      scenario=np.full(len(t), "normal"), episodes={}, stride_s=3.0,
                      window_s=6.0)  # fmt: skip
    assert m["false_alarms"] == 0 and m["false_alarms_bound"] == pytest.approx(3.0, rel=0.01)
    assert m["episodes"] == 0 and m["delay_median_s"] is None
    assert alarm_rate(m).startswith("0 in 1 h")


def test_novelty_is_small_for_training_classes_and_large_away_from_them():
    from fdd.learn.novelty import Novelty

    rng = np.random.default_rng(1)
    runs = np.repeat(np.arange(20), 30)  # 20 runs of 30 windows; runs 0-9 class 0
    y = (runs >= 10).astype(int)
    X = rng.normal(0.0, 1.0, size=(600, 4)) + 6.0 * y[:, None]
    X[:, 0] += rng.normal(0.0, 3.0, size=20)[runs]  # feature 0 moves with the run (a room)
    model = Novelty.fit(X, y, runs, ["room", "a", "b", "c"])
    assert model.features == ("room", "a", "b", "c")
    near = model.score(rng.normal(6.0, 1.0, size=(200, 4)))
    far, between = model.score(np.full((1, 4), 20.0)), model.score(np.full((1, 4), 3.0))
    assert np.median(near) < 0.5 < between[0] < far[0]
    # Four sigmas off in the feature that moves from run to run is a new room; in a steady
    # one it is something new.
    roomy, steady = np.zeros((1, 4)), np.zeros((1, 4))
    roomy[0, 0], steady[0, 1] = 4.0, 4.0
    assert model.score(roomy)[0] < 1.0 < model.score(steady)[0]
    x = np.array([[np.nan, 6.0, 6.0, 6.0]])  # a missing value reads as the training median
    assert np.isfinite(model.score(x)).all()
    chunked = model.score(np.tile(X, (2, 1)))  # more windows than one chunk
    np.testing.assert_array_equal(chunked[:600], model.score(X))


def test_the_unknown_channel_takes_the_drift_that_raises_soonest_within_the_budget():
    from fdd.learn.alarms import _unknown_channel, novel_windows

    reference = tuple(np.linspace(0.0, 1.0, 999))  # p = 1 / 1000 beyond 1.0
    # Normal driving with a stretch of moderately novel windows, p = 0.05 (-log p = 3.0):
    # a drift below 3 adds them up (at 2, about a nat a window), from 3 on not.
    moderate = reference[int(0.95 * 999)]
    runs = [np.r_[np.zeros(20), np.full(10, moderate), np.zeros(20)], np.zeros(50)]
    # A level must be more than one novel window adds (log 1000 - drift): two in a row raise
    # at best. Below 2.5 the stretch forces a level that takes three novel windows or more;
    # from 2.5 on two do, and the largest drift, deafest to moderate novelty, wins the tie.
    (drift, level), sustained, fitted = _unknown_channel(runs, reference, allowed=0, min_windows=2)
    assert (drift, level) == (6.0, 1.0) and fitted["chosen"]["windows"] == 2
    at_two = next(c for c in fitted["curve"] if c["drift"] == 2.0)
    assert at_two["level"] == 10.0 and at_two["windows"] == 3  # a peak of 9.8; ceil(10 / 4.9)
    assert [c["windows"] for c in fitted["curve"] if c["drift"] >= 2.5] == [2] * 8
    # The sustained CUSUM serves windows of p = 0.01 (4.6 nats): at drift 2.5 the stretch
    # (2.98 nats a window) peaks at 4.8, so its level is 5.0, three such windows; at 3.0 the
    # stretch adds nothing and the level is the first above one window's 3.9, 4.0: three
    # windows too, and the larger drift wins the tie; at 4.0, 3.0 takes five.
    assert sustained == (3.0, 4.0) and fitted["sustained"]["chosen"]["windows"] == 3
    curve = {c["drift"]: (c["level"], c["windows"]) for c in fitted["sustained"]["curve"]}
    assert curve[2.5] == (5.0, 3) and curve[4.0] == (3.0, 5)
    # No fast pair within the budget, no sustained one either.
    _, none, fitted = _unknown_channel([np.full(600, 2.0)], reference, allowed=0, min_windows=2)
    assert none == (0.0, None) and fitted["sustained"]["chosen"] is None
    # Nor without hours of Normal driving to fit it on (thresholds from the held-out folds).
    _, none, _ = _unknown_channel(runs, reference, allowed=0, min_windows=2, sustained=False)
    assert none == (0.0, None)
    # A window length of new data after the first novel window: 6 s windows every 3 s take
    # three in a row, every 1.5 s five; at min_windows 4 no level below what three novel
    # windows add (3 x (log 1000 - drift)) is a candidate, and the fastest takes four.
    assert [novel_windows(s, 6.0) for s in (3.0, 1.5, 1.0)] == [3, 5, 7]
    (drift, level), _, fitted = _unknown_channel(runs, reference, allowed=0, min_windows=4)
    assert fitted["chosen"]["windows"] == 4 and level > 3 * (np.log(1000) - drift)


def test_a_known_onsets_straddling_windows_leave_its_first_alarm_to_its_class():
    """6 s windows every 3 s: the two that straddle an onset hold both states, novel to a
    model of pure windows; the third holds the fault alone, and the model knows it. The
    fitted channel waits for that third window, so the first alarm is the fault's own; three
    novel windows in a row (a fault the model does not know) raise Unknown at the third."""
    from fdd.learn.alarms import _unknown_channel, novel_windows

    reference = tuple(np.linspace(0.0, 1.0, 999))
    (drift, level), _, _ = _unknown_channel(
        [np.zeros(50)], reference, allowed=0, min_windows=novel_windows(3.0, 6.0)
    )
    fitted = DecisionLayer(**{**layer(raise_at=0.5).to_dict(), "novelty_reference": reference,
                              "novelty_drift": drift, "unknown_at": level})  # fmt: skip
    t = np.arange(1, 11) * 3.0
    normal, dropout = [0.98, 0.01, 0.01], [0.01, 0.98, 0.01]
    onset = np.array([normal] * 4 + [[0.6, 0.35, 0.05]] * 2 + [dropout] * 4)
    straddling = np.r_[[0.0] * 4, [5.0] * 2, [0.0] * 4]
    _, _, alarms = run_alarms(fitted, t, onset, novelty=straddling)
    assert [a.cls for a in alarms] == ["Dropout"] and alarms[0].raised_at == 21.0
    unknown = np.r_[[0.0] * 4, [5.0] * 3, [0.0] * 3]
    _, _, alarms = run_alarms(fitted, t, np.array([normal] * 10), novelty=unknown)
    assert [a.cls for a in alarms] == ["Unknown"] and alarms[0].raised_at == 21.0


def test_a_run_of_novel_windows_raises_unknown_and_clears_when_they_stop():
    calm = layer()
    reference = tuple(np.linspace(0.0, 1.0, 99))  # p-values from 1/100 up
    unknown = DecisionLayer(**{**calm.to_dict(), "novelty_reference": reference,
                               "novelty_drift": 2.0, "unknown_at": 10.0})  # fmt: skip
    t = np.arange(1, 17) * 3.0
    novelty = np.r_[[0.5, 0.5], [5.0] * 4, [0.5] * 10]
    normal = np.tile([0.9, 0.05, 0.05], (16, 1))
    _, active, alarms = run_alarms(unknown, t, normal, novelty=novelty)
    # Each novel window (p = 1/100) adds log(100) - 2 = 2.6 nats: the fourth reaches 10.4, at
    # 18 s; each calm one (p = 51/100) takes 2 - log(100/51) = 1.33 off: the eighth, at 42 s,
    # brings the CUSUM back to zero.
    assert [a.cls for a in alarms] == ["Unknown"] and alarms[0].raised_at == 18.0
    assert alarms[0].cleared_at == 42.0 and alarms[0].probability == pytest.approx(0.99)
    assert list(active[:5]) == [None] * 5 and active[5] == "Unknown"
    _, _, none = run_alarms(calm, t, normal, novelty=novelty)  # no channel: no Unknown
    assert none == []
    # Windows a known fault explains (its posterior at clear_at or above, on its way to its
    # own alarm) raise no Unknown, however novel: an onset's windows straddle two states.
    dropout = np.tile([0.3, 0.6, 0.1], (16, 1))
    posteriors, _, explained = run_alarms(unknown, t, dropout, novelty=novelty)
    assert posteriors[5, 1] >= 0.5  # at 18 s, where the CUSUM reaches its level
    assert [a.cls for a in explained] == ["Dropout"] and explained[0].raised_at == 24.0


def test_sustained_moderate_novelty_raises_unknown_through_the_slow_cusum():
    """Windows beyond 99 % of the reference (p = 11/1000, 4.51 nats) never feed the fast
    CUSUM (drift 6); the sustained one (drift 3) gains 1.51 a window and reaches 4.0 at the
    third, 15 s, and peaks at 9.1 after the sixth; calm windows (p = 1) take 3 each off, and
    the fourth, at 36 s, brings it back to zero."""
    reference = tuple(np.linspace(0.0, 1.0, 999))
    fast = {**layer().to_dict(), "novelty_reference": reference, "novelty_drift": 6.0,
            "unknown_at": 1.0}  # fmt: skip
    both = DecisionLayer(**{**fast, "sustained_drift": 3.0, "sustained_at": 4.0})
    t = np.arange(1, 13) * 3.0
    novelty = np.r_[[0.0] * 2, [reference[989]] * 6, [0.0] * 4]
    normal = np.tile([0.9, 0.05, 0.05], (12, 1))
    _, _, alarms = run_alarms(both, t, normal, novelty=novelty)
    assert [(a.cls, a.raised_at, a.cleared_at) for a in alarms] == [("Unknown", 15.0, 36.0)]
    assert run_alarms(DecisionLayer(**fast), t, normal, novelty=novelty)[2] == []
    # An experiment of an older fdd has no sustained CUSUM, and keeps working.
    old = {k: v for k, v in both.to_dict().items() if not k.startswith("sustained")}
    assert DecisionLayer.from_dict(old).sustained_at is None


def test_each_features_evidence_is_the_tail_of_the_class_the_model_favours():
    """Two classes, two steady features, held out by run: a window's evidence in a feature
    is log(1 / 0.05) plus its tail excess against the class its scores favour, 0 inside the
    threshold, and no more than log(held-out windows + 1); its novelty is ``score``'s."""
    from fdd.learn.novelty import TAIL, Novelty

    rng = np.random.default_rng(2)
    runs = np.repeat(np.arange(20), 30)
    y = (runs >= 10).astype(int)
    X = rng.normal(0.0, 1.0, size=(600, 2)) + 6.0 * y[:, None]
    model = Novelty.fit(X, y, runs, ["a", "b"])
    assert model.classes == (0, 1) and model.held == (300, 300)
    x = np.array([[0.0, 0.0], [0.0, 9.0], [6.0, 6.0], [500.0, 0.0]])
    near_zero = np.tile([0.9, 0.1], (4, 1))
    novelty, evidence = model.assess(x, near_zero)
    np.testing.assert_array_equal(novelty, model.score(x))
    d = np.abs(x - model.centers[0]) / model.scales[0]
    e = (d - model.thresholds[0]) / model.excess[0]
    expected = np.where(e > 0, np.minimum(np.log(1 / TAIL) + e, np.log(301)), 0.0)
    np.testing.assert_allclose(evidence, expected)
    assert evidence[0].tolist() == [0.0, 0.0] and evidence[1, 1] > 3.0
    assert evidence[3, 0] == pytest.approx(np.log(301))  # as small as 300 windows resolve
    # The same windows as the model's scores favour the other class: (6, 6) is inside it.
    _, other = model.assess(x, near_zero[:, ::-1])
    assert other[2].tolist() == [0.0, 0.0] and other[0].min() > 3.0


def test_a_feature_moved_a_little_in_every_window_raises_unknown_through_its_own_cusum():
    """One feature 4 nats a window (just beyond the held-out tail), the others nothing: the
    window's score stays below every reference window's (p = 1, the fast and sustained
    CUSUMs stay at zero), and the feature's CUSUM gains 2 nats a window and reaches its
    level of 7 at the fourth, 9 s after the first, at 18 s; it peaks at 12 after the sixth,
    and calm windows take 2 off each: the sixth brings it back to zero, at 42 s."""
    reference = tuple(np.linspace(1.0, 2.0, 999))
    fast = {**layer().to_dict(), "novelty_reference": reference, "novelty_drift": 3.0,
            "unknown_at": 10.0, "sustained_drift": 2.0, "sustained_at": 10.0}  # fmt: skip
    per_feature = DecisionLayer(**{**fast, "feature_levels": (100.0, 7.0, 100.0)})
    t = np.arange(1, 17) * 3.0
    evidence = np.zeros((16, 3))
    evidence[2:8, 1] = 4.0
    normal = np.tile([0.9, 0.05, 0.05], (16, 1))
    novelty = np.zeros(16)
    _, active, alarms = run_alarms(per_feature, t, normal, novelty=novelty, evidence=evidence)
    assert [(a.cls, a.raised_at, a.cleared_at) for a in alarms] == [("Unknown", 18.0, 42.0)]
    assert run_alarms(DecisionLayer(**fast), t, normal, novelty=novelty, evidence=evidence)[2] == []
    assert run_alarms(per_feature, t, normal, novelty=novelty)[2] == []  # no evidence, no part
    f = per_feature.start()  # one window at a time is the same
    pushed = zip(t, normal, evidence, strict=True)
    online = [f.push(float(ti), s, None, 0.0, e)[1] for ti, s, e in pushed]
    assert online == list(active) and f.alarms == alarms
    old = {k: v for k, v in per_feature.to_dict().items() if k != "feature_levels"}
    assert DecisionLayer.from_dict(old).feature_levels == ()  # an older fdd's experiment


def test_feature_levels_take_the_factor_that_keeps_each_left_out_run_within_the_budget():
    """Three runs of Normal driving, one feature quiet and one with an excursion per run of
    peaks 10, 20 and 30 nats (evidence 12, 22, 32 in one window, the CUSUM peaking at 10,
    20, 30). Each run left out in turn, the others' largest times the factor is its level:
    up to 1.5 the third run (30 against 20 x 1.5 = 30: a peak at the level raises) does; at
    1.75 none (30 against 35, 20 and 10 against 52.5). The levels are 1.75 x 30 = 52.5 and
    the floor for the quiet feature."""
    from fdd.learn.alarms import _excursion_peaks, _feature_channel

    runs = []
    for peak in (10.0, 20.0, 30.0):
        e = np.zeros((6, 2))
        e[2, 1] = peak + 2.0
        runs.append(e)
    np.testing.assert_array_equal(_excursion_peaks(runs[1]), [[0.0, 20.0]])
    unknown, driving = with_unknown(), normal_driving(runs)
    levels, fitted = _feature_channel(unknown, driving, allowed=0, floor=5.0)
    assert fitted["factor"] == 1.75 and levels == (5.0, 52.5)
    assert [c["alarms"] for c in fitted["curve"]] == [1, 1, 1, 0]  # 1.0, 1.25, 1.5, 1.75
    assert _feature_channel(unknown, driving, allowed=1, floor=5.0)[0] == (5.0, 30.0)
    assert _feature_channel(unknown, driving[:1], allowed=0, floor=5.0)[0] == ()  # one run
    # A feature that cross-checks no sensor (a room's ranges) is not summed: the quiet one
    # alone keeps the budget at the first factor.
    quiet_only = _feature_channel(unknown, driving, 0, 5.0, summable=np.array([True, False]))
    assert quiet_only[0] == (5.0, None) and quiet_only[1]["factor"] == 1.0


def test_an_excursion_during_a_known_alarm_costs_no_alarm():
    """Two runs of Normal driving, one feature: the first's excursion (peak 12) comes while
    the model calls a fault in windows 2-9, the second's (peak 10) in Normal windows. With
    the first run left out, a level of 10 x the factor is reached while its known alarm is
    raised, so at factor 1 the layer raises that alarm alone: the budget's one alarm, spent
    by the known classes, leaves the feature its level of 12. Counting the feature's
    excursions apart from the alarms, the factor would have to rise to 1.25."""
    from fdd.learn.alarms import _feature_channel

    faulty, quiet = np.zeros((16, 1)), np.zeros((16, 1))
    faulty[3, 0], quiet[2, 0] = 14.0, 12.0
    driving = normal_driving([faulty, quiet])
    called = driving[0].scores.copy()
    called[2:10] = [0.02, 0.96, 0.02]
    driving[0] = Driving(driving[0].t_end, called, driving[0].novelty, faulty)
    unknown = with_unknown()
    alarms = run_alarms(unknown, driving[0].t_end, called, novelty=driving[0].novelty)[2]
    assert [a.cls for a in alarms] == ["Dropout"]
    levels, fitted = _feature_channel(unknown, driving, allowed=1, floor=5.0)
    assert fitted["factor"] == 1.0 and levels == (12.0,) and fitted["curve"][0]["alarms"] == 1
    assert _feature_channel(unknown, driving, allowed=0, floor=5.0)[0] == ()


def test_a_feature_constant_within_runs_is_not_summed():
    """The runs of the test above with a third feature that is one unit's constant: the same
    in every window of a run, another in each run, and 300 nats beyond the tail in the
    third run alone. Summed, no factor keeps that run within the budget when it is left out;
    its run means carry all of its variance (the first two vary within runs, their means
    alike), so it is not summed and the levels are those above. The share between runs by
    hand: runs [0, 2] and [2, 4] have means 1 and 3 (variance 2) and variance 1 within each,
    so 2 / 3."""
    from fdd.learn.alarms import _feature_channel, run_share

    runs, values = [], []
    for k, peak in enumerate((10.0, 20.0, 30.0)):
        e = np.zeros((6, 3))
        e[2, 1] = peak + 2.0
        e[1:5, 2] = 77.0 if k == 2 else 0.0  # 4 windows x 75 nats: a peak of 300
        runs.append(e)
        v = np.tile([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0]], (3, 1))
        v[:, 2] = k
        values.append(v)
    unknown = with_unknown()
    assert _feature_channel(unknown, normal_driving(runs), allowed=0, floor=5.0)[0] == ()
    levels, fitted = _feature_channel(unknown, normal_driving(runs, values), allowed=0, floor=5.0)
    assert levels == (5.0, 52.5, None) and fitted["not_summed"] == [2]
    np.testing.assert_allclose(run_share([np.array([[0.0], [2.0]]), np.array([[2.0], [4.0]])]),
                               [2 / 3])  # fmt: skip
    np.testing.assert_array_equal(run_share(values), [0.0, 0.0, 1.0])
    fast = {**layer().to_dict(), "novelty_reference": tuple(np.linspace(1.0, 2.0, 999)),
            "novelty_drift": 3.0, "unknown_at": 10.0}  # fmt: skip
    t, normal = np.arange(1, 7) * 3.0, np.tile([0.9, 0.05, 0.05], (6, 1))
    for summed, raised in (((5.0, 52.5, None), []), ((5.0, 52.5, 100.0), [("Unknown", 9.0)])):
        third = DecisionLayer(**{**fast, "feature_levels": summed})
        alarms = run_alarms(third, t, normal, novelty=np.zeros(6), evidence=runs[2])[2]
        assert [(a.cls, a.raised_at) for a in alarms] == raised
    assert DecisionLayer.from_dict(third.to_dict()).feature_levels == (5.0, 52.5, 100.0)
    kept = DecisionLayer(**{**fast, "feature_levels": levels})
    assert DecisionLayer.from_dict(json.loads(json.dumps(kept.to_dict()))) == kept
