"""Mutation fuzzing of the real circuits: operators, one document at a time, and the long round.

A *document* is one copy of the real neuroWalknet tree (``circuits/``, copied to a temporary
folder once) in which one to three files are mutated by the operators below, compiled in
process, optionally with one of the real overlays (``experiments/``, ``hypotheses/``), which
may itself be mutated or be applied to a mutated base. Every outcome must be a success or a
:class:`~nwn_dsl.errors.CircuitError` whose every problem names one of the tree's files and a
line; anything else (another exception, an unlocated problem, a document that takes longer than
the time limit) is a crash.

``python tests/nwn_fuzz.py --documents 10000`` (``make fuzz-long``) runs the long round with a
fresh seed, prints the figures and writes each crash (seed, index, operators, the mutated files,
the traceback) under ``--crashes``. ``--seed S --only I`` replays document ``I`` of seed ``S``.
The derandomized CI round is ``tests/test_fuzz_operators.py``.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import signal
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # run as a script from anywhere
    sys.path.insert(0, str(REPO))

from nwn_dsl import CircuitError, compile_circuit  # noqa: E402

__all__ = ["OPERATORS", "Outcome", "Tree", "main", "mutate_document", "run_document"]

_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_SLOT = "NWNFUZZSLOT"  # a scalar the dumped text then replaces by a spelling YAML cannot dump

# ----------------------------------------------------------------------------- data helpers


def _places(node: Any, path: tuple = ()) -> list[tuple[tuple, Any]]:
    """Every (path, value) of a parsed document, containers and scalars, depth first."""
    found = [(path, node)]
    if isinstance(node, dict):
        for k, v in node.items():
            found += _places(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            found += _places(v, path + (i,))
    return found


def _get(data: Any, path: tuple) -> Any:
    for p in path:
        data = data[p]
    return data


def _set(data: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _dump(data: Any) -> str:
    return yaml.dump(data, Dumper=_DUMPER, sort_keys=False, allow_unicode=True, width=10 ** 9)


def _load(text: str) -> Any:
    return yaml.load(text, Loader=_LOADER)


def _scalar_paths(data: Any, want: Callable[[Any], bool] = lambda v: True) -> list[tuple]:
    return [p for p, v in _places(data) if p and not isinstance(v, (dict, list)) and want(v)]


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _pick_scalar(rng: random.Random, data: Any, prefer: Callable[[Any], bool]) -> tuple | None:
    preferred = _scalar_paths(data, prefer)
    paths = preferred if preferred and rng.random() < 0.8 else _scalar_paths(data)
    return rng.choice(paths) if paths else None


def _with_spelling(rng: random.Random, text: str, spellings: list[str], prefer=_is_number) -> str:
    """Replace one scalar (a number, mostly) by a raw spelling, written into the YAML text as it is."""
    data = _load(text)
    path = _pick_scalar(rng, data, prefer)
    if path is None:
        return text
    return _dump(_set(data, path, _SLOT)).replace(_SLOT, rng.choice(spellings), 1)


def _lines(text: str) -> list[str]:
    return text.splitlines(keepends=True)


def _code_line(rng: random.Random, lines: list[str]) -> int:
    """A random line that is not blank or a comment (any line when there is none)."""
    code = [i for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")]
    return rng.choice(code) if code else rng.randrange(len(lines))


# ----------------------------------------------------------------------------- operators
# Each operator takes a random generator and the text of one file, and returns the new text
# (or bytes, for binary files).


def huge_integers(rng: random.Random, text: str) -> str:
    """An integer beyond 64 bits (or at its edges) where a number was."""
    k = rng.choice([19, 20, 23, 40, 309, 400, 4300])
    value = rng.choice([2 ** 63, 2 ** 64, -(2 ** 63) - 1, 10 ** k, -(10 ** k), 99999999999999999999999])
    return _with_spelling(rng, text, [str(value)])


def huge_floats(rng: random.Random, text: str) -> str:
    """A float beyond the double range, in the spellings YAML and the expression grammar read."""
    return _with_spelling(rng, text, ["1.0e+309", "-1.5e999", "1.8e308", "2e308", "1e999", "-1e400",
                                      "1" + "0" * 400 + ".0", "4.9e-325", "'1e999 * 2'", "'x + 1e999'"])


NAN_INF = [".nan", ".NaN", ".NAN", ".inf", ".Inf", ".INF", "-.inf", "+.inf", "nan", "NaN", "inf", "-inf",
           "Infinity", "'nan'", "'inf'", "1e999", "'-1e999'", "'0 / 0'"]


def nan_inf(rng: random.Random, text: str) -> str:
    """``nan`` and ``inf`` in every spelling, where a number was."""
    return _with_spelling(rng, text, NAN_INF)


_STRANGE = ["é", "名前", "x\u200by", "\u202eabc", "a\x00b", "\x1b[31m", "a\x7fb", "\ufffe", "\U0001f600", "a\u0301",
            "ﬁ", "Ⅻ", "a b", "", " ", "a\tb", "\ud800", "\\", "\"", "'", "a\nb", "\x85", "\u2028"]


def unicode_names(rng: random.Random, text: str) -> str:
    """Unicode and control characters in a name (a ``name:`` value, a mapping key or a unit name)."""
    data = _load(text)
    strange = rng.choice(_STRANGE)
    if rng.random() < 0.3:  # written raw into the text, not escaped by the dumper
        lines = _lines(text)
        i = _code_line(rng, lines) if lines else 0
        cut = rng.randrange(len(lines[i]) + 1) if lines else 0
        if lines:
            lines[i] = lines[i][:cut] + strange + lines[i][cut:]
            return "".join(lines)
        return strange
    keys = [(p, v) for p, v in _places(data) if isinstance(v, dict) and v]
    names = _scalar_paths(data, lambda v: isinstance(v, str))
    if keys and rng.random() < 0.4:
        path, node = rng.choice(keys)
        key = rng.choice(list(node))
        node[f"{key}{strange}" if rng.random() < 0.5 else strange + str(key)] = node.pop(key)
    elif names:
        path = rng.choice(names)
        old = _get(data, path)
        _set(data, path, rng.choice([strange, old + strange, strange + old, old[:1] + strange + old[1:]]))
    return _dump(data)


def long_strings(rng: random.Random, text: str) -> str:
    """A very long name, text or expression."""
    n = rng.choice([1_000, 10_000, 100_000, 1_000_000])
    value = rng.choice(["a" * n, "x" + ".y" * (n // 2), "1 + " * (n // 4) + "1", "(" * n + "1" + ")" * n,
                        "-" * n + "1", "not " * (n // 4) + "1", "min(" + "1, " * min(n, 200) + "1)", "é" * n])
    data = _load(text)
    path = _pick_scalar(rng, data, lambda v: isinstance(v, str))
    if path is None:
        return text
    return _dump(_set(data, path, value))


def long_lists(rng: random.Random, text: str) -> str:
    """A very long list: an entry repeated, or many short entries."""
    data = _load(text)
    lists = [p for p, v in _places(data) if isinstance(v, list) and v]
    n = rng.choice([100, 1_000, 3_000])
    if not lists:
        path = _pick_scalar(rng, data, lambda v: True)
        return _dump(_set(data, path, list(range(n)))) if path else text
    path = rng.choice(lists)
    node = _get(data, path)
    if rng.random() < 0.5:
        node.extend([node[rng.randrange(len(node))]] * n)
    else:
        node.extend(f"x{i}" if isinstance(node[0], str) else i for i in range(n))
    return _dump(data)


def deep_nesting(rng: random.Random, text: str) -> str:
    """A value nested hundreds or thousands of levels deep (flow and block style)."""
    d = rng.choice([30, 100, 300, 1_000, 5_000, 20_000])
    style = rng.randrange(4)
    if style == 0:
        spelled = "[" * d + "1" + "]" * d
    elif style == 1:
        spelled = "{a: " * d + "1" + "}" * d
    elif style == 2:
        spelled = "'" + "(" * d + "1" + ")" * d + "'"
    else:
        spelled = "'" + "-" * d + "1'"
    if rng.random() < 0.2:  # block style: indentation levels
        return text + "".join(" " * i + "k:\n" for i in range(min(d, 2_000))) + " " * min(d, 2_000) + "v: 1\n"
    return _with_spelling(rng, text, [spelled], prefer=lambda v: True)


def tabs(rng: random.Random, text: str) -> str:
    """Tabs in indentation, after a colon or inside a value."""
    lines = _lines(text)
    if not lines:
        return "\t"
    for _ in range(rng.randint(1, 3)):
        i = _code_line(rng, lines)
        line = lines[i]
        where = rng.randrange(3)
        if where == 0:
            stripped = line.lstrip(" ")
            lines[i] = "\t" * max(1, (len(line) - len(stripped)) // 2) + stripped
        elif where == 1 and ": " in line:
            lines[i] = line.replace(": ", ":\t", 1)
        else:
            cut = rng.randrange(len(line) + 1)
            lines[i] = line[:cut] + "\t" + line[cut:]
    return "".join(lines)


def bom(rng: random.Random, text: str) -> str:
    """A byte-order mark at the start, twice, or inside a line."""
    choice = rng.randrange(3)
    if choice == 0:
        return "\ufeff" + text
    if choice == 1:
        return "\ufeff\ufeff" + text
    lines = _lines(text)
    i = _code_line(rng, lines) if lines else 0
    return "".join(lines[:i] + ["\ufeff" + (lines[i] if lines else "")] + lines[i + 1:])


def line_ends(rng: random.Random, text: str) -> str:
    """CRLF line ends (all or some), lone CRs, no final newline, Unicode line separators."""
    choice = rng.randrange(5)
    if choice == 0:
        return text.replace("\n", "\r\n")
    if choice == 1:
        return "".join(line.replace("\n", "\r\n") if rng.random() < 0.5 else line for line in _lines(text))
    if choice == 2:
        return text.replace("\n", "\r")
    if choice == 3:
        return text.rstrip("\n")
    return text.replace("\n", rng.choice(["\u2028", "\x85", "\u2029"]), rng.randint(1, 5))


def empty_files(rng: random.Random, text: str) -> str:
    """An empty file, or one with nothing but whitespace, comments or document markers."""
    return rng.choice(["", "\n", "   \n\n", "# only a comment\n", "---\n", "...\n", "--- \n...\n", "~\n", "null\n",
                       "[]\n", "{}\n", "''\n", "\t\n", "nwn: 1\n", "---\n" + text + "---\n" + text])


def binary_files(rng: random.Random, text: str) -> bytes:
    """Random bytes, invalid UTF-8 inside valid YAML, other encodings, NUL bytes."""
    raw = text.encode("utf-8")
    choice = rng.randrange(6)
    if choice == 0:
        return rng.randbytes(rng.choice([1, 16, 1000, 100_000]))
    if choice == 1:
        cut = rng.randrange(len(raw) + 1)
        return raw[:cut] + rng.choice([b"\xff", b"\xc3", b"\xed\xa0\x80", b"\x80\x80", b"\xf8\x88\x80\x80\x80"]) \
            + raw[cut:]
    if choice == 2:
        return text.encode(rng.choice(["utf-16", "utf-16-le", "utf-32", "cp500"]))
    if choice == 3:
        cut = rng.randrange(len(raw) + 1)
        return raw[:cut] + b"\x00" * rng.randint(1, 4) + raw[cut:]
    if choice == 4:
        return b"\x89PNG\r\n\x1a\n" + rng.randbytes(200)
    return raw.replace(b"e", b"\xe9", rng.randint(1, 3))  # latin-1 e-acute bytes


def duplicate_keys(rng: random.Random, text: str) -> str:
    """A ``key: value`` line repeated at its indentation (same or another value), or a key copied in flow style."""
    lines = _lines(text)
    keyed = [i for i, line in enumerate(lines) if ":" in line and not line.lstrip().startswith(("#", "-"))]
    if not keyed:
        return text + "nwn: 1\n"
    i = rng.choice(keyed)
    line = lines[i]
    copy = line if rng.random() < 0.5 else line.split(":", 1)[0] + ": 1\n"
    if rng.random() < 0.3 and "{" in line and ", " in line:
        start = line.index("{") + 1
        first = line[start:].split(",", 1)[0]
        lines[i] = line[:start] + first + ", " + line[start:]
    else:
        lines.insert(i + 1, copy if copy.endswith("\n") else copy + "\n")
    return "".join(lines)


_TAGGED = ["&a 1", "*a", "&x [1, 2]", "!!str 1", "!!int '3'", "!!float '1.5'", "!custom x",
           "!!python/object/apply:os.system ['true']", "!!python/name:os.system", "!!binary aGk=", "!!set {a}",
           "!!timestamp 2001-12-14", "!<tag:yaml.org,2002:str> x", "!!map {a: 1}", "!!omap [a: 1]"]


def anchors_and_tags(rng: random.Random, text: str) -> str:
    """YAML anchors, aliases, tags (safe and unsafe) and merge keys."""
    choice = rng.randrange(4)
    if choice == 0:
        return _with_spelling(rng, text, _TAGGED, prefer=lambda v: True)
    lines = _lines(text)
    i = _code_line(rng, lines) if lines else 0
    if choice == 1:
        insert = rng.choice(["<<: {a: 1}\n", "<<: *a\n", "base: &a {nwn: 1}\nother: *a\n", "? [a, b]\n: 1\n",
                             "? complex\n: key\n", "%YAML 1.1\n---\n", "%TAG ! tag:example.com,2000:\n---\n"])
        return "".join(lines[:i] + [insert] + lines[i:])
    if choice == 2 and lines:
        cut = lines[i].find(": ")
        tag = rng.choice(["&anchor ", "*anchor ", "!!str ", "!!null ", "!local ", "!!python/tuple "])
        lines[i] = lines[i][:cut + 2] + tag + lines[i][cut + 2:] if cut >= 0 else tag + lines[i]
        return "".join(lines)
    return "anchor: &doc\n" + text.replace("\nnwn: 1", "\nnwn: *doc", 1)


def remove_keys(rng: random.Random, text: str) -> str:
    """A key (or list entry) removed, anywhere: required fields, names, whole sections."""
    data = _load(text)
    places = [(p, v) for p, v in _places(data) if p]
    if not places:
        return text
    path, _ = rng.choice(places)
    parent = _get(data, path[:-1])
    del parent[path[-1]]
    return _dump(data)


def duplicate_entries(rng: random.Random, text: str) -> str:
    """A list entry or a mapping value duplicated (the same name twice, a section copied elsewhere)."""
    data = _load(text)
    containers = [(p, v) for p, v in _places(data) if isinstance(v, (dict, list)) and v]
    if not containers:
        return text
    path, node = rng.choice(containers)
    if isinstance(node, list):
        i = rng.randrange(len(node))
        node.insert(rng.randrange(len(node) + 1), node[i])
    else:
        key = rng.choice(list(node))
        other = rng.choice(containers)[1]
        if isinstance(other, dict):
            other[rng.choice([key, f"{key}2", "name", "units", "params"])] = node[key]
        else:
            other.append({key: node[key]})
    return _dump(data)


def retype_values(rng: random.Random, text: str) -> str:
    """A value of another type: null, a boolean, a list, a mapping, a negative or zero number, text."""
    data = _load(text)
    places = [p for p, _ in _places(data) if p]
    if not places:
        return text
    value = rng.choice([None, True, False, [], {}, [1, 2], {"a": 1}, -1, 0, -0.0, 1.5, "", "x", "1..3", "x -> y",
                        "{i}", "for", 2 ** 31, -(2 ** 31) - 1, 1e-320])
    return _dump(_set(data, rng.choice(places), value))


OPERATORS: dict[str, Callable[[random.Random, str], str | bytes]] = {
    op.__name__: op for op in (huge_integers, huge_floats, nan_inf, unicode_names, long_strings, long_lists,
                               deep_nesting, tabs, bom, line_ends, empty_files, binary_files, duplicate_keys,
                               anchors_and_tags, remove_keys, duplicate_entries, retype_values)
}

# ----------------------------------------------------------------------------- the tree


class Tree:
    """A private copy of the real circuits, restored after every document."""

    def __init__(self, root: Path | None = None):
        self.tmp = Path(tempfile.mkdtemp(prefix="nwn_fuzz_", dir=root))
        shutil.copytree(REPO / "circuits", self.tmp / "circuits")
        self.base = self.tmp / "circuits" / "neurowalknet"
        self.circuit = self.base / "hexapod.yaml"
        self.base_files = sorted(p for p in self.base.glob("*.yaml"))
        self.overlays = sorted(self.base.glob("experiments/*.yaml")) + sorted(self.base.glob("hypotheses/*.yaml"))
        self.originals = {p: p.read_bytes() for p in self.base_files + self.overlays}
        self.texts = {p: b.decode("utf-8") for p, b in self.originals.items()}

    def restore(self, paths) -> None:
        for p in paths:
            p.write_bytes(self.originals[p])

    def close(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


@dataclass
class Document:
    """One mutated tree: the files changed, the operators used and the overlay (if any)."""

    index: int
    changes: dict[Path, bytes] = field(default_factory=dict)
    operators: list[str] = field(default_factory=list)
    overlay: Path | None = None


def mutate_document(tree: Tree, rng: random.Random, index: int = 0, operators: list[str] | None = None) -> Document:
    """One to three mutations of the tree's files; with an overlay half of the time."""
    doc = Document(index)
    if rng.random() < 0.5:
        doc.overlay = rng.choice(tree.overlays)
    targets = tree.base_files + ([doc.overlay] * 3 if doc.overlay else [])
    for name in operators or [rng.choice(list(OPERATORS)) for _ in range(rng.choice([1, 1, 1, 2, 3]))]:
        path = rng.choice(targets)
        old = doc.changes.get(path, tree.originals[path])
        try:
            text = old.decode("utf-8")
        except UnicodeDecodeError:
            continue  # already binary: nothing left to mutate as text
        try:
            new = OPERATORS[name](rng, text)
        except (yaml.YAMLError, RecursionError, ValueError, TypeError, AttributeError):
            continue  # the text no longer parses as YAML: a data operator has nothing to work on
        doc.changes[path] = new if isinstance(new, bytes) else new.encode("utf-8", errors="surrogatepass")
        doc.operators.append(name)
    return doc


