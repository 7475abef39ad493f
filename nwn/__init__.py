"""nwn — neural walking networks as data: the Python API of the ``nwn`` command line.

The same operations as the command line, for notebooks and scripts::

    import nwn
    walk = nwn.run(velocity=30, duration=20)                    # nwn run --velocity 30 --duration 20
    walk.summary["gait"]["gait_class"], walk.trace["swing"]     # summary.json, trace as xarray
    walk.to_dataframe()                                         # one row per leg, its gait metrics
    ens = nwn.sweep(velocity=[30, 15], seeds=range(4), posture="random", duration=30, out="runs/ens")
    ens.to_dataframe()                                          # one row per point: axes and metrics
    nwn.compare("runs/a", "runs/b").to_dataframe()              # differences with bootstrap intervals
    nwn.explore(out="circuit.html", run=walk)                   # the circuit as a page, with the run's traces

Bad input raises :class:`UsageError` (arguments) or :class:`CircuitError` (circuit files, with
``file:line:col``); the command line prints either in one line and exits 2. See docs/api.md.
This is the only package that imports the others: ``nwn_dsl`` (the circuit language),
``simulate`` (engine, bodies, closed loop) and ``analysis`` (metrics and plots of run
directories); docs/architecture.md.
"""

# The functions are bound after their use-case subpackages are imported, so that ``nwn.run``
# is the function even though ``nwn/run/`` is a package (a later ``import nwn.run.x`` does not
# rebind the package attribute). Their modules import nothing heavy until called.
from nwn._version import __version__
from nwn.circuits import copy_circuits, diff
from nwn.compare.api import compare
from nwn.errors import MissingDependency, NwnWarning, UsageError
from nwn.explore.api import explore
from nwn.figures.api import figures
from nwn.hypothesis.api import hypothesis
from nwn.report.api import report
from nwn.run.api import load_run, run
from nwn.search.api import search
from nwn.sensitivity.api import sensitivity
from nwn.sweep.api import load_sweep, sweep
from nwn_dsl.errors import CircuitError

__all__ = [
    "CircuitDiff",
    "CircuitError",
    "Claim",
    "Comparison",
    "ExplorerPage",
    "FigureSet",
    "HypothesisReport",
    "Manifest",
    "MissingDependency",
    "NwnWarning",
    "Run",
    "RunSpec",
    "SearchResult",
    "SensitivityAnalysis",
    "Sweep",
    "UsageError",
    "__version__",
    "compare",
    "copy_circuits",
    "diff",
    "explore",
    "figures",
    "hypothesis",
    "load_run",
    "load_sweep",
    "report",
    "run",
    "search",
    "sensitivity",
    "sweep",
]

#: Record types, imported on first use (they bring numpy and pydantic).
_LAZY = {"CircuitDiff": "nwn_dsl.diff", "Claim": "nwn.figures.record", "Comparison": "nwn.compare.record",
         "ExplorerPage": "nwn.explore",
         "FigureSet": "nwn.figures.record", "HypothesisReport": "nwn.hypothesis.record",
         "Manifest": "analysis.manifest", "Run": "nwn.run.record", "RunSpec": "nwn.run.settings",
         "SearchResult": "nwn.search.record", "SensitivityAnalysis": "nwn.sensitivity.record",
         "Sweep": "nwn.sweep.record"}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module

        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'nwn' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
