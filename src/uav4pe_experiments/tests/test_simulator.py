"""The headless mission simulator: the conf0 baseline, determinism, result and event files, bad input."""
import json
import os

import pytest

from uav4pe_environments.maps import MapError
from uav4pe_experiments import sim_cli
from uav4pe_navigation.metrics import SCHEMA_VERSION
from uav4pe_navigation.runlog import read_jsonl
from uav4pe_experiments.simulator import SimulationError, run_mission
from uav4pe_navigation.config import ConfigError


class ConstantPolicy:
    """A test policy sending one action at every decision."""

    def __init__(self, action):
        self.action = action
        self.observations = []

    def reset(self):
        self.observations.clear()

    def act(self):
        return self.action, {"tree_queries": 0}

    def observe(self, action, observation):
        assert action == self.action
        self.observations.append(observation)


def test_always_explore_as_run_needs_about_as_many_commands_as_2022():
    # 2022 simulation conf0 runs on map-16BD took 46..49 commands (mean 48.5).
    result = run_mission("conf0", "map-16BD", 0, policy=ConstantPolicy(2), max_run_time_s=720,
                         navigation="navigation_as_run")
    assert result.endReason == "explored_and_landed" and result.fullyExplored
    assert result.exploredArea == 100.0 and result.targetFound == 1 and result.takeoffsCount == 1
    assert 44 <= result.actionsTotal <= 54
    assert result.actionsCount == [0, 0, result.actionsTotal, 0, 0]
    assert result.actionsToFullExploration in (result.actionsTotal - 1, result.actionsTotal)
    assert result.unsafeEvents == 0 and result.emergencyLandings == 0 and result.lowestBattery == 0.58
    assert result.timeToTarget_s < result.timeToFullExploration_s < result.missionTime_s


def test_planner_conf0_and_observations_follow_the_flight_state(tmp_path):
    result = run_mission("conf0", "map-16A", 3, out_dir=tmp_path, navigation="navigation")
    assert set(result.actionSequence) == {2} and result.fullyExplored
    policy = ConstantPolicy(1)
    run_mission("conf0", "map-16A", 0, policy=policy, max_run_time_s=60, decision_period_s=2.0)
    # a decision every 2 s: LANDED while the take-off runs (delay 3 s + climb), then HOVERING
    assert policy.observations[:2] == [0, 0] and set(policy.observations[3:]) == {1}
    assert len(policy.observations) == 29


def test_result_and_event_files(tmp_path):
    result = run_mission("conf7.1", "map-16AD", 1, out_dir=tmp_path, max_run_time_s=120)
    names = sorted(os.listdir(tmp_path))
    assert names == ["conf7.1_map-16AD_seed1_120s.events.jsonl", "conf7.1_map-16AD_seed1_120s.result.json"]
    record = json.loads((tmp_path / names[1]).read_text())
    assert record["schema_version"] == SCHEMA_VERSION and record["conf"] == "conf7.1"
    assert record["actionsTotal"] == len(record["actionSequence"]) == 12
    assert sum(record["actionsCount"]) == 12 and record["eventLog"] == names[0]
    assert record["treeQueriesTotal"] == 12 * 1000
    assert record["endReason"] == "max_run_time" and record["missionTime_s"] == 120.0
    for key in ("targetFound", "exploredArea", "takeoffsCount", "flightTime_s", "pathLength_m", "lowestBattery",
                "emergencyLandings", "timeToTarget_s", "timeToFullExploration_s", "unsafeEvents", "timing"):
        assert key in record
    events = read_jsonl(tmp_path / names[0])
    kinds = {e["event"] for e in events}
    assert {"run_start", "decision", "command", "state", "run_end"} <= kinds
    assert sum(e["event"] == "command" for e in events) == 12
    assert all(events[i]["t"] <= events[i + 1]["t"] for i in range(len(events) - 1))
    assert result.to_record()["actionSequence"] == record["actionSequence"]


def test_same_seed_same_result_and_different_seeds_differ():
    def record(seed):
        data = run_mission("conf7.1", "map-16B", seed, max_run_time_s=200).to_record()
        data.pop("timing")
        return data
    first = record(5)
    assert record(5) == first
    assert any(record(s)["actionSequence"] != first["actionSequence"] for s in (6, 7))


