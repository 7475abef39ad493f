"""Two runs, or two ensembles of runs, side by side, with bootstrap intervals (:mod:`.core`)."""

__all__: list[str] = []
