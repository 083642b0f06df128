"""Replay of the 2022 runs: the log reader, and the shipped sample of 2022 logs replayed with the as-run settings
(the simulation runs must still match the logs command by command); bad logs are skipped and counted."""
import dataclasses
import gzip
import json
import re
import shutil

import pytest

from uav4pe_environments.vocabulary import Action
from uav4pe_experiments import cli, navlog, paths, replay
from uav4pe_navigation.config import load_navigation_config

SAMPLE = paths.navigation_log_sample_dir()
SHORT = "simulation/conf12/Exp-22-09-21T22-43-48/map-16B/map-16B_logRun_N0_.txt.gz"

HEADER = ("Using Map: map-16A\nPath published\nSimulator topics loaded\nRequest arm_disarm Result: False.\n"
          "Waiting for spar...\nwaiting for command\n")


def test_log_reader_splits_glued_messages_and_rebuilds_the_explored_cells():
    text = HEADER + (
        "received: Explore\nRequest arm_disarm Result: False.\nTakeoff in progress...\nTake-off complete!\n"
        "Moving to un-explored cell: [7, 7]\nExplored: 0.0 %\nReached cell [0.25, 0.25, 1.2, 0.0]\n"
        "XXXXXXXXXXXXXXXX\nMoving to un-explored cell: [6, 7]received: Explore\nExplored: 0.0 %\n"
        "Reached cell [0.5, 0.25, 1.2, 0.0]\nX..T.......\x00...X\nreceived: InspectReached cell [0.5, 0.5, 1.2, 0.0]\n"
        "received: Land\nGoing to a safe zone... explore_state, Skipping command. Spar state: 4.\nLanding...\n"
        "Landed.\nNavigation stopped\n")
    run = navlog.parse_log_text(text, "x/simulation/conf0/Exp-1/map-16A/map-16A_logRun_N0_.txt")
    assert run.actions == [Action.EXPLORE, Action.EXPLORE, Action.INSPECT, Action.LAND]
    first, second, inspect, land = run.commands
    assert first.takeoffs == 1 and first.moves == [(7, 7), (6, 7)] and first.reached == [(7, 7)]
    assert first.newly_explored == [] and second.explored_before == 0
    assert second.newly_explored == [(6, 7)] and inspect.explored_before == 1 and inspect.newly_explored == [(6, 6)]
    assert land.skipped_goals == 1 and land.landings == 1 and land.steps[0] == "going_to_safe_cell"
    assert run.explored_final == 2 and run.place == ("simulation", "conf0", "Exp-1") and run.lines == 24


@pytest.mark.parametrize("text, message", [
    (HEADER + "received: Explore\nMoving to un-explored cell: [7, 7]\nExplo", r"x\.txt:9: the last line has no end"),
    (HEADER + "received: Explore\nMoving to un-explored cell: [7, 7]\n", r"x\.txt:8: the log ends without "
                                                                          r"'Navigation stopped'"),
    (HEADER + "received: Explore\nPlanner says: go\nNavigation stopped\n", r"x\.txt:8: 'Planner says: go' is not "
                                                                         r"a message of the 2022 navigation log"),
    ('{"t": 0.0, "event": "run_start"}\n', r"x\.txt:1: does not start with 'Using Map: <map>'"),
    (HEADER.replace("map-16A", "map-99") + "Navigation stopped\n", r"x\.txt:1: unknown map 'map-99'"),
    (HEADER + "Navigation stopped\n", r"x\.txt:7: no command was received"),
])
def test_bad_logs_name_the_file_and_line(text, message):
    with pytest.raises(navlog.NavigationLogError, match=message):
        navlog.parse_log_text(text, "x.txt")