# ----------------------------------------------------------------------------- outcomes


@dataclass
class Outcome:
    kind: str  # "valid" | "located" | "crash"
    detail: str = ""


class _TooSlow(Exception):
    pass


def _alarm(signum, frame):
    raise _TooSlow


def _unlocated(err: CircuitError, files: set[str]) -> list[str]:
    bad = []
    for p in err.problems:
        loc = p.location
        if loc.line < 1 or not any(loc.file.endswith(f) for f in files):
            bad.append(str(p))
    return bad


def run_document(tree: Tree, doc: Document, time_limit: float = 60.0) -> Outcome:
    """Write the document's files, compile, classify the outcome, restore the tree."""
    for path, data in doc.changes.items():
        path.write_bytes(data)
    files = {str(p.relative_to(tree.tmp)) for p in tree.originals}
    use_alarm = hasattr(signal, "SIGALRM") and time_limit > 0
    if use_alarm:
        old = signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, time_limit)
    try:
        compile_circuit(tree.circuit, [doc.overlay] if doc.overlay else [])
        return Outcome("valid")
    except CircuitError as err:
        bad = _unlocated(err, files) if err.problems else ["a CircuitError without problems"]
        return Outcome("crash", "unlocated: " + "; ".join(bad)[:2000]) if bad else Outcome("located")
    except _TooSlow:
        return Outcome("crash", f"took longer than {time_limit:g} s")
    except BaseException as exc:  # noqa: BLE001 - the point is to catch everything that escapes
        if isinstance(exc, KeyboardInterrupt):
            raise
        return Outcome("crash", "".join(traceback.format_exception(exc))[-4000:])
    finally:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
        tree.restore(doc.changes)


