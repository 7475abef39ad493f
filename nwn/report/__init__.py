"""Pages people look at: the page style and its pieces (:mod:`.html`), run and sweep pages
(:mod:`.pages`) and a run's circuit section (:mod:`.circuit`)."""

__all__: list[str] = []
