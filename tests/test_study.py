"""Study files of ``nwn sensitivity`` and ``nwn search``: validation with located errors, metrics, objectives.

The shipped studies (``circuits/neurowalknet/studies/``) must load and resolve against the
packaged circuit; bad files give every problem with its ``file:line:col``.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from nwn.study.document import Metric, Term, load_study, parameter_label
from nwn.study.evaluate import metric_value, study_context
from nwn.study.objective import objective
from nwn_dsl.errors import CircuitError

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "circuits" / "neurowalknet" / "studies"

GOOD = """nwn_study: 1
study: t
description: a test study
runs:
  kn: {experiment: knebel_all, duration: 10}
  walk: {velocity: [30, 15], duration: 5}
parameters:
  R5iD: {low: 0.1, high: 0.3}
  pep[FL,HR]: {low: 4, high: 8}
metrics:
  period: {run: kn, path: deafferented.legs.FL.depressor.period_mean}
  contra: {run: walk, path: gait.contralateral_phase.FR/FL, circular: true}
sensitivity: {method: morris, trajectories: 2}
search:
  trials: 4
  objective:
    - {metric: contra@30, target: 0.5}
    - {metric: period, at_most: 6}
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("name", ["gait_sensitivity", "fig8d_search", "s4_hr_least_coupled"])
def test_the_shipped_studies_load_and_resolve(name):
    path = STUDIES / f"{name}.yaml"
    study = load_study(path)
    ctx = study_context(study, path)
    assert study.study == name and ctx.circuit.name == "hexapod.yaml"
    assert (study.sensitivity is not None) == (name == "gait_sensitivity")
    assert set(ctx.specs) | set(ctx.figures) == set(study.runs)


def test_a_good_study_has_outputs_per_velocity(tmp_path):
    study = load_study(_write(tmp_path, GOOD))
    assert study.output_names() == ["period", "contra@30", "contra@15"]
    assert parameter_label("pep[FL,HR]") == ("pep", ("FL", "HR"))
    ctx = study_context(study, tmp_path / "study.yaml")
    assert ctx.specs["kn"].experiment == "knebel_all" and ctx.specs["walk"].velocity is None


@pytest.mark.parametrize(("edit", "message", "line"), [
    (("trajectories: 2", "trajectores: 2"), r"unknown key 'trajectores' \(did you mean 'trajectories'\?\)", 13),
    (("low: 0.1, high: 0.3", "low: 0.3, high: 0.1"), "low must be below high", 8),
    (("run: kn,", "run: nope,"), "metric period: unknown run 'nope'; runs: kn, walk", 11),
    (("metric: contra@30", "metric: contra@40"), "unknown metric output 'contra@40'", 17),
    (("kn: {experiment: knebel_all, duration: 10}", "kn: {figure: fig8, duration: 10}"),
     "a figure's runs come from figures.yaml; drop duration", 5),
    (("pep[FL,HR]:", "pep[FL,,HR]:"), "a parameter is NAME or NAME", 9),
])
def test_bad_study_files_are_located(tmp_path, edit, message, line):
    path = _write(tmp_path, GOOD.replace(*edit))
    with pytest.raises(CircuitError) as err:
        load_study(path)
    found = [p for p in err.value.problems if p.location.line == line and p.location.file == str(path)]
    assert found and any(__import__("re").search(message, p.message) for p in found), str(err.value)


def test_unknown_parameters_and_legs_are_located(tmp_path):
    path = _write(tmp_path, GOOD.replace("R5iD:", "R5iDD:").replace("pep[FL,HR]", "pep[FL,XX]"))
    with pytest.raises(CircuitError) as err:
        study_context(load_study(path), path)
    text = str(err.value)
    assert f"{path}:8:" in text and "did you mean 'R5iD'" in text
    assert f"{path}:9:" in text and "unknown leg(s) XX" in text


def test_a_missing_block_names_the_command(tmp_path):
    path = _write(tmp_path, GOOD.split("sensitivity:")[0])
    with pytest.raises(CircuitError, match="no 'search:' block"):
        load_study(path, require="search")


def test_metric_values_indicators_and_circular_phases():
    summary = {"gait": {"gait_class": "tetrapod", "contralateral_phase": {"FR/FL": 0.95}, "legs": {"FL": {}}}}
    assert metric_value(Metric(run="w", path="gait.gait_class", equals="tetrapod"), summary, "t") == 1.0
    phase = Metric(run="w", path=["gait", "contralateral_phase", "FR/FL"], circular=True, center=0.0)
    assert metric_value(phase, summary, "p") == pytest.approx(-0.05)
    absent: dict = {}
    assert math.isnan(metric_value(Metric(run="w", path="gait.legs.FL.period_mean"), summary, "T", absent))
    assert absent["T"].at == "gait.legs.FL.period_mean"
    with pytest.raises(CircuitError, match="is 'tetrapod', not a number"):
        metric_value(Metric(run="w", path="gait.gait_class"), summary, "g")


def test_the_objective_sums_weighted_costs(tmp_path):
    study = load_study(_write(tmp_path, GOOD))
    value, parts = objective(study, {"contra@30": 0.9, "period": 7.0}, {})
    assert [p["cost"] for p in parts] == [pytest.approx(0.4), pytest.approx(1.0)] and value == pytest.approx(1.4)
    value, parts = objective(study, {"contra@30": float("nan"), "period": 5.0}, {})
    assert value == study.search.missing  # unmeasurable costs `missing`, a bound that holds costs 0
    term = Term(metric="a", below=["b", "c"], margin=0.1)
    assert term.label == "a below b, c"
