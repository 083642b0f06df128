"""A picture of one run, from its result record and event log only (no re-simulation, no display needed).

Left: the map (cells by type: boundary, safe, dangerous, unexplored, target), the cells the run explored, the flown
path, the start cell, take-offs, landings (touchdowns), emergency landings and unsafe events. Right, over mission
time: the planner's belief over the flight states at each decision, the chosen actions, the battery and the
explored percentage (with the moment the target was found).

Inputs are what every harness writes (``uav4pe_navigation.recorder``): ``<run>.result.json`` (or a campaign's
``<map>_logRun_N<k>_result.json``, whose ``mission`` holds the record) and the event log it names. The path and
the battery come from the log's ``track`` events; a log without them (older runs) still gives a picture, the path
through the centres of the cells reached and the battery at the events that report it, and says so.

    plot_run("sim_runs/conf7.1_map-16A_seed0.result.json")          # -> conf7.1_map-16A_seed0.plot.png beside it
    uav4pe-sim --plot                                               # the same, right after the run
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import matplotlib

matplotlib.use('Agg')  # headless: no display is ever needed
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from uav4pe_environments import vocabulary  # noqa: E402
from uav4pe_environments.maps import GridMap, MapError, load_map  # noqa: E402
from uav4pe_environments.vocabulary import Cell  # noqa: E402

from uav4pe_experiments.errors import InputError  # noqa: E402
from uav4pe_experiments.files import save_png  # noqa: E402

PLOT_SUFFIX = '.plot.png'

# Cell colours, by the vocabulary's codes; explored cells are drawn over unexplored ones.
CELL_COLOURS = {Cell.BOUNDARY: '#4d4d4d', Cell.SAFE: '#93c47d', Cell.DANGEROUS: '#e06666',
                Cell.UNEXPLORED: '#d9d9d9', Cell.TARGET: '#ffd966', Cell.EXPLORED: '#6fa8dc'}
CELL_LEGEND = ((Cell.SAFE, 'safe'), (Cell.DANGEROUS, 'dangerous'), (Cell.UNEXPLORED, 'unexplored'),
               (Cell.EXPLORED, 'explored by this run'), (Cell.TARGET, 'target cell'), (Cell.BOUNDARY, 'boundary'))
ACTION_COLOURS = ('#7f7f7f', '#9467bd', '#1f77b4', '#ff7f0e', '#2ca02c')  # per vocabulary.Action


class RunPlotError(InputError):
    """A run whose files cannot be drawn (the message names the file and what is wrong)."""


@dataclasses.dataclass
class RunTrace:
    """What the picture shows, taken from the result record and the event log."""

    result: Dict[str, Any]
    decisions: List[Dict[str, Any]]               # t, action, belief (or None)
    explored: List[Tuple[float, float]]           # (t, explored %)
    explored_cells: List[Tuple[int, int]]         # cells this run explored, in order
    path_rc: np.ndarray                           # (n, 2) row, column (fractional) of the flown path
    path_from_track: bool                         # False: path through the centres of the cells reached
    battery: List[Tuple[float, float]]            # (t, fraction)
    battery_from_track: bool
    takeoffs: List[Tuple[float, Tuple[float, float]]]      # (t, (row, col))
    touchdowns: List[Tuple[float, Tuple[int, int]]]        # (t, cell)
    emergencies: List[Tuple[float, Tuple[float, float]]]   # (t, (row, col)) where the emergency landing began
    unsafe: List[Tuple[float, Tuple[int, int], str]]       # (t, cell, kind)
    target_found_t: Optional[float]
    end_t: float


def read_run(result_path: Union[str, Path]) -> Tuple[Dict[str, Any], List[Dict[str, Any]], Path]:
    """(result record, events, event-log path) of a run's result file (a ``uav4pe-sim`` result or a campaign's)."""
    result_path = Path(result_path)
    try:
        document = json.loads(result_path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise RunPlotError(f'{result_path}: cannot read the result: {exc.strerror}')
    except json.JSONDecodeError as exc:
        raise RunPlotError(f'{result_path}:{exc.lineno}: the result is not valid JSON: {exc.msg}')
    record = document.get('mission', document) if isinstance(document, dict) else None
    if not isinstance(record, dict) or 'actionSequence' not in record:
        raise RunPlotError(f'{result_path}: not a run result (no actionSequence key)')
    log_name = record.get('eventLog')
    if not log_name:
        raise RunPlotError(f'{result_path}: the result names no event log (key eventLog)')
    log_path = result_path.parent / str(log_name)
    events = []
    try:
        with open(log_path, encoding='utf-8') as handle:
            for number, line in enumerate(handle, start=1):
                if not line.strip():
                    continue
                try:
                    event = json.loads(line)
                except json.JSONDecodeError as exc:
                    raise RunPlotError(f'{log_path}:{number}: not a JSON event: {exc.msg}')
                if not isinstance(event, dict) or 't' not in event or 'event' not in event:
                    raise RunPlotError(f'{log_path}:{number}: an event needs the keys t and event')
                events.append(event)
    except OSError as exc:
        raise RunPlotError(f'{log_path}: cannot read the event log named by {result_path.name}: {exc.strerror}')
    return record, events, log_path


def _world_to_rc(position, grid_map: GridMap) -> Tuple[float, float]:
    """Fractional (row, col) of a map-frame position; the harnesses put the world origin at the start cell."""
    r0, c0 = grid_map.start_cell
    return (r0 - float(position[0]) / grid_map.cell_size_m, c0 - float(position[1]) / grid_map.cell_size_m)


def trace_run(result: Dict[str, Any], events: Sequence[Dict[str, Any]], grid_map: GridMap) -> RunTrace:
    """Collect the picture's series from the events (see the module docstring)."""
    decisions, explored, explored_cells = [], [(0.0, 0.0)], []
    track, battery_points = [], []
    takeoffs, touchdowns, emergencies, unsafe = [], [], [], []
    cell_path: List[Tuple[float, float]] = [tuple(float(v) for v in grid_map.start_cell)]
    target_found_t = None
    end_t = float(result.get('missionTime_s') or 0.0)
    for event in events:
        t, kind = float(event['t']), event['event']
        if kind == 'decision':
            decisions.append({'t': t, 'action': int(event['action']), 'belief': event.get('belief')})
        elif kind == 'track':
            track.append((t, _world_to_rc(event['position_enu_m'], grid_map)))
            battery_points.append((t, float(event['battery'])))
        elif kind == 'cell_reached':
            cell = tuple(int(v) for v in event['cell'])
            cell_path.append((float(cell[0]), float(cell[1])))
            if event.get('newly_explored'):
                explored_cells.append(cell)
            if 'explored_pct' in event:
                explored.append((t, float(event['explored_pct'])))
        elif kind == 'target_found' and target_found_t is None:
            target_found_t = t
        elif kind == 'touchdown':
            touchdowns.append((t, tuple(int(v) for v in event['cell'])))
        elif kind == 'unsafe':
            unsafe.append((t, tuple(int(v) for v in event.get('cell', grid_map.start_cell)), str(event.get('kind'))))
        elif kind in ('takeoff_started', 'emergency_landing'):
            (takeoffs if kind == 'takeoff_started' else emergencies).append((t, None))
        elif kind == 'run_end':
            end_t = max(end_t, t)
            if 'explored_pct' in event:
                explored.append((t, float(event['explored_pct'])))
        if 'battery' in event and kind != 'track':
            battery_points.append((t, float(event['battery'])))
    from_track = len(track) >= 2

    def where(t: float) -> Tuple[float, float]:
        """The UAV's (row, col) at time t: the last track sample, else the last cell reached or touched down on."""
        if from_track:
            times = [s[0] for s in track]
            index = int(np.searchsorted(times, t, side='right')) - 1
            return track[max(index, 0)][1]
        last = tuple(float(v) for v in grid_map.start_cell)
        for event in events:
            if float(event['t']) > t:
                break
            if event['event'] in ('cell_reached', 'touchdown', 'landed') and 'cell' in event:
                last = tuple(float(v) for v in event['cell'])
        return last

    takeoffs = [(t, where(t)) for t, _ in takeoffs]
    emergencies = [(t, where(t)) for t, _ in emergencies]
    path = np.array([rc for _, rc in track] if from_track else cell_path, dtype=float).reshape(-1, 2)
    battery_points.sort(key=lambda p: p[0])
    if explored[-1][0] < end_t:
        explored.append((end_t, float(result.get('exploredArea', explored[-1][1]))))
    return RunTrace(result, decisions, explored, explored_cells, path, from_track, battery_points, from_track,
                    takeoffs, touchdowns, emergencies, unsafe, target_found_t, end_t)


