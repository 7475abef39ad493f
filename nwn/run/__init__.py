"""Running one experiment: its settings and their precedence, the experiment registry, the
orchestration (compile → body → closed loop → run directory → analysis) and the manifest.

:mod:`.settings` resolves what a run is asked to do and records where each setting came from;
:mod:`.orchestrate` runs it end to end; :mod:`.manifest` writes what a run needs to be
reproduced and read.
"""

__all__: list[str] = []
