"""Motor-neuron burst analysis of deafferented (frozen-body) preparations.

Without sensory feedback the leg CPGs' output is read directly from the motor
neurons ``mn`` [T, n_legs, n_channels] (mV).  A channel is *active* while its
value exceeds a threshold; active stretches are bursts.  This yields, per leg,
burst period and duty, the levator:depressor duration ratio and the phase of
each leg's bursts relative to a reference leg — the quantities of a
footfall-style motor-burst diagram (cf. Schilling & Cruse 2020, Fig. 8).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import numpy as np

from .events import (
    PhaseStat,
    circular_distance,
    clean_activity,
    complete_intervals,
    nan_stats,
    relative_phase,
    rising_edges,
)
from .topology import Topology

__all__ = [
    "BurstStats", "DEFAULT_CHANNELS", "DEFAULT_IN_PHASE_TOLERANCE", "DEFAULT_THRESHOLD", "DeafferentedReport",
    "LegBursts", "activity", "burst_stats", "deafferented_metrics",
]

#: Default activity threshold (mV): a motor neuron is active when its value is > 0.
DEFAULT_THRESHOLD = 0.0
#: Default circular tolerance (fraction of a cycle) of :meth:`DeafferentedReport.all_in_phase`.
DEFAULT_IN_PHASE_TOLERANCE = 0.1
#: Channels analysed by default.
DEFAULT_CHANNELS: tuple[str, ...] = ("depressor", "retractor", "levator")


@dataclass(frozen=True)
class BurstStats:
    """Bursts of one channel of one leg (times in s, NaN where not measurable).

    Attributes
    ----------
    n_bursts : int
        Burst onsets in the window.
    period_mean, period_std : float
        Onset-to-onset interval.
    duration_mean : float
        Mean duration of the complete bursts.
    duty : float
        Active fraction, averaged over complete cycles (see :func:`burst_stats`).
    """

    n_bursts: int
    period_mean: float
    period_std: float
    duration_mean: float
    duty: float

    @property
    def has_bursts(self) -> bool:
        return self.n_bursts > 0


@dataclass(frozen=True)
class LegBursts:
    """One leg's burst statistics per channel and its phase relative to the reference leg.

    Attributes
    ----------
    leg : str
    channels : dict of str to BurstStats
        Per motor-neuron channel.
    levator_depressor_ratio : float
        Levator duty / depressor duty: the burst-duration ratio when both channels burst once
        per cycle, still defined when bursts are cut at the window's edges.
    phase : PhaseStat
        Onsets of the phase channel relative to the reference leg's.
    """

    leg: str
    channels: dict[str, BurstStats]
    levator_depressor_ratio: float
    phase: PhaseStat

    @property
    def has_bursts(self) -> bool:
        """Whether the phase channel burst at all (phase is NaN otherwise)."""
        return bool(self.channels) and next(iter(self.channels.values())).has_bursts


@dataclass(frozen=True)
class DeafferentedReport:
    """Burst analysis of all legs over one window (the ``deafferented`` section of summary.json).

    Attributes
    ----------
    legs : dict of str to LegBursts
    reference : str
        The leg every phase is relative to.
    phase_channel : str
        The channel whose onsets define the phases.
    threshold : float
        Activity threshold (mV).
    contralateral_phase, ipsilateral_phase : dict of str to PhaseStat
        Keyed ``"leg/reference"`` (the right leg relative to the left one; a leg relative to its
        anterior neighbour).
    """

    legs: dict[str, LegBursts]
    reference: str
    phase_channel: str
    threshold: float
    contralateral_phase: dict[str, PhaseStat] = field(default_factory=dict)
    ipsilateral_phase: dict[str, PhaseStat] = field(default_factory=dict)

    def legs_without_bursts(self) -> list[str]:
        return [name for name, leg in self.legs.items() if not leg.has_bursts]

    def all_in_phase(self, tolerance: float = DEFAULT_IN_PHASE_TOLERANCE) -> bool:
        """True when every leg bursts and its phase is within ``tolerance`` cycles of 0."""
        phases = np.array([leg.phase.mean for leg in self.legs.values()])
        if phases.size == 0 or self.legs_without_bursts() or not np.all(np.isfinite(phases)):
            return False
        return bool(np.all(circular_distance(phases, 0.0) <= tolerance))

    def to_dict(self, tolerance: float = DEFAULT_IN_PHASE_TOLERANCE) -> dict[str, object]:
        legs: dict[str, object] = {}
        for name, leg in self.legs.items():
            legs[name] = {
                "has_bursts": leg.has_bursts,
                **{ch: asdict(stats) for ch, stats in leg.channels.items()},
                "levator_depressor_ratio": leg.levator_depressor_ratio,
                "phase": leg.phase.mean,
                "phase_concentration": leg.phase.concentration,
            }
        return {
            "threshold_mV": self.threshold,
            "reference_leg": self.reference,
            "phase_channel": self.phase_channel,
            "legs": legs,
            "contralateral_phase": {k: v.mean for k, v in self.contralateral_phase.items()},
            "ipsilateral_phase": {k: v.mean for k, v in self.ipsilateral_phase.items()},
            "legs_without_bursts": self.legs_without_bursts(),
            "in_phase_tolerance": tolerance,
            "all_in_phase": self.all_in_phase(tolerance),
        }


def burst_stats(active: np.ndarray, t: np.ndarray) -> BurstStats:
    """Onset-to-onset period, mean complete-burst duration and duty of one activity signal.

    Duty is the active fraction averaged over complete cycles (onset to next onset), so a window
    covering a fractional number of cycles does not bias it; with fewer than two onsets (tonic
    or silent output) it is the active fraction of the whole window.

    Parameters
    ----------
    active : numpy.ndarray of bool, shape (T,)
    t : numpy.ndarray, shape (T,)
        Sample times (s).

    Returns
    -------
    BurstStats

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 20, 0.5)
    >>> stats = burst_stats(np.mod(t, 5) < 2, t)
    >>> stats.n_bursts, stats.period_mean, stats.duration_mean, stats.duty
    (3, 5.0, 2.0, 0.4)
    """
    a = np.asarray(active, dtype=bool)
    onsets = rising_edges(a)
    period_mean, period_std = nan_stats(np.diff(t[onsets]))
    starts, ends = complete_intervals(a)
    if onsets.size >= 2:
        active_cum = np.concatenate(([0], np.cumsum(a)))
        duty = float(np.mean((active_cum[onsets[1:]] - active_cum[onsets[:-1]]) / np.diff(onsets)))
    else:
        duty = float(a.mean()) if a.size else float("nan")
    return BurstStats(
        n_bursts=int(onsets.size),
        period_mean=period_mean,
        period_std=period_std,
        duration_mean=nan_stats(t[ends] - t[starts])[0],
        duty=duty,
    )


def activity(
    mn: np.ndarray,
    threshold: float = DEFAULT_THRESHOLD,
    min_gap: int = 0,
    min_duration: int = 0,
) -> np.ndarray:
    """Boolean activity of every motor neuron: value > threshold, optionally de-chattered.

    The value is compared as float32, as the authors recorded it: a switched-off motor neuron
    decays geometrically and reaches 0 in float32 after a fraction of a second, but never in
    float64, where "> 0" would call every neuron tonically active.

    Parameters
    ----------
    mn : numpy.ndarray, shape (T, n_legs, n_channels)
        Motor-neuron outputs (mV).
    threshold : float, optional
        mV.
    min_gap, min_duration : int, optional
        :func:`analysis.events.clean_activity` per channel (samples).

    Returns
    -------
    numpy.ndarray of bool, shape (T, n_legs, n_channels)

    Examples
    --------
    >>> import numpy as np
    >>> mn = np.array([1e-46, 0.0, 3.0]).reshape(3, 1, 1)  # 1e-46 is 0 in float32
    >>> activity(mn).ravel()
    array([False, False,  True])
    """
    act = np.asarray(mn, dtype=np.float32) > threshold
    if min_gap or min_duration:
        for li in range(act.shape[1]):
            for ci in range(act.shape[2]):
                act[:, li, ci] = clean_activity(act[:, li, ci], min_gap, min_duration)
    return act


def deafferented_metrics(
    mn: np.ndarray,
    t: np.ndarray,
    topology: Topology,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    reference: str | None = None,
    phase_channel: str = "depressor",
    channels: Sequence[str] = DEFAULT_CHANNELS,
    min_gap: int = 0,
    min_duration: int = 0,
) -> DeafferentedReport:
    """Burst statistics and inter-leg phases of a windowed motor-neuron trace.

    Parameters
    ----------
    mn : numpy.ndarray, shape (T, n_legs, n_channels)
        Motor-neuron outputs (mV) in the analysis window.
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    topology : Topology
        Legs, relations and channel names of the run.
    threshold : float, optional
        Activity threshold (mV).
    reference : str, optional
        The leg phases are relative to (default: the first leg).
    phase_channel : str, optional
        Analysed first; its onsets define ``has_bursts`` and the phases.
    channels : sequence of str, optional
        The channels whose statistics are reported.
    min_gap, min_duration : int, optional
        Suppress threshold chatter (samples).

    Returns
    -------
    DeafferentedReport

    Notes
    -----
    Assumed, not checked: the window holds the preparation's steady rhythm; a pair that drifts
    has a low phase concentration, and its mean phase means nothing.

    Examples
    --------
    >>> from analysis.run_dir import load_run
    >>> run = load_run("tests/data/walk_small")
    >>> report = deafferented_metrics(run.get("mn"), run.t, run.topology)
    >>> report.reference, report.phase_channel, sorted(report.legs) == sorted(run.legs)
    ('FL', 'depressor', True)
    """
    names = list(topology.legs)
    chan = list(topology.mn_channels)
    reference = names[0] if reference is None else reference
    wanted = [phase_channel] + [c for c in channels if c != phase_channel and c in chan]
    act = activity(mn, threshold, min_gap, min_duration)
    pidx = chan.index(phase_channel)
    onsets = [t[rising_edges(act[:, li, pidx])] for li in range(len(names))]
    ref_onsets = onsets[names.index(reference)] if reference in names else np.empty(0)
    out: dict[str, LegBursts] = {}
    for li, leg in enumerate(names):
        stats = {c: burst_stats(act[:, li, chan.index(c)], t) for c in wanted}
        ratio = float("nan")
        if "levator" in stats and "depressor" in stats and stats["depressor"].duty > 0:
            ratio = stats["levator"].duty / stats["depressor"].duty
        out[leg] = LegBursts(
            leg=leg,
            channels=stats,
            levator_depressor_ratio=ratio,
            phase=relative_phase(ref_onsets, onsets[li]),
        )
    def phases(pairs) -> dict[str, PhaseStat]:
        return {f"{leg}/{ref}": relative_phase(onsets[names.index(ref)], onsets[names.index(leg)])
                for ref, leg in pairs if leg in names and ref in names}

    contra = phases(topology.contralateral_pairs())
    ipsi = phases(topology.ipsilateral_pairs())
    return DeafferentedReport(
        legs=out,
        reference=reference,
        phase_channel=phase_channel,
        threshold=threshold,
        contralateral_phase=contra,
        ipsilateral_phase=ipsi,
    )
