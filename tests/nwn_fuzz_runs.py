"""Mutation fuzzing of the run-directory readers: every outcome is exit 0 or exit 2, never 3.

A *case* is a copy of a real run directory (and of a two-run sweep folder) in which one to
three files are mutated by the operators below: manifest.json and summary.json (values of the
wrong type, deep nesting, huge numbers and strings, markup, deleted and added keys, bytes that
are not UTF-8), trace.npz (truncated, bytes flipped, members replaced by arrays of other shapes
and types, forged ``.npy`` headers) and results.csv (not UTF-8, ragged rows, huge fields). Each
case runs one reader in this process through the command line's error policy
(:func:`nwn.cli.main.main`): ``analyze``, ``report`` (sweep folders and runs), ``compare``,
and the sweep's and figures' reuse checks. Exit 3, any other exception, or a reader that
takes longer than the time limit is a crash.

``python tests/nwn_fuzz_runs.py --cases 2000`` (``make fuzz-long``) runs the long round with a
fresh seed and writes each crash (seed, index, operators, files, output) under ``--crashes``;
``--seed S --only I`` replays case ``I``. The derandomized round in ``make test`` is
``tests/test_hostile_fuzz.py``.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # run as a script from anywhere
    sys.path.insert(0, str(REPO))

from nwn_fuzz import round_arguments  # noqa: E402

__all__ = ["Case", "READERS", "Sample", "make_sample", "mutate_case", "run_case"]

FROZEN = ["--experiment", "knebel_all", "--quiet"]


# ----------------------------------------------------------------------------- JSON operators

def _places(node: Any, path: tuple = ()) -> list[tuple]:
    found = [path]
    if len(path) > 12:
        return found
    if isinstance(node, dict):
        for k, v in node.items():
            found += _places(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node[:50]):
            found += _places(v, path + (i,))
    return found


def _get(data: Any, path: tuple) -> Any:
    for p in path:
        data = data[p]
    return data


def _hostile_value(rng: random.Random) -> Any:
    """A value of a type (or size) the reader does not expect."""
    deep: Any = 0
    for _ in range(rng.choice([10, 70, 3000])):
        deep = [deep] if rng.random() < 0.5 else {"k": deep}
    return rng.choice([
        None, True, False, 0, -1, 1, 2 ** 63, -(2 ** 64), 10 ** 400, 1e308, -1e308, 1e-320, 0.5,
        "", "x", "nan", "inf", "<img src=x onerror=alert(1)>", "\x1b]0;title\x07\x1b[2J", "a" * 200_000,
        [], [1, 2], ["a"], [[0, 1], [2, "x"]], {}, {"a": 1}, {"value": [], "source": {}}, deep,
        "../../etc/passwd", "/dev/zero", "/etc/passwd",
    ])


def _set_value(rng: random.Random, data: Any) -> Any:
    paths = _places(data)
    path = rng.choice(paths)
    value = _hostile_value(rng)
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _delete_key(rng: random.Random, data: Any) -> Any:
    paths = [p for p in _places(data) if p and isinstance(_get(data, p[:-1]), dict)]
    if paths:
        path = rng.choice(paths)
        del _get(data, path[:-1])[path[-1]]
    return data


def _add_key(rng: random.Random, data: Any) -> Any:
    dicts = [p for p in _places(data) if isinstance(_get(data, p), dict)]
    if dicts:
        _get(data, rng.choice(dicts))[rng.choice(["completed", "sweep", "video", "topology", "x", "<b>"])] = \
            _hostile_value(rng)
    return data


JSON_OPERATORS: dict[str, Callable[[random.Random, Any], Any]] = {
    "set_value": _set_value, "delete_key": _delete_key, "add_key": _add_key}


def _mutate_json_text(rng: random.Random, text: str) -> bytes:
    choice = rng.random()
    if choice < 0.08:
        return text.encode("utf-8")[: rng.randrange(max(1, len(text)))]
    if choice < 0.12:
        return b"\xff\xfe" + text.encode("utf-16-le")
    if choice < 0.15:
        return b"[" * 100_000 + b"]" * 100_000
    if choice < 0.18:
        return text.replace("1", "NaN", 1).encode()
    data = json.loads(text)
    for _ in range(rng.randint(1, 3)):
        data = JSON_OPERATORS[rng.choice(list(JSON_OPERATORS))](rng, data)
    try:
        return json.dumps(data).encode()
    except (RecursionError, ValueError):
        return b"[" * 5000 + b"]" * 5000


# ----------------------------------------------------------------------------- trace and table operators

def _npy(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, array, allow_pickle=False)
    return buf.getvalue()


def _forged_header(shape: tuple, dtype: str = "<f8") -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": dtype, "fortran_order": False, "shape": shape})
    return buf.getvalue() + b"\0" * 64


def _mutate_trace(rng: random.Random, data: bytes) -> bytes:
    choice = rng.random()
    if choice < 0.2:
        return data[: rng.randrange(len(data))]
    if choice < 0.35:
        out = bytearray(data)
        for _ in range(rng.randint(1, 20)):
            out[rng.randrange(len(out))] = rng.randrange(256)
        return bytes(out)
    if choice < 0.45:  # a field of a central-directory record: version, flags, method, sizes, offsets
        out = bytearray(data)
        start = out.find(b"PK\x01\x02")
        offset = start + rng.randrange(4, 44, 2)
        out[offset:offset + 2] = rng.randrange(65536).to_bytes(2, "little")
        return bytes(out)
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        members = {name: zf.read(name) for name in zf.namelist()}
    name = rng.choice(sorted(members))
    kind = rng.random()
    if kind < 0.25:
        del members[name]
    elif kind < 0.5:
        members[name] = _forged_header(rng.choice([(10 ** 12,), (2 ** 40, 6), (-1,), (3, 0, 10 ** 9)]))
    else:
        members[name] = _npy(rng.choice([np.zeros(0), np.zeros((3, 2)), np.array(["a", "b"]), np.zeros(7, bool),
                                         np.full((5, 6), np.nan), np.arange(10)[::-1].astype(float),
                                         np.zeros((4, 6, 3, 2)), np.array(1.0), np.zeros(3, complex)]))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for key, value in members.items():
            zf.writestr(key, value)
    return out.getvalue()


def _mutate_csv(rng: random.Random, text: str) -> bytes:
    choice = rng.random()
    if choice < 0.25:
        return b"run,x\n\xff\xfe\xfa,1\n"
    if choice < 0.4:
        return text.encode() + b"a," * 10 + b"\n"
    if choice < 0.55:
        return ("run,x\n" + "y" * 300_000 + ",1\n").encode()
    if choice < 0.7:
        return b""
    lines = text.splitlines()
    k = rng.randrange(len(lines))
    lines[k] = rng.choice(['"unterminated', ",,,,,,,", "<script>alert(1)</script>", "\x00\x00", "nan,inf,-inf"])
    return "\n".join(lines).encode()


# ----------------------------------------------------------------------------- samples and cases


@dataclass
class Sample:
    """Real outputs to mutate: a run directory and a sweep folder of two runs, in ``root``."""

    root: Path

    @property
    def run(self) -> Path:
        return self.root / "run"

    @property
    def sweep(self) -> Path:
        return self.root / "sweep"


def make_sample(root: Path) -> Sample:
    """Make the sample outputs with the real command line (a few seconds of frozen-body runs)."""
    sample = Sample(Path(root))
    for args in (["run", *FROZEN, "--duration", "2", "--out", str(sample.run), "--plots"],
                 ["sweep", *FROZEN, "--param", "R5ch=0,1", "--duration", "2", "--out", str(sample.sweep)]):
        proc = subprocess.run([sys.executable, "-m", "nwn", *args], capture_output=True, text=True, cwd=REPO,
                              timeout=300)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr)
    return sample


@dataclass
class Case:
    """One mutated copy: which reader, which files were mutated how, and the folder."""

    reader: str
    folder: Path
    operators: list[str] = field(default_factory=list)


def _targets(sample: Sample, work: Path, reader: str) -> tuple[Path, list[Path]]:
    """The copied folder the reader reads, and the files that may be mutated in it."""
    if reader in ("report_sweep", "compare_ensemble"):
        folder = work / "sweep"
        shutil.copytree(sample.sweep, folder, symlinks=True)
        runs = sorted(p for p in folder.iterdir() if p.is_dir() and (p / "trace.npz").exists())
        files = [folder / "results.csv", folder / "sweep.json"] + [r / n for r in runs
                                                                  for n in ("manifest.json", "summary.json",
                                                                            "trace.npz")]
        return folder, files
    folder = work / "run"
    shutil.copytree(sample.run, folder, symlinks=True)
    return folder, [folder / "manifest.json", folder / "summary.json", folder / "trace.npz"]


def mutate_case(sample: Sample, work: Path, rng: random.Random, reader: str | None = None) -> Case:
    """Copy the sample into ``work`` and mutate one to three of its files for one reader."""
    reader = reader or rng.choice(list(READERS))
    folder, files = _targets(sample, work, reader)
    case = Case(reader, folder)
    for path in rng.sample(files, k=min(len(files), rng.randint(1, 3))):
        if not path.exists():
            continue
        if path.suffix == ".npz":
            data = _mutate_trace(rng, path.read_bytes())
        elif path.suffix == ".csv":
            data = _mutate_csv(rng, path.read_text(encoding="utf-8"))
        else:
            data = _mutate_json_text(rng, path.read_text(encoding="utf-8"))
        path.write_bytes(data)
        case.operators.append(f"{path.relative_to(folder)}")
    if rng.random() < 0.6:
        for manifest in [folder / "manifest.json", *folder.glob("*/manifest.json")]:
            _resign(manifest)
        case.operators.append("re-signed")
    if rng.random() < 0.05:
        marker = (folder if reader != "report_sweep" else next(folder.glob("0*"))) / "INCOMPLETE"
        marker.write_text("killed\n")
        case.operators.append("INCOMPLETE")
    return case


def _resign(manifest: Path) -> None:
    """Record the run's files as they are now in its manifest (if it is still a JSON object with
    ``files``): a forged run directory whose files all match, so the readers behind the
    verification see the mutations too."""
    try:
        data = json.loads(manifest.read_bytes())
    except (OSError, ValueError, RecursionError):
        return
    if not isinstance(data, dict) or not isinstance(data.get("files"), dict):
        return
    for name in list(data["files"]):
        path = manifest.parent / str(name)
        if path.is_file() and not path.is_symlink() and Path(name).name == name:
            content = path.read_bytes()
            data["files"][name] = {"size": len(content), "sha256": hashlib.sha256(content).hexdigest()}
    try:
        manifest.write_text(json.dumps(data))
    except (RecursionError, ValueError):
        pass


def _cli(argv: list[str]) -> int:
    from nwn.cli.main import main

    return main(argv)


def _reuse(folder: Path) -> int:
    """The sweep's and the figures' reuse checks on a mutated run: a decision, never an exception."""
    from nwn.figures.runs import matches
    from nwn.run.settings import make_spec
    from nwn.sweep.store import kept_run

    kept_run(folder, "0" * 64)
    manifest = folder / "manifest.json"
    text = manifest.read_bytes()
    try:
        sweep = json.loads(text).get("sweep") or {}
        point = sweep.get("point_hash") if isinstance(sweep, dict) else None
    except (ValueError, AttributeError, UnicodeDecodeError, RecursionError):
        point = None
    if isinstance(point, str):
        kept_run(folder, point)
    matches(folder, make_spec(experiment="knebel_all", duration=2.0))
    return 0


READERS: dict[str, Callable[[Case, Path], int]] = {
    "analyze": lambda case, out: _cli(["analyze", str(case.folder), "--quiet"]),
    "analyze_json": lambda case, out: _cli(["analyze", str(case.folder), "--json", "--t-start", "0.5"]),
    "report_run": lambda case, out: _cli(["report", str(case.folder), "--out", str(out / "page.html")]),
    "report_sweep": lambda case, out: _cli(["report", str(case.folder), "--out", str(out / "page.html")]),
    "compare_runs": lambda case, out: _cli(["compare", str(case.folder), str(case.folder), "--out",
                                            str(out / "cmp"), "--bootstrap", "100"]),
    "compare_ensemble": lambda case, out: _cli(["compare", str(case.folder), str(case.folder), "--out",
                                                str(out / "cmp"), "--bootstrap", "100"]),
    "reuse": lambda case, out: _reuse(case.folder),
}
#: Relative weights of the readers (a page costs a second or more; analyze tens of milliseconds).
WEIGHTS = {"analyze": 3, "analyze_json": 2, "report_run": 1, "report_sweep": 1, "compare_runs": 2,
           "compare_ensemble": 1, "reuse": 3}


@dataclass
class Outcome:
    kind: str  # "ok" (exit 0), "refused" (exit 2), "crash"
    detail: str = ""


class _Timeout(BaseException):
    pass


def run_case(case: Case, out: Path, time_limit: float = 30.0) -> Outcome:
    """Run the case's reader; a crash is exit 3, another exception or the time limit."""
    def expire(*_):
        raise _Timeout()

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, time_limit)
    stderr = io.StringIO()
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(stderr):
            code = READERS[case.reader](case, out)
    except _Timeout:
        return Outcome("crash", f"longer than {time_limit:g} s")
    except BaseException:  # noqa: BLE001 - every escaping exception is the finding
        return Outcome("crash", traceback.format_exc())
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    if code == 0:
        return Outcome("ok")
    if code == 2:
        lines = [line for line in stderr.getvalue().splitlines() if line.strip()]
        if "Traceback" in stderr.getvalue():
            return Outcome("crash", stderr.getvalue())
        return Outcome("refused", lines[-1] if lines else "")
    return Outcome("crash", f"exit {code}: {stderr.getvalue()[-3000:]}")


