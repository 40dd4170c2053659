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

A second, independent channel says "fault, type unknown": per class and feature, a CUSUM (Page
1954) of the windows' tail evidence (``fdd.learn.novelty.Novelty.evidence``: -log of the
p-value of the window's distance from the class in that feature, 0 inside the held-out tail)
less a drift of -log TAIL, so a window just at the tail's threshold adds nothing and a feature
that stays beyond it accumulates. Feature by feature, not the window's largest excess over all
of them: a fault shows as a steady excess in one or a few features, which a maximum over many
features, each of them now and then in its tail on Normal driving, dilutes. Each feature's
CUSUM has its own level: at least a floor, and above the highest it reached on the Normal
driving the thresholds are fitted on (a feature that wanders in some rooms raises nothing
there, and is less sensitive everywhere). The statistic is the smallest over classes of the
largest over features of CUSUM / level: at 1, every class has a feature whose evidence against
it reached its level. An alarm of class ``Unknown`` is raised then, while no known fault is
raised or likelier than not (a known fault's onset windows straddle two states and are novel,
but that fault is on its way to its own alarm), and cleared when the statistic returns to zero
(the windows look like some class again in every feature) or a known fault is raised.

Everything is causal, so pushing windows one at a time (``AlarmFilter.push``, the robot) and
a recording at once (``run_alarms``) give the same alarms: the second is the first in a loop.
The parameters are fitted on training runs only (``fit_layer``): the temperature and the
transitions from them, ``raise_at`` as the most sensitive threshold whose alarms on Normal
driving stay within the budget, and the Unknown CUSUMs' floor within what that leaves, its
false alarms counted by cross-fitting over the Normal runs (``_unknown_channel``). Normal
driving is hours of it the final model never saw (``fdd train --alarm-data``) or else the
training part's Normal runs as the folds' held-out predictions and novelty models have them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from itertools import pairwise

import numpy as np
import pandas as pd

from fdd.faults.base import NORMAL, UNKNOWN
from fdd.learn.calibration import FLOOR, fit_temperature
from fdd.learn.novelty import TAIL

