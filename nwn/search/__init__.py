"""``nwn search``: a setting of a study's parameters that minimises its objective (Optuna; :mod:`.core`).

:mod:`.owner` tells whose running trials are stale, :mod:`.page` writes ``index.html``,
:mod:`.record` is the result record and :mod:`.api` the function ``nwn.search``.
"""

__all__: list[str] = []
