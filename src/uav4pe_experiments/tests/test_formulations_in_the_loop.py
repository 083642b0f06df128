"""Formulations and policies in the headless mission: the navigation report the policies observe, the tabular
and energy formulations in flight, the search tree in the run log, the sim-vision campaign mode, and the
side-by-side success comparison."""
import json
import math

import pytest

from uav4pe_experiments import campaign, mission_success, sim_cli
from uav4pe_experiments.simulator import run_mission
from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.formulation import NavigationReport
from uav4pe_navigation.runlog import read_jsonl


class ReportingPolicy:
    """Explores and keeps every report it is given."""

    def __init__(self):
        self.reports = []

    def reset(self):
        self.reports.clear()

    def act(self):
        return 2, {"tree_queries": 0}

    def observe(self, action, observation):
        raise AssertionError("a policy with observe_report is given the report")

    def observe_report(self, action, report):
        assert action == 2
        self.reports.append(report)


def test_a_policy_with_observe_report_sees_what_the_navigation_reports():
    policy = ReportingPolicy()
    result = run_mission("explorer", "map-16A", 0, policy=policy, max_run_time_s=120, vision=True)
    reports = policy.reports
    assert len(reports) == 11 and all(isinstance(r, NavigationReport) for r in reports)
    # what the ROS node publishes after the tick before each decision: decision k at 10 k s sees the tick at 10 k - 0.2
    assert [r.mission_time_s for r in reports] == pytest.approx([10 * k - 0.2 for k in range(1, 12)])
    assert reports[0].flight_state in (0, 1, 2) and reports[-1].flight_state == 2
    batteries = [r.battery_fraction for r in reports]
    assert batteries == sorted(batteries, reverse=True) and 0.78 < batteries[-1] < 0.85  # 600 s endurance
    explored = [r.explored_fraction for r in reports]
    assert explored == sorted(explored) and explored[-1] > 0.1
    assert reports[-1].target_found == bool(result.targetFound) and reports[-1].surface_type in (0, 1, -3)


def test_the_tabular_file_flies_the_published_mission():
    published = run_mission("conf7.1", "map-16AD", 3, max_run_time_s=300).to_record()
    tabular = run_mission("tabular-uav4pe", "map-16AD", 3, max_run_time_s=300).to_record()
    for record in (published, tabular):
        record.pop("timing")
        record.pop("conf")
    assert tabular == published


def test_the_energy_formulation_flies_and_logs_its_belief():
    result = run_mission("uav4pe-energy", "map-16BD", 1, max_run_time_s=150)
    assert result.actionsCount[2] >= 13 and result.emergencyLandings == 0 and result.unsafeEvents == 0
    decisions = [e for e in result.events if e["event"] == "decision"]
    assert len(decisions) == 15 and decisions[0]["tree_queries"] == 1000
    detail = decisions[-1]["belief_detail"]
    assert detail["target_found"] in (0.0, 1.0) and 0.7 < detail["battery_mean"] < 0.8
    assert math.isclose(sum(decisions[-1]["belief"]), 1.0)


def test_the_cli_writes_each_decisions_search_tree_to_the_event_log(tmp_path, capsys):
    assert sim_cli.main(["--conf", "conf7.1", "--map", "map-16A", "--max-run-time", "30", "--out", str(tmp_path),
                         "--log-tree", "2"]) == 0
    capsys.readouterr()
    events = read_jsonl(tmp_path / "conf7.1_map-16A_seed0_30s.events.jsonl")  # the run length is in the name
    decisions = [e for e in events if e["event"] == "decision"]
    assert len(decisions) == 3
    for event in decisions:
        tree = event["tree"]
        assert tree["visits"] == 1000 and sum(a["visits"] for a in tree["actions"]) == 1000
        assert [a["value"] for a in tree["actions"]] == pytest.approx(
            [None if math.isnan(v) else v for v in event["root_values"]])
        for action in tree["actions"]:
            for child in action.get("children", []):
                assert "children" not in child["actions"][0]  # two levels, no deeper
    plain = tmp_path / "plain"
    assert sim_cli.main(["--conf", "conf7.1", "--max-run-time", "30", "--out", str(plain)]) == 0
    assert all("tree" not in e for e in read_jsonl(plain / "conf7.1_map-16A_seed0_30s.events.jsonl"))


