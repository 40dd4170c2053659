"""The decision layer: from window probabilities to alarms a robot is told of.

A window's class probabilities are noisy: half-overlapping windows of one run are called
differently, and one odd window in an hour of Normal driving is a false alarm if it is
reported as it comes. The layer is a causal filter over the classes (a hybrid HMM: Bourlard
and Morgan 1994) with sticky transitions, faults rare and persistent, and raise / clear
hysteresis on the probability that some fault is present:

- evidence of a window: its calibrated probabilities (``fdd.learn.calibration``) divided by
  the class prior the model was fitted for, a scaled likelihood p(x | c) up to a constant;
- forward recursion alpha_t = normalise(p(x_t | .) * alpha_{t-1} A^k), k the strides since
  the previous window (a window missing from a table only propagates the prior);
- an alarm of the likeliest fault is raised when P(fault) = 1 - alpha_t(Normal) reaches
  ``raise_at``, and cleared when it falls to ``clear_at``; an alarm of another fault whose own
  probability reaches ``raise_at`` replaces it.

A second, independent channel says "fault, type unknown": each window's novelty score
(``fdd.learn.novelty``: how unlike every training class it is) becomes a conformal p-value
against the held-out training windows' scores, and two CUSUMs (Page 1954) add -log p less a
drift per window: a fast one with a large drift, for windows unlike everything (three in a row
raise it at the paper's window and stride: ``novel_windows``), and a sustained one
with a small drift, for windows only moderately novel but for long (a fault whose every window
is beyond 99 % of the held-out ones, where Normal driving has such windows now and then). An
alarm of class ``Unknown`` is raised when either reaches its level while no known fault is
raised or likelier than not (a known fault's onset windows straddle two states and are novel,
but that fault is on its way to its own alarm), and cleared when both return to zero or a known
fault is raised. A third part of the channel reads each feature on its own
(``Novelty.assess``): a CUSUM per feature of its evidence less ``FEATURE_DRIFT``, for a fault
that moves one feature a little in every window, which one score per window (the most novel
feature's) never shows; each feature's level is its largest excursion on the hours of Normal
driving times a factor, the smallest factor at which the layer's alarms, every class and
part counted, stay within the budget on each of those runs left out of the levels in turn
(``_feature_channel``). It sums the cross-checks only (``novelty.cross_checked``): a
feature that describes the room (a sector's ranges) moves for as long as the robot drives in
an unusual one, window after window. A CUSUM adds windows as
independent pieces of evidence, so it reads only the features whose windows in a run of Normal
driving are so: those whose run means carry at most ``RUN_SHARE`` of their variance there
(``run_share``, the intraclass correlation of two windows of one run). One that is constant in
a run and differs between runs (a unit's accelerometer offset, a room's range noise) would add
one unit's constant window after window and raise an alarm for every unusual unit; one score
per window reads it.

Everything is causal, so pushing windows one at a time (``AlarmFilter.push``, the robot) and
a recording at once (``run_alarms``) give the same alarms: the second is the first in a loop.
The parameters are fitted on training runs only (``fit_layer``): the temperature and the
transitions from them, ``raise_at`` as the most sensitive threshold whose alarms on Normal
driving stay within the budget less the share kept for Unknown (``alarms.unknown_share``),
and the Unknown CUSUMs' drifts and levels within what that leaves. Normal driving is hours
of it the final model never saw (``fdd train --alarm-data``) or else the training part's
Normal runs as the folds' held-out predictions have them.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass, field, replace
from itertools import pairwise

import numpy as np
import pandas as pd

from fdd.faults.base import NORMAL, UNKNOWN
from fdd.learn.calibration import FLOOR, fit_temperature

Size = tuple[str, float, str]  # a window's size estimate: its class, the value, its unit
RAISE_LOGITS = np.arange(0.0, 30.01, 0.25)  # candidate raise thresholds, as log-odds of a fault
UNKNOWN_LEVELS = np.arange(1.0, 200.01, 0.5)  # candidate CUSUM levels for "Unknown" (nats)
UNKNOWN_DRIFTS = np.arange(1.0, 6.01, 0.5)  # candidate nats a window takes off that CUSUM
SUSTAINED_P = 0.01  # the p-value of a moderately novel window, which the sustained CUSUM serves
FEATURE_DRIFT = 2.0  # nats a window takes off each feature's CUSUM: beyond the held-out tail
# (5 %, 3.0 nats and more) a window adds 1 nat and more, inside it takes 2 off
FEATURE_FACTORS = np.arange(1.0, 10.01, 0.25)  # candidate multiples of the largest excursion
RUN_SHARE = 0.5  # of a feature's variance over Normal driving, at most this between run means


@dataclass(frozen=True)
class Alarm:
    """One alarm: its class, when it was raised and cleared (s, run time; None while it is
    active), its peak probability, and the fault's median estimated size while it was active
    (None when the diagnoser estimates no size for the class)."""

    cls: str
    raised_at: float
    cleared_at: float | None
    probability: float
    size: float | None = None
    unit: str = ""


@dataclass(frozen=True)
class Driving:
    """One run of Normal driving as a model scores it, its windows in time order: their
    ends (s), class probabilities (n, k), novelty scores (None: no Unknown channel), evidence
    per feature (n, d; None: no per-feature part) and the novelty features' values (n, d;
    None: every feature counts as varying within runs)."""

    t_end: np.ndarray
    scores: np.ndarray
    novelty: np.ndarray | None = None
    evidence: np.ndarray | None = None
    values: np.ndarray | None = None


@dataclass(frozen=True)
class DecisionLayer:
    """The fitted parameters of the layer, as stored in an experiment (``decision.json``)."""

    classes: tuple[str, ...]
    temperature: float
    prior: tuple[float, ...]  # the class prior the model's probabilities carry
    transition: tuple[tuple[float, ...], ...]  # P(class at the next stride | class now)
    stride_s: float
    raise_at: float  # P(fault) at which an alarm is raised
    clear_at: float  # P(fault) at or below which it is cleared
    fitted: dict = field(default_factory=dict)  # what the thresholds were chosen on
    novelty_reference: tuple[float, ...] = ()  # held-out training windows' scores, sorted
    novelty_drift: float = 0.0  # nats a window takes off the CUSUM
    unknown_at: float | None = None  # the CUSUM level raising "Unknown" (None: no channel)
    sustained_drift: float = 0.0  # the same of the sustained CUSUM
    sustained_at: float | None = None  # its level (None: no sustained CUSUM)
    feature_levels: tuple[float | None, ...] = ()  # per novelty feature: its CUSUM level,
    # None for one not summed (``RUN_SHARE``); (): no per-feature part

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> DecisionLayer:
        return cls(
            classes=tuple(d["classes"]),
            temperature=float(d["temperature"]),
            prior=tuple(d["prior"]),
            transition=tuple(tuple(r) for r in d["transition"]),
            stride_s=float(d["stride_s"]),
            raise_at=float(d["raise_at"]),
            clear_at=float(d["clear_at"]),
            fitted=dict(d["fitted"]),
            novelty_reference=tuple(d["novelty_reference"]),
            novelty_drift=float(d["novelty_drift"]),
            unknown_at=d["unknown_at"],
            sustained_drift=float(d.get("sustained_drift", 0.0)),  # an older fdd had none
            sustained_at=d.get("sustained_at"),
            feature_levels=tuple(d.get("feature_levels", ())),
        )

    def start(self) -> AlarmFilter:
        """A filter for one run, from its start."""
        return AlarmFilter(self)


class ForwardFilter:
    """The forward recursion over classes; ``posterior`` after each window. In probabilities,
    not logs: on six classes a log-sum-exp's call overhead would be the cost (14 times this
    recursion's), and every state is fed by the transitions each step, so nothing underflows."""

    def __init__(self, layer: DecisionLayer):
        self.layer = layer
        self._prior = np.asarray(layer.prior, dtype=float)
        self._powers: dict[int, np.ndarray] = {}
        self._start = np.zeros(len(layer.classes))
        self._start[layer.classes.index(NORMAL)] = 1.0
        self._alpha: np.ndarray | None = None
        self._t: float | None = None

    def _power(self, k: int) -> np.ndarray:
        if k not in self._powers:
            a = np.asarray(self.layer.transition, dtype=float)
            self._powers[k] = np.linalg.matrix_power(a, k)
        return self._powers[k]

    def push(self, t: float, scores: np.ndarray) -> np.ndarray:
        """The class posterior after the window ending at ``t`` (s) with probabilities
        ``scores``; the first window of a run starts from Normal one stride before."""
        if self._alpha is None:
            previous, k = self._start, 1
        else:
            previous = self._alpha
            k = max(1, round((t - self._t) / self.layer.stride_s))
        # The tempered probabilities (calibration.tempered) up to their normaliser, which
        # the posterior's normalisation removes.
        logp = np.log(np.clip(np.asarray(scores, dtype=float), FLOOR, 1.0)) / self.layer.temperature
        alpha = (previous @ self._power(k)) * (np.exp(logp - logp.max()) / self._prior)
        self._alpha = alpha / alpha.sum()
        self._t = t
        return self._alpha