@pytest.fixture(scope="module")
def sample_replay(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay")
    assert cli.main(["replay", str(SAMPLE), "--out", str(out), "--quiet"]) == 0
    return out


def _records(out):
    return {str(p.relative_to(out / "runs")): json.loads(p.read_text()) for p in (out / "runs").rglob("*.json")}


def test_the_sample_simulation_runs_match_their_logs_command_by_command(sample_replay):
    # the default timing: each command where the log received it among the navigation's steps, nothing fitted
    summary = json.loads((sample_replay / "summary.json").read_text())
    assert summary["timing"] == "log-order" and summary["skipped"] == 0 and summary["runs"] == 8
    by_type = {row["type"]: row for row in summary["by_type"]}
    assert set(by_type) == {"simulation", "emulation"} and by_type["emulation"]["runs"] == 2
    simulation = by_type["simulation"]
    assert simulation["runs"] == 6
    # five of the six stay within a cell at every command and at the end; the conf7.1 run parts from its log at its
    # 12th command (the path after an Inspect) and ends 39 cells off
    assert simulation["every_command_within"] == simulation["final_within"] == 5
    assert simulation["takeoffs_equal"] == simulation["landings_equal"] == 6
    assert {row["conf"] for row in summary["by_type_conf"] if row["type"] == "simulation"} == \
        {"conf0", "conf1", "conf7.1", "conf8", "conf12"}
    logs = sorted(p.relative_to(SAMPLE) for p in SAMPLE.rglob("*.txt.gz"))
    records = _records(sample_replay)
    for log in logs:
        record = records[str(log)[:-len(".txt.gz")] + ".json"]
        assert record["commands"] == len(record["explored_cells_at_each_command"]["2022"]) - 1
        assert record["fitted_commands"] == 0
        if record["type"] == "simulation":
            if str(log).startswith("simulation/conf7.1/"):
                assert not record["every_command_within_one_cell"]
                assert (record["max_gap_cells"], record["first_gap_command"]) == (39, 12)
            else:
                assert record["every_command_within_one_cell"] and record["max_gap_cells"] <= 1
    assert "| simulation | conf0 | map-16BD | 1 | 1 (100 %) | 1 (100 %) | 1 (100 %) | 1 | 1 |" in \
        (sample_replay / "summary.md").read_text()


def test_the_sample_on_the_planners_grid_fits_the_first_commands_lead(tmp_path):
    assert cli.main(["replay", str(SAMPLE), "--out", str(tmp_path), "--quiet", "--timing", "grid"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["timing"] == "grid" and summary["runs"] == 8
    simulation = next(row for row in summary["by_type"] if row["type"] == "simulation")
    # the first command's lead fitted per run (commands 1 to 8): the conf7.1 and conf8 runs stay within a cell at
    # every command; the other four are 2 cells off from a held-out command on, and only the first conf12 run at
    # its end
    assert simulation["every_command_within"] == simulation["after_fit_within"] == 2
    assert simulation["final_within"] == 5
    assert simulation["takeoffs_equal"] == simulation["landings_equal"] == 6
    off = {"simulation/conf0/": (2, 33), "simulation/conf1/": (2, 24),
           "simulation/conf12/Exp-22-09-21T22-43-48/map-16B/map-16B_logRun_N0_": (2, 54),
           "simulation/conf12/Exp-22-09-21T22-43-48/map-16B/map-16B_logRun_N1_": (2, 23)}
    records = _records(tmp_path)
    for log in sorted(p.relative_to(SAMPLE) for p in (SAMPLE / "simulation").rglob("*.txt.gz")):
        record = records[str(log)[:-len(".txt.gz")] + ".json"]
        assert record["fitted_commands"] == min(replay.FIT_COMMANDS, record["commands"] - 1)
        assert record["first_gap_from_log"]
        expected = next((v for k, v in off.items() if str(log).startswith(k)), None)
        if expected is not None:
            assert not record["every_command_within_one_cell"]
            assert (record["max_gap_cells"], record["first_gap_command"]) == expected
            assert record["first_gap_command"] > replay.FIT_COMMANDS
        else:
            assert record["every_command_within_one_cell"] and record["max_gap_cells"] <= 1


def test_the_earlier_first_gap_estimate_is_kept_as_an_option(tmp_path, sample_replay):
    assert cli.main(["replay", str(SAMPLE), "--out", str(tmp_path), "--quiet", "--timing", "grid",
                     "--first-gap", "estimate"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    simulation = next(row for row in summary["by_type"] if row["type"] == "simulation")
    assert simulation["every_command_within"] == 1 and simulation["final_within"] == 4
    conf12 = [json.loads(p.read_text()) for p in (tmp_path / "runs" / "simulation" / "conf12").rglob("*.json")]
    # one conf12 log starts with Explore and tells the first command's gap; the other takes the folder's median
    assert sorted(r["first_gap_from_log"] for r in conf12) == [False, True]
    assert len({r["first_command_gap_s"] for r in conf12}) == 1
    assert all(r["fitted_commands"] == 0 for r in _records(tmp_path).values())


def test_the_fitted_lead_is_the_best_the_scan_finds_and_inside_what_the_first_segment_allows():
    nav = load_navigation_config("navigation_as_run")
    for log in ("simulation/conf0", "simulation/conf12"):
        for path in sorted((SAMPLE / log).rglob("*.txt.gz")):
            run = navlog.read_log(path)
            low, high = replay._probe_interval(run, nav)
            gap, score = replay.fit_first_gap(run, nav)
            assert low <= gap <= high and score == replay.fit_score(run, gap, nav)[:2]
            if run.commands[0].action != Action.EXPLORE:
                assert (low, high) == (replay.MIN_FIRST_GAP_S, replay.DECISION_PERIOD_S)
            estimate = replay.estimate_first_gap(run, nav)
            for other in [low, high] + ([estimate] if estimate is not None else []):
                assert score <= replay.fit_score(run, other, nav)[:2]


def test_workers_give_the_same_comparisons(tmp_path, sample_replay):
    assert cli.main(["replay", str(SAMPLE), "--out", str(tmp_path), "--quiet", "--workers", "2"]) == 0
    assert _records(tmp_path) == _records(sample_replay)
    assert (tmp_path / "summary.json").read_text() == (sample_replay / "summary.json").read_text()


def test_a_divergence_names_the_command_and_what_each_side_did():
    run = navlog.read_log(SAMPLE / SHORT)
    comparison = replay.replay_run(run)
    record = comparison.to_record()
    divergence = record["first_divergence"]
    assert divergence is not None and divergence["what"] in ("explored_before", "newly_explored", "moves",
                                                             "reached", "takeoffs", "landings")
    assert divergence["2022"] != divergence["replay"] and 0 <= divergence["command"] < record["commands"]
    # with the published execution (a new command takes over at once) the 2022 run is not reproduced
    as_run = load_navigation_config("navigation_as_run")
    published = replay.replay_run(run, dataclasses.replace(as_run, execution="published"))
    assert comparison.every_command_within and not published.every_command_within


def test_bad_logs_are_skipped_counted_and_named_once_each(tmp_path, capsys):
    logs = tmp_path / "logs"
    good = logs / "simulation" / "conf12" / "Exp-22-09-21T22-43-48" / "map-16B"
    good.mkdir(parents=True)
    shutil.copy(SAMPLE / SHORT, good)
    text = gzip.decompress((SAMPLE / SHORT).read_bytes()).decode()
    (good / "map-16B_logRun_N7_.txt").write_text(text[:len(text) // 2].rstrip("\n")[:-3])   # cut mid-line
    (good / "map-16B_logRun_N8_.txt").write_text(text.replace("Landing...", "Landing... (v2)", 1))
    (good / "map-16B_logRun_N9_.txt").write_text(text.replace("Using Map: map-16B", "Using Map: map-17"))
    out = tmp_path / "out"
    assert cli.main(["replay", str(logs), "--out", str(out), "--quiet"]) == 2
    skipped = [line for line in capsys.readouterr().err.splitlines() if line.startswith("skipped: ")]
    assert len(skipped) == 3
    for name, reason in (("N7", "the last line has no end"), ("N8", "is not a message of the 2022 navigation log"),
                         ("N9", "unknown map 'map-17'")):
        line = next(s for s in skipped if name in s)
        assert re.search(r"map-16B_logRun_%s_\.txt:\d+: " % name, line) and reason in line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 1 and summary["skipped"] == 3 and len(summary["skipped_logs"]) == 3
    assert [p.name for p in (out / "runs").rglob("*.json")] == ["map-16B_logRun_N0_.json"]
    assert not list(out.rglob(".*"))


def test_missing_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["replay", str(tmp_path / "nowhere"), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nowhere: no such file or folder" in err[0] and not out.exists()


def _profile(name, actions, explored, replayed=None, folder="sim/conf7.1/Exp-1", map_name="map-16A"):
    return replay.LoggedProfile(name, ("simulation", folder, map_name), tuple(actions), tuple(explored),
                                None if replayed is None else tuple(replayed))


def test_2022_self_agreement_compares_only_what_the_shared_commands_decided():
    E, I = int(Action.EXPLORE), int(Action.INSPECT)
    shared = [E] * 5
    # a and b: the same five commands then different ones; they differ by 2 cells at the start of their 7th
    # command, which their shared commands did not decide, and agree within a cell before it
    a = _profile("a", shared + [E, E], [0, 3, 6, 9, 12, 15, 18, 21], replayed=[0, 3, 6, 9, 12, 15, 18, 21])
    b = _profile("b", shared + [I, I], [0, 3, 7, 9, 12, 16, 16, 16], replayed=[0, 3, 6, 9, 12, 18, 16, 16])
    # c shares the five commands with a and b but is 2 cells from a at the third and 3 from b at the sixth
    c = _profile("c", shared + [I, E], [0, 3, 8, 9, 12, 13, 13, 16])
    # d: another map, never paired; e: the same folder and map but only four commands in common
    d = _profile("d", shared + [E, E], [0, 9, 9, 9, 9, 9, 9, 9], map_name="map-16B")
    e = _profile("e", [E, E, E, E, I, I, I], [0, 3, 6, 9, 12, 12, 12, 12])
    rows = replay.self_agreement([a, b, c, d, e])
    assert len(rows) == 1
    row = rows[0]
    assert row["type"] == "simulation" and row["shared_commands"] == "5-9"
    assert row["pairs"] == 3 and row["pairs_within"] == 1            # a-b within; a-c and b-c are 2 cells apart
    # the replays: a matches its log everywhere; b's is 2 cells off at the start of command 5 (shared-decided)
    assert row["replay_prefixes"] == 4 and row["replay_within"] == 2  # a twice; b never (c has no replay)
    assert row["pairs_within_pct"] == pytest.approx(33.3) and row["replay_within_pct"] == pytest.approx(50.0)


def test_one_trajectory_can_match_only_runs_that_span_two_cells_at_every_command():
    assert replay.best_single_match([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 0, 0]]) == 3
    assert replay.best_single_match([[0, 5], [0, 1], [3, 1], [3, 2]]) == 2
    assert replay.best_single_match([[0, 0], [9, 9]]) == 1 and replay.best_single_match([]) == 0
    # the windows are chosen jointly: the best window at the first command is not the one with most runs
    runs = [[0, 0]] * 3 + [[2, 5]] * 2 + [[4, 5]] * 2   # [0, 2] keeps 5 runs, then 3; [2, 4] keeps 4, then 4
    assert replay.best_single_match(runs) == 4


def test_identical_command_groups_count_what_one_trajectory_and_the_replay_match():
    E = int(Action.EXPLORE)
    runs = [_profile("r%d" % n, [E] * 3, explored, replayed=[1, 2, 4, 6])
            for n, explored in enumerate([[1, 2, 3, 5], [1, 3, 5, 7], [1, 2, 4, 6], [1, 4, 7, 9]])]
    (group,) = replay.identical_command_groups(runs)
    assert group["runs"] == 4 and group["commands"] == 3
    assert group["one_trajectory_can_match"] == 3 and group["replay_matched"] == 3
    assert replay.identical_command_groups(runs[:2]) == []   # fewer than three runs: not a group


# --- commands timed by the log's order -------------------------------------------------------------------------

def test_step_marks_count_a_re_commanded_cell_as_repeats():
    marks = replay.StepMarks()
    seen = []
    for kind, cell in [("takeoff_complete", None), ("moving_to_cell", (7, 7)), ("cell_reached", (7, 7)),
                       ("moving_to_cell", (7, 7)), ("cell_reached", (7, 7)), ("moving_to_cell", (6, 7)),
                       ("goal_skipped", None), ("moving_to_cell", (6, 7)), ("goal_skipped", None)]:
        marks.add(kind, cell)
        seen.append(marks.mark)
    assert seen == [(1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (4, 0), (5, 0), (5, 1), (5, 2)]
    marks.restart()
    marks.add("landing")
    assert marks.mark == (1, 0)
    # a landing between two moves to one cell makes the second a new step
    marks.add("moving_to_cell", (6, 7))
    assert marks.mark == (2, 0)


def test_the_logged_marks_say_where_each_next_command_was_received():
    text = HEADER + (
        "received: Explore\nRequest arm_disarm Result: False.\nTakeoff in progress...\nTake-off complete!\n"
        "Moving to un-explored cell: [7, 7]\nExplored: 0.0 %\nReached cell [0.25, 0.25, 1.2, 0.0]\n"
        "Moving to un-explored cell: [7, 7]\nExplored: 0.0 %\nReached cell [0.25, 0.25, 1.2, 0.0]\n"
        "Moving to un-explored cell: [6, 7]\nreceived: Explore\nExplored: 0.0 %\nReached cell [0.5, 0.25, 1.2, 0.0]\n"
        "received: Land\nGoing to a safe zone... explore_state, Skipping command. Spar state: 4.\nLanding...\n"
        "Landed.\nNavigation stopped\n")
    run = navlog.parse_log_text(text, "x/simulation/conf0/Exp-1/map-16A/map-16A_logRun_N0_.txt")
    # the take-off (2 steps), (7, 7) moved to and reached (2), again (2 repeats), the move to (6, 7): 5 distinct;
    # then its reached line (1); then the landing's four steps
    assert replay.logged_marks(run) == [(5, 0), (1, 0), (4, 0)]


class _Source:
    def __init__(self):
        self.taken = []

    def take(self, now_s, due, observed_state, wait_s):
        assert due
        self.taken.append(now_s)
        return ("decision at %.2f" % now_s,)


def _drive(gate, events, script, until_s, tick_s=0.02):
    """Tick the gate from 0 to ``until_s``; ``script`` maps a tick index to the events that tick's navigation
    update adds (after the gate was asked); a command taken at a tick starts in that tick's update."""
    for index in range(int(round(until_s / tick_s)) + 1):
        now = index * tick_s
        if gate.take(now, False, 0, 0.0):
            events.append({"t": now, "event": "command_started"})
        events.extend(script.get(index, []))


def test_log_order_release_places_each_command_at_the_logged_step_inside_its_window():
    events, source = [], _Source()
    # the log: command 0's segment ends after 2 distinct steps, command 1's after none, command 2's after one
    gate = replay.LogOrderRelease(source, events, [(2, 0), (0, 0), (1, 0), (0, 0)], first_s=1.0, window_s=2.0)
    script = {150: [{"event": "moving_to_cell", "cell": [7, 7]}], 200: [{"event": "cell_reached", "cell": [7, 7]}],
              1250: [{"event": "moving_to_cell", "cell": [6, 7]}], 1350: [{"event": "cell_reached", "cell": [6, 7]}]}
    _drive(gate, events, script, 40.0)
    r = gate.released
    assert r[0] == pytest.approx(1.0)
    # command 0's two steps were done at 4 s and nothing came next: command 1 on the grid of a first command on
    # time, one period after it; command 2 idle, on the grid one period later
    assert r[1] == pytest.approx(11.0) and r[2] == pytest.approx(21.0)
    # command 3 comes after one step of command 2's segment; by its window's start (29 s) our navigation had
    # made two: at the window's start, "ahead"
    assert r[3] == pytest.approx(29.0)
    assert gate.outcomes == ["aligned", "aligned", "ahead"]
    assert source.taken == r


def test_log_order_release_waits_to_the_window_end_for_a_step_that_never_comes():
    events, source = [], _Source()
    gate = replay.LogOrderRelease(source, events, [(3, 0), (0, 0)], first_s=0.5, window_s=2.0)
    _drive(gate, events, {}, 20.0)
    assert gate.released == [pytest.approx(0.5), pytest.approx(10.5)] and gate.outcomes == ["behind"]


def test_log_order_release_goes_just_before_a_step_it_sees_coming():
    events, source = [], _Source()
    gate = replay.LogOrderRelease(source, events, [(0, 0), (0, 0)], first_s=0.0, window_s=2.0,
                                  next_step_s=lambda: 4.0, tick_s=0.02)
    _drive(gate, events, {}, 12.0)
    # command 1 came before any step of the first command's segment: before the step due at 4 s, not on the grid
    assert gate.released == [0.0, pytest.approx(3.98)] and gate.outcomes == ["aligned"]


def test_the_sample_replayed_in_log_order_places_the_commands_and_fits_nothing(sample_replay):
    tmp_path = sample_replay
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["timing"] == "log-order" and summary["runs"] == 8
    records = _records(tmp_path)
    for record in records.values():
        assert record["fitted_commands"] == 0
        assert sum(record["commands_released"].values()) == record["commands"] - 1
    simulation = next(row for row in summary["by_type"] if row["type"] == "simulation")
    released = summary["commands_released"]["simulation"]
    assert released["aligned"] > 3 * (released["ahead"] + released["behind"])
    # conf0 (always Explore): most commands placed at the logged step, and within a cell at every one
    (conf0,) = [r for r in records.values() if r["type"] == "simulation" and r["conf"] == "conf0"]
    assert conf0["commands_released"]["aligned"] > 0.7 * (conf0["commands"] - 1) and conf0["max_gap_cells"] <= 1
    assert simulation["every_command_within"] == simulation["final_within"] == 5
    assert "Commands timed by the log's order" in (tmp_path / "summary.md").read_text()
    # where the paths part, counted against the segments reached up to there
    for row in summary["paths_part"]:
        assert 0 <= row["other_cell"] <= row["parted"] <= row["segments"]
    parted = sum(r["paths_part"] is not None for r in records.values())
    assert sum(row["parted"] for row in summary["paths_part"]) == parted
    rules = summary["takeoff_next_cell_as_strategy"]["simulation"]
    assert 0 <= rules["2022"][0] <= rules["2022"][1] and rules["2022"][1] > 0
    # the same take-offs by approach: a subset of them (a diagonal first move after an approach), per side
    approach = summary["takeoff_by_approach"]["simulation"]
    for side in ("2022", "replay"):
        binned = list(approach[side].values())
        assert binned and sum(n for n, _, _ in binned) <= rules[side][1]
        assert all(0 <= following + axis <= n for n, following, axis in binned)
    assert "by the approach" in (tmp_path / "summary.md").read_text()
    assert set(summary["takeoff_same_situation_2022"]["simulation"]) == {"groups", "cases", "majority",
                                                                        "groups_with_both"}
    assert "## Where the paths part" in (tmp_path / "summary.md").read_text()
    # how often a cell is commanded in a row: every run's moves, per side, summed over the runs; the 2022 side is
    # the log's moves
    simulation_records = [r for r in records.values() if r["type"] == "simulation"]
    for side in ("2022", "replay"):
        for key in ("cell_repeats", "takeoff_first_cell_repeats"):
            summed = {}
            for record in simulation_records:
                for k, n in record[key][side].items():
                    summed[k] = summed.get(k, 0) + n
            assert summary[key]["simulation"][side] == summed
        takeoffs = summary["takeoff_first_cell_repeats"]["simulation"][side]
        assert sum(takeoffs.values()) == sum(n for n, _, _ in approach[side].values())
    for record in simulation_records:
        logged = replay.logged_segments(navlog.read_log(record["source"]))
        histogram = record["cell_repeats"]["2022"]
        assert sum(int(k) * n for k, n in histogram.items()) == sum(len(s.moves) for s in logged) > 0
    assert summary["cell_repeats"]["simulation"]["2022"] != summary["cell_repeats"]["simulation"]["replay"]
    assert "## How often a cell is commanded in a row" in (tmp_path / "summary.md").read_text()


@pytest.mark.parametrize("args, message", [(["--timing", "later"], "--timing"),
                                           (["--timing", "log-order", "--window", "0"], "--window"),
                                           (["--timing", "log-order", "--window", "x"], "--window"),
                                           (["--timing", "grid", "--window", "3"],
                                            "--window applies only with --timing log-order"),
                                           (["--first-gap", "estimate"], "--first-gap applies only with --timing grid"),
                                           (["--timing", "grid", "--members", "2"],
                                            "--members applies only with --timing log-order"),
                                           (["--members", "-1"], "--members")])
def test_bad_timing_options_are_named(tmp_path, capsys, args, message):
    try:
        code = cli.main(["replay", str(SAMPLE), "--out", str(tmp_path / "out"), "--quiet"] + args)
    except SystemExit as stop:
        code = stop.code
    assert code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_where_the_paths_part_counts_a_re_commanded_cell_once():
    E, I = int(Action.EXPLORE), int(Action.INSPECT)
    seg = replay.Segment
    logged = [seg(E, 0, moves=[(7, 7), (7, 7), (6, 7)]), seg(I, 1), seg(E, 1, moves=[(6, 7), (6, 6), (5, 6)])]
    # the same cells, commanded a different number of times: no parting
    same = [seg(E, 0, moves=[(7, 7), (6, 7), (6, 7)]), seg(I, 1), seg(E, 1, moves=[(6, 6), (6, 6), (5, 6)])]
    assert replay.where_paths_part(logged, same) == (None, {"start -> Explore": 1, "Explore -> Inspect": 1,
                                                            "Inspect -> Explore": 1})
    other = same[:2] + [seg(E, 1, moves=[(6, 7), (6, 8)])]
    assert replay.where_paths_part(logged, other)[0] == (2, "Inspect -> Explore", "other cell")
    shorter = same[:2] + [seg(E, 1, moves=[(6, 6)])]
    assert replay.where_paths_part(logged, shorter)[0] == (2, "Inspect -> Explore", "a move more or less")


def test_cell_repeats_count_each_cell_commanded_in_a_row_over_the_whole_run():
    E, H = int(Action.EXPLORE), int(Action.HOVER)
    seg = replay.Segment
    segments = [seg(E, 0, moves=[(7, 7)] * 4 + [(7, 6), (6, 6), (6, 6)]),
                seg(H, 0),                                   # no moves: the cell before and after is one run
                seg(E, 0, moves=[(6, 6), (6, 5)] + [(5, 5)] * 9),
                seg(E, 0, moves=[(5, 5), (7, 6)])]           # [7, 6] again, later: a run of its own
    assert replay.cell_repeats(segments) == {1: 3, 3: 1, 4: 1, 10: 1}
    assert replay.cell_repeats([]) == {}
    cases = [replay.TakeoffCase((3, 5), (E,), (7, 7), 4, True, 0.3, None),
             replay.TakeoffCase((3, 5), (E,), (7, 7), 5, False, -0.1, "none"),
             replay.TakeoffCase((3, 5), (E,), (7, 7), 4, True, 1.2, None),
             replay.TakeoffCase(None, (H,), (7, 8), 10, True, None, None)]   # not after a landing's approach
    assert replay.takeoff_repeats(cases) == {4: 2, 5: 1}


def test_the_take_off_rule_checks_the_cell_after_the_first_against_the_strategy():
    E, L = int(Action.EXPLORE), int(Action.LAND)
    seg = replay.Segment
    # map-16A: from [7, 7] with nothing explored the as-run strategy probes [8, 7] and [7, 8] (safe cells) and
    # takes [6, 7]; the run's first take-off is not counted
    segments = [seg(E, 0, moves=[(7, 7), (6, 6)], takeoffs=1), seg(L, 0, landings=1),
                seg(E, 0, moves=[(7, 7), (7, 7), (7, 7), (6, 7)], takeoffs=1), seg(L, 0, landings=1),
                seg(E, 0, moves=[(7, 7), (6, 6)], takeoffs=1), seg(L, 0, landings=1),
                seg(E, 0, moves=[(7, 7), (7, 7)], takeoffs=1)]    # one cell only: not counted
    assert replay.takeoff_rule(segments, "map-16A") == (1, 2)


def test_take_off_cases_tell_the_approach_and_which_border_was_crossed_first():
    E, L, I = int(Action.EXPLORE), int(Action.LAND), int(Action.INSPECT)
    seg = replay.Segment
    # map-16A, nothing explored: from [7, 7] the strategy takes [6, 7]; from [7, 8] (the first cell's row, the
    # origin's column: the row border crossed first) [6, 8]; from [8, 7] [8, 6]
    segments = [seg(E, 0, moves=[(7, 7), (3, 5)], takeoffs=1), seg(L, 0, landings=1),        # approach from [3, 5]
                seg(E, 0, moves=[(7, 7), (7, 7), (6, 8)], takeoffs=1), seg(I, 0), seg(L, 0, landings=1),
                seg(E, 0, moves=[(7, 7), (6, 7)], takeoffs=1), seg(L, 0, landings=1),       # approach from [6, 7]
                seg(E, 0, moves=[(9, 7), (8, 6)], takeoffs=1)]                               # approach from [6, 7]
    first, second, third = replay.takeoff_cases(segments, "map-16A")
    # [3, 5] is 5 rows and 3 columns from the origin towards [7, 7]: (5 - 3) / sqrt(34)
    assert first.approach == (3, 5) and first.first == (7, 7) and first.repeats == 2
    assert first.since == (L, E) and not first.following and first.crossed == "row"
    assert first.asymmetry == pytest.approx(2 / 34 ** 0.5) and replay.asymmetry_bin(first.asymmetry) == "+0.5"
    assert second.approach == (6, 8) and second.since == (I, L, E) and second.following and second.crossed is None
    assert second.asymmetry == pytest.approx(1.0)   # [6, 8]: straight along the rows towards [7, 7]
    # [9, 7] is a row the other way: [6, 7] lies 2 rows away from it (-2) and a column towards it (+1)
    assert third.approach == (6, 7) and third.first == (9, 7) and third.asymmetry == pytest.approx(-3 / 5 ** 0.5)
    assert not third.following and third.crossed == "col"
    assert replay.takeoff_bins([first, second, third]) == {"+0.5": [1, 0, 1], "+1.0": [1, 1, 0], "-1.5": [1, 0, 1]}
    assert replay.takeoff_rule(segments, "map-16A") == (1, 3)
    # the same logged situation twice with both outcomes, once alone (not counted: groups of 3 or more)
    a, b = ("map-16A",) + first.situation, ("map-16A",) + second.situation
    outcomes = replay.same_situation_outcomes([(a, True), (a, False), (a, True), (a, True), (b, False)])
    assert outcomes == {"groups": 1, "cases": 4, "majority": 3, "groups_with_both": 1}


def test_an_ensemble_member_draws_the_timing_the_log_does_not_record_from_its_seed():
    import random
    run = navlog.read_log(SAMPLE / SHORT)
    _, plain = replay.replay_log_order(run)
    _, drawn = replay.replay_log_order(run, rng=random.Random(3))
    _, again = replay.replay_log_order(run, rng=random.Random(3))
    assert drawn.released == again.released and drawn.released != plain.released
    assert len(drawn.released) == len(plain.released) == len(run.commands)
    # each command still goes inside its window of the planner's grid
    for k in range(2, len(drawn.released)):
        low, high = drawn.window(k)
        assert low - 1e-9 <= drawn.released[k] <= high + 0.02 + 1e-9


def test_the_sample_with_an_ensemble_says_how_much_the_log_decides(tmp_path, sample_replay):
    assert cli.main(["replay", str(SAMPLE), "--out", str(tmp_path), "--quiet", "--members", "3", "--seed", "1",
                     "--workers", "2"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    records = _records(tmp_path)
    for name, record in records.items():
        e = record["ensemble"]
        assert e["members"] == 3 and e["seed"] == 1 and e["pairs"] == 3
        assert 0 <= e["pairs_within"] <= e["pairs_within_2"] <= 3 and 0 <= e["members_within"] <= 3
        assert e["any_within"] == (e["members_within"] > 0 or record["every_command_within_one_cell"])
        assert e["members_within"] <= e["members_final_within"] and e["pairs_within_2"] <= e["pairs_final_within_2"]
        assert e["any_final_within"] == (e["members_final_within"] > 0 or record["final_within_one_cell"])
        # the replay itself is the one without the ensemble
        plain = _records(sample_replay)[name]
        assert record["explored_cells_at_each_command"] == plain["explored_cells_at_each_command"]
        assert plain["ensemble"] is None
    (simulation,) = [row for row in summary["ensemble"] if row["type"] == "simulation"]
    assert simulation["runs"] == 6 and simulation["members"] == 18
    assert simulation["ceiling_pct"] == pytest.approx(100.0 * (simulation["pairs_within_2_pct"] / 100.0) ** 0.5,
                                                      abs=0.1)
    assert simulation["replay_within"] == 5 and simulation["any_within"] >= 5
    assert simulation["final_ceiling_pct"] >= simulation["ceiling_pct"] and simulation["replay_final_within"] == 5
    assert "## How much the log decides" in (tmp_path / "summary.md").read_text()
    # the same seed gives the same ensembles, in one process or two
    again = tmp_path / "again"
    assert cli.main(["replay", str(SAMPLE), "--out", str(again), "--quiet", "--members", "3", "--seed", "1"]) == 0
    assert _records(again) == records