Size = tuple[str, float, str]  # a window's size estimate: its class, the value, its unit
RAISE_LOGITS = np.arange(0.0, 30.01, 0.25)  # candidate raise thresholds, as log-odds of a fault
UNKNOWN_FLOORS = np.arange(1.0, 400.01, 1.0)  # candidate floors of the Unknown CUSUMs' levels
UNKNOWN_DRIFT = float(-np.log(TAIL))  # nats a window takes off them: its tail threshold's
UNKNOWN_FOLDS = 4  # the Normal runs' cross-fitting folds, for the floor's false alarms
# New data (s) that novel windows in a row must span to raise Unknown: what two windows span at
# the paper's 3 s stride, so that a shorter stride, whose overlapping windows all show the same
# odd moment, is no quicker to call it unknown (novel_windows).
UNKNOWN_SECONDS = 3.0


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
    ends (s), class probabilities (n, k) and novelty evidence (n, classes, features;
    ``Novelty.evidence``; None: no Unknown channel)."""

    t_end: np.ndarray
    scores: np.ndarray
    evidence: np.ndarray | None = None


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
    unknown_levels: tuple[float, ...] = ()  # per novelty feature, its CUSUMs' level (): none
    unknown_drift: float = UNKNOWN_DRIFT  # nats a window takes off them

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
            # An older fdd's Unknown channel (CUSUMs of one score per window) is not this one:
            # its experiments raise no Unknown until trained again.
            unknown_levels=tuple(d.get("unknown_levels", ())),
            unknown_drift=float(d.get("unknown_drift", UNKNOWN_DRIFT)),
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
    """The "Unknown" channel's statistic: per class and feature g = max(0, g + evidence -
    drift); returned, the smallest over classes of the largest over features of g / level."""

    def __init__(self, levels: tuple[float, ...], drift: float):
        self.levels = np.asarray(levels, dtype=float)
        self.drift = drift
        self.g: np.ndarray | float = 0.0

    def push(self, evidence: np.ndarray) -> float:
        self.g = np.maximum(0.0, self.g + evidence - self.drift)
        return float((self.g / self.levels).max(axis=1).min())


class AlarmFilter:
    """The layer on one run, window by window: what the robot runs."""

    def __init__(self, layer: DecisionLayer):
        self.layer = layer
        self.forward = ForwardFilter(layer)
        self.hysteresis = Hysteresis(layer.classes, layer.raise_at, layer.clear_at)
        levels = layer.unknown_levels
        self.cusum = NoveltyCusum(levels, layer.unknown_drift) if levels else None
        normal = layer.classes.index(NORMAL)
        self._faults = np.array([i for i in range(len(layer.classes)) if i != normal])
        self._unknown: list[Alarm] = []
        self._open: tuple[float, float] | None = None  # an Unknown alarm's raise and peak

    def push(
        self,
        t: float,
        scores: np.ndarray,
        size: Size | None = None,
        evidence: np.ndarray | None = None,
    ) -> tuple[np.ndarray, str | None]:
        """The posterior after the window ending at ``t`` and the class of the alarm active
        then (None: no alarm). ``size`` is the window's size estimate (class, value, unit),
        ``evidence`` its novelty evidence (classes, features; ``Novelty.evidence``; None: no
        Unknown channel)."""
        posterior = self.forward.push(t, scores)
        self.hysteresis.push(t, posterior, size)
        known = self.hysteresis.active
        if self.cusum is not None and evidence is not None:
            g = self.cusum.push(evidence)
            if self._open is not None and (g <= 0.0 or known is not None):
                self._unknown.append(Alarm(UNKNOWN, self._open[0], t, self._open[1]))
                self._open = None
            explained = self._faults.size and posterior[self._faults].max() >= self.layer.clear_at
            if self._open is None and known is None and not explained and g >= 1.0:
                self._open = (t, 0.0)
            if self._open is not None:
                # The window's p-value against its nearest class, in its most novel feature.
                nearest = float(np.exp(-np.asarray(evidence).max(axis=1).min()))
                self._open = (self._open[0], max(self._open[1], 1.0 - nearest))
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
    weights: np.ndarray,
    budget_per_hour: float,
    clear_at: float,
    driving: list[Driving] | None = None,
    source: str = "alarm data",
    ceiling: float = 0.0,
) -> DecisionLayer:
    """The layer for a model, from its held-out predictions on training runs (``scores``
    (n, k) of windows of held-out folds, with their ``labels``, ``run_id``, ``t_end``,
    ``scenario``; ``records`` the runs' records; ``weights`` the training's sample weights).

    The raise threshold is the lowest candidate (at or above ``clear_at``) whose alarms on
    Normal driving stay within ``budget_per_hour`` per hour of it; the Unknown channel's
    levels then within what the budget leaves (``_unknown_channel``), when the driving carries
    novelty evidence (``ceiling``: the most one window gives, ``Novelty.ceiling``). Normal
    driving is ``driving`` when given (``source`` says what it is: runs the model never saw,
    scored by it, hours enough to resolve the budget, or the training part's Normal runs as
    the folds that did not see them score them), else the Normal runs among the held-out
    predictions, without evidence. With no Normal driving, or
    when no candidate stays within it, the highest candidate (and ``fitted`` says so)."""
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
    if driving is None:
        source, held_out = "held-out folds", scenario == "normal"
        driving = driving_runs(scores[held_out], run_id[held_out], t_end[held_out])
    paths = [(d.t_end, run_alarms(base, d.t_end, d.scores)[0]) for d in driving]
    hours = sum(len(d.t_end) for d in driving) * stride_s / 3600.0
    allowed = np.floor(budget_per_hour * hours + 1e-9)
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
        if hours and raised <= allowed:
            break
    layer = DecisionLayer(**(asdict(base) | {"raise_at": curve[-1]["raise_at"],
                                             "clear_at": clear_at}))  # fmt: skip
    fitted = {
        "normal_source": source,
        "normal_runs": len(driving),
        "normal_hours": hours,
        "budget_per_hour": budget_per_hour,
        "known_alarms": curve[-1]["alarms"],
        "windows": len(y),
        "transitions": counts,
        "curve": curve,
    }
    if driving and all(d.evidence is not None for d in driving):
        levels, fitted["unknown"] = _unknown_channel(
            [d.evidence for d in driving],
            classes.index(NORMAL),
            allowed - curve[-1]["alarms"],
            min_windows=novel_windows(stride_s),
            ceiling=ceiling,
        )
        layer = DecisionLayer(**(asdict(layer) | {"unknown_levels": levels}))
    total = sum(len(run_alarms(layer, d.t_end, d.scores, evidence=d.evidence)[2])
                for d in driving)  # fmt: skip
    fitted |= {"alarms_at_raise": total, "budget_met": bool(hours and total <= allowed)}
    return DecisionLayer(**(asdict(layer) | {"fitted": fitted}))


def driving_runs(
    scores: np.ndarray,
    run_id: np.ndarray,
    t_end: np.ndarray,
    evidence: np.ndarray | None = None,
) -> list[Driving]:
    """Windows of Normal driving (any order) as one ``Driving`` per run, in run order."""
    out = []
    for run in sorted(set(run_id)):
        mine = np.flatnonzero(run_id == run)
        mine = mine[np.argsort(t_end[mine], kind="stable")]
        out.append(Driving(t_end[mine], scores[mine], None if evidence is None else evidence[mine]))
    return out


def _unknown_channel(
    runs: list[np.ndarray], normal: int, allowed: float, *, min_windows: int, ceiling: float
) -> tuple[tuple[float, ...], dict]:
    """Per feature, the Unknown CUSUMs' level, from Normal driving's evidence (``runs``: per
    run (n, classes, features); ``normal`` the Normal class's index).

    A feature's level is the larger of a floor and the highest its Normal CUSUM reached on the
    runs. The floor is the lowest candidate above what ``min_windows`` - 1 windows of the most
    evidence (``ceiling`` each) can add (``novel_windows``) at which the channel raises at most
    ``allowed`` times on the runs, counted by cross-fitting: each fold of runs scored with
    levels from the others (a run's own highest would hide what is new in it, and a new room
    brings features no other run moved), the alarms of an excursion (from zero back to zero)
    counted once. Raises only fall as the floor rises, so a bisection finds it; when none keeps the
    budget, the highest (``fitted`` says so)."""
    drift = UNKNOWN_DRIFT
    paths = [_cusum_path(e, drift) for e in runs]
    peaks = np.array([p[:, normal, :].max(axis=0) if len(p) else np.zeros(p.shape[2])
                      for p in paths])  # fmt: skip
    floors = UNKNOWN_FLOORS[UNKNOWN_FLOORS > (min_windows - 1) * max(ceiling - drift, 0.0)]
    folds = np.arange(len(runs)) % min(UNKNOWN_FOLDS, max(len(runs), 1))

    def raises(floor: float) -> int:
        n = 0
        for k in np.unique(folds):
            others = peaks[folds != k]
            levels = np.maximum(floor, others.max(axis=0)) if len(others) else np.full(
                peaks.shape[1], floor)  # fmt: skip
            n += sum(_excursions(paths[i], levels) for i in np.flatnonzero(folds == k))
        return n

    lo, hi = 0, len(floors) - 1
    met = raises(float(floors[hi])) <= max(allowed, 0)
    while met and lo < hi:  # the lowest floor within the budget
        mid = (lo + hi) // 2
        if raises(float(floors[mid])) <= max(allowed, 0):
            hi = mid
        else:
            lo = mid + 1
    floor = float(floors[hi])
    levels = np.maximum(floor, peaks.max(axis=0))
    fitted = {
        "floor": floor,
        "budget_met": bool(met),
        "cross_fitted_alarms": raises(floor),
        "allowed": float(allowed),
        "min_windows": min_windows,
        "drift": drift,
        "above_floor": int((levels > floor).sum()),  # features whose level their peak set
        "features": len(levels),
    }
    return tuple(levels.tolist()), fitted


def _cusum_path(evidence: np.ndarray, drift: float) -> np.ndarray:
    """(n, classes, features) the CUSUMs after each window of one run."""
    out = np.empty_like(evidence, dtype=float)
    g = np.zeros(evidence.shape[1:])
    for i, e in enumerate(evidence):
        g = np.maximum(0.0, g + e - drift)
        out[i] = g
    return out


def _excursions(path: np.ndarray, levels: np.ndarray) -> int:
    """How many of a run's excursions (from zero until the statistic is back at zero) reach
    the statistic 1 at ``levels``: one Unknown alarm each at most."""
    stat = (path / levels).max(axis=2).min(axis=1)
    if not len(stat):
        return 0
    on = stat > 0.0
    starts = np.flatnonzero(on & ~np.concatenate([[False], on[:-1]]))
    if not len(starts):
        return 0
    peaks = np.maximum.reduceat(np.where(on, stat, 0.0), starts)
    return int((peaks >= 1.0).sum())


def novel_windows(stride_s: float) -> int:
    """Novel windows in a row, at least, that raise Unknown at a stride of ``stride_s``: one
    and those spanning ``UNKNOWN_SECONDS`` of new data after it (2 at 3 s, 4 at 1 s)."""
    return 1 + max(1, round(UNKNOWN_SECONDS / stride_s))


def alarms_by_run(
    layer: DecisionLayer,
    scores: np.ndarray,
    run_id: np.ndarray,
    t_end: np.ndarray,
    evidence: Callable[[np.ndarray], np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, dict[str, list[Alarm]]]:
    """The layer over the windows of many runs (any order), each run from its start: per
    window the class of the active alarm (NORMAL when none) and P(fault), and each run's
    alarms. ``evidence`` gives the novelty evidence of the windows at given positions (one
    run at a time: all windows' would be windows x classes x features floats at once)."""
    decision = np.full(len(t_end), NORMAL, dtype=object)
    fault = np.zeros(len(t_end))
    normal = layer.classes.index(NORMAL)
    out: dict[str, list[Alarm]] = {}
    for run in sorted(set(run_id)):
        mine = np.flatnonzero(run_id == run)
        mine = mine[np.argsort(t_end[mine], kind="stable")]
        posteriors, active, out[run] = run_alarms(
            layer, t_end[mine], scores[mine],
            evidence=None if evidence is None else evidence(mine),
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
    normal_weight: float,
    budget_per_hour: float,
    clear_at: float,
    driving: list[Driving] | None = None,
    source: str = "alarm data",
    ceiling: float = 0.0,
) -> DecisionLayer:
    """``fit_layer`` on one model's held-out fold predictions as an experiment stores them
    (``predictions.parquet``, split ``cv``: every window of the training part, scored by the
    fold model that did not see its run), and ``driving`` (what ``source`` says) for its
    thresholds when given."""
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
        weights=sample_weights(labels, normal_weight),
        budget_per_hour=budget_per_hour,
        clear_at=clear_at,
        driving=driving,
        source=source,
        ceiling=ceiling,
    )