class Hysteresis:
    """Raise and clear alarms from a sequence of class posteriors."""

    def __init__(self, classes: tuple[str, ...], raise_at: float, clear_at: float):
        self.classes, self.raise_at, self.clear_at = classes, raise_at, clear_at
        self._normal = classes.index(NORMAL)
        self._faults = np.array([i for i in range(len(classes)) if i != self._normal])
        self.active: int | None = None
        self.raised_at = 0.0
        self.peak = 0.0
        self.sizes: list[float] = []
        self.unit = ""
        self.alarms: list[Alarm] = []

    def push(self, t: float, posterior: np.ndarray, size: Size | None = None) -> None:
        """Update with the posterior after the window ending at ``t``; ``size`` is the
        window's size estimate (class, value, unit), counted for an alarm of its class."""
        fault = 1.0 - posterior[self._normal]
        likeliest = int(self._faults[np.argmax(posterior[self._faults])])
        if self.active is not None:
            if fault <= self.clear_at:
                self._close(t)
            elif likeliest != self.active and posterior[likeliest] >= self.raise_at:
                self._close(t)
        if self.active is None and fault >= self.raise_at:
            self.active, self.raised_at, self.peak, self.sizes = likeliest, t, 0.0, []
        if self.active is not None:
            self.peak = max(self.peak, float(posterior[self.active]))
            if size is not None and size[0] == self.classes[self.active] and np.isfinite(size[1]):
                self.sizes.append(float(size[1]))
                self.unit = size[2]

    def _close(self, t: float | None) -> None:
        self.alarms.append(self._alarm(t))
        self.active = None

    def _alarm(self, cleared_at: float | None) -> Alarm:
        size = float(np.median(self.sizes)) if self.sizes else None
        return Alarm(
            self.classes[self.active],
            self.raised_at,
            cleared_at,
            self.peak,
            size,
            self.unit if size is not None else "",
        )

    def all_alarms(self) -> list[Alarm]:
        """The cleared alarms and the active one (``cleared_at`` None), in order."""
        return self.alarms + ([self._alarm(None)] if self.active is not None else [])

    @property
    def raises(self) -> int:
        return len(self.alarms) + (self.active is not None)


