"""The derandomized CI round of the long fuzzing (``make fuzz-long``): every mutation operator, small.

Each operator of :mod:`nwn_fuzz` mutates the real neuroWalknet tree (copied once per module) a
few times, with and without a real overlay; every outcome must be a success or a
:class:`~nwn_dsl.errors.CircuitError` whose problems all carry a file and a line. The examples
are drawn by hypothesis, derandomized by the ``default`` profile (``tests/conftest.py``), so CI
sees the same documents on every run; ``HYPOTHESIS_PROFILE=explore`` draws fresh ones. The
regression tests at the end pin documents that once crashed.
"""

from __future__ import annotations

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nwn_fuzz import OPERATORS, Document, Tree, mutate_document, run_document

SETTINGS = settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                           HealthCheck.too_slow])


@pytest.fixture(scope="module")
def tree():
    t = Tree()
    yield t
    t.close()


def _assert_no_crash(tree: Tree, doc: Document) -> str:
    outcome = run_document(tree, doc, time_limit=120)
    assert outcome.kind != "crash", f"{doc.operators} overlay={doc.overlay}: {outcome.detail}"
    return outcome.kind


@pytest.mark.parametrize("operator", list(OPERATORS))
@SETTINGS
@given(rng=st.randoms(use_true_random=False))
def test_each_operator_gives_success_or_located_errors(tree, operator, rng):
    doc = mutate_document(tree, rng, operators=[operator])
    assert doc.operators in ([operator], [])
    _assert_no_crash(tree, doc)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(rng=st.randoms(use_true_random=False))
def test_mixed_mutations_and_overlays_on_mutated_bases(tree, rng):
    _assert_no_crash(tree, mutate_document(tree, rng))


def test_the_unmutated_tree_and_every_overlay_compile(tree):
    assert _assert_no_crash(tree, Document(0)) == "valid"
    for overlay in tree.overlays:
        assert _assert_no_crash(tree, Document(0, overlay=overlay)) == "valid", overlay.name


def test_the_long_round_counts_outcomes(tree, tmp_path, capsys):
    from nwn_fuzz import main

    assert main(["--documents", "6", "--seed", "7", "--crashes", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "documents tried 6, valid " in out and "crashes 0" in out


# ----------------------------------------------------------------------------- regressions


def _one(tree: Tree, name: str, text: str | bytes, overlay: str | None = None) -> Document:
    path = tree.base / name
    data = text if isinstance(text, bytes) else text.encode("utf-8", errors="surrogatepass")
    return Document(0, {path: data}, ["regression"], tree.base / overlay if overlay else None)


def test_ref_beyond_64_bits_in_height_net(tree):
    text = tree.texts[tree.base / "height_net.yaml"]
    import re

    doc = _one(tree, "height_net.yaml", re.sub(r"ref: \d+", "ref: 99999999999999999999999", text, count=1))
    assert _assert_no_crash(tree, doc) == "located"


def test_a_file_that_is_not_utf8(tree):
    assert _assert_no_crash(tree, _one(tree, "ring.yaml", b"\x89PNG\r\n\x1a\n" + random.Random(1).randbytes(50))) \
        == "located"