def _draw_map(axis, trace: RunTrace, grid_map: GridMap) -> None:
    codes = np.array(grid_map.cells, dtype=int)
    for row, col in trace.explored_cells:
        if codes[row, col] in (Cell.UNEXPLORED, Cell.TARGET):
            codes[row, col] = Cell.EXPLORED if codes[row, col] == Cell.UNEXPLORED else Cell.TARGET
    order = sorted(CELL_COLOURS)
    index = np.vectorize({code: i for i, code in enumerate(order)}.get)(codes)
    axis.imshow(index, cmap=ListedColormap([CELL_COLOURS[c] for c in order]), vmin=-0.5, vmax=len(order) - 0.5,
                interpolation='nearest', origin='upper')
    rows, cols = grid_map.shape
    axis.set_xticks(np.arange(-0.5, cols, 1), minor=True)
    axis.set_yticks(np.arange(-0.5, rows, 1), minor=True)
    axis.grid(which='minor', color='white', linewidth=0.4)
    axis.tick_params(which='minor', length=0)
    step = max(1, int(math.ceil(max(rows, cols) / 8)))
    axis.set_xticks(range(0, cols, step))
    axis.set_yticks(range(0, rows, step))
    axis.set_xlabel('column')
    axis.set_ylabel('row')
    explored_targets = {tuple(c) for c in trace.explored_cells}
    for row, col in grid_map.target_cells():
        axis.plot(col, row, marker='*', markersize=14, color='#bf9000' if (row, col) in explored_targets else 'k',
                  markeredgecolor='k', linestyle='none')
    if len(trace.path_rc):
        axis.plot(trace.path_rc[:, 1], trace.path_rc[:, 0], '-', color='#073763', linewidth=1.0, alpha=0.8)
    sr, sc = grid_map.start_cell
    axis.plot(sc, sr, marker='s', markersize=9, markerfacecolor='none', markeredgecolor='k', markeredgewidth=1.5,
              linestyle='none')
    for _t, (row, col) in trace.takeoffs:
        axis.plot(col, row, marker='^', markersize=8, color='#38761d', markeredgecolor='k', linestyle='none')
    for _t, (row, col) in trace.touchdowns:
        axis.plot(col, row, marker='v', markersize=8, color='#0b5394', markeredgecolor='k', linestyle='none')
    for _t, (row, col) in trace.emergencies:
        axis.plot(col, row, marker='X', markersize=11, color='#cc0000', markeredgecolor='k', linestyle='none')
    for _t, (row, col), _kind in trace.unsafe:
        axis.plot(col, row, marker='o', markersize=12, markerfacecolor='none', markeredgecolor='#cc0000',
                  markeredgewidth=2, linestyle='none')
    handles = [Patch(facecolor=CELL_COLOURS[code], edgecolor='k', label=label) for code, label in CELL_LEGEND]
    handles += [
        Line2D([], [], color='#073763', label='flown path' if trace.path_from_track else 'cells reached (no track)'),
        Line2D([], [], marker='s', markerfacecolor='none', markeredgecolor='k', linestyle='none', label='start'),
        Line2D([], [], marker='*', color='k', markersize=10, linestyle='none', label='target'),
        Line2D([], [], marker='^', color='#38761d', markeredgecolor='k', linestyle='none',
               label=f'take-off ({len(trace.takeoffs)})'),
        Line2D([], [], marker='v', color='#0b5394', markeredgecolor='k', linestyle='none',
               label=f'touchdown ({len(trace.touchdowns)})'),
        Line2D([], [], marker='X', color='#cc0000', markeredgecolor='k', linestyle='none',
               label=f'emergency landing began ({len(trace.emergencies)})'),
        Line2D([], [], marker='o', markerfacecolor='none', markeredgecolor='#cc0000', linestyle='none',
               label=f'unsafe event ({len(trace.unsafe)})'),
    ]
    axis.legend(handles=handles, loc='upper left', bbox_to_anchor=(0.0, -0.08), ncol=2, fontsize=7, frameon=False)