class NoveltyCusum:
    """The "Unknown" channel's statistic: g = max(0, g - log p - drift), p the conformal
    p-value of a window's novelty score among the reference scores."""

    def __init__(self, reference: tuple[float, ...], drift: float):
        self.reference = np.asarray(reference, dtype=float)
        self.drift = drift
        self.g = 0.0
        self.p = 1.0

    def push(self, score: float) -> float:
        n = len(self.reference)
        at_least = n - np.searchsorted(self.reference, score, side="left")
        self.p = (1.0 + at_least) / (1.0 + n)
        self.g = max(0.0, self.g - float(np.log(self.p)) - self.drift)
        return self.g


class FeatureCusums:
    """The per-feature part of the Unknown channel: g = max(0, g + evidence - FEATURE_DRIFT),
    one statistic per novelty feature."""

    def __init__(self, features: int):
        self.g = np.zeros(features)

    def push(self, evidence: np.ndarray) -> np.ndarray:
        self.g = np.maximum(0.0, self.g + np.asarray(evidence, dtype=float) - FEATURE_DRIFT)
        return self.g


class AlarmFilter:
    """The layer on one run, window by window: what the robot runs."""

    def __init__(self, layer: DecisionLayer):
        self.layer = layer
        self.forward = ForwardFilter(layer)
        self.hysteresis = Hysteresis(layer.classes, layer.raise_at, layer.clear_at)
        # The Unknown channel's CUSUMs and their levels: the fast one, and the sustained one.
        self.cusums: list[tuple[NoveltyCusum, float]] = []
        for drift, level in ((layer.novelty_drift, layer.unknown_at),
                             (layer.sustained_drift, layer.sustained_at)):  # fmt: skip
            if layer.unknown_at is not None and level is not None:
                self.cusums.append((NoveltyCusum(layer.novelty_reference, drift), level))
        self._read = np.array([lv is not None for lv in layer.feature_levels], dtype=bool)
        self._levels = np.array([lv for lv in layer.feature_levels if lv is not None], dtype=float)
        summed = self.cusums and len(self._levels)
        self.features = FeatureCusums(len(self._levels)) if summed else None
        normal = layer.classes.index(NORMAL)
        self._faults = np.array([i for i in range(len(layer.classes)) if i != normal])
        self._unknown: list[Alarm] = []
        self._open: tuple[float, float] | None = None  # an Unknown alarm's raise and peak

    def push(
        self,
        t: float,
        scores: np.ndarray,
        size: Size | None = None,
        novelty: float | None = None,
        evidence: np.ndarray | None = None,
    ) -> tuple[np.ndarray, str | None]:
        """The posterior after the window ending at ``t`` and the class of the alarm active
        then (None: no alarm). ``size`` is the window's size estimate (class, value, unit),
        ``novelty`` its novelty score and ``evidence`` its evidence per feature
        (``Novelty.assess``; None: no Unknown channel, or no per-feature part)."""
        posterior = self.forward.push(t, scores)
        self.hysteresis.push(t, posterior, size)
        known = self.hysteresis.active
        if self.cusums and novelty is not None:
            g = [c.push(novelty) for c, _ in self.cusums]
            reached = any(gi >= level for gi, (_, level) in zip(g, self.cusums, strict=True))
            if self.features is not None and evidence is not None:
                gf = self.features.push(np.asarray(evidence)[self._read])
                g.append(float(gf.max()))
                reached = reached or bool((gf >= self._levels).any())
            if self._open is not None and (max(g) <= 0.0 or known is not None):
                self._unknown.append(Alarm(UNKNOWN, self._open[0], t, self._open[1]))
                self._open = None
            explained = self._faults.size and posterior[self._faults].max() >= self.layer.clear_at
            if self._open is None and known is None and not explained and reached:
                self._open = (t, 0.0)
            if self._open is not None:
                self._open = (self._open[0], max(self._open[1], 1.0 - self.cusums[0][0].p))
        if known is not None:
            return posterior, self.layer.classes[known]
        return posterior, None if self._open is None else UNKNOWN

    @property
    def alarms(self) -> list[Alarm]:
        """Every alarm so far in the order raised, the active ones with ``cleared_at`` None."""
        unknown = self._unknown + (
            [] if self._open is None else [Alarm(UNKNOWN, self._open[0], None, self._open[1])]
        )
        return sorted(self.hysteresis.all_alarms() + unknown, key=lambda a: a.raised_at)


