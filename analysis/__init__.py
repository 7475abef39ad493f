"""nwn analysis: metrics and plots computed from run directories only."""

from importlib import import_module

#: Public name → submodule that defines it. Submodules are imported on first use, so importing
#: the package (for one function, or the CLI's start-up) does not load everything.
_LAZY = {
    "BodyMetrics": "body",
    "FallCriteria": "robustness",
    "body_metrics": "body",
    "detect_fall": "robustness",
    "foot_positions": "kinematics",
    "RobustnessCriteria": "robustness",
    "criteria_from_manifest": "robustness",
    "robustness_metrics": "robustness",
    "BurstStats": "deafferented",
    "DeafferentedReport": "deafferented",
    "LegBursts": "deafferented",
    "burst_stats": "deafferented",
    "deafferented_metrics": "deafferented",
    "PhaseStat": "events",
    "circular_distance": "events",
    "circular_mean": "events",
    "relative_phase": "events",
    "GaitClass": "gait",
    "GaitTolerances": "gait",
    "LegSteps": "gait",
    "classify_gait": "gait",
    "gait_metrics": "gait",
    "ground_class": "gait",
    "lag_3l1": "gait",
    "leg_steps": "gait",
    "pair_phases": "gait",
    "swing_count_fractions": "gait",
    "swing_onsets": "gait",
    "footfall": "plots",
    "motor_bursts": "plots",
    "Run": "run_dir",
    "RunDirectoryError": "run_dir",
    "load_run": "run_dir",
    "analyze": "summary",
    "analyze_run": "summary",
    "summarize": "summary",
    "write_summary": "summary",
    "AnalysisWindowError": "window",
    "Window": "window",
    "analysis_window": "window",
    "default_t_start": "window",
}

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
    "RobustnessCriteria",
    "Run",
    "RunDirectoryError",
    "Window",
    "analysis_window",
    "analyze",
    "analyze_run",
    "body_metrics",
    "burst_stats",
    "circular_distance",
    "circular_mean",
    "classify_gait",
    "criteria_from_manifest",
    "ground_class",
    "deafferented_metrics",
    "default_t_start",
    "detect_fall",
    "foot_positions",
    "footfall",
    "gait_metrics",
    "lag_3l1",
    "leg_steps",
    "load_run",
    "motor_bursts",
    "pair_phases",
    "relative_phase",
    "robustness_metrics",
    "summarize",
    "swing_count_fractions",
    "swing_onsets",
    "write_summary",
]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
