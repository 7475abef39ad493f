"""``nwn figures``: the paper's figures regenerated through the normal experiment path.

The catalogue (``circuits/neurowalknet/figures.yaml``) says what each figure runs and claims;
:mod:`.runs` runs or reuses the run directories, one module per figure family draws and checks
(:mod:`.walking`, :mod:`.mirror`, :mod:`.lag`, :mod:`.curve`, :mod:`.motor`; the catalogue names them by family), and
:mod:`.build` writes ``figures.json`` and the gallery (:mod:`.gallery`).
"""

from .build import build_figures

__all__ = ["build_figures"]