def test_battery_emergency_during_a_long_hover():
    result = run_mission("hover", "map-16A", 0, policy=ConstantPolicy(1), max_run_time_s=720)
    assert result.emergencyLandings == 1 and result.takeoffsCount == 1
    assert 0.05 < result.lowestBattery <= 0.10
    assert result.unsafeEvents == 0
    kinds = [e["event"] for e in result.events]
    assert kinds.index("emergency_landing") < kinds.index("emergency_landing_completed")


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(seed=-1), SimulationError, "seed must be a non-negative integer"),
    (dict(max_run_time_s=-5.0), SimulationError, "max run time must be a positive number"),
    (dict(map_name="map-99"), MapError, "unknown map 'map-99'"),
    (dict(conf="conf99"), ValueError, "conf99"),
    (dict(navigation="warp"), ConfigError, "unknown navigation settings 'warp'"),
])
def test_bad_input_leaves_no_files(tmp_path, kwargs, error, message):
    args = dict(conf="conf7.1", map_name="map-16A", seed=0, out_dir=tmp_path / "out")
    args.update(kwargs)
    with pytest.raises(error, match=message):
        run_mission(**args)
    assert not (tmp_path / "out").exists()


def test_cli_runs_the_main_job_and_rejects_bad_input(tmp_path, capsys):
    assert sim_cli.main(["--conf", "conf0", "--map", "map-16B", "--seed", "2", "--out", str(tmp_path),
                         "--max-run-time", "60"]) == 0
    out = capsys.readouterr().out
    assert "conf0 on map-16B, seed 2" in out and "max_run_time" in out
    assert (tmp_path / "conf0_map-16B_seed2_60s.result.json").is_file()
    assert sim_cli.main(["--map", "nowhere", "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown map 'nowhere'" in err[0]
    assert not (tmp_path / "bad").exists()
    with pytest.raises(SystemExit) as exit_info:
        sim_cli.main(["--seed", "-3"])
    assert exit_info.value.code == 2
    assert capsys.readouterr().err == "uav4pe-sim: error: argument --seed: must be >= 0, got -3\n"
    with pytest.raises(SystemExit):
        sim_cli.main(["--max-run-time", "-720"])
    assert capsys.readouterr().err.count("\n") == 1


def test_planner_step_limit_and_default_run_time(monkeypatch):
    from types import SimpleNamespace

    from uav4pe_experiments import simulator
    from uav4pe_navigation import mission_setup
    config = SimpleNamespace(name="tiny", n_steps=3, max_run_time_s=[30.0, 60.0])
    monkeypatch.setattr(mission_setup, "load_config", lambda conf: config)
    monkeypatch.setattr(simulator, "make_policy", lambda conf, seed: ConstantPolicy(1))
    result = simulator.run_mission("tiny", "map-16A", 0)
    assert result.maxRunTime_s == 60.0 and result.missionTime_s == 60.0
    assert result.actionSequence == [1, 1, 1]


def test_command_timing_puts_the_first_command_late_and_the_rest_on_the_planners_grid():
    import dataclasses

    from uav4pe_navigation.config import CommandTiming, load_navigation_config
    as_run = load_navigation_config("navigation_as_run")
    result = run_mission("conf0", "map-16A", 0, policy=ConstantPolicy(1), max_run_time_s=60, navigation=as_run)
    times = [e["t"] for e in result.events if e["event"] == "command"]
    start, delay = as_run.command_timing.start_s, as_run.command_timing.first_delay_s
    assert times == pytest.approx([start + delay] + [start + 10.0 * k for k in range(1, len(times))])
    assert times[-1] < 60 <= times[-1] + 10
    with pytest.raises(SimulationError, match="first_delay_s .* must be shorter than the decision period"):
        run_mission("conf0", "map-16A", 0, policy=ConstantPolicy(1), max_run_time_s=60,
                    navigation=dataclasses.replace(as_run, command_timing=CommandTiming(0.0, 10.0)))
