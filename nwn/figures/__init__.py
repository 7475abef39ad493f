"""``nwn figures``: the paper's figures regenerated through the normal experiment path.

The catalogue (``circuits/neurowalknet/figures.yaml``) says what each figure runs and claims;
:mod:`.runs` runs or reuses the run directories, one module per figure family draws and checks
(:mod:`.walking`, :mod:`.mirror`, :mod:`.lag`, :mod:`.curve`, :mod:`.motor`; the catalogue names them by family),
:mod:`.build` writes ``figures.json`` and the gallery (:mod:`.gallery`), and :mod:`.attractors` runs the
attractor map of the tetrapod versions (``attractor_map.yaml`` beside the circuit).
"""

from simulate._lazy import lazy_attributes

_LAZY = {"build_figures": "build"}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
