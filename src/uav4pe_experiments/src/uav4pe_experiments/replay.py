"""Replay a 2022 run: drive the navigation with the run's logged commands and compare, command by command.

The commands of a 2022 navigation log (``uav4pe_experiments.navlog``) are issued by :class:`ReplayPolicy` at the
planner's period (no planner) through the headless simulator with the 2022 settings (``navigation_as_run``). Our
run's event log is cut into the same per-command segments as the 2022 log (the cells moved to and reached, the
cells explored, take-offs and landings after each command) and the two are compared:

* the explored cells when each command's handling started (the 2022 node wrote "received:" then) and at the end:
  the match goals count a run when it stays within one cell at every command (``every_command_within``) and
  when it ends within one cell (``final_within``);
* the first divergence: the first command whose segment differs (what 2022 did, what we did).

The 2022 logs have no times. By default (``timing="log-order"``) every command is released where the log
received it among the navigation's steps (take-off, each move, each reached cell, landing, ...
``navlog.STEP_EVENTS``; :class:`LogOrderRelease`): after as many steps since the previous command as the log
shows, counted so that re-commanding one cell is not a step (:class:`StepMarks`), within ``LOG_ORDER_WINDOW_S``
of the planner's 10 s grid. Nothing is fitted to the explored cells, and what is left to differ is what the
navigation did between the commands; the summary counts the commands placed as in the log, and those our
navigation reached before (ahead) or not by (behind) the ends of their windows. The earlier timing
(``timing="grid"``) issues the commands on the planner's grid and takes two instants from the log:

* **the first command's lead.** In most 2022 batches the second command came less than a period after the
  first (the planner's first search was slow, the next ones kept its 10 s grid), and the lead varied from run to
  run. It sets the phase of every later command against the navigation's steps, so it is fitted per run
  (``first_gap="fit"``, the default, :func:`fit_first_gap`): of the leads that put the second command where the
  log does among the first command's steps (for a first Explore, between the steps of a probe that runs it alone;
  for any other first command, any lead), every 0.25 s, the middle one of those whose replay is closest to the
  log's explored cells at the next ``FIT_COMMANDS`` commands. Commands 1 to ``FIT_COMMANDS`` are thus fitted; the
  summary also counts each run's held-out part (the later commands and the end, ``after_fit_within``). The earlier
  rule (``first_gap="estimate"``): halfway between the probe's step the log reached and the next one, and for a
  first command other than Explore the median of the folder's estimates (else a full period).
* **the end.** Each run was killed at its maxRunTime, 0 to 10 s after its last command: our run's last segment is
  cut after as many steps as the log's (when our navigation makes fewer, at the run's end).

With the 2022 navigation's timing modelled as it ran (``uav4pe_navigation.as_run_executor``: spar's timer on
its own schedule), the log order matches more runs than the fitted grid (200 random simulation runs: 90 against
85 at every command, 142 against 119 at the end).

How closely 2022 repeats itself bounds how closely any replay can match it. :func:`self_agreement` measures it
from the logs alone: two runs of one experiment folder and map that received the same first K commands were
driven identically up to command K, so they differ there only by the 2022 simulation's own variability (ROS
timing, the emulator's state); the summary gives, per range of K, the share of such pairs whose explored cells
stay within the tolerance of each other at every shared command, beside the share of the same run prefixes that
our replay matches. :func:`best_single_match` gives, for runs that received identical commands throughout, how
many of them a single trajectory (any replay) could match at every command. After each take-off but a run's first,
:func:`takeoff_cases` records the logged situation (the cell the UAV last flew from, the commands since, the first
cell and its repeats) and whether the next cell is the as-run strategy's from the first cell;
:func:`same_situation_outcomes` counts how often 2022 itself took both outcomes from one logged situation.
"""
from __future__ import annotations

import collections
import dataclasses
import functools
import itertools
import json
import math
import random
import statistics
import zlib
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from uav4pe_environments.vocabulary import ACTION_LABELS, Action
from uav4pe_navigation.as_run_executor import GOAL_LATENCY_S, SPAR_PERIOD_S

from uav4pe_experiments.files import write_text
from uav4pe_experiments.navlog import STEP_EVENTS, LoggedRun, NavigationLogError, parse_log_text

Cell = Tuple[int, int]
DECISION_PERIOD_S = 10.0  # the 2022 planner's period (original-framework.md 1.3)
TOLERANCE_CELLS = 1
STEP_KINDS = frozenset(STEP_EVENTS.values())
MIN_FIRST_GAP_S = 0.1
FIT_COMMANDS = 8   # the commands after the first whose starts fit the first command's lead (see fit_first_gap)
REPEAT_COLUMNS = 12   # the repeat tables' last column counts this many times in a row or more
FIT_STEP_S = 0.25
LOG_ORDER_WINDOW_S = 2.0   # how far from the planner's grid LogOrderRelease may move a command (see its docstring)
# An ensemble member's per-goal latency (see ensemble()): uniform, this far either side of the fitted GOAL_LATENCY_S.
# With it the members match the 2022 logs about as often as they match each other, as draws of one process would
# (200 random simulation runs, 4 members: 0 ms 44.5 % of members match the log, 63.8 % of member pairs each other;
# 3 ms 41.0 and 52.4 %; 6 ms 37.8 and 45.9 %).
MEMBER_LATENCY_SPREAD_S = 0.006
TIMINGS = ("grid", "log-order")
# ranges of shared commands K in self_agreement; shorter shared prefixes (K < 5) are not counted
SHARED_BINS: Tuple[Tuple[int, Optional[int]], ...] = ((5, 10), (10, 20), (20, 40), (40, None))


class ReplayPolicy:
    """A policy object for ``simulator.run_mission`` that issues a fixed command sequence in order."""

    def __init__(self, actions: Sequence[int]):
        if not actions:
            raise ValueError("a replay needs at least one command")
        self.actions = [int(a) for a in actions]
        self._next = 0

    def reset(self) -> None:
        self._next = 0

    def act(self):
        index = min(self._next, len(self.actions) - 1)
        self._next += 1
        return self.actions[index], {"tree_queries": 0, "replayed_index": index}

    def observe(self, action: int, observation: int) -> None:
        pass


@dataclasses.dataclass
class Segment:
    """What a navigation did from one command to the next."""

    action: int
    explored_before: int
    moves: List[Cell] = dataclasses.field(default_factory=list)
    reached: List[Cell] = dataclasses.field(default_factory=list)
    newly_explored: List[Cell] = dataclasses.field(default_factory=list)
    takeoffs: int = 0
    landings: int = 0
    steps: int = 0


def segments_from_events(events: Sequence[Dict[str, Any]], last_steps: Optional[int] = None
                         ) -> Tuple[List[Segment], int]:
    """Our run's events cut where each command's handling started (``command_started``, or ``command`` for an
    executor that handles a command on arrival), as the 2022 log's "received:" lines were written.

    Returns (segments, explored cells at the end). ``last_steps`` ends the segment of the last command after that
    many navigation steps, where the 2022 run was stopped.
    """
    cut = "command_started" if any(e["event"] == "command_started" for e in events) else "command"
    n_commands = sum(1 for e in events if e["event"] == cut)
    segments: List[Segment] = []
    explored = 0
    for event in events:
        kind = event["event"]
        if kind == cut:
            segments.append(Segment(int(event["action"]), explored))
            continue
        if not segments:
            continue
        current = segments[-1]
        if kind in STEP_KINDS:
            if last_steps is not None and len(segments) == n_commands and current.steps >= last_steps:
                break
            current.steps += 1
        if kind == "moving_to_cell":
            current.moves.append(tuple(event["cell"]))
        elif kind == "cell_reached":
            current.reached.append(tuple(event["cell"]))
            if event.get("newly_explored"):
                current.newly_explored.append(tuple(event["cell"]))
                explored += 1
        elif kind == "takeoff_complete":
            current.takeoffs += 1
        elif kind == "landed":
            current.landings += 1
    return segments, explored


def logged_segments(run: LoggedRun) -> List[Segment]:
    return [Segment(c.action, c.explored_before, list(c.moves), list(c.reached), list(c.newly_explored), c.takeoffs,
                    c.landings, len(c.steps)) for c in run.commands]


@dataclasses.dataclass
class Divergence:
    command: int       # 0-based command index
    action: int
    what: str          # which part differs first
    logged: Any
    replayed: Any