def pick_reader(rng: random.Random) -> str:
    names = list(WEIGHTS)
    return rng.choices(names, weights=[WEIGHTS[n] for n in names])[0]


def _save_crash(folder: Path, seed: int, index: int, case: Case, outcome: Outcome) -> Path:
    where = folder / f"{seed}-{index}"
    if where.exists():
        shutil.rmtree(where)
    shutil.copytree(case.folder, where / "input", symlinks=True)
    (where / "crash.txt").write_text(f"seed {seed} case {index} reader {case.reader}\noperators {case.operators}\n\n"
                                     f"{outcome.detail}\n", encoding="utf-8")
    return where


def main(argv: list[str] | None = None) -> int:
    """Run the long round; exit 1 when a case crashed."""
    args, seed = round_arguments(argv, __doc__.split("\n\n")[0], "case", 2000, "fuzz_crashes_runs", 30.0)
    counts = {"ok": 0, "refused": 0, "crash": 0}
    indices = [args.only] if args.only is not None else range(args.count)
    with tempfile.TemporaryDirectory(prefix="nwn-fuzz-runs-") as tmp:
        print(f"nwn fuzz-long (run directories): seed {seed}, {len(indices)} cases", flush=True)
        sample = make_sample(Path(tmp) / "sample")
        start = time.perf_counter()
        for n, i in enumerate(indices, 1):
            rng = random.Random(f"{seed}:{i}")
            work = Path(tmp) / "case"
            shutil.rmtree(work, ignore_errors=True)
            work.mkdir()
            case = mutate_case(sample, work, rng, pick_reader(rng))
            outcome = run_case(case, work, args.time_limit)
            counts[outcome.kind] += 1
            if outcome.kind == "crash":
                where = _save_crash(args.crashes, seed, i, case, outcome)
                print(f"CRASH case {i} ({case.reader}; {', '.join(case.operators)}): "
                      f"{outcome.detail.strip().splitlines()[-1][:200]} -> {where}", flush=True)
            if n % 100 == 0 or n == len(indices):
                print(f"  {n}/{len(indices)}: {counts['ok']} read, {counts['refused']} refused (exit 2), "
                      f"{counts['crash']} crashes ({n / (time.perf_counter() - start):.1f} cases/s)", flush=True)
    print(f"cases {len(indices)}, read {counts['ok']}, refused {counts['refused']}, crashes {counts['crash']}; "
          f"seed {seed}")
    return 1 if counts["crash"] else 0


if __name__ == "__main__":
    sys.exit(main())