def run_alarms(
    layer: DecisionLayer,
    t_end: np.ndarray,
    scores: np.ndarray,
    sizes: list[Size | None] | None = None,
    novelty: np.ndarray | None = None,
    evidence: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, list[Alarm]]:
    """One run's windows (in time order) through a fresh filter: the posteriors (n, k), the
    active alarm's class after each window (None: none) and the alarms."""
    f = layer.start()
    posteriors = np.zeros((len(t_end), len(layer.classes)))
    active = np.full(len(t_end), None, dtype=object)
    for i, t in enumerate(t_end):
        posteriors[i], active[i] = f.push(
            float(t),
            scores[i],
            None if sizes is None else sizes[i],
            None if novelty is None else float(novelty[i]),
            None if evidence is None else evidence[i],
        )
    return posteriors, active, f.alarms


def transition_matrix(
    records: list[dict], ends: dict[str, float], classes: list[str], stride_s: float
) -> tuple[np.ndarray, dict]:
    """Per-stride class transitions counted on the runs' fault schedules (their first fault,
    as the labels have it, over its scheduled span: an intermittent fault is present from
    its first ON phase to its last), each run up to ``ends`` (its last window's end): Normal
    -> c at the rate faults of c began after a run's start, c -> Normal at the rate they
    ended before its end by a stride or more and by more than any of their own OFF phases (a
    periodic fault whose run ends in an OFF phase would have come back; counted as ended, it
    lowers how sure the filter can get of that fault), both per stride spent in the state
    they leave, with half a count added (a transition never seen is rare, not impossible);
    c -> another fault, never scheduled, gets that half count spread over the others."""
    k = len(classes)
    normal = classes.index(NORMAL)
    onsets, clears, time = np.zeros(k), np.zeros(k), np.zeros(k)
    for r in records:
        end = ends[r["run_id"]]
        spent = 0.0
        f = r["faults"][0] if r["faults"] else None
        if f is not None and f["phases"] and f["class"] in classes:
            c = classes.index(f["class"])
            phases = f["phases"]
            a, b = phases[0][0], min(phases[-1][1], end)
            if b > a:
                spent = b - a
                time[c] += spent
                onsets[c] += a > 1e-6
                gaps = [q[0] - p[1] for p, q in pairwise(phases)]
                clears[c] += b + max([stride_s, *gaps]) <= end
        time[normal] += end - spent
    strides = time / stride_s
    a = np.zeros((k, k))
    faults = [i for i in range(k) if i != normal]
    for c in faults:
        a[normal, c] = (onsets[c] + 0.5) / (strides[normal] + 1.0)
        a[c, normal] = (clears[c] + 0.5) / (strides[c] + 1.0)
        for other in faults:
            if other != c:
                a[c, other] = 0.5 / (strides[c] + 1.0) / max(len(faults) - 1, 1)
    a[np.arange(k), np.arange(k)] = 1.0 - a.sum(axis=1)
    counts = {
        "onsets": {classes[i]: int(onsets[i]) for i in faults},
        "clears": {classes[i]: int(clears[i]) for i in faults},
        "hours": {classes[i]: float(time[i] / 3600.0) for i in range(k)},
    }
    return a, counts