def _draw_timelines(axes, trace: RunTrace) -> None:
    belief_axis, action_axis, battery_axis, explored_axis = axes
    end = max(trace.end_t, 1e-6)
    beliefs = [(d['t'], d['belief']) for d in trace.decisions
               if isinstance(d['belief'], list) and len(d['belief']) == vocabulary.N_FLIGHT_STATES]
    if beliefs:
        times = [t for t, _ in beliefs] + [end]
        values = np.array([b for _, b in beliefs] + [beliefs[-1][1]], dtype=float).T
        belief_axis.stackplot(times, values, step='post', labels=vocabulary.FLIGHT_STATE_NAMES, alpha=0.85)
        belief_axis.legend(fontsize=6, ncol=5, loc='lower left', bbox_to_anchor=(0.0, 1.0), frameon=False)
        belief_axis.set_ylim(0, 1)
    else:
        belief_axis.text(0.5, 0.5, 'no belief in the decisions (a policy without one)', ha='center', va='center',
                         transform=belief_axis.transAxes, fontsize=8)
    belief_axis.set_ylabel('belief')
    for action in vocabulary.Action:
        times = [d['t'] for d in trace.decisions if d['action'] == int(action)]
        action_axis.plot(times, [int(action)] * len(times), '|', markersize=10, markeredgewidth=2,
                         color=ACTION_COLOURS[int(action)])
    action_axis.set_yticks(range(vocabulary.N_ACTIONS))
    action_axis.set_yticklabels([f'{name} ({count})' for name, count in
                                 zip(vocabulary.ACTION_NAMES, _action_counts(trace))], fontsize=7)
    action_axis.set_ylim(-0.6, vocabulary.N_ACTIONS - 0.4)
    if trace.battery:
        times, values = zip(*trace.battery)
        style = '-' if trace.battery_from_track else 'o'
        battery_axis.plot(times, [100 * v for v in values], style, color='#bf9000', markersize=3)
    if not trace.battery_from_track:
        battery_axis.text(0.5, 0.5, 'no track events in the log: battery only where an event reports it',
                          ha='center', va='center', transform=battery_axis.transAxes, fontsize=7)
    for t, _where in trace.emergencies:
        battery_axis.axvline(t, color='#cc0000', linestyle=':', linewidth=1)
    battery_axis.set_ylim(0, 105)
    battery_axis.set_ylabel('battery %')
    times, values = zip(*trace.explored)
    explored_axis.step(times, values, where='post', color='#0b5394')
    if trace.target_found_t is not None:
        explored_axis.axvline(trace.target_found_t, color='#bf9000', linestyle='--', linewidth=1)
        explored_axis.annotate('target found', (trace.target_found_t, 5), fontsize=7, color='#7f6000',
                               xytext=(3, 0), textcoords='offset points')
    explored_axis.set_ylim(0, 105)
    explored_axis.set_ylabel('explored %')
    explored_axis.set_xlabel('mission time (s)')
    for axis in axes:
        axis.set_xlim(0, end)
        axis.grid(True, axis='x', alpha=0.3)


