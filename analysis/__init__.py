"""nwn analysis: metrics and plots computed from run directories only."""

from .body import BodyMetrics, FallCriteria, body_metrics, detect_fall
from .deafferented import (
    BurstStats,
    DeafferentedReport,
    LegBursts,
    burst_stats,
    deafferented_metrics,
)
from .events import PhaseStat, circular_distance, circular_mean, relative_phase
from .gait import (
    GaitClass,
    GaitTolerances,
    LegSteps,
    classify_gait,
    gait_metrics,
    ground_class,
    lag_3l1,
    leg_steps,
    pair_phases,
    swing_count_fractions,
    swing_onsets,
)
from .plots import footfall, motor_bursts
from .run_dir import Run, RunDirectoryError, load_run
from .summary import analyze, summarize, write_summary
from .window import AnalysisWindowError, Window, analysis_window, default_t_start

__all__ = [
    "AnalysisWindowError",
    "BodyMetrics",
    "BurstStats",
    "DeafferentedReport",
    "FallCriteria",
    "GaitClass",
    "GaitTolerances",
    "LegBursts",
    "LegSteps",
    "PhaseStat",
    "Run",
    "RunDirectoryError",
    "Window",
    "analysis_window",
    "analyze",
    "body_metrics",
    "burst_stats",
    "circular_distance",
    "circular_mean",
    "classify_gait",
    "ground_class",
    "deafferented_metrics",
    "default_t_start",
    "detect_fall",
    "footfall",
    "gait_metrics",
    "lag_3l1",
    "leg_steps",
    "load_run",
    "motor_bursts",
    "pair_phases",
    "relative_phase",
    "summarize",
    "swing_count_fractions",
    "swing_onsets",
    "write_summary",
]
