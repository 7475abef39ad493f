"""``nwn hypothesis``: what a hypothesis changes across every figure's claims (:mod:`.core`).

:mod:`.effects` compares the two sides claim by claim and number by number with bootstrap
intervals, :mod:`.page` writes ``index.html``, :mod:`.record` is the result record and
:mod:`.api` the function ``nwn.hypothesis``.
"""

__all__: list[str] = []