def fit_layer(
    scores: np.ndarray,
    labels: np.ndarray,
    run_id: np.ndarray,
    t_end: np.ndarray,
    scenario: np.ndarray,
    records: list[dict],
    classes: list[str],
    *,
    stride_s: float,
    window_s: float,
    weights: np.ndarray,
    budget_per_hour: float,
    clear_at: float,
    unknown_share: float,
    novelty: np.ndarray | None = None,
    driving: list[Driving] | None = None,
    summable: np.ndarray | None = None,
) -> DecisionLayer:
    """The layer for a model, from its held-out predictions on training runs (``scores``
    (n, k) of windows of held-out folds, with their ``labels``, ``run_id``, ``t_end``,
    ``scenario``; ``records`` the runs' records; ``weights`` the training's sample weights;
    ``novelty`` their novelty scores from the folds' novelty models, for the Unknown channel).

    The raise threshold is the lowest candidate (at or above ``clear_at``) whose alarms on
    Normal driving stay within ``budget_per_hour`` per hour of it, less ``unknown_share`` of
    those alarms (rounded down to whole alarms: kept for the Unknown channel, when there is
    one, which would otherwise inherit what the known classes left, often nothing); the
    Unknown channel's drift and level then the pair, among those whose alarms there stay
    within what the budget leaves, that raises soonest on windows unlike any reference window
    (``_unknown_channel``), novel for a window length of new data at least (``novel_windows``).
    Normal driving is ``driving`` when given (runs the model never saw, scored by it: hours
    enough to resolve the budget), else the Normal runs among the held-out predictions. With
    no Normal driving, or when no candidate stays within it, the highest candidate (and
    ``fitted`` says so)."""
    y = np.array([classes.index(c) for c in labels])
    temperature = fit_temperature(scores, y, weights)
    # The weighted share of each class, with one average window added to each (a class with
    # no window must not get an infinite likelihood ratio).
    mass = np.array([weights[y == i].sum() for i in range(len(classes))]) + weights.mean()
    prior = mass / mass.sum()
    ends = pd.Series(t_end).groupby(run_id).max().to_dict()
    transition, counts = transition_matrix(records, ends, classes, stride_s)
    base = DecisionLayer(
        tuple(classes), temperature, tuple(prior.tolist()),
        tuple(tuple(r) for r in transition.tolist()), stride_s, 0.5, 0.5,
    )  # fmt: skip
    source = "alarm data"
    if driving is None:
        source, held_out = "held-out folds", scenario == "normal"
        driving = driving_runs(
            scores[held_out], run_id[held_out], t_end[held_out], _at(novelty, held_out)
        )
    paths = [(d.t_end, run_alarms(base, d.t_end, d.scores)[0]) for d in driving]
    hours = sum(len(d.t_end) for d in driving) * stride_s / 3600.0
    allowed = np.floor(budget_per_hour * hours + 1e-9)
    known = np.floor(allowed * (1.0 - unknown_share) + 1e-9) if novelty is not None else allowed
    curve = []
    for logit in RAISE_LOGITS[RAISE_LOGITS >= np.log(clear_at / (1.0 - clear_at))]:
        on = float(1.0 / (1.0 + np.exp(-logit)))
        raised = 0
        for t, p in paths:
            h = Hysteresis(base.classes, on, clear_at)
            for ti, pi in zip(t, p, strict=True):
                h.push(float(ti), pi)
            raised += h.raises
        curve.append({"raise_at": on, "alarms": raised})
        if hours and raised <= known:
            break
    layer = DecisionLayer(**(asdict(base) | {"raise_at": curve[-1]["raise_at"],
                                             "clear_at": clear_at}))  # fmt: skip
    fitted = {
        "normal_source": source,
        "normal_runs": len(driving),
        "normal_hours": hours,
        "budget_per_hour": budget_per_hour,
        "known_budget": float(known),
        "known_alarms": curve[-1]["alarms"],
        "windows": len(y),
        "transitions": counts,
        "curve": curve,
    }
    if novelty is not None:
        reference = tuple(np.sort(np.asarray(novelty, dtype=float)).tolist())
        (drift, level), sustained, fitted["unknown"] = _unknown_channel(
            [d.novelty for d in driving],
            reference,
            allowed - curve[-1]["alarms"],
            min_windows=novel_windows(stride_s, window_s),
            sustained=source == "alarm data",
        )
        layer = DecisionLayer(**(asdict(layer) | {"novelty_reference": reference,
                                                  "novelty_drift": drift,
                                                  "unknown_at": level,
                                                  "sustained_drift": sustained[0],
                                                  "sustained_at": sustained[1]}))  # fmt: skip
        if source == "alarm data" and driving and all(d.evidence is not None for d in driving):
            ceiling = float(np.log(len(reference) + 1.0))
            floor = (novel_windows(stride_s, window_s) - 1) * (ceiling - FEATURE_DRIFT)
            levels, fitted["features"] = _feature_channel(layer, driving, allowed, floor, summable)
            layer = replace(layer, feature_levels=levels)
    total = sum(len(run_alarms(layer, d.t_end, d.scores, novelty=d.novelty,
                               evidence=d.evidence)[2]) for d in driving)  # fmt: skip
    fitted |= {"alarms_at_raise": total, "budget_met": bool(hours and total <= allowed)}
    return DecisionLayer(**(asdict(layer) | {"fitted": fitted}))


