"""Where runs go: a read-only, full or missing output folder is one line and no half-written run.

Read-only and full file systems are real tmpfs mounts (root only, as in CI); without the right
to mount, those tests skip and say why.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from nwn_testing import error_line

REPO = Path(__file__).resolve().parents[1]
RUN = ["run", "--experiment", "knebel_all", "--duration", "1", "--quiet"]


def nwn(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_read_only_file_system_is_refused_before_the_run(mount) -> None:
    folder = mount("ro,size=64k")
    error_line(nwn(*RUN, "--out", str(folder / "runs" / "k")), "does not accept files", "Read-only")
    assert not any(folder.iterdir())


def test_a_full_disk_leaves_nothing_that_looks_complete(mount) -> None:
    folder = mount("size=16k")
    proc = nwn(*RUN, "--out", str(folder / "k"))
    error_line(proc, "No space left")
    assert not any(folder.iterdir()), list(folder.iterdir())


def test_a_sweep_into_a_read_only_folder_is_refused(mount) -> None:
    folder = mount("ro,size=64k")
    proc = nwn("sweep", "--experiment", "knebel_all", "--param", "R5chD=0.1,0.2", "--duration", "1", "--quiet",
               "--out", str(folder / "sweep"))
    error_line(proc, "does not accept files")


def test_a_missing_parent_folder_is_created(tmp_path) -> None:
    proc = nwn(*RUN, "--out", str(tmp_path / "new" / "deeper" / "k"))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "new" / "deeper" / "k" / "manifest.json").exists()


def test_a_file_in_the_way_of_the_parent_is_one_line(tmp_path) -> None:
    (tmp_path / "plain").write_text("not a folder")
    error_line(nwn(*RUN, "--out", str(tmp_path / "plain" / "k")), "not a folder")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders; the tmpfs test covers it")
def test_read_only_folder_for_a_user(tmp_path) -> None:
    folder = tmp_path / "ro"
    folder.mkdir(mode=0o555)
    error_line(nwn(*RUN, "--out", str(folder / "k")), "does not accept files")