# ----------------------------------------------------------------------------- the long round


def _save_crash(folder: Path, seed: int, doc: Document, outcome: Outcome, tree: Tree) -> Path:
    where = folder / f"seed{seed}_doc{doc.index}"
    where.mkdir(parents=True, exist_ok=True)
    for path, data in doc.changes.items():
        (where / path.relative_to(tree.base).as_posix().replace("/", "__")).write_bytes(data)
    (where / "crash.txt").write_text(f"seed {seed} document {doc.index}\noperators {doc.operators}\n"
                                     f"overlay {doc.overlay.name if doc.overlay else None}\n\n{outcome.detail}\n",
                                     encoding="utf-8")
    return where


def round_arguments(argv: list[str] | None, description: str, unit: str, count: int, crashes: str,
                    time_limit: float) -> tuple[argparse.Namespace, int]:
    """The options of a long round (``--UNITs N --seed S --only I --crashes DIR --time-limit S``)
    and its seed (a fresh random one unless given)."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument(f"--{unit}s", dest="count", type=int, default=count)
    ap.add_argument("--seed", type=int, default=None, help="default: a fresh random seed (printed)")
    ap.add_argument("--only", type=int, default=None, help=f"replay one {unit} of the seed")
    ap.add_argument("--crashes", type=Path, default=Path(crashes))
    ap.add_argument("--time-limit", type=float, default=time_limit, help=f"seconds per {unit}")
    args = ap.parse_args(argv)
    return args, args.seed if args.seed is not None else int.from_bytes(os.urandom(4), "little")


def main(argv: list[str] | None = None) -> int:
    """Run the long round; exit 1 when a document crashed."""
    args, seed = round_arguments(argv, __doc__.split("\n\n")[0], "document", 10_000, "fuzz_crashes", 60.0)
    shm = Path("/dev/shm")
    tree = Tree(shm if shm.is_dir() else None)
    counts = {"valid": 0, "located": 0, "crash": 0}
    by_operator: dict[str, int] = dict.fromkeys(OPERATORS, 0)
    indices = [args.only] if args.only is not None else range(args.count)
    start = time.perf_counter()
    print(f"nwn fuzz-long: seed {seed}, {len(indices)} documents against {tree.circuit.name} "
          f"and {len(tree.overlays)} overlays", flush=True)
    try:
        for n, i in enumerate(indices, 1):
            doc = mutate_document(tree, random.Random(f"{seed}:{i}"), i)
            outcome = run_document(tree, doc, args.time_limit)
            counts[outcome.kind] += 1
            for name in doc.operators:
                by_operator[name] += 1
            if outcome.kind == "crash":
                where = _save_crash(args.crashes, seed, doc, outcome, tree)
                print(f"CRASH document {i} ({', '.join(doc.operators)}): {outcome.detail.splitlines()[-1][:200]} "
                      f"-> {where}", flush=True)
            if n % 500 == 0 or n == len(indices):
                rate = n / (time.perf_counter() - start)
                print(f"  {n}/{len(indices)} documents: {counts['valid']} valid, {counts['located']} located errors, "
                      f"{counts['crash']} crashes ({rate:.1f} documents/s)", flush=True)
    finally:
        tree.close()
    elapsed = time.perf_counter() - start
    print(f"documents tried {len(indices)}, valid {counts['valid']}, located errors {counts['located']}, "
          f"crashes {counts['crash']}; {elapsed:.0f} s; seed {seed}")
    print("mutations per operator: " + ", ".join(f"{k} {v}" for k, v in by_operator.items()))
    return 1 if counts["crash"] else 0


if __name__ == "__main__":
    sys.exit(main())