def _action_counts(trace: RunTrace) -> List[int]:
    counts = [0] * vocabulary.N_ACTIONS
    for decision in trace.decisions:
        if 0 <= decision['action'] < vocabulary.N_ACTIONS:
            counts[decision['action']] += 1
    return counts


def run_figure(trace: RunTrace, grid_map: GridMap):
    """The matplotlib figure of a traced run."""
    result = trace.result
    figure = plt.figure(figsize=(13.0, 7.2))
    grid = figure.add_gridspec(4, 2, width_ratios=(1.0, 1.35), hspace=0.35, wspace=0.28)
    _draw_map(figure.add_subplot(grid[:, 0]), trace, grid_map)
    first = figure.add_subplot(grid[0, 1])
    axes = [first] + [figure.add_subplot(grid[i, 1], sharex=first) for i in range(1, 4)]
    for axis in axes[:-1]:
        axis.tick_params(labelbottom=False)
    _draw_timelines(axes, trace)
    found = 'found' if result.get('targetFound') else 'not found'
    figure.suptitle(
        f"{result.get('conf')} on {result.get('map')}, seed {result.get('seed')} ({result.get('type', 'run')}): "
        f"{result.get('endReason', '?')} at {trace.end_t:.0f} s; "
        f"explored {float(result.get('exploredArea', 0)):.2f} %, "
        f"target {found}, {len(result.get('actionSequence', []))} actions, "
        f"{result.get('takeoffsCount', len(trace.takeoffs))} take-offs, "
        f"{result.get('emergencyLandings', len(trace.emergencies))} emergency landings", fontsize=10)
    return figure


def resolve_run_map(result: Dict[str, Any], grid_map: Union[GridMap, str, Path, None], source: Path) -> GridMap:
    """The map a run flew: the one given, else the shipped map of the result's name."""
    if isinstance(grid_map, GridMap):
        return grid_map
    try:
        return load_map(grid_map if grid_map is not None else str(result.get('map')))
    except MapError as exc:
        raise RunPlotError(f'{source}: cannot load the map of this run ({exc}); give the map file it flew')


def default_plot_path(result_path: Union[str, Path]) -> Path:
    """``X.result.json`` -> ``X.plot.png``; a campaign's ``..._result.json`` -> ``..._plot.png``."""
    result_path = Path(result_path)
    name = result_path.name
    for suffix, replacement in (('.result.json', PLOT_SUFFIX), ('_result.json', '_plot.png')):
        if name.endswith(suffix):
            return result_path.with_name(name[:-len(suffix)] + replacement)
    return result_path.with_suffix(PLOT_SUFFIX)


def plot_run(result_path: Union[str, Path], out_path: Union[str, Path, None] = None,
             grid_map: Union[GridMap, str, Path, None] = None) -> Path:
    """Draw the run of ``result_path`` to ``out_path`` (default: beside the result); returns the PNG path."""
    result, events, _log = read_run(result_path)
    the_map = resolve_run_map(result, grid_map, Path(result_path))
    if the_map.name != result.get('map'):
        raise RunPlotError(f'{result_path}: the run flew map {result.get("map")!r}, not {the_map.name!r}')
    figure = run_figure(trace_run(result, events, the_map), the_map)
    return save_png(figure, out_path if out_path is not None else default_plot_path(result_path), dpi=100)