@dataclasses.dataclass
class RunComparison:
    source: str
    map_name: str
    place: Tuple[str, str, str]        # (type, conf, experiment folder), see LoggedRun.place
    commands: int
    explorable: int
    first_gap_s: float
    first_gap_from_log: bool
    logged_final: int
    replayed_final: int
    max_explored_gap: int              # largest |ours - 2022| in explored cells at a command or at the end
    first_explored_gap: Optional[int]  # first command where the gap exceeds the tolerance (len = at the end)
    divergence: Optional[Divergence]
    logged_takeoffs: int
    replayed_takeoffs: int
    logged_landings: int
    replayed_landings: int
    explored_logged: List[int]
    explored_replayed: List[int]
    fitted_commands: int = 0           # commands 1..this fitted the first command's lead (fit_first_gap)
    release: Dict[str, int] = dataclasses.field(default_factory=dict)  # LogOrderRelease outcomes, counted
    parting: Optional[Tuple[int, str, str]] = None   # where the paths part (where_paths_part)
    transitions: Dict[str, int] = dataclasses.field(default_factory=dict)  # segments up to there, by transition
    takeoff_rule: Dict[str, Tuple[int, int]] = dataclasses.field(default_factory=dict)  # "2022", "replay"
    takeoff_bins: Dict[str, Dict[str, List[int]]] = dataclasses.field(default_factory=dict)  # takeoff_bins by side
    takeoff_cases_2022: List[TakeoffCase] = dataclasses.field(default_factory=list)  # takeoff_cases of the log
    cell_repeats: Dict[str, Dict[int, int]] = dataclasses.field(default_factory=dict)  # by side
    takeoff_repeats: Dict[str, Dict[int, int]] = dataclasses.field(default_factory=dict)  # by side
    ensemble: Optional[Dict[str, Any]] = None   # see ensemble()

    @property
    def after_fit_within(self) -> bool:
        """Within the tolerance at every command after the fitted ones, and at the end (the held-out part)."""
        return all(abs(a - b) <= TOLERANCE_CELLS for a, b in
                   zip(self.explored_logged[self.fitted_commands + 1:],
                       self.explored_replayed[self.fitted_commands + 1:]))

    @property
    def every_command_within(self) -> bool:
        return self.first_explored_gap is None

    @property
    def final_within(self) -> bool:
        return abs(self.logged_final - self.replayed_final) <= TOLERANCE_CELLS

    def to_record(self) -> Dict[str, Any]:
        """The per-run comparison file's JSON object."""
        pct = 100.0 / self.explorable
        record = {"source": self.source, "type": self.place[0], "conf": self.place[1], "expFolder": self.place[2],
                  "map": self.map_name, "commands": self.commands,
                  "first_command_gap_s": round(self.first_gap_s, 2), "first_gap_from_log": self.first_gap_from_log,
                  "every_command_within_one_cell": self.every_command_within,
                  "fitted_commands": self.fitted_commands,
                  "commands_released": self.release,
                  "paths_part": None if self.parting is None else dict(zip(("command", "transition", "how"),
                                                                            self.parting)),
                  "segments_by_transition": self.transitions,
                  "takeoff_next_cell_as_strategy": {k: list(v) for k, v in self.takeoff_rule.items()},
                  "takeoff_by_approach": self.takeoff_bins,
                  "takeoff_situations_2022": [[_jsonable(c.approach), list(c.since), list(c.first), c.repeats,
                                               c.following] for c in self.takeoff_cases_2022],
                  "cell_repeats": {side: {str(k): n for k, n in v.items()} for side, v in self.cell_repeats.items()},
                  "takeoff_first_cell_repeats": {side: {str(k): n for k, n in v.items()}
                                                 for side, v in self.takeoff_repeats.items()},
                  "after_fit_within_one_cell": self.after_fit_within,
                  "final_within_one_cell": self.final_within,
                  "explored_final_pct": {"2022": round(self.logged_final * pct, 2),
                                         "replay": round(self.replayed_final * pct, 2)},
                  "max_gap_cells": self.max_explored_gap, "first_gap_command": self.first_explored_gap,
                  "takeoffs": {"2022": self.logged_takeoffs, "replay": self.replayed_takeoffs},
                  "landings": {"2022": self.logged_landings, "replay": self.replayed_landings},
                  "explored_cells_at_each_command": {"2022": self.explored_logged, "replay": self.explored_replayed}}
        record["ensemble"] = self.ensemble
        d = self.divergence
        record["first_divergence"] = None if d is None else {
            "command": d.command, "action": ACTION_LABELS[d.action] if 0 <= d.action < len(ACTION_LABELS) else d.action,
            "what": d.what, "2022": _jsonable(d.logged), "replay": _jsonable(d.replayed)}
        return record