def _at(values: np.ndarray | None, index: np.ndarray) -> np.ndarray | None:
    return None if values is None else values[index]


def driving_runs(
    scores: np.ndarray,
    run_id: np.ndarray,
    t_end: np.ndarray,
    novelty: np.ndarray | None = None,
    evidence: np.ndarray | None = None,
    values: np.ndarray | None = None,
) -> list[Driving]:
    """Windows of Normal driving (any order) as one ``Driving`` per run, in run order."""
    out = []
    for run in sorted(set(run_id)):
        mine = np.flatnonzero(run_id == run)
        mine = mine[np.argsort(t_end[mine], kind="stable")]
        out.append(Driving(t_end[mine], scores[mine], _at(novelty, mine), _at(evidence, mine),
                           _at(values, mine)))  # fmt: skip
    return out


def _unknown_channel(
    runs: list[np.ndarray],
    reference: tuple[float, ...],
    allowed: float,
    *,
    min_windows: int,
    sustained: bool = True,
) -> tuple[tuple[float, float], tuple[float, float | None], dict]:
    """The Unknown CUSUMs' drifts and levels, fast and sustained.

    Fast: for each candidate drift, the lowest level above what ``min_windows`` - 1 novel
    windows can add (``min_windows`` in a row at least: ``novel_windows``) that at most
    ``allowed`` of the Normal runs' CUSUM excursions (from zero back to zero: one alarm each at
    most) reach; of these pairs, the one that raises in the fewest windows of a sequence unlike
    every reference window (p = 1 / (n + 1) each), the larger drift on a tie: it ignores the
    moderate novelty that Normal driving unlike the training runs (other rooms, longer runs)
    produces more often than the held-out training runs show. Sustained: for each smaller drift,
    the lowest level at which the two CUSUMs together (an excursion lasts until both are back at
    zero) raise at most ``allowed`` times on the same runs; of these, the one that raises in the
    fewest windows of p = ``SUSTAINED_P`` each, the larger drift on a tie; none when no drift
    below -log SUSTAINED_P keeps the budget, the fast pair does not, or ``sustained`` is False:
    the training part's held-out Normal runs (minutes long, in the training rooms) cannot say
    how often hours of driving elsewhere stay moderately novel, and a level fitted on them
    raised 26 alarms in the ideal world's four hours of Normal driving, where the fast one alone
    raises none."""
    ceiling = float(np.log(len(reference) + 1.0))  # -log p of the most novel window
    curve = []
    for drift in UNKNOWN_DRIFTS[UNKNOWN_DRIFTS < ceiling]:
        levels = _levels(float(drift), ceiling, min_windows)
        peaks = _peaks(runs, reference, (float(drift),))[:, 0]
        met = [lv for lv in levels if (peaks >= lv).sum() <= max(allowed, 0)]
        level = float(met[0] if met else levels[-1])
        windows = int(np.ceil(level / (ceiling - drift)))
        curve.append({"drift": float(drift), "level": level, "windows": windows, "met": bool(met)})
    best = min(curve, key=lambda c: (not c["met"], c["windows"], -c["drift"]))
    moderate = -float(np.log(SUSTAINED_P))
    candidates = []
    for drift in (
        UNKNOWN_DRIFTS[UNKNOWN_DRIFTS < min(moderate, best["drift"])]
        if best["met"] and sustained
        else []
    ):
        peaks = _peaks(runs, reference, (best["drift"], float(drift)))
        fast = peaks[:, 0] >= best["level"]
        met = [lv for lv in _levels(float(drift), ceiling, min_windows)
               if (fast | (peaks[:, 1] >= lv)).sum() <= max(allowed, 0)]  # fmt: skip
        if met:
            windows = int(np.ceil(met[0] / (moderate - drift)))
            candidates.append({"drift": float(drift), "level": float(met[0]), "windows": windows})
    slow = min(candidates, key=lambda c: (c["windows"], -c["drift"])) if candidates else None
    fitted = {"chosen": best, "curve": curve, "sustained": {"chosen": slow, "curve": candidates},
              "min_windows": min_windows}  # fmt: skip
    pair = (slow["drift"], slow["level"]) if slow else (0.0, None)
    return (best["drift"], best["level"]), pair, fitted


