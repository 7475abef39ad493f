"""The user's files: no command replaces or deletes what nwn did not write, two writers of one folder
cannot both succeed, no link inside an output is followed, and a failure leaves nothing behind.

Real processes on real folders: two ``nwn run`` at once, a writer killed with SIGKILL, folders
with a user's files and links where nwn's outputs would go (:mod:`analysis.outputs`).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from nwn_testing import PROBE_TIMEOUT, REPO, error_line, nwn

from analysis.outputs import RUN, OutputError, check_target, copy_files, lock

FROZEN = ["--experiment", "knebel_all", "--quiet"]


def tree(folder: Path) -> dict[str, bytes]:
    """Every file below ``folder`` (links as their target's text) by relative path."""
    out = {}
    for path in sorted(folder.rglob("*")):
        key = str(path.relative_to(folder))
        if path.is_symlink():
            out[key] = f"-> {os.readlink(path)}".encode()
        elif path.is_file():
            out[key] = path.read_bytes()
    return out


def user_folder(path: Path, *names: str) -> dict[str, bytes]:
    """A folder of the user's own files; returns its content to compare afterwards."""
    path.mkdir(parents=True, exist_ok=True)
    for name in names or ("notes.txt",):
        (path / name).parent.mkdir(parents=True, exist_ok=True)
        (path / name).write_text(f"the user's {name}\n")
    return tree(path)


def no_leftovers(folder: Path) -> None:
    """No temporary file or folder, and no lock, of nwn's in ``folder`` (recursively)."""
    left = [p.name for p in folder.rglob(".*") if ".tmp" in p.name or p.name.endswith(".nwn-lock") or ".old-" in p.name]
    assert left == [], left


@pytest.fixture(scope="module")
def a_run(tmp_path_factory) -> Path:
    run = tmp_path_factory.mktemp("outputs") / "run"
    proc = nwn("run", *FROZEN, "--duration", "1", "--out", run, timeout=180)
    assert proc.returncode == 0, proc.stderr
    return run


# ----------------------------------------------------------------------------- nwn run


def test_run_force_replaces_only_a_run_directory(tmp_path):
    out = tmp_path / "mine"
    before = user_folder(out, "data.csv", "sub/thesis.tex")
    for force in ([], ["--force"]):
        error_line(nwn("run", *FROZEN, "--duration", "1", "--out", out, *force), "is not a run directory",
                   "choose another output path")
    assert tree(out) == before
    no_leftovers(tmp_path)


def test_run_force_keeps_a_run_directory_that_holds_a_users_file(a_run, tmp_path):
    import shutil

    out = tmp_path / "run"
    shutil.copytree(a_run, out)
    (out / "my_notes.txt").write_text("mine")
    error_line(nwn("run", *FROZEN, "--duration", "1", "--out", out, "--force"), "my_notes.txt",
               "--force replaces only nwn's own files")
    assert (out / "my_notes.txt").read_text() == "mine"


def test_two_runs_into_one_folder_one_succeeds_the_other_fails_at_once(tmp_path):
    out = tmp_path / "run"
    # long enough (about 10 s of wall time on a loaded 2-core machine) that the second process,
    # with its own start-up, meets the first one still writing
    first = subprocess.Popen([sys.executable, "-m", "nwn", "run", *FROZEN, "--duration", "300", "--out", str(out)],
                             cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock_file = tmp_path / ".run.nwn-lock"
    deadline = time.monotonic() + PROBE_TIMEOUT
    while not lock_file.exists() and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert lock_file.exists(), "the first run did not take its lock"
    second = nwn("run", *FROZEN, "--duration", "3", "--out", out, "--force")
    running = first.poll() is None
    error_line(second, "is being written by another nwn process", f"pid {first.pid}")
    assert running, "the second run should fail while the first one still runs"
    _, err = first.communicate(timeout=PROBE_TIMEOUT * 4)
    assert first.returncode == 0, err
    assert (out / "trace.npz").is_file()
    no_leftovers(tmp_path)


def test_a_killed_writer_blocks_nobody_and_its_leftovers_go(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "nwn", "run", "--velocity", "30", "--duration", "600", "--out",
                             str(out), "--quiet"], cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + PROBE_TIMEOUT * 3
    while not (tmp_path / ".run.nwn-lock").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=PROBE_TIMEOUT)
    stale = tmp_path / ".run.tmp-deadbeef"  # what a writer killed inside the rename leaves
    stale.mkdir()
    (stale / "trace.npz").write_bytes(b"half")
    again = nwn("run", *FROZEN, "--duration", "1", "--out", out, timeout=PROBE_TIMEOUT * 3)
    assert again.returncode == 0, again.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_lock_is_exclusive_between_processes_and_reentrant_within_one(tmp_path):
    target = tmp_path / "x"
    code = ("import sys, time; from analysis.outputs import lock\n"
            "with lock(sys.argv[1]):\n    print('locked', flush=True); time.sleep(30)")
    holder = subprocess.Popen([sys.executable, "-c", code, str(target)], cwd=REPO, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(OutputError, match=f"pid {holder.pid}"):
            with lock(target):
                pass
    finally:
        holder.kill()
        holder.wait()
    with lock(target), lock(target):
        assert (tmp_path / ".x.nwn-lock").exists()
    assert list(tmp_path.iterdir()) == []


def test_a_link_as_the_output_is_refused(tmp_path):
    real = user_folder(tmp_path / "real")
    (tmp_path / "out").symlink_to(tmp_path / "real", target_is_directory=True)
    error_line(nwn("run", *FROZEN, "--duration", "1", "--out", tmp_path / "out", "--force"), "symbolic link")
    assert tree(tmp_path / "real") == real


# ----------------------------------------------------------------------------- demo, figures, sweep, compare


def test_demo_does_not_replace_a_users_walk(tmp_path):
    out = tmp_path / "demo"
    before = user_folder(out, "walk/notes.txt")
    error_line(nwn("demo", "--out", out, "--duration", "1", "--quiet"), "is not a demo folder")
    assert tree(out) == before


def test_figures_do_not_overwrite_a_users_index_html(tmp_path):
    out = tmp_path / "site"
    before = user_folder(out, "index.html", "runs/fig7/data.txt")
    error_line(nwn("figures", "--only", "fig7", "--quick", "--out", out), "is not a figures folder")
    assert tree(out) == before


def test_figures_do_not_delete_a_users_folder_under_runs(tmp_path):
    from nwn.figures.build import SCHEMA
    from nwn.figures.catalog import catalog_path, load_catalog
    from nwn.figures.runs import plan_runs
    from nwn.run.settings import default_circuit

    out = tmp_path / "figures"
    out.mkdir()
    (out / "figures.json").write_text(json.dumps({"schema": SCHEMA, "quick": True, "figures": {}}))
    plan = plan_runs(load_catalog(catalog_path(default_circuit())), default_circuit(), ["fig7"], True)[0]
    before = user_folder(out / "runs" / plan.figure / plan.name, "mine.txt")
    error_line(nwn("figures", "--only", "fig7", "--quick", "--out", out), "is not a run directory")
    assert tree(out / "runs" / plan.figure / plan.name) == before


def test_a_sweep_into_a_users_folder_is_refused_even_with_force(tmp_path):
    out = tmp_path / "sweep"
    before = user_folder(out, "results.csv")
    for force in ([], ["--force"]):
        error_line(nwn("sweep", *FROZEN, "--param", "R5ch=0,1", "--duration", "1", "--out", out, *force),
                   "is not a sweep folder")
    assert tree(out) == before


def test_a_sweep_writes_through_no_link_and_over_no_users_run(tmp_path):
    out = tmp_path / "sweep"
    outside = user_folder(tmp_path / "outside", "victim.txt")
    args = ["sweep", *FROZEN, "--param", "R5ch=0,1", "--duration", "1", "--out", out]
    assert nwn(*args, timeout=PROBE_TIMEOUT * 4).returncode == 0
    (out / "results.csv").unlink()
    (out / "results.csv").symlink_to(tmp_path / "outside" / "victim.txt")
    (out / "results.md").unlink()
    (out / "results.md").symlink_to(tmp_path / "outside" / "victim.txt")
    assert nwn(*args, timeout=PROBE_TIMEOUT * 4).returncode == 0
    assert tree(tmp_path / "outside") == outside
    assert not (out / "results.csv").is_symlink() and "R5ch" in (out / "results.csv").read_text()
    run = next(p for p in out.iterdir() if p.name.startswith("00_"))
    import shutil

    shutil.rmtree(run)
    mine = user_folder(run, "mine.txt")
    error_line(nwn(*args), "is not a run directory")
    assert tree(run) == mine


def test_compare_does_not_write_into_a_users_folder(a_run, tmp_path):
    out = tmp_path / "mine"
    before = user_folder(out)
    error_line(nwn("compare", a_run, a_run, "--out", out), "is not a comparison folder")
    assert tree(out) == before


# ----------------------------------------------------------------------------- circuits --copy, report


def test_circuits_copy_never_follows_a_link_inside_the_folder(tmp_path):
    outside = user_folder(tmp_path / "outside")
    copy = tmp_path / "copy"
    copy.mkdir()
    (copy / "neurowalknet").symlink_to(tmp_path / "outside", target_is_directory=True)
    error_line(nwn("circuits", "--copy", copy), "is not a copy of the circuit library")
    assert tree(tmp_path / "outside") == outside
    fresh = tmp_path / "fresh"
    assert nwn("circuits", "--copy", fresh).returncode == 0
    import shutil

    for entry in fresh.iterdir():  # an earlier copy, emptied but for its marker
        if not entry.name.startswith("."):
            shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
    (fresh / "neurowalknet").symlink_to(tmp_path / "outside", target_is_directory=True)
    error_line(nwn("circuits", "--copy", fresh), "symbolic link")
    assert tree(tmp_path / "outside") == outside


def test_copying_files_stops_before_overwriting_and_leaves_nothing(tmp_path):
    source = tmp_path / "a.txt"
    source.write_text("a")
    dest = tmp_path / "dest"
    user_folder(dest, "b/one.txt")
    with pytest.raises(OutputError, match="already exists"):
        copy_files([(source, "x/a.txt"), (source, "b/one.txt")], dest)
    assert sorted(p.name for p in dest.rglob("*")) == ["b", "one.txt"]
    with pytest.raises(OSError):
        copy_files([(source, "x/a.txt"), (tmp_path / "missing", "y/z.txt")], dest)
    assert sorted(p.name for p in dest.rglob("*")) == ["b", "one.txt"]


def test_report_into_an_existing_folder_fails_and_leaves_nothing(a_run, tmp_path):
    folder = tmp_path / "existing"
    before = user_folder(folder)
    error_line(nwn("report", a_run, "--out", folder), "is a folder")
    assert tree(folder) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["existing"]
    no_leftovers(a_run.parent)


def test_report_does_not_overwrite_a_users_page_or_a_link(a_run, tmp_path):
    page = tmp_path / "page.html"
    page.write_text("<html>the user's page</html>")
    error_line(nwn("report", a_run, "--out", page), "is not a page nwn wrote")
    assert page.read_text() == "<html>the user's page</html>"
    (tmp_path / "link.html").symlink_to(page)
    error_line(nwn("report", a_run, "--out", tmp_path / "link.html"), "symbolic link")
    assert page.read_text() == "<html>the user's page</html>"


def test_the_rules_in_one_place(a_run, tmp_path):
    """A missing target is fine, a user's file is not, a run directory needs force."""
    assert check_target(tmp_path / "new" / "run", RUN, force=False)
    with pytest.raises(OutputError, match="not a folder"):
        check_target(Path(__file__), RUN, force=True)
    with pytest.raises(OutputError, match="--force"):
        check_target(a_run, RUN, force=False)
    assert check_target(a_run, RUN, force=True) == a_run


# ----------------------------------------------------------------------------- half-written results


def test_a_truncated_trace_is_redone_on_resume_and_refused_elsewhere(tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", *FROZEN, "--param", "R5ch=0,1", "--duration", "1", "--out", out]
    assert nwn(*args, timeout=PROBE_TIMEOUT * 4).returncode == 0
    run = next(p for p in sorted(out.iterdir()) if p.name.startswith("00_"))
    trace = run / "trace.npz"
    trace.write_bytes(trace.read_bytes()[: trace.stat().st_size // 2])
    error_line(nwn("analyze", run), "trace.npz", "incomplete")
    error_line(nwn("report", run, "--out", tmp_path / "page.html"), "trace.npz")
    again = nwn(*args, timeout=PROBE_TIMEOUT * 4)
    assert again.returncode == 0, again.stderr
    assert "1 simulated" in again.stdout + again.stderr and "1 kept" in again.stdout + again.stderr
    assert nwn("analyze", run, "--quiet").returncode == 0
