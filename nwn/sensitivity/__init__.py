"""``nwn sensitivity``: which parameters govern each metric of a study (SALib Morris or Sobol; :mod:`.core`).

:mod:`.page` writes ``index.html``, :mod:`.record` is the result record and :mod:`.api` the
function ``nwn.sensitivity``.
"""

__all__: list[str] = []
