"""What ``nwn sensitivity`` and ``nwn search`` share: the study file (:mod:`.document`), the
evaluation of parameter samples on the sweep executor (:mod:`.evaluate`) and the search
objective (:mod:`.objective`)."""

__all__: list[str] = []
