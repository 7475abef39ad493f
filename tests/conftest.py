"""Hypothesis profiles: the suite is reproducible by default, exploration is opt-in.

``default`` derandomizes the property tests, so ``make test`` (and CI) draw the same examples
on every run and a red CI always means a change broke something. ``explore`` draws fresh
random examples each run, to look for new failures: ``make fuzz`` or
``HYPOTHESIS_PROFILE=explore pytest tests/test_language_fuzz.py``. A failure found there is
printed with its example; turn it into a regular test.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("default", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