def _feature_channel(
    layer: DecisionLayer,
    driving: list[Driving],
    allowed: float,
    floor: float,
    summable: np.ndarray | None = None,
) -> tuple[tuple[float | None, ...], dict]:
    """Each feature's CUSUM level from the evidence of runs of Normal driving (``driving``):
    the feature's largest excursion over the runs times the smallest of ``FEATURE_FACTORS``
    at which, each run in turn left out of the largest, ``layer`` with those levels raises at
    most ``allowed`` alarms on the left-out runs, of every class and part: an excursion while
    an alarm is already raised, or a fault likelier than not, adds none, and one that outlasts
    it adds one. ``floor`` at least (a window length of novel data after the first window, as
    ``novel_windows``). The factor, not the largest alone: a feature's largest excursion over
    a few hours is a sample of its tail, and an unseen hour exceeds it more often the more
    features there are; leaving a run out measures how often. A feature whose run means
    carry more than ``RUN_SHARE`` of its variance in the runs' ``values`` gets None: it is
    not summed, and so does one ``summable`` marks False (the novelty features that do not
    cross-check a sensor: a room's ranges, which one unusual room moves for hours). None
    (``()``) when no factor keeps the budget, or there is a single run."""
    d = driving[0].evidence.shape[1] if driving else 0
    values = [r.values for r in driving]
    read = np.ones(d, dtype=bool) if summable is None else np.asarray(summable, dtype=bool)
    if values and all(v is not None for v in values):
        read = read & (run_share(values) <= RUN_SHARE)
    peaks = [_excursion_peaks(r.evidence[:, read]) for r in driving]
    largest = np.array([p.max(axis=0) if len(p) else np.zeros(read.sum()) for p in peaks])
    fitted = {"not_summed": np.flatnonzero(~read).tolist()}

    def summed(levels: np.ndarray) -> tuple[float | None, ...]:
        kept = iter(levels.tolist())
        return tuple(next(kept) if r else None for r in read)

    curve = []
    for factor in FEATURE_FACTORS if len(driving) > 1 else []:
        raised = 0
        for r, run in enumerate(driving):
            others = np.delete(largest, r, axis=0).max(axis=0)
            trial = replace(layer, feature_levels=summed(np.maximum(factor * others, floor)))
            raised += len(run_alarms(trial, run.t_end, run.scores, novelty=run.novelty,
                                     evidence=run.evidence)[2])  # fmt: skip
        curve.append({"factor": float(factor), "alarms": raised})
        if raised <= allowed:
            levels = summed(np.maximum(factor * largest.max(axis=0), floor))
            return levels, fitted | {"factor": float(factor), "curve": curve}
    return (), fitted | {"factor": None, "curve": curve}


