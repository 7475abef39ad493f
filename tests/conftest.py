"""Hypothesis profiles: the suite is reproducible by default, exploration is opt-in.

``default`` derandomizes the property tests, so ``make test`` (and CI) draw the same examples
on every run and a red CI always means a change broke something. ``explore`` draws fresh
random examples each run, to look for new failures: ``make fuzz`` or
``HYPOTHESIS_PROFILE=explore pytest tests/test_language_fuzz.py``. A failure found there is
printed with its example; turn it into a regular test.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("default", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def mount(tmp_path):
    """``mount(options)`` mounts a small tmpfs and returns its folder; unmounted afterwards.

    Read-only and full file systems are real tmpfs mounts (root only, as in CI); without the
    right to mount, the test skips and says why.
    """
    mounted: list[Path] = []

    def make(options: str) -> Path:
        folder = tmp_path / f"fs{len(mounted)}"
        folder.mkdir()
        proc = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)], capture_output=True,
                              text=True)
        if proc.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.strip() or 'not root'}); CI runs it as root")
        mounted.append(folder)
        return folder

    yield make
    for folder in mounted:
        subprocess.run(["umount", str(folder)], capture_output=True)
