"""nwn — the application: the ``nwn`` command line, experiments, run directories, sweeps, benchmarks.

This is the only package that imports the others: ``nwn_dsl`` (the circuit language),
``simulate`` (engine, bodies, closed loop) and ``analysis`` (metrics and plots of run
directories). See docs/architecture.md.
"""

__all__: list[str] = []