def test_the_sim_vision_campaign_mode_runs_the_camera_in_the_loop(tmp_path):
    assert "sim-vision" in campaign.MODES
    spec = campaign.RunSpec("sim-vision", "simulation", "conf0", "", ".yaml", "map-16A", 0, 5, 40.0, "x")
    record, log = campaign.MODES["sim-vision"].resolve()(spec, load_config("conf0"), "map-16A", tmp_path)
    assert record["navigationSettings"] == "navigation+vision" and "vision_s" in record["timing"]
    assert log.is_file()


def _result(folder, conf, map_name, index, explored=True, target=1, emergencies=0, unsafe=0, time_s=400.0):
    path = folder / conf / map_name / ("%s_logRun_N%d_result.json" % (map_name, index))
    path.parent.mkdir(parents=True, exist_ok=True)
    mission = dict(conf=conf, map=map_name, fullyExplored=explored, targetFound=target, unsafeEvents=unsafe,
                   emergencyLandings=emergencies, missionTime_s=time_s)
    path.write_text(json.dumps({"mission": mission}))


def test_wilson_intervals_and_fishers_test():
    assert mission_success.wilson_interval(8, 48) == pytest.approx((0.0870, 0.2958), abs=1e-4)
    assert mission_success.wilson_interval(48, 48) == pytest.approx((0.9259, 1.0), abs=1e-4)
    assert mission_success.wilson_interval(0, 12) == pytest.approx((0.0, 0.2425), abs=1e-4)
    assert mission_success.fisher_exact_p(3, 3, 0, 3) == pytest.approx(0.1, abs=1e-9)


def test_the_comparison_counts_strict_successes_by_configuration(tmp_path, capsys):
    for i in range(4):
        _result(tmp_path, "base", "map-16A", i, explored=i == 0, emergencies=int(i > 0))
        _result(tmp_path, "new", "map-16A", i)
    _result(tmp_path, "new", "map-16B", 0, unsafe=1)
    out = tmp_path / "report.md"
    assert mission_success.main([str(tmp_path), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text == out.read_text()
    assert "| base | 4 | 1 | 25.0 % | [4.6, 69.9] % | 1 | 4 | 3 | 0 | 3 | 400 s |" in text
    assert "| new | 5 | 4 | 80.0 % | [37.6, 96.4] % | 5 | 5 | 0 | 1 | 0 | 400 s |" in text
    assert "- new vs base: success 80.0 % [37.6, 96.4] % vs 25.0 % [4.6, 69.9] % (ratio 3.20;" in text
    assert mission_success.main([str(tmp_path), "--by-map"]) == 0
    assert "| new | map-16B | 1 | 0 | 0.0 % |" in capsys.readouterr().out


def test_the_comparison_rejects_bad_input_in_one_line(tmp_path, capsys):
    assert mission_success.main([str(tmp_path / "missing")]) == 2
    assert capsys.readouterr().err.strip().endswith("missing: not a folder")
    assert mission_success.main([str(tmp_path)]) == 2
    assert "not a campaign data folder" in capsys.readouterr().err
    bad = tmp_path / "x" / "m_result.json"
    bad.parent.mkdir()
    bad.write_text('{"mission": {"conf": "a"}}')
    out = tmp_path / "never.md"
    assert mission_success.main([str(tmp_path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "m_result.json: result file lacks key 'map'" in err[0] and not out.exists()


def test_a_malformed_formulation_is_one_line_and_nothing_written(tmp_path, capsys):
    shipped = load_config("tabular-uav4pe").source
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(shipped).read().replace("Explore:      [0.01, 0.05, 0.90, 0.01, 0.03]",
                                                "Explore:      [0.01, 0.05, 0.90, 0.01]", 1))
    out = tmp_path / "out"
    assert sim_cli.main(["--conf", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["uav4pe-sim: error: %s:16: key 'formulation.parameters.T.Explore': row has 4 entries, expected 5 "
                   "(Landed, Hovering, Exploring, Inspecting, Landing)" % bad]
    assert not out.exists()