def run_share(values: list[np.ndarray]) -> np.ndarray:
    """(d,) the share of each feature's variance over runs (``values``, (n, d) each) that
    lies between the runs' means: the variance of the means over it plus the mean variance
    within a run; 0 for a feature constant everywhere. NaN windows are left out, and a run
    with none of a feature's adds nothing to it."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a feature NaN in a whole run
        means = np.array([np.nanmean(v, axis=0) for v in values])
        within = np.nanmean(np.array([np.nanvar(v, axis=0) for v in values]), axis=0)
        between = np.nanvar(means, axis=0, ddof=1) if len(values) > 1 else np.zeros_like(within)
    total = np.nan_to_num(between) + np.nan_to_num(within)
    return np.divide(np.nan_to_num(between), total, out=np.zeros_like(total), where=total > 0)


def _excursion_peaks(evidence: np.ndarray) -> np.ndarray:
    """(excursions, d): each feature's CUSUM peak over each excursion of a run's windows
    (from all at zero until all are back at zero)."""
    cusums = FeatureCusums(evidence.shape[1])
    rows, peak = [], np.zeros(evidence.shape[1])
    for e in evidence:
        g = cusums.push(e)
        peak = np.maximum(peak, g)
        if not g.any() and peak.any():
            rows.append(peak)
            peak = np.zeros_like(peak)
    if peak.any():
        rows.append(peak)
    return np.array(rows, dtype=float).reshape(-1, evidence.shape[1])


def novel_windows(stride_s: float, window_s: float) -> int:
    """Novel windows in a row, at least, that raise Unknown (windows of ``window_s`` every
    ``stride_s``): one and those spanning a window length of new data after it, 3 at the
    paper's 6 s every 3 s. The windows that straddle a known fault's onset are novel to a
    model trained on pure windows, and they span one window length; the first window after
    them holds the fault alone, and its class claims it (an alarm of a known class, or its
    posterior at ``clear_at``) before Unknown can be raised. Counted in data, not in windows,
    so a shorter stride, whose overlapping windows all show the same odd moment, is no
    quicker to call it unknown."""
    return 1 + max(1, round(window_s / stride_s))


def _levels(drift: float, ceiling: float, windows: int) -> np.ndarray:
    """Candidate CUSUM levels for ``drift``: above what ``windows`` - 1 windows can add."""
    return UNKNOWN_LEVELS[UNKNOWN_LEVELS > (windows - 1) * (ceiling - drift)]


def _peaks(
    runs: list[np.ndarray], reference: tuple[float, ...], drifts: tuple[float, ...]
) -> np.ndarray:
    """(excursions, len(drifts)): CUSUMs of ``drifts`` fed the same windows of each run, the
    peak of each over each excursion (from all at zero until all are back at zero: how long
    an Unknown alarm of the channel lasts at most)."""
    rows = []
    for scores in runs:
        cusums = [NoveltyCusum(reference, d) for d in drifts]
        peak = [0.0] * len(drifts)  # Python floats: a few per window, where numpy costs more
        for s in scores:
            g = [c.push(float(s)) for c in cusums]
            peak = [max(a, b) for a, b in zip(peak, g, strict=True)]
            if max(g) <= 0.0 and max(peak) > 0.0:
                rows.append(peak)
                peak = [0.0] * len(drifts)
        if max(peak) > 0.0:
            rows.append(peak)
    return np.array(rows, dtype=float).reshape(-1, len(drifts))


def alarms_by_run(
    layer: DecisionLayer,
    scores: np.ndarray,
    run_id: np.ndarray,
    t_end: np.ndarray,
    novelty: np.ndarray | None = None,
    evidence: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, dict[str, list[Alarm]]]:
    """The layer over the windows of many runs (any order), each run from its start: per
    window the class of the active alarm (NORMAL when none) and P(fault), and each run's
    alarms."""
    decision = np.full(len(t_end), NORMAL, dtype=object)
    fault = np.zeros(len(t_end))
    normal = layer.classes.index(NORMAL)
    out: dict[str, list[Alarm]] = {}
    for run in sorted(set(run_id)):
        mine = np.flatnonzero(run_id == run)
        mine = mine[np.argsort(t_end[mine], kind="stable")]
        posteriors, active, out[run] = run_alarms(
            layer, t_end[mine], scores[mine], novelty=_at(novelty, mine),
            evidence=_at(evidence, mine),
        )  # fmt: skip
        decision[mine] = np.where(active == None, NORMAL, active)  # noqa: E711 (elementwise)
        fault[mine] = 1.0 - posteriors[:, normal]
    return decision, fault, out


def fit_from_predictions(
    cv: pd.DataFrame,
    records: dict[str, dict],
    classes: list[str],
    *,
    stride_s: float,
    window_s: float,
    normal_weight: float,
    budget_per_hour: float,
    clear_at: float,
    unknown_share: float,
    driving: list[Driving] | None = None,
    summable: np.ndarray | None = None,
) -> DecisionLayer:
    """``fit_layer`` on one model's held-out fold predictions as an experiment stores them
    (``predictions.parquet``, split ``cv``: every window of the training part, scored by the
    fold model that did not see its run, with its fold's novelty score when it has one), and
    ``driving`` for its thresholds when given."""
    from fdd.learn.models import sample_weights

    labels = cv["label"].to_numpy(dtype=object)
    runs = cv["run_id"].to_numpy(dtype=object)
    return fit_layer(
        cv[[f"score_{c}" for c in classes]].to_numpy(dtype=float),
        labels,
        runs,
        cv["t_end"].to_numpy(dtype=float),
        cv["scenario"].to_numpy(dtype=object),
        [records[r] for r in sorted(set(runs))],
        classes,
        stride_s=stride_s,
        window_s=window_s,
        weights=sample_weights(labels, normal_weight),
        budget_per_hour=budget_per_hour,
        clear_at=clear_at,
        novelty=cv["novelty"].to_numpy(dtype=float) if "novelty" in cv else None,
        driving=driving,
        unknown_share=unknown_share,
        summable=summable,
    )