def _jsonable(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


_COMPARED = ("explored_before", "newly_explored", "moves", "reached", "takeoffs", "landings")


def _first_divergence(logged: Sequence[Segment], ours: Sequence[Segment]) -> Optional[Divergence]:
    for k, (a, b) in enumerate(zip(logged, ours)):
        for what in _COMPARED:
            if getattr(a, what) != getattr(b, what):
                return Divergence(k, a.action, what, getattr(a, what), getattr(b, what))
    if len(logged) != len(ours):
        k = min(len(logged), len(ours))
        return Divergence(k, (logged if k < len(logged) else ours)[k].action, "commands", len(logged), len(ours))
    return None


def compare(run: LoggedRun, events: Sequence[Dict[str, Any]], first_gap_s: float = DECISION_PERIOD_S,
            first_gap_from_log: bool = False, fitted_commands: int = 0,
            release: Sequence[str] = ()) -> RunComparison:
    logged = logged_segments(run)
    ours, ours_final = segments_from_events(events, last_steps=logged[-1].steps)
    n = len(logged)
    # our run ends once the map is explored and the UAV landed: later commands find nothing left to explore
    explored_ours = [ours[k].explored_before if k < len(ours) else ours_final for k in range(n)] + [ours_final]
    explored_logged = [s.explored_before for s in logged] + [run.explored_final]
    gaps = [abs(a - b) for a, b in zip(explored_logged, explored_ours)]
    first_gap = next((k for k, gap in enumerate(gaps) if gap > TOLERANCE_CELLS), None)
    parting, transitions = where_paths_part(logged, ours)
    cases = {"2022": takeoff_cases(logged, run.map_name), "replay": takeoff_cases(ours, run.map_name)}
    rule = {side: _following(v) for side, v in cases.items()}
    bins = {side: takeoff_bins(v) for side, v in cases.items()}
    return RunComparison(
        run.source, run.map_name, run.place, n, run.explorable, first_gap_s, first_gap_from_log, run.explored_final,
        ours_final, max(gaps), first_gap, _first_divergence(logged, ours),
        sum(s.takeoffs for s in logged), sum(s.takeoffs for s in ours), sum(s.landings for s in logged),
        sum(s.landings for s in ours), explored_logged, explored_ours, fitted_commands,
        dict(collections.Counter(release)), parting, transitions, rule, bins, cases["2022"],
        {"2022": cell_repeats(logged), "replay": cell_repeats(ours)},
        {side: takeoff_repeats(v) for side, v in cases.items()})


def _distinct(moves: Sequence[Cell], after: Optional[Cell] = None) -> List[Cell]:
    """The cells moved to, a cell commanded again in a row once, and without a first cell equal to ``after``."""
    cells = [cell for cell, _ in itertools.groupby(moves)]
    return cells[1:] if cells and after is not None and cells[0] == after else cells


def _transition(segments: Sequence[Segment], k: int) -> str:
    name = lambda action: ACTION_LABELS[action] if 0 <= action < len(ACTION_LABELS) else str(action)
    return "%s -> %s" % ("start" if k == 0 else name(segments[k - 1].action), name(segments[k].action))


def where_paths_part(logged: Sequence[Segment], ours: Sequence[Segment]
                     ) -> Tuple[Optional[Tuple[int, str, str]], Dict[str, int]]:
    """Where our path first parts from the log's: the first command whose segment moves to other cells (each cell
    once however many times it was commanded in a row, the previous segment's last cell not counted again), as
    (command, transition "previous command -> command", how: "other cell" when the two choose different cells,
    "a move more or less" when one is the other with moves added at the end); None when they never part. Also the
    segments per transition up to and including that one (what the parting rates are counted against)."""
    seen: Dict[str, int] = collections.Counter()
    last: Tuple[Optional[Cell], Optional[Cell]] = (None, None)
    for k, (a, b) in enumerate(zip(logged, ours)):
        label = _transition(logged, k)
        seen[label] += 1
        cells_a, cells_b = _distinct(a.moves, last[0]), _distinct(b.moves, last[1])
        if cells_a != cells_b:
            n = min(len(cells_a), len(cells_b))
            return (k, label, "a move more or less" if cells_a[:n] == cells_b[:n] else "other cell"), dict(seen)
        last = (a.moves[-1] if a.moves else last[0], b.moves[-1] if b.moves else last[1])
    return None, dict(seen)


@functools.lru_cache(maxsize=None)
def _grid(map_name: str):
    from uav4pe_environments.maps import load_map
    return load_map(map_name)


@dataclasses.dataclass(frozen=True)
class TakeoffCase:
    """One take-off but a run's first, followed by moves to two cells or more (see :func:`takeoff_cases`)."""

    approach: Optional[Cell]       # the last cell moved to before it (where the UAV flew to the landing from)
    since: Tuple[int, ...]         # the commands after that move's segment (the last three), this one included
    first: Cell                    # the first cell moved to after the take-off
    repeats: int                   # how many times in a row it was commanded
    following: bool                # the next cell is the one the as-run strategy gives from the first cell
    asymmetry: Optional[float]     # see takeoff_cases; None unless the first move is diagonal after an approach
    crossed: Optional[str]         # when not following: "row", "col" or "none", the pose cell the next one fits

    @property
    def situation(self) -> Tuple[Any, ...]:
        """What the log tells of it: the approach, the commands since, the first cell and its repeats."""
        return (self.approach, self.since, self.first, self.repeats)


def takeoff_cases(segments: Sequence[Segment], map_name: str) -> List[TakeoffCase]:
    """Every take-off but a run's first that is followed by moves to two cells or more.

    ``following``: the cell moved to after the first cell (however often that was commanded) is the one the as-run
    strategy gives from the first cell with the cells explored by then, i.e. the UAV was measured in the first
    cell when it planned. After a landing at the map origin the first move is diagonal, and the UAV touched down
    a little off the origin, towards the cell it flew to the landing from: ``asymmetry`` is how much more that
    approach came along the row axis than along the column axis, towards the first cell, ``(dr_a dr_f - dc_a dc_f)
    / |(dr_a, dc_a)|`` (``dr``, ``dc``: row and column offsets from the origin cell of the approach cell ``a`` and
    of the first cell ``f``; the difference of the approach direction's two components, -1.41 to 1.41): positive,
    the UAV crosses the first cell's row border first, negative its column border. ``crossed`` names the pose
    cell that gives the next cell when it is not the strategy's from the first cell: ``row`` (the first cell's
    row, the origin's column), ``col``, or ``none`` (still the origin cell)."""
    from uav4pe_navigation.strategy import ExplorationMap, make_strategy
    strategy, grid_map = make_strategy("as_run"), _grid(map_name)
    origin = grid_map.start_cell
    explored: List[Cell] = []
    cases: List[TakeoffCase] = []
    takeoffs = 0
    approach: Optional[Cell] = None
    since: List[int] = []
    for segment in segments:
        since.append(segment.action)
        if segment.takeoffs and takeoffs:
            cells = _distinct(segment.moves)
            if len(cells) >= 2:
                exploration = ExplorationMap(grid_map)
                for cell in explored:
                    exploration.mark_reached(cell)
                first, after = tuple(cells[0]), tuple(cells[1])
                following = tuple(strategy.next_cell(exploration, first)) == after
                crossed = None
                if not following:
                    poses = (("row", (first[0], origin[1])), ("col", (origin[0], first[1])), ("none", origin))
                    crossed = next((name for name, pose in poses
                                    if tuple(strategy.next_cell(exploration, pose)) == after), None)
                asymmetry = None
                fr, fc = first[0] - origin[0], first[1] - origin[1]
                if approach is not None and abs(fr) == 1 and abs(fc) == 1:
                    ar, ac = approach[0] - origin[0], approach[1] - origin[1]
                    if ar or ac:
                        asymmetry = (ar * fr - ac * fc) / (ar * ar + ac * ac) ** 0.5
                repeats = sum(1 for _ in itertools.takewhile(lambda m: tuple(m) == first, segment.moves))
                cases.append(TakeoffCase(approach, tuple(since[-3:]), first, repeats, following, asymmetry, crossed))
        takeoffs += segment.takeoffs
        explored += segment.newly_explored
        if segment.moves:
            approach = tuple(segment.moves[-1])
            since = []
    return cases


def takeoff_rule(segments: Sequence[Segment], map_name: str) -> Tuple[int, int]:
    """After every take-off but a run's first: (how many times the cell moved to after the first cell, however
    often that was commanded, is the one the as-run strategy gives from the first cell with the cells explored by
    then, the take-offs followed by moves to two cells or more). Where the UAV is measured when it plans after
    the first cell decides it; the 2022 logs show how often it was in that first cell."""
    return _following(takeoff_cases(segments, map_name))


def _following(cases: Sequence[TakeoffCase]) -> Tuple[int, int]:
    return sum(c.following for c in cases), len(cases)


def cell_repeats(segments: Sequence[Segment]) -> Dict[int, int]:
    """How many times in a row each cell was commanded ("Moving to un-explored cell" for the same cell, one move
    after the other, over the whole run whatever the commands between): {times in a row: how often}. The 2022 node
    planned again from the cell under the measured position after every goal, and a goal converges within 0.25 m
    (a cell), so a cell that reaching it does not change (safe, or explored already: the way across the map) is
    commanded again until the UAV is measured in it: how many times measures how fast the UAV crossed a cell
    border, move by move (``sum(k * n)`` is the run's moves)."""
    out: Dict[int, int] = collections.Counter()
    moves = [tuple(m) for segment in segments for m in segment.moves]
    for _cell, group in itertools.groupby(moves):
        out[sum(1 for _ in group)] += 1
    return dict(sorted(out.items()))


def takeoff_repeats(cases: Sequence[TakeoffCase]) -> Dict[int, int]:
    """Of the take-offs after a landing at the origin (those with an approach asymmetry, see :func:`takeoff_cases`):
    how many times in a row the first cell was commanded, {times: take-offs}."""
    return dict(sorted(collections.Counter(c.repeats for c in cases if c.asymmetry is not None).items()))


def asymmetry_bin(asymmetry: float) -> str:
    """The half-unit bin of a :class:`TakeoffCase` asymmetry, e.g. "+1.0" (from "-1.5" to "+1.5")."""
    return "%+.1f" % (round(asymmetry * 2.0) / 2.0)


def takeoff_bins(cases: Sequence[TakeoffCase]) -> Dict[str, List[int]]:
    """Per asymmetry bin: [take-offs, following the strategy, crossed on the approach's axis (row for a positive
    asymmetry, col for a negative one)]."""
    out: Dict[str, List[int]] = {}
    for case in cases:
        if case.asymmetry is None:
            continue
        row = out.setdefault(asymmetry_bin(case.asymmetry), [0, 0, 0])
        axis = "row" if case.asymmetry > 0 else "col" if case.asymmetry < 0 else None
        row[0] += 1
        row[1] += case.following
        row[2] += axis is not None and case.crossed == axis
    return out


def same_situation_outcomes(cases: Iterable[Tuple[Tuple[Any, ...], bool]], min_cases: int = 3) -> Dict[str, int]:
    """2022 against itself after take-offs: cases (situation, following the strategy), the situation being the map
    and :attr:`TakeoffCase.situation`, grouped by situation; over the groups of at least ``min_cases``: how many
    groups and cases, how many cases have their group's majority outcome, and how many groups saw both outcomes.
    What the log tells of a take-off leaves this much of its outcome open."""
    groups: Dict[Tuple[Any, ...], List[bool]] = collections.defaultdict(list)
    for situation, following in cases:
        groups[situation].append(bool(following))
    kept = [v for v in groups.values() if len(v) >= min_cases]
    return {"groups": len(kept), "cases": sum(len(v) for v in kept),
            "majority": sum(max(sum(v), len(v) - sum(v)) for v in kept),
            "groups_with_both": sum(1 for v in kept if 0 < sum(v) < len(v))}


def _navigation_config(navigation: Any):
    from uav4pe_navigation.config import NavigationConfig, load_navigation_config
    return navigation if isinstance(navigation, NavigationConfig) else load_navigation_config(navigation)


def _run(run: LoggedRun, actions: Sequence[int], nav_config, first_delay_s: float, duration_s: float):
    from uav4pe_navigation.config import CommandTiming
    from uav4pe_experiments.simulator import run_mission
    config = dataclasses.replace(nav_config, command_timing=CommandTiming(0.0, first_delay_s))
    return run_mission(conf="replay", map_name=run.map_name, seed=0, policy=ReplayPolicy(actions),
                       max_run_time_s=duration_s, navigation=config, decision_period_s=DECISION_PERIOD_S)


def _probe_steps(run: LoggedRun, nav_config) -> Tuple[float, float]:
    """For a first Explore: the times of our navigation's steps n and n + 1 when it runs that command alone (a
    probe), n being the steps the log shows before the second command; the second came between them."""
    probe = _run(run, run.actions[:1], nav_config, 0.0, DECISION_PERIOD_S)
    times = [e["t"] for e in probe.events if e["event"] in STEP_KINDS]
    n = len(run.commands[0].steps)
    before = times[n - 1] if 0 < n <= len(times) else 0.0
    after = times[n] if n < len(times) else DECISION_PERIOD_S
    return before, after


def estimate_first_gap(run: LoggedRun, navigation: Any = "navigation_as_run") -> Optional[float]:
    """Seconds from the first command to the second, from where the log places the second among the navigation's
    steps (see the module docstring); None when the log cannot tell (the first command is not Explore)."""
    if len(run.commands) < 2 or run.commands[0].action != Action.EXPLORE:
        return None
    before, after = _probe_steps(run, _navigation_config(navigation))
    return min(DECISION_PERIOD_S, max(MIN_FIRST_GAP_S, 0.5 * (before + after)))


def _probe_interval(run: LoggedRun, nav_config) -> Tuple[float, float]:
    """The first command's leads over the second that put the second where the log does among the steps of a
    first Explore (:func:`_probe_steps`); any lead for another first command."""
    if run.commands[0].action != Action.EXPLORE:
        return MIN_FIRST_GAP_S, DECISION_PERIOD_S
    before, after = _probe_steps(run, nav_config)
    return max(MIN_FIRST_GAP_S, before), max(MIN_FIRST_GAP_S, min(DECISION_PERIOD_S, after))


def fit_score(run: LoggedRun, gap_s: float, navigation: Any = "navigation_as_run",
              commands: int = FIT_COMMANDS) -> Tuple[int, int, int]:
    """How far our replay with the first command ``gap_s`` ahead of the second is from the log over commands
    1..``commands`` (the first ones after the lead): (the commands whose start finds explored cells more than the
    tolerance off, the cells beyond the tolerance summed, the navigation steps before each command off, summed).
    A command our replay did not start in time counts as off by all the log's cells and steps so far, and one."""
    nav_config = _navigation_config(navigation)
    m = min(commands, len(run.commands) - 1)
    result = _run(run, run.actions[:m + 1], nav_config, DECISION_PERIOD_S - gap_s, (m + 0.5) * DECISION_PERIOD_S)
    ours, _ = segments_from_events(result.events)
    misses = excess = steps = 0
    for k in range(1, m + 1):
        logged_steps = sum(len(c.steps) for c in run.commands[:k])
        logged_cells = run.commands[k].explored_before
        if k < len(ours):
            gap = abs(ours[k].explored_before - logged_cells)
            steps += abs(logged_steps - sum(segment.steps for segment in ours[:k]))
        else:
            gap, steps = logged_cells + TOLERANCE_CELLS + 1, steps + logged_steps + 1
        if gap > TOLERANCE_CELLS:
            misses += 1
            excess += gap - TOLERANCE_CELLS
    return misses, excess, steps


def fit_first_gap(run: LoggedRun, navigation: Any = "navigation_as_run") -> Tuple[float, Tuple[int, int]]:
    """(the first command's lead over the second, its misses and excess cells of :func:`fit_score`): of the leads
    that the first segment allows (:func:`_probe_interval`), every ``FIT_STEP_S``, the middle one of those whose
    replay is closest to the log's explored cells over the next ``FIT_COMMANDS`` commands."""
    nav_config = _navigation_config(navigation)
    if len(run.commands) < 2:
        return DECISION_PERIOD_S, (0, 0)
    low, high = _probe_interval(run, nav_config)
    n = max(1, int(round((high - low) / FIT_STEP_S)))
    leads = sorted({round(low + (high - low) * (i + 0.5) / n, 3) for i in range(n)})
    # the steps are too rough to choose between leads with equal cells: only (misses, excess) count
    scores = {g: fit_score(run, g, nav_config)[:2] for g in leads}
    best = min(scores.values())
    winners = sorted(g for g, v in scores.items() if v == best)
    return winners[len(winners) // 2], best


class StepMarks:
    """Where a navigation is among its steps, as (distinct steps, repeats): a move to the cell of the move before
    it (the 2022 node re-commanded a cell until the measured pose was in it, "Moving to un-explored cell: [7, 7]"
    four times in a row), and the reached or skipped line that ends such a move, is a *repeat*; every other step
    is *distinct*. ``distinct`` counts distinct steps since :meth:`restart`, ``repeats`` the repeats since the last
    distinct step. How many times a cell was re-commanded depends on how short of it each move converged, which
    our emulator does not reproduce to the step, so the replay places commands on this count, not on the steps."""

    def __init__(self):
        self.distinct = 0
        self.repeats = 0
        self._last_move: Optional[Cell] = None
        self._in_repeat = False

    def restart(self) -> None:
        self.distinct = 0

    def add(self, kind: str, cell: Optional[Cell] = None) -> None:
        if kind == "moving_to_cell":
            repeat = cell is not None and cell == self._last_move
            self._last_move, self._in_repeat = cell, repeat
        elif kind in ("cell_reached", "goal_skipped"):
            repeat = self._in_repeat
        else:
            repeat, self._last_move, self._in_repeat = False, None, False
        if repeat:
            self.repeats += 1
        else:
            self.distinct += 1
            self.repeats = 0

    @property
    def mark(self) -> Tuple[int, int]:
        return self.distinct, self.repeats


def logged_marks(run: LoggedRun) -> List[Tuple[int, int]]:
    """Per command of the log, the :class:`StepMarks` mark at the end of its segment (distinct steps counted from
    the command's start): where the next command was received."""
    marks = StepMarks()
    out = []
    for command in run.commands:
        marks.restart()
        moves, reached = iter(command.moves), iter(command.reached)
        for kind in command.steps:
            cell = next(moves, None) if kind == "moving_to_cell" else \
                next(reached, None) if kind == "cell_reached" else None
            marks.add(kind, cell)
        out.append(marks.mark)
    return out


class LogOrderRelease:
    """A decision source that releases a run's commands where its 2022 log placed them among the navigation's
    steps (``timing="log-order"``, see the module docstring).

    The first command goes at ``first_s``. Command k >= 1 goes at the first tick at which the commands before it
    have all started and our navigation, since command k - 1 started, has got as far among its steps as the log
    shows at the end of command k - 1's segment (``marks[k - 1]``, a :class:`StepMarks` mark; one step later when
    our navigation re-commanded a cell fewer times), as long as that tick is inside command k's window on the
    planner's grid, and not before the command's time on the grid unless the executor's next step
    (``next_step_s()``) would come first: a command received between two steps then goes on the grid if our
    navigation is still between them, else just before the later one ("aligned"); at the window's start when
    our navigation had gone past the log's step by then ("ahead"), at the window's end when it has not got there
    ("behind"). The second command's window is (``MIN_FIRST_GAP_S``, one period] after the first (the 2022
    planner's first search was slow, the second command could follow it closely) and its time on the grid the
    window's end; command k >= 2's window is ``window_s`` either side of its time on the grid, one period per
    command after the second.
    """

    def __init__(self, source: Any, events: List[Dict[str, Any]], marks: Sequence[Tuple[int, int]], first_s: float,
                 window_s: float, period_s: float = DECISION_PERIOD_S, cut: str = "command_started",
                 next_step_s: Optional[Callable[[], Optional[float]]] = None, tick_s: float = 0.02,
                 rng: Optional[random.Random] = None):
        self.source, self.events, self.marks = source, events, list(marks)
        self.rng = rng                    # with it, a command at the logged step goes at a random time in it
        self._drawn: Optional[Tuple[int, float]] = None   # (command, its drawn time)
        self.next_step_s, self.tick_s = next_step_s, float(tick_s)
        self.first_s, self.window_s, self.period_s, self.cut = float(first_s), float(window_s), float(period_s), cut
        self.released: List[float] = []   # the release times
        self.outcomes: List[str] = []       # per command after the first: "aligned", "ahead" or "behind"
        self._seen = 0
        self._started = 0
        self._ours = StepMarks()

    def window(self, k: int) -> Tuple[float, float]:
        if k == 1:
            return self.released[0] + MIN_FIRST_GAP_S, self.released[0] + self.period_s
        nominal = self.released[1] + (k - 1) * self.period_s
        return nominal - self.window_s, nominal + self.window_s

    def take(self, now_s: float, due: bool, observed_state: int, wait_s: float):
        k = len(self.released)
        if k >= len(self.marks):
            return ()
        for event in self.events[self._seen:]:
            kind = event["event"]
            if kind == self.cut:
                self._started += 1
                self._ours.restart()
            elif kind in STEP_KINDS:
                cell = event.get("cell")
                self._ours.add(kind, tuple(cell) if cell is not None else None)
        self._seen = len(self.events)
        if k == 0:
            if now_s < self.first_s - 1e-9:
                return ()
        else:
            low, high = self.window(k)
            # the grid time: for the second command, that of a first command on time (its window's end)
            nominal = high if k == 1 else 0.5 * (low + high)
            ours, logged = self._ours.mark, self.marks[k - 1]
            there = self._started >= k and ours >= logged   # (distinct, repeats), compared in that order
            past = there and ours != logged
            if now_s < low - 1e-9:
                return ()
            if not there and now_s < high - 1e-9:
                return ()
            if there and not past and self.rng is not None:
                # the log tells the step, not when in it: a time drawn between now and the next step (or the
                # window's end), the grid time when the navigation is idle
                upcoming = self.next_step_s() if self.next_step_s is not None else None
                if self._drawn is None or self._drawn[0] != k:
                    if upcoming is None:
                        at = max(now_s, nominal)
                    else:
                        at = now_s + self.rng.random() * max(0.0, min(upcoming, high) - now_s)
                    self._drawn = (k, at)
                if now_s < min(self._drawn[1], high) - 1e-9 and \
                        (upcoming is None or now_s + self.tick_s < upcoming - 1e-9):
                    return ()
            elif there and not past and now_s < nominal - 1e-9:
                upcoming = self.next_step_s() if self.next_step_s is not None else None
                if upcoming is None or now_s + self.tick_s < upcoming - 1e-9:
                    return ()
            self.outcomes.append("behind" if not there else "ahead" if past else "aligned")
        self.released.append(now_s)
        return self.source.take(now_s, True, observed_state, wait_s)


def replay_log_order(run: LoggedRun, navigation: Any = "navigation_as_run", window_s: Optional[float] = None,
                     actions: Optional[Sequence[int]] = None, rng: Optional[random.Random] = None
                     ) -> Tuple[Any, LogOrderRelease]:
    """Our run of the log's commands (or the first of them, ``actions``) released by :class:`LogOrderRelease`:
    (the mission result, the release source). With ``rng``, one member of the ensemble (:func:`ensemble`): the
    timing the log does not record drawn from it: spar's timer phase, each goal's latency and each command's time in
    its step."""
    from uav4pe_experiments.simulator import run_mission
    nav_config = _navigation_config(navigation)
    window_s = LOG_ORDER_WINDOW_S if window_s is None else float(window_s)
    actions = list(run.actions if actions is None else actions)
    marks = logged_marks(run)[:len(actions)]
    cut = "command_started" if nav_config.execution == "as_run" else "command"
    gates: List[LogOrderRelease] = []

    def gate(planner, events, executor):
        spar = getattr(executor, "spar", None)
        if rng is not None and spar is not None:
            spar.set_phase(rng.random() * SPAR_PERIOD_S)
            latencies = random.Random(rng.random())
            low, high = GOAL_LATENCY_S - MEMBER_LATENCY_SPREAD_S, GOAL_LATENCY_S + MEMBER_LATENCY_SPREAD_S
            spar.draw_latencies(lambda: latencies.uniform(max(0.0, low), high))
        gates.append(LogOrderRelease(planner, events, marks, first_s, window_s, DECISION_PERIOD_S, cut,
                                     getattr(executor, "next_step_s", None), 1.0 / nav_config.loop_rate_hz, rng))
        return gates[-1]

    timing = nav_config.command_timing   # the first command when the 2022 one came after the navigation started
    first_s = timing.start_s + timing.first_delay_s
    # the last command's window ends (n - 1) periods and the window after the first; one period more for its steps
    duration = first_s + len(actions) * DECISION_PERIOD_S + window_s
    result = run_mission(conf="replay", map_name=run.map_name, seed=0, policy=ReplayPolicy(actions),
                         max_run_time_s=duration, navigation=nav_config, decision_period_s=DECISION_PERIOD_S,
                         command_gate=gate)
    return result, gates[0]


def ensemble(run: LoggedRun, comparison: RunComparison, members: int, seed: int = 0, navigation: Any =
             "navigation_as_run", window_s: Optional[float] = None) -> Dict[str, Any]:
    """How much the log decides: ``members`` more replays of the run in log order, each drawing what the 2022 log
    does not record (spar's timer phase against the emulator's ticks, uniform over its 50 ms period, each goal's
    latency, uniform within ``MEMBER_LATENCY_SPREAD_S`` of the fitted one, and the time of each command placed at
    its logged step, uniform between reaching the step and the next one) from a
    generator seeded by ``seed``, the log's name and the member's number. Counted, at every command within one
    cell: the members that match the log (``members_within``), the pairs of members that match each other
    (``pairs_within`` of ``pairs``: how often the same log, replayed with other unrecorded timing, gives the same
    run again; ``pairs_within_2``: within two cells, see :meth:`ReplaySummary.ensembles`), the members that match
    this replay (``replay_like``), and whether any member or the replay matches the log (``any_within``); the same
    for the final explored area alone (``members_final_within``, ``pairs_final_within_2``, ``any_final_within``)."""
    if members < 1:
        raise ValueError("an ensemble needs at least one member, got %r" % (members,))
    name = run_name(run) or run.source
    logged = comparison.explored_logged
    explored = []
    for m in range(members):
        rng = random.Random(zlib.crc32(("%d:%s:%d" % (seed, name, m)).encode()))
        result, gate = replay_log_order(run, navigation, window_s, rng=rng)
        member = compare(run, result.events, DECISION_PERIOD_S, True, 0, gate.outcomes)
        explored.append(member.explored_replayed)
    pairs = [(a, b) for a in range(members) for b in range(a + 1, members)]
    every, end = range(len(logged)), [len(logged) - 1]   # the explored cells at every command and at the end
    one, two = TOLERANCE_CELLS, 2 * TOLERANCE_CELLS
    within = [_within(e, logged, every, one) for e in explored]
    final = [_within(e, logged, end, one) for e in explored]
    return {"members": members, "seed": seed, "members_within": sum(within), "pairs": len(pairs),
            "pairs_within": sum(_within(explored[a], explored[b], every, one) for a, b in pairs),
            "pairs_within_2": sum(_within(explored[a], explored[b], every, two) for a, b in pairs),
            "replay_like": sum(_within(e, comparison.explored_replayed, every, one) for e in explored),
            "any_within": any(within) or comparison.every_command_within,
            "members_final_within": sum(final),
            "pairs_final_within_2": sum(_within(explored[a], explored[b], end, two) for a, b in pairs),
            "any_final_within": any(final) or comparison.final_within}


def replay_run(run: LoggedRun, navigation: Any = "navigation_as_run",
               default_first_gap_s: float = DECISION_PERIOD_S, first_gap: str = "fit", timing: str = "log-order",
               window_s: Optional[float] = None, members: int = 0, seed: int = 0) -> RunComparison:
    """Replay one logged run and compare it with its log. ``timing``: "log-order" (each command where the log
    placed it among the navigation's steps, :class:`LogOrderRelease`, within ``window_s`` of the planner's grid)
    or "grid" (the planner's 10 s grid, the first command's lead by ``first_gap``: "fit", :func:`fit_first_gap`,
    or "estimate", :func:`estimate_first_gap`, else ``default_first_gap_s``). With ``members`` (log order only),
    also :func:`ensemble` of that many members (``seed``), in the comparison's ``ensemble``."""
    nav_config = _navigation_config(navigation)
    if members and timing != "log-order":
        raise ValueError("an ensemble needs timing='log-order'")
    if timing == "log-order":
        result, gate = replay_log_order(run, nav_config, window_s)
        gap = gate.released[1] - gate.released[0] if len(gate.released) > 1 else DECISION_PERIOD_S
        comparison = compare(run, result.events, gap, len(run.commands) > 1, 0, gate.outcomes)
        if members:
            comparison.ensemble = ensemble(run, comparison, members, seed, nav_config, window_s)
        return comparison
    if timing != "grid":
        raise ValueError("timing must be one of %s, not %r" % (", ".join(TIMINGS), timing))
    if first_gap == "fit":
        gap, _ = fit_first_gap(run, nav_config)
        from_log = len(run.commands) > 1
    elif first_gap == "estimate":
        estimate = estimate_first_gap(run, nav_config)
        from_log = estimate is not None
        gap = estimate if estimate is not None else default_first_gap_s
    else:
        raise ValueError("first_gap must be 'fit' or 'estimate', not %r" % (first_gap,))
    lead = DECISION_PERIOD_S - gap  # the first command this much after t = 0, the second at one period
    result = _run(run, run.actions, nav_config, lead, len(run.actions) * DECISION_PERIOD_S)
    fitted = min(FIT_COMMANDS, len(run.commands) - 1) if first_gap == "fit" else 0
    return compare(run, result.events, gap, from_log, fitted)


@dataclasses.dataclass(frozen=True)
class LoggedProfile:
    """What :func:`self_agreement` needs of one logged run (and, once replayed, of our run)."""

    name: str
    group: Tuple[str, str, str]         # (type, experiment folder, map)
    actions: Tuple[int, ...]
    explored: Tuple[int, ...]           # explored cells when each command's handling started, then at the end
    replayed: Optional[Tuple[int, ...]] = None   # the same, from our replay (RunComparison.explored_replayed)

    @classmethod
    def of(cls, run: LoggedRun) -> "LoggedProfile":
        return cls(run.source, (run.place[0], experiment_folder(run.source), run.map_name), tuple(run.actions),
                   tuple(c.explored_before for c in run.commands) + (run.explored_final,))


def _shared_indices(a: LoggedProfile, b: LoggedProfile) -> Tuple[int, List[int]]:
    """(K, the explored-list indices both runs owe to their first K common commands): the start of each shared
    command, the start of command K when both have one, and the end when the whole sequences are equal."""
    k = 0
    for x, y in zip(a.actions, b.actions):
        if x != y:
            break
        k += 1
    if a.actions == b.actions:
        return k, list(range(len(a.explored)))
    both_go_on = k < len(a.actions) and k < len(b.actions)
    return k, list(range(k + 1 if both_go_on else k))


def _within(x: Sequence[int], y: Sequence[int], indices: Sequence[int], tolerance: int) -> bool:
    return all(abs(x[i] - y[i]) <= tolerance for i in indices)


def _bin_label(low: int, high: Optional[int]) -> str:
    return "%d-%d" % (low, high - 1) if high is not None else "%d+" % low


def self_agreement(profiles: Sequence[LoggedProfile], tolerance: int = TOLERANCE_CELLS,
                   bins: Sequence[Tuple[int, Optional[int]]] = SHARED_BINS) -> List[Dict[str, Any]]:
    """2022 against itself, per run type and range of shared commands K (see the module docstring).

    For every pair of runs of one (type, folder, map) whose first K >= ``bins[0][0]`` commands are equal: whether
    their explored cells stay within ``tolerance`` of each other at every shared command (``pairs_within``), and,
    for both runs of the pair when they were replayed, whether our replay stays within ``tolerance`` of the log at
    the same commands (``replay_prefixes``, ``replay_within``)."""
    groups: Dict[Tuple[str, str, str], List[LoggedProfile]] = collections.defaultdict(list)
    for profile in profiles:
        groups[profile.group].append(profile)
    rows: Dict[Tuple[str, int], Dict[str, Any]] = {}
    for (kind, _, _), members in sorted(groups.items()):
        for i, a in enumerate(members):
            for b in members[i + 1:]:
                k, indices = _shared_indices(a, b)
                where = next((n for n, (low, high) in enumerate(bins)
                              if k >= low and (high is None or k < high)), None)
                if where is None or not indices:
                    continue
                row = rows.setdefault((kind, where), {
                    "type": kind, "shared_commands": _bin_label(*bins[where]), "pairs": 0, "pairs_within": 0,
                    "replay_prefixes": 0, "replay_within": 0})
                row["pairs"] += 1
                row["pairs_within"] += _within(a.explored, b.explored, indices, tolerance)
                for p in (a, b):
                    if p.replayed is not None:
                        row["replay_prefixes"] += 1
                        row["replay_within"] += _within(p.explored, p.replayed, indices, tolerance)
    out = []
    for key in sorted(rows):
        row = rows[key]
        row["pairs_within_pct"] = round(100.0 * row["pairs_within"] / row["pairs"], 1)
        row["replay_within_pct"] = (round(100.0 * row["replay_within"] / row["replay_prefixes"], 1)
                                    if row["replay_prefixes"] else None)
        out.append(row)
    return out


def best_single_match(explored: Sequence[Sequence[int]], tolerance: int = TOLERANCE_CELLS) -> int:
    """The most runs (explored cells at each command, runs given identical commands) that one trajectory can
    stay within ``tolerance`` cells of at every command: the largest subset whose values span at most
    2 x ``tolerance`` at every command (an exact search over the windows, memoised on the runs still kept)."""
    runs = [tuple(e) for e in explored]
    if not runs:
        return 0
    n_points = min(len(e) for e in runs)
    best = [0]
    memo: Dict[Tuple[int, frozenset], int] = {}

    def search(point: int, kept: frozenset) -> int:
        if len(kept) <= best[0]:
            return 0
        if point == n_points:
            best[0] = max(best[0], len(kept))
            return len(kept)
        key = (point, kept)
        if key in memo:
            return memo[key]
        values = sorted({runs[r][point] for r in kept})
        result = 0
        for low in values:   # every maximal window [low, low + 2 tolerance] starts at a value
            inside = frozenset(r for r in kept if low <= runs[r][point] <= low + 2 * tolerance)
            result = max(result, search(point + 1, inside))
        memo[key] = result
        return result

    search(0, frozenset(range(len(runs))))
    return best[0]


def identical_command_groups(profiles: Sequence[LoggedProfile], tolerance: int = TOLERANCE_CELLS,
                             min_runs: int = 3) -> List[Dict[str, Any]]:
    """Per (type, folder, map) and command sequence received by at least ``min_runs`` runs: how many runs, how
    many one trajectory could match at every command (:func:`best_single_match`) and how many our replay did."""
    groups: Dict[Tuple[Tuple[str, str, str], Tuple[int, ...]], List[LoggedProfile]] = collections.defaultdict(list)
    for profile in profiles:
        groups[(profile.group, profile.actions)].append(profile)
    out = []
    for (group, _), members in sorted(groups.items()):
        if len(members) < min_runs:
            continue
        everywhere = range(len(members[0].explored))
        out.append({"type": group[0], "folder": group[1], "map": group[2], "commands": len(members[0].actions),
                    "runs": len(members), "one_trajectory_can_match": best_single_match(
                        [m.explored for m in members], tolerance),
                    "replay_matched": sum(m.replayed is not None and _within(m.explored, m.replayed, everywhere,
                                                                            tolerance) for m in members)})
    return out


def run_name(run: LoggedRun) -> str:
    """The run's path in the original tree (``<type>/<conf>/<Exp-...>/<map>/<log>``, without ``.txt``), or the
    log's file name."""
    kind, conf, exp = run.place
    base = run.source.replace("\\", "/").rsplit("/", 1)[-1]
    for suffix in (".gz", ".txt"):
        base = base[:-len(suffix)] if base.endswith(suffix) else base
    if conf == "?":
        return base
    return "/".join((kind, conf, exp, run.map_name, base))


@dataclasses.dataclass
class ReplaySummary:
    """Match counts over many replayed runs, grouped by type, configuration and map, and the skipped logs."""

    comparisons: List[Dict[str, Any]] = dataclasses.field(default_factory=list)  # RunComparison.to_record()s
    skipped: List[str] = dataclasses.field(default_factory=list)                  # one line per skipped log
    profiles: List[LoggedProfile] = dataclasses.field(default_factory=list)       # for the 2022 self-agreement
    timing: str = "log-order"                                                      # how the commands were timed

    def agreement(self) -> List[Dict[str, Any]]:
        return self_agreement(self.profiles)

    def identical_groups(self) -> List[Dict[str, Any]]:
        return identical_command_groups(self.profiles)

    def add(self, comparison: RunComparison) -> None:
        record = comparison.to_record()
        kept = {k: record[k] for k in ("source", "type", "conf", "map", "commands", "every_command_within_one_cell",
                                       "final_within_one_cell", "after_fit_within_one_cell", "explored_final_pct",
                                       "takeoffs", "landings")}
        for key in ("commands_released", "paths_part", "segments_by_transition", "takeoff_next_cell_as_strategy",
                    "takeoff_by_approach", "takeoff_situations_2022", "cell_repeats", "takeoff_first_cell_repeats",
                    "ensemble"):
            kept[key] = record[key]
        self.comparisons.append(kept)

    def groups(self, keys: Sequence[str]) -> List[Tuple[Tuple[str, ...], Dict[str, Any]]]:
        """Match counts per group of ``keys`` (e.g. ("type", "conf", "map"))."""
        grouped: Dict[Tuple[str, ...], List[Dict[str, Any]]] = collections.defaultdict(list)
        for record in self.comparisons:
            grouped[tuple(record[k] for k in keys)].append(record)
        return [(key, _counts(grouped[key])) for key in sorted(grouped, key=_natural_key)]

    def released(self) -> Dict[str, Dict[str, int]]:
        """With ``timing="log-order"``: per run type, the commands after the first that :class:`LogOrderRelease`
        placed where the log did ("aligned"), at their window's start ("ahead") or end ("behind")."""
        out: Dict[str, Dict[str, int]] = {}
        for record in self.comparisons:
            counts = out.setdefault(record["type"], {"aligned": 0, "ahead": 0, "behind": 0})
            for key, n in record.get("commands_released", {}).items():
                counts[key] += n
        return out if self.timing == "log-order" else {}

    def partings(self) -> List[Dict[str, Any]]:
        """Per run type and transition (previous command -> command): the segments reached before the paths part
        (:func:`where_paths_part`, counted in every run up to its parting), how many part there, and how."""
        rows: Dict[Tuple[str, str], Dict[str, Any]] = {}
        for record in self.comparisons:
            for label, n in record.get("segments_by_transition", {}).items():
                row = rows.setdefault((record["type"], label), {"type": record["type"], "transition": label,
                                                                "segments": 0, "parted": 0, "other_cell": 0})
                row["segments"] += n
            part = record.get("paths_part")
            if part is not None:
                row = rows[(record["type"], part["transition"])]
                row["parted"] += 1
                row["other_cell"] += part["how"] == "other cell"
        out = sorted(rows.values(), key=lambda r: (r["type"], -r["parted"], r["transition"]))
        for row in out:
            row["parted_pct"] = round(100.0 * row["parted"] / row["segments"], 1)
        return out

    def takeoff_rules(self) -> Dict[str, Dict[str, List[int]]]:
        """Per run type, :func:`takeoff_rule` summed over the runs: {"2022": [followed, take-offs], "replay": ...}."""
        out: Dict[str, Dict[str, List[int]]] = {}
        for record in self.comparisons:
            sums = out.setdefault(record["type"], {"2022": [0, 0], "replay": [0, 0]})
            for side, (followed, total) in record.get("takeoff_next_cell_as_strategy", {}).items():
                sums[side][0] += followed
                sums[side][1] += total
        return out

    def takeoff_approach(self) -> Dict[str, Dict[str, Dict[str, List[int]]]]:
        """Per run type and side ("2022", "replay"), :func:`takeoff_bins` summed over the runs."""
        out: Dict[str, Dict[str, Dict[str, List[int]]]] = {}
        for record in self.comparisons:
            sides = out.setdefault(record["type"], {"2022": {}, "replay": {}})
            for side, bins in record.get("takeoff_by_approach", {}).items():
                for label, counts in bins.items():
                    row = sides[side].setdefault(label, [0, 0, 0])
                    for i, n in enumerate(counts):
                        row[i] += n
        return out

    def repeats(self, key: str = "cell_repeats") -> Dict[str, Dict[str, Dict[int, int]]]:
        """Per run type and side, a repeat histogram summed over the runs: ``key`` "cell_repeats"
        (:func:`cell_repeats`) or "takeoff_first_cell_repeats" (:func:`takeoff_repeats`)."""
        out: Dict[str, Dict[str, Dict[int, int]]] = {}
        for record in self.comparisons:
            sides = out.setdefault(record["type"], {"2022": {}, "replay": {}})
            for side, histogram in record.get(key, {}).items():
                for k, n in histogram.items():
                    sides[side][int(k)] = sides[side].get(int(k), 0) + n
        return {kind: {side: dict(sorted(h.items())) for side, h in sides.items()} for kind, sides in out.items()}

    def takeoff_situations(self) -> Dict[str, Dict[str, int]]:
        """Per run type, :func:`same_situation_outcomes` over the 2022 take-offs of every run."""
        cases: Dict[str, List[Tuple[Tuple[Any, ...], bool]]] = collections.defaultdict(list)
        for record in self.comparisons:
            for approach, since, first, repeats, following in record.get("takeoff_situations_2022", ()):
                situation = (record["map"], None if approach is None else tuple(approach), tuple(since),
                             tuple(first), repeats)
                cases[record["type"]].append((situation, following))
        return {kind: same_situation_outcomes(v) for kind, v in sorted(cases.items())}

    def ensembles(self) -> List[Dict[str, Any]]:
        """Per run type, :func:`ensemble` summed over the runs that have one: how often a member matches the log
        and the replay, how often two members match each other (``pairs_within_pct``, the mean over the runs of
        each run's share), ``ceiling_pct``, and the runs that the replay or any member matches.

        The ceiling: if 2022's runs given a log varied as the members do, a replay X matches the log with some
        chance q (the log within one cell of X at every command); two independent draws then both fall within one
        cell of X with chance q^2, and two such draws are within two cells of each other. So q^2 is at most the
        chance that two members agree within two cells (``pairs_within_2``), and on average over the runs q is at
        most the square root of the mean of that chance: no replay, however faithful, matches more runs."""
        rows: Dict[str, Dict[str, Any]] = {}
        for record in self.comparisons:
            e = record.get("ensemble")
            if not e:
                continue
            row = rows.setdefault(record["type"], {"type": record["type"], "runs": 0, "members": 0,
                                                   "members_within": 0, "replay_like": 0, "pairs_share": 0.0,
                                                   "pairs_share_2": 0.0, "final_share_2": 0.0,
                                                   "members_final_within": 0, "any_final_within": 0,
                                                   "replay_final_within": 0,
                                                   "any_within": 0, "replay_within": 0})
            row["runs"] += 1
            row["members"] += e["members"]
            row["members_within"] += e["members_within"]
            row["replay_like"] += e["replay_like"]
            row["pairs_share"] += e["pairs_within"] / e["pairs"] if e["pairs"] else 1.0
            row["pairs_share_2"] += e["pairs_within_2"] / e["pairs"] if e["pairs"] else 1.0
            row["final_share_2"] += e["pairs_final_within_2"] / e["pairs"] if e["pairs"] else 1.0
            row["members_final_within"] += e["members_final_within"]
            row["any_final_within"] += bool(e["any_final_within"])
            row["replay_final_within"] += bool(record["final_within_one_cell"])
            row["any_within"] += bool(e["any_within"])
            row["replay_within"] += bool(record["every_command_within_one_cell"])
        out = []
        for row in (rows[k] for k in sorted(rows)):
            share = row.pop("pairs_share") / row["runs"]
            share_2 = row.pop("pairs_share_2") / row["runs"]
            final_2 = row.pop("final_share_2") / row["runs"]
            row.update(members_within_pct=round(100.0 * row["members_within"] / row["members"], 1),
                       replay_like_pct=round(100.0 * row["replay_like"] / row["members"], 1),
                       pairs_within_pct=round(100.0 * share, 1), pairs_within_2_pct=round(100.0 * share_2, 1),
                       ceiling_pct=round(100.0 * math.sqrt(share_2), 1),
                       replay_within_pct=round(100.0 * row["replay_within"] / row["runs"], 1),
                       any_within_pct=round(100.0 * row["any_within"] / row["runs"], 1),
                       members_final_within_pct=round(100.0 * row["members_final_within"] / row["members"], 1),
                       pairs_final_within_2_pct=round(100.0 * final_2, 1),
                       final_ceiling_pct=round(100.0 * math.sqrt(final_2), 1),
                       replay_final_within_pct=round(100.0 * row["replay_final_within"] / row["runs"], 1),
                       any_final_within_pct=round(100.0 * row["any_final_within"] / row["runs"], 1))
            out.append(row)
        return out

    def to_json(self) -> str:
        return json.dumps({"tolerance_cells": TOLERANCE_CELLS, "timing": self.timing,
                           "commands_released": self.released(), "runs": len(self.comparisons),
                           "skipped": len(self.skipped), "skipped_logs": self.skipped,
                           "by_type": [dict(zip(("type",), k), **v) for k, v in self.groups(("type",))],
                           "by_type_conf": [dict(zip(("type", "conf"), k), **v)
                                            for k, v in self.groups(("type", "conf"))],
                           "by_type_conf_map": [dict(zip(("type", "conf", "map"), k), **v)
                                                for k, v in self.groups(("type", "conf", "map"))],
                           "self_agreement_2022": self.agreement(),
                           "paths_part": self.partings(), "takeoff_next_cell_as_strategy": self.takeoff_rules(),
                           "takeoff_by_approach": self.takeoff_approach(),
                           "takeoff_same_situation_2022": self.takeoff_situations(),
                           "cell_repeats": self.repeats("cell_repeats"),
                           "takeoff_first_cell_repeats": self.repeats("takeoff_first_cell_repeats"),
                           "identical_command_groups": self.identical_groups(),
                           "ensemble": self.ensembles()},
                          indent=1) + "\n"

    def to_markdown(self) -> str:
        lines = ["# Replay of the 2022 runs", "",
                 "Runs replayed: %d; logs skipped: %d. A run matches *every command* when the replay's explored "
                 "cells are within %d cell of the log's when every command's handling started and at the end; "
                 "*final* when they are at the end; *after the fit* at every command after those that fitted the "
                 "first command's lead (commands 1 to %d, see fit_first_gap) and at the end: the held-out part."
                 % (len(self.comparisons), len(self.skipped), TOLERANCE_CELLS, FIT_COMMANDS), ""]
        if self.timing == "log-order":
            lines += ["Commands timed by the log's order (LogOrderRelease): each where the log received it among the "
                      "navigation's steps, within the window of the planner's grid; nothing is fitted, so *after the "
                      "fit* is *every command*. Commands after the first, placed as in the log / at the window's "
                      "start (our navigation ahead) / at its end (behind): "
                      + "; ".join("%s %d / %d / %d" % (kind, c["aligned"], c["ahead"], c["behind"])
                                  for kind, c in sorted(self.released().items())) + ".", ""]
        for keys in (("type",), ("type", "conf"), ("type", "conf", "map")):
            lines += ["| %s | runs | every command | after the fit | final | take-offs equal | landings equal |"
                      % " | ".join(keys), "|%s---:|---:|---:|---:|---:|---:|" % ("---|" * len(keys))]
            for key, c in self.groups(keys):
                lines.append("| %s | %d | %d (%.0f %%) | %d (%.0f %%) | %d (%.0f %%) | %d | %d |" % (
                    " | ".join(key), c["runs"], c["every_command_within"], c["every_command_within_pct"],
                    c["after_fit_within"], c["after_fit_within_pct"],
                    c["final_within"], c["final_within_pct"], c["takeoffs_equal"], c["landings_equal"]))
            lines.append("")
        lines += self._agreement_markdown() + self._ensemble_markdown() + self._parting_markdown() + \
            self._repeats_markdown()
        if self.skipped:
            lines += ["## Skipped logs", ""] + ["- %s" % message for message in self.skipped] + [""]
        return "\n".join(lines) + "\n"


    def _ensemble_markdown(self) -> List[str]:
        rows = self.ensembles()
        if not rows:
            return []
        lines = ["## How much the log decides", "",
                 "Each run replayed again by an ensemble of members, each drawing what the log does not record "
                 "(spar's timer phase against the emulator's ticks, each goal's latency within %.0f ms of the fitted "
                 "one, and when in its logged step each command came); at every command within one cell: members "
                 "that match the log, members that match the replay, pairs of members that match each other (within "
                 "one cell, and within two: the mean over the runs of each run's share), the ceiling (the square "
                 "root of the two-cell agreement: if 2022 varied as the members do, no replay matches more runs on "
                 "average, see ReplaySummary.ensembles), and the runs that the replay, or the replay or any member, "
                 "match." % (1000 * MEMBER_LATENCY_SPREAD_S), "",
                 "| type | runs | members | members match the log | members match the replay | members agree "
                 "| within two cells | ceiling | the replay matches | replay or a member |",
                 "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in rows:
            lines.append("| %s | %d | %d | %d (%.1f %%) | %d (%.1f %%) | %.1f %% | %.1f %% | %.1f %% | %d (%.1f %%) "
                         "| %d (%.1f %%) |"
                         % (r["type"], r["runs"], r["members"], r["members_within"], r["members_within_pct"],
                            r["replay_like"], r["replay_like_pct"], r["pairs_within_pct"], r["pairs_within_2_pct"],
                            r["ceiling_pct"], r["replay_within"], r["replay_within_pct"], r["any_within"],
                            r["any_within_pct"]))
        lines += ["", "The final explored area alone, within one cell:", "",
                  "| type | members match the log | members agree within two cells | ceiling | the replay matches "
                  "| replay or a member |", "|---|---:|---:|---:|---:|---:|"]
        for r in rows:
            lines.append("| %s | %d (%.1f %%) | %.1f %% | %.1f %% | %d (%.1f %%) | %d (%.1f %%) |"
                         % (r["type"], r["members_final_within"], r["members_final_within_pct"],
                            r["pairs_final_within_2_pct"], r["final_ceiling_pct"], r["replay_final_within"],
                            r["replay_final_within_pct"], r["any_final_within"], r["any_final_within_pct"]))
        return lines + [""]

    def _parting_markdown(self) -> List[str]:
        rows = [r for r in self.partings() if r["parted"]]
        rules = self.takeoff_rules()
        if not rows and not rules:
            return []
        lines = ["## Where the paths part", "",
                 "The first command whose segment moves to other cells than the log's (a cell commanded again in a "
                 "row counted once), by transition from the previous command: the segments of that transition "
                 "reached up to the parting, how many part there, and how many of those choose another cell (the "
                 "others make a move more or less).", "",
                 "| type | transition | segments | part there | other cell |", "|---|---|---:|---:|---:|"]
        for r in rows:
            lines.append("| %s | %s | %d | %d (%.1f %%) | %d |" % (r["type"], r["transition"], r["segments"],
                                                                   r["parted"], r["parted_pct"], r["other_cell"]))
        lines.append("")
        if rules:
            lines += ["After each take-off but a run's first, the cell moved to after the first cell is the one the "
                      "as-run strategy gives from that first cell (the UAV measured in it when it planned):", ""]
            for kind, sides in sorted(rules.items()):
                lines.append("- %s: 2022 %s, replay %s" % (kind, _share(*sides["2022"]), _share(*sides["replay"])))
            lines.append("")
        approach = self.takeoff_approach()
        if any(sides["2022"] or sides["replay"] for sides in approach.values()):
            lines += ["The same take-offs after a landing at the origin (a diagonal first move), by the approach: how "
                      "much more the UAV flew to the landing along the row axis than along the column axis, towards "
                      "the first cell (the difference of the approach direction's two components, -1.41 to 1.41, "
                      "see takeoff_cases; positive: it touches down off the origin towards the first cell's row "
                      "border and crosses that border first). Following: the next cell is the strategy's from the "
                      "first cell; approach's axis: it is the strategy's from the cell across that border only "
                      "(the UAV measured there).", "",
                      "| type | asymmetry | 2022 take-offs | following | approach's axis | replay take-offs | "
                      "following | approach's axis |", "|---|---|---:|---:|---:|---:|---:|---:|"]
            for kind, sides in sorted(approach.items()):
                for label in sorted(set(sides["2022"]) | set(sides["replay"]), key=float):
                    a, b = sides["2022"].get(label, [0, 0, 0]), sides["replay"].get(label, [0, 0, 0])
                    lines.append("| %s | %s | %d | %s | %d | %d | %s | %d |" % (
                        kind, label, a[0], _pct(a[1], a[0]), a[2], b[0], _pct(b[1], b[0]), b[2]))
            lines.append("")
        same = {k: v for k, v in self.takeoff_situations().items() if v["groups"]}
        if same:
            lines += ["2022 against itself after take-offs: take-offs of one map in the same logged situation (the "
                      "cell the UAV last moved to before it, the commands since, the first cell after it and how "
                      "often that was commanded), in groups of 3 or more; the share with their group's majority "
                      "outcome (following the strategy or not) is about as often as any replay can follow the log "
                      "there, the log telling no more of them.", ""]
            for kind, v in same.items():
                lines.append("- %s: %d groups, %d take-offs, %s with the majority outcome; %d groups saw both" % (
                    kind, v["groups"], v["cases"], _share(v["majority"], v["cases"]), v["groups_with_both"]))
            lines.append("")
        return lines

    def _repeats_markdown(self) -> List[str]:
        cells, takeoffs = self.repeats("cell_repeats"), self.repeats("takeoff_first_cell_repeats")
        if not any(sides["2022"] or sides["replay"] for sides in cells.values()):
            return []
        top = REPEAT_COLUMNS
        head = " | ".join(str(k) for k in range(1, top)) + " | %d+" % top
        lines = ["## How often a cell is commanded in a row", "",
                 "A cell that reaching it does not change (safe, or explored already) is commanded again until the "
                 "UAV is measured in it (cell_repeats): how many times in a row, counted over every run's moves; "
                 "more times than 2022 means our UAV crossed the cell borders later, fewer means sooner.", ""]
        for title, table in (("Every move:", cells), ("The first cell after a take-off after a landing at the origin "
                                                       "(takeoff_repeats):", takeoffs)):
            lines += [title, "", "| type | side | %s |" % head, "|---|---|%s" % ("---:|" * top)]
            for kind, sides in sorted(table.items()):
                for side in ("2022", "replay"):
                    h = sides[side]
                    row = [h.get(k, 0) for k in range(1, top)] + [sum(n for k, n in h.items() if k >= top)]
                    lines.append("| %s | %s | %s |" % (kind, side, " | ".join(str(n) for n in row)))
            lines.append("")
        return lines

    def _agreement_markdown(self) -> List[str]:
        rows, groups = self.agreement(), self.identical_groups()
        if not rows and not groups:
            return []
        lines = ["## How closely 2022 repeats itself", "",
                 "Pairs of runs of one experiment folder and map that received the same first K commands: the share "
                 "whose explored cells stay within %d cell of each other at every shared command, beside the share "
                 "of the same run prefixes (both runs of each pair) that the replay matches within %d cell of its "
                 "log." % (TOLERANCE_CELLS, TOLERANCE_CELLS), "",
                 "| type | shared commands K | pairs | 2022 pairs within | run prefixes | replay within |",
                 "|---|---|---:|---:|---:|---:|"]
        for r in rows:
            lines.append("| %s | %s | %d | %d (%.1f %%) | %d | %s |" % (
                r["type"], r["shared_commands"], r["pairs"], r["pairs_within"], r["pairs_within_pct"],
                r["replay_prefixes"], "-" if r["replay_within_pct"] is None
                else "%d (%.1f %%)" % (r["replay_within"], r["replay_within_pct"])))
        lines.append("")
        if groups:
            lines += ["Runs of one folder and map that received identical commands throughout: how many a single "
                      "trajectory (a replay with one lead for all of them) could match within %d cell at every "
                      "command, and how many the replay matches (with the first command's lead fitted, each run has "
                      "its own)." % TOLERANCE_CELLS, "",
                      "| type | folder | map | commands | runs | one trajectory can match | replay matches |",
                      "|---|---|---|---:|---:|---:|---:|"]
            for g in groups:
                lines.append("| %s | %s | %s | %d | %d | %d | %d |" % (
                    g["type"], g["folder"].rsplit("/", 1)[-1], g["map"], g["commands"], g["runs"],
                    g["one_trajectory_can_match"], g["replay_matched"]))
            lines.append("")
        return lines


def _pct(part: int, whole: int) -> str:
    return "%d (%.0f %%)" % (part, 100.0 * part / whole) if whole else "0"


def _share(part: int, whole: int) -> str:
    return "%d of %d (%.0f %%)" % (part, whole, 100.0 * part / whole) if whole else "0 of 0"


def _counts(records: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    n = len(records)
    every = sum(r["every_command_within_one_cell"] for r in records)
    final = sum(r["final_within_one_cell"] for r in records)
    after = sum(r["after_fit_within_one_cell"] for r in records)
    return {"runs": n, "every_command_within": every, "every_command_within_pct": round(100.0 * every / n, 1),
            "after_fit_within": after, "after_fit_within_pct": round(100.0 * after / n, 1),
            "final_within": final, "final_within_pct": round(100.0 * final / n, 1),
            "takeoffs_equal": sum(r["takeoffs"]["2022"] == r["takeoffs"]["replay"] for r in records),
            "landings_equal": sum(r["landings"]["2022"] == r["landings"]["replay"] for r in records)}


def _natural_key(key: Tuple[str, ...]):
    import re
    return [[int(t) if t.isdigit() else t for t in re.split(r"(\d+)", part)] for part in key]


def _replay_text(job: Tuple[str, str, Any, float, str, str, Optional[float], int, int]
                 ) -> Tuple[RunComparison, str]:
    """One run replayed from its log text (a worker process's task): (its comparison, its output name)."""
    name, text, nav_config, default_gap, first_gap, timing, window_s, members, seed = job
    run = parse_log_text(text, name)
    return replay_run(run, nav_config, default_gap, first_gap, timing, window_s, members, seed), run_name(run)


def _in_order(jobs: Iterable[Any], work: Callable[[Any], Any], workers: int) -> Iterable[Any]:
    """``map(work, jobs)`` over ``workers`` processes, in order, with at most two jobs per worker in flight (the
    log texts are not all read ahead)."""
    if workers <= 1:
        yield from map(work, jobs)
        return
    import concurrent.futures
    pending: "collections.deque" = collections.deque()
    with concurrent.futures.ProcessPoolExecutor(workers) as pool:
        for job in jobs:
            pending.append(pool.submit(work, job))
            if len(pending) >= 2 * workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()


def replay_logs(sources: Iterable[Tuple[str, Callable[[], str]]], out_dir: Optional[Path] = None,
                navigation: Any = "navigation_as_run", on_skip: Callable[[str], None] = lambda line: None,
                on_run: Callable[[RunComparison], None] = lambda c: None,
                on_read: Callable[[str], None] = lambda name: None,
                sources_again: Optional[Callable[[], Iterable[Tuple[str, Callable[[], str]]]]] = None,
                first_gap: str = "fit", workers: int = 1, timing: str = "log-order",
                window_s: Optional[float] = None, members: int = 0, seed: int = 0) -> ReplaySummary:
    """Replay every log of ``sources`` ((name, text reader) pairs, see ``navlog.iter_log_sources``).

    Two passes over the logs (memory stays flat): the first reads each log (and, with ``first_gap="estimate"``,
    estimates its first-command gap, giving each experiment folder's median for the logs that do not tell theirs);
    the second (over ``sources_again()`` when given, else the same, re-iterable, sources) replays and compares, in
    ``workers`` processes, with the commands timed by ``timing`` (see :func:`replay_run`; with ``members``, each
    run's :func:`ensemble` too, seeded by ``seed``). A log that cannot be
    read is reported once through ``on_skip`` (a line naming the file and line) and counted in the summary.
    With ``out_dir``, each run's comparison goes to ``<out>/runs/<type>/<conf>/<Exp>/<map>/<log>.json`` (written
    atomically) and the summary to ``<out>/summary.json`` and ``summary.md``.
    """
    if first_gap not in ("fit", "estimate"):
        raise ValueError("first_gap must be 'fit' or 'estimate', not %r" % (first_gap,))
    if timing not in TIMINGS:
        raise ValueError("timing must be one of %s, not %r" % (", ".join(TIMINGS), timing))
    if members and timing != "log-order":
        raise ValueError("an ensemble needs timing='log-order'")
    nav_config = _navigation_config(navigation)
    summary = ReplaySummary(timing=timing)
    gaps: Dict[str, List[float]] = {}
    profiles: Dict[str, LoggedProfile] = {}
    bad = set()
    for name, read in sources:
        try:
            run = parse_log_text(read(), name)
        except NavigationLogError as err:
            bad.add(name)
            summary.skipped.append(str(err))
            on_skip(str(err))
            continue
        if first_gap == "estimate" and timing == "grid":
            gap = estimate_first_gap(run, nav_config)
            if gap is not None:
                gaps.setdefault(experiment_folder(run.source), []).append(gap)
        profiles[name] = LoggedProfile.of(run)
        on_read(name)
    medians = {folder: statistics.median(values) for folder, values in gaps.items()}
    jobs = ((name, read(), nav_config, medians.get(experiment_folder(name), DECISION_PERIOD_S), first_gap, timing,
             window_s, members, seed)
            for name, read in (sources_again() if sources_again is not None else sources) if name not in bad)
    used = set()
    for comparison, relative in _in_order(jobs, _replay_text, workers):
        summary.add(comparison)
        name = comparison.source
        if name in profiles:
            profiles[name] = dataclasses.replace(profiles[name], replayed=tuple(comparison.explored_replayed))
        if out_dir is not None:
            if relative in used:  # two logs of the same name outside the original tree
                relative = "%s.%d" % (relative, len(used))
            used.add(relative)
            write_text(Path(out_dir) / "runs" / (relative + ".json"),
                       json.dumps(comparison.to_record(), indent=1) + "\n")
        on_run(comparison)
    summary.profiles = list(profiles.values())
    if out_dir is not None:
        write_text(Path(out_dir) / "summary.json", summary.to_json())
        write_text(Path(out_dir) / "summary.md", summary.to_markdown())
    return summary


def experiment_folder(source: str) -> str:
    """``.../<conf>/<Exp-...>`` of a log path ``.../<conf>/<Exp-...>/<map>/<log>.txt`` (or its parent folder)."""
    parts = source.replace("\\", "/").split("/")
    return "/".join(parts[:-2]) if len(parts) > 2 else "/".join(parts[:-1])
