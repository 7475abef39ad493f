"""Speed measurements: the neural engine (:mod:`.engine`), the closed loop (:mod:`.loop`), the
start-up cost of a run (:mod:`.startup`) and sweep throughput (:mod:`.sweep`)."""

__all__: list[str] = []
