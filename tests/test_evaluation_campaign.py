"""A short campaign (PD and PID, ideal sensors, a one-factor sweep): grades, ranks, the cache."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from puma_tools.evaluation import cases
from puma_tools.evaluation.cache import CaseCache, case_key
from puma_tools.evaluation.campaign import (
    Campaign,
    CampaignError,
    check_jobs,
    payload_totals,
    run_campaign,
)
from puma_tools.evaluation.cases import Case, CaseError, Settings, cases_of, run_case
from puma_tools.evaluation.grading import payload_grade
from puma_tools.evaluation.montecarlo import CriterionSpread, _arm_points
from puma_tools.evaluation.report import campaign_json, write_report

SHORT = Settings(sensors="ideal", factors=(2.0,))


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("evaluate-cache")


@pytest.fixture(scope="module")
def campaign(cache_dir: Path) -> Campaign:
    return run_campaign(["pd", "pid"], SHORT, jobs=1, cache_dir=cache_dir)


def test_pid_earns_more_points_than_pd_and_ranks_first(campaign: Campaign) -> None:
    by_law = {r.law: r for r in campaign.laws}
    pd, pid = by_law["pd"], by_law["pid"]
    assert pd.points is not None and pid.points is not None
    assert pid.points > pd.points
    assert (pid.rank, pd.rank) == (1, 2)
    assert (pid.thesis_rank, pd.thesis_rank) == (1, 2)  # the thesis: 31 against 15
    assert pid.grades is not None and pd.grades is not None
    # PD's standard peak 0.298 rad on joint 2 (> 0.1): transient 3; PID's 0.0108: 2.
    assert (pd.grades.transient, pid.grades.transient) == (3, 2)
    # PD leaves joint 2 sagging under gravity: static 3.
    assert pd.grades.static == 3
    assert pid.grades.static < pd.grades.static


def test_the_payload_is_graded_on_the_payload_runs_error_after_the_load_with_the_added_beside(
    campaign: Campaign,
) -> None:
    pd = next(r for r in campaign.laws if r.law == "pd")
    totals = pd.figures["payload_totals_rad"]
    assert pd.figures["payload_total_rad"] == totals["after_load"]
    assert pd.grades is not None and pd.grades.payload == payload_grade(totals["after_load"])
    # Identical runs up to t = 3 s, then joint 2 (gravity) sags most under the 2.5 kg mass.
    assert totals["added"][1] > totals["added"][0] > 0.0
    # PD's own error after the load (its sag under gravity and the load) is more than the
    # part the load adds, and less than the payload run's whole error summed (its e_total / h).
    whole = pd.tests["payload"]["total_error_rad_s"][1] / 0.005
    assert totals["added"][1] < totals["after_load"][1] < whole


def test_a_campaign_of_one_thesis_law_reports_its_correlation_as_undefined(
    campaign: Campaign, tmp_path: Path,
) -> None:
    one = Campaign(campaign.settings, [r for r in campaign.laws if r.law == "pid"],
                   campaign.unevaluated_rows, 6, 0, 6, 0.0)
    text = write_report(one, tmp_path / "one", figures=False).read_text("utf-8")
    assert "correlation of the points undefined (fewer than two laws with a row" in text


def test_laws_tied_on_an_arm_are_both_first_there_whatever_their_names(
    campaign: Campaign,
) -> None:
    pid = next(r for r in campaign.laws if r.law == "pid")
    twin = dataclasses.replace(pid, law="another_pid")  # ranks first by name alone
    assert pid.grades is not None

    def spread() -> CriterionSpread:
        return CriterionSpread("transient", 0.01, pid.grades.transient if pid.grades else None,
                               values=[0.01, 0.01], grades=[2, 2])

    pd = next(r for r in campaign.laws if r.law == "pd")
    points = _arm_points([pid, twin, pd], {r.law: {"transient": spread()}
                                            for r in (pid, twin, pd)}, 2)
    assert points["another_pid"].ranks == [1, 1] and points["pid"].ranks == [2, 2]
    assert points["pid"].as_dict()["first_share"] == 1.0  # tied first on both arms
    assert points["pd"].as_dict()["first_share"] == 0.0


def test_the_two_payload_readings_on_made_up_traces() -> None:
    h = 0.005
    standard = np.full((1201, 3), 0.01)  # 6 s from the run's start, every h
    payload = standard.copy()
    payload[600:] += [0.0, 0.002, 0.0]  # the load at t = 3 s: sample 600 on
    payload[599] = 7.0  # before the load: in neither reading's sum as a payload run's error
    totals = payload_totals({"error_trace_rad": standard.tolist(), "h": h},
                            {"error_trace_rad": payload.tolist(), "h": h})
    assert totals["after_load"] == pytest.approx([601 * 0.01, 601 * 0.012, 601 * 0.01])
    assert totals["added"] == pytest.approx([6.99, 601 * 0.002 + 6.99, 6.99])


def test_every_disagreement_names_its_criterion(campaign: Campaign) -> None:
    for law in campaign.laws:
        assert law.thesis is not None and law.grades is not None
        ours, theirs = law.grades.as_dict(), law.thesis.grades.as_dict()
        differing = [c for c in ours if ours[c] != theirs[c]]
        assert [d.split(":")[0] for d in law.disagreements if not d.startswith("rank")] == (
            differing
        )


def test_pds_payload_grade_is_the_theses(campaign: Campaign) -> None:
    # The thesis's PD total 0.829 / 6.7 / 0.721 is grade 4 (6.7 > 3.5); ours, the added error
    # summed over the samples, is far above 3.5 rad on joint 2 (gravity sag): grade 4 too.
    pd = next(r for r in campaign.laws if r.law == "pd")
    assert pd.grades is not None and pd.thesis is not None
    assert pd.grades.payload == pd.thesis.grades.payload == 4


def test_a_second_campaign_computes_nothing(campaign: Campaign, cache_dir: Path) -> None:
    again = run_campaign(["pd", "pid"], SHORT, jobs=1, cache_dir=cache_dir)
    assert (again.computed, again.cached) == (0, campaign.cases)
    assert campaign.computed == campaign.cases
    assert campaign_json(again)["laws"] == campaign_json(campaign)["laws"]


def test_the_cache_key_changes_with_the_inputs_and_the_code(tmp_path: Path) -> None:
    a = Case("pd", "standard", SHORT)
    b = Case("pd", "standard", Settings(sensors="hardware", factors=(2.0,)))
    assert case_key(a, "v1") != case_key(b, "v1")
    assert case_key(a, "v1") != case_key(a, "v2")
    # The step cost does not depend on the sensors; the sweep depends on its factors.
    assert case_key(Case("pd", "cost", SHORT), "v") == case_key(Case("pd", "cost", b.settings),
                                                              "v")
    wide = Settings(factors=(2.0, 5.0))
    assert case_key(Case("pd", "robustness", SHORT), "v") != case_key(
        Case("pd", "robustness", wide), "v")
    cache = CaseCache(tmp_path, version="v1")
    cache.put(a, {"error": "pd/standard: it broke"})  # errors are not kept
    assert cache.get(a) is None
    cache.put(a, {"peak_error_rad": [1.0, 2.0, 3.0]})
    assert cache.get(a) == {"peak_error_rad": [1.0, 2.0, 3.0]}
    assert CaseCache(tmp_path, version="v2").get(a) is None


def test_only_laws_with_an_internal_model_get_the_mismatch_case() -> None:
    assert "mismatch" not in [c.test for c in cases_of("pid", SHORT)]


def test_a_case_that_raises_is_reported_not_fatal(monkeypatch: pytest.MonkeyPatch) -> None:
    assert "error" not in run_case(Case("pd", "setpoint", SHORT))

    def broken(options: object, **_: object) -> None:
        raise ValueError("the law fell over")

    monkeypatch.setattr(cases, "run_offline", broken)
    result = run_case(Case("pd", "setpoint", SHORT))
    assert result["error"] == "pd/setpoint: ValueError: the law fell over"
    # A campaign over it reports the law as failed instead of stopping.
    failed = run_campaign(["pd"], SHORT)
    assert failed.laws[0].grades is None and failed.laws[0].errors


def test_bad_settings_are_refused_naming_the_value() -> None:
    with pytest.raises(CampaignError, match="unknown control law 'nope'"):
        run_campaign(["pd", "nope"], SHORT)
    with pytest.raises(CampaignError, match="got 0"):
        check_jobs(0)
    with pytest.raises(CaseError, match="unknown model 'wobbly'"):
        Settings(model="wobbly")
    with pytest.raises(CaseError, match="offline only"):
        Settings(sensors="ideal", graph=True)
    with pytest.raises(CaseError, match="> 1"):
        Settings(factors=(0.5,))
    with pytest.raises(CaseError, match="--model identified is an offline arm"):
        Settings(sensors="hardware", graph=True, model="identified")


def test_section_8_5_on_the_identified_arm_ranks_the_str_above_pid(tmp_path: Path) -> None:
    # Thesis §8.5: on the identified time-varying model "the STR performs best ... the PID is
    # the least efficient". Ours (hardware words): explicit STR 29 points, PID 26.
    identified = Settings(sensors="hardware", model="identified", factors=(2.0,))
    campaign = run_campaign(["pid", "str_explicit"], identified, jobs=1, cache_dir=tmp_path)
    ranks = {r.law: r.rank for r in campaign.laws}
    assert ranks == {"str_explicit": 1, "pid": 2}


def test_the_report_holds_both_tables_the_disagreements_and_the_figures(
    campaign: Campaign, tmp_path: Path
) -> None:
    report = write_report(campaign, tmp_path, figures=True).read_text("utf-8")
    assert "Order of merit, ours beside the thesis's" in report
    assert "| 1 | `pid` |" in report and "PID (fixed) | 3 3 2 1 1 2 | 31" in report
    assert "## Disagreements with the thesis" in report
    assert "Thesis rows with no registered law" in report or len(campaign.unevaluated_rows) == 0
    assert (tmp_path / "figures" / "payload-pd.png").stat().st_size > 10_000
    json.dumps(campaign_json(campaign), allow_nan=False)  # strict JSON
