"""The 2022 navigation logs read message by message: what the original navigation did after each command.

``extract --legacy`` applies the original post-processing's line rules (and its blind spots) to build the results
CSV; the replay (``uav4pe_experiments.replay``) needs more: every command received, every cell the navigation moved
to and reached, take-offs and landings, in order. This module reads a log into a :class:`LoggedRun` of
:class:`LoggedCommand` segments (what happened from one ``received:`` line to the next).

Two threads of the original node wrote the log without a lock (original-framework.md 2.7), so two messages are
sometimes glued on one line (``Moving to un-explored cell: [7, 5]received: Explore``). Here every line is split
into its messages by the fixed message vocabulary, so nothing is lost; map prints (rows of ``X . x T G R``) are
skipped, the explored cells are rebuilt from the reached cells on the map (a reached U or T cell became explored,
as in the original's ``explore_state``).

Bad input raises :class:`NavigationLogError` naming the file and line: a log cut short (no final ``Navigation
stopped``, the line the node wrote when the run's time was up, or a last line without its end), a log of another
framework version (a line outside the 2022 vocabulary, no ``Using Map:`` start-up line), or an unknown map.
"""
from __future__ import annotations

import dataclasses
import fnmatch
import gzip
import re
import tarfile
from pathlib import Path
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

from uav4pe_environments.maps import GridMap, MapError, load_map
from uav4pe_environments.vocabulary import ACTION_LABELS, Action

from uav4pe_experiments.errors import InputError

Cell = Tuple[int, int]

#: The command words of ``received:`` lines (original-framework.md 1.2), by action id.
COMMAND_WORDS: Dict[str, int] = {"Stay on ground": Action.STAY_ON_GROUND, "Hover in place": Action.HOVER,
                                 "Explore": Action.EXPLORE, "Inspect": Action.INSPECT, "Land": Action.LAND}
MODE_LINES = {"Simulator topics loaded": "simulation", "Mavros topics loaded": "mavros"}
EXPERIMENT_TYPES = ("simulation", "emulation", "real")

# Every message the 2022 node wrote, longest alternatives first where one is a prefix of another.
_MESSAGES = [
    ("map", r"Using Map: (?P<mapname>\S+?)(?=Path published|$)"),
    ("path", r"Path published"),
    ("topics", r"(?P<topicsname>Simulator topics loaded|Mavros topics loaded)"),
    ("arm", r"Request arm_disarm Result: (?:True|False)\."),
    ("wait_spar", r"Waiting for spar\.\.\."),
    ("wait_command", r"waiting for command"),
    ("command", r"received: (?P<word>Stay on ground|Hover in place|Explore|Inspect|Land)"),
    ("debug_command", r"received: (?:0\.25 m (?:front|back|left|right)|unrecognized command: [^\n]*?\.)"),
    ("takeoff_start", r"Takeoff in progress\.\.\."),
    ("takeoff", r"Take-off complete!"),
    ("move", r"Moving to un-explored cell: \[(?P<mr>-?\d+), (?P<mc>-?\d+)\]"),
    ("explored", r"Explored: (?P<pct>-?\d+(?:\.\d+)?) %"),
    ("reached", r"Reached cell \[(?P<rx>-?\d+(?:\.\d+)?), (?P<ry>-?\d+(?:\.\d+)?), -?\d+(?:\.\d+)?, "
                r"-?\d+(?:\.\d+)?\]"),
    ("waypoint", r"Reached waypoint\."),
    ("completed", r"Exploration Completed\."),
    ("safe_zone", r"Going to a safe zone\.\.\. ?"),
    ("landing", r"Landing\.\.\."),
    ("landed", r"Landed\."),
    ("check_landed", r"Check if landed"),
    ("battery_low", r"Battery under critical level, Safe landing start\."),
    ("battery_landed", r"Emergency land completed\."),
    ("skipped", r"(?P<where>explore_state|go_to_state), Skipping command\. Spar state: (?P<spar>\d+)\."),
    ("stopped", r"Navigation stopped"),
]
_MESSAGE = re.compile("|".join("(?P<%s>%s)" % (name, pattern) for name, pattern in _MESSAGES))
# A printed map row; a piece of one (another thread's message cut into it) is skipped character by character.
_MAP_ROW = re.compile(r"X[X.xTGR?]{14}X")
_MAP_CHARS = frozenset("X.xTGR?")


#: The navigation's steps (log message kind -> the executor event of the same step), in the order logged; the
#: replay places the commands of a run where the log places them among these steps.
STEP_EVENTS: Dict[str, str] = {
    "takeoff_start": "takeoff_in_progress", "takeoff": "takeoff_complete", "move": "moving_to_cell",
    "reached": "cell_reached", "skipped": "goal_skipped", "safe_zone": "going_to_safe_cell", "landing": "landing",
    "landed": "landed", "check_landed": "check_landed", "completed": "exploration_completed"}


class NavigationLogError(InputError):
    """A navigation log that cannot be replayed; the message names the file and line."""


@dataclasses.dataclass
class LoggedCommand:
    """One command and what the 2022 navigation did until the next command (or the end of the run)."""

    index: int                 # 0-based position in the run's command sequence
    action: int                # 0..4
    line: int                  # 1-based line of the ``received:`` message
    explored_before: int       # explorable cells explored when the command arrived
    moves: List[Cell] = dataclasses.field(default_factory=list)     # "Moving to un-explored cell" targets
    reached: List[Cell] = dataclasses.field(default_factory=list)   # "Reached cell" cells
    newly_explored: List[Cell] = dataclasses.field(default_factory=list)  # reached cells that became explored
    takeoffs: int = 0          # "Take-off complete!"
    landings: int = 0          # "Landed."
    skipped_goals: int = 0     # "explore_state, Skipping command." (a goal aborted or preempted)
    steps: List[str] = dataclasses.field(default_factory=list)  # the navigation's steps (STEP_EVENTS names)

    @property
    def label(self) -> str:
        return ACTION_LABELS[self.action]


@dataclasses.dataclass
class LoggedRun:
    """A 2022 run as its navigation log tells it."""

    source: str
    map_name: str
    topics: str                # "simulation" (uavasr) or "mavros" (PX4 SITL in Gazebo, or the real UAV)
    explorable: int
    commands: List[LoggedCommand]
    explored_final: int        # explorable cells explored at the end (at the original's stop, see below)
    completed: bool            # every explorable cell explored
    target_reached: bool
    lines: int

    @property
    def actions(self) -> List[int]:
        return [c.action for c in self.commands]

    @property
    def place(self) -> Tuple[str, str, str]:
        """(type, configuration, experiment folder) from the original tree's path
        ``<type>/<conf>/<Exp-...>/<map>/<log>``; the type falls back to the log's topics line ("simulation", or
        "mavros" for emulation or a real flight) and the others to "?" for a log outside that tree."""
        parts = self.source.replace("\\", "/").split("/")
        for i, part in enumerate(parts[:-2]):
            if part in EXPERIMENT_TYPES and len(parts) - i == 5:
                return part, parts[i + 1], parts[i + 2]
        return self.topics, "?", "?"

    def explored_pct(self, cells: int) -> float:
        return round(100.0 * cells / self.explorable, 2)


def _cell_of_waypoint(x: float, y: float, grid_map: GridMap) -> Cell:
    """The cell of a ``Reached cell [x, y, z, yaw]`` waypoint (cell centres, original-framework.md 2.3)."""
    size = grid_map.cell_size_m
    return (grid_map.start_cell[0] - int(round(x / size)), grid_map.start_cell[1] - int(round(y / size)))


def split_messages(line: str, where: str) -> List[re.Match]:
    """The messages on one physical line, in order; text outside the 2022 vocabulary is an error."""
    if _MAP_ROW.fullmatch(line):
        return []
    found = []
    pos = 0
    while pos < len(line):
        match = _MESSAGE.match(line, pos)
        if match is not None and match.end() > pos:
            found.append(match)
            pos = match.end()
            continue
        if line[pos] in _MAP_CHARS:
            pos += 1
            continue
        raise NavigationLogError("%s: %r is not a message of the 2022 navigation log (another framework version?)"
                                 % (where, line[pos:pos + 60]))
    return found


def parse_log_text(text: str, source: str = "<log>") -> LoggedRun:
    """Read one 2022 navigation log; see the module docstring for what is an error."""
    if "\x00" in text:
        text = text.replace("\x00", "")  # one emulation log has a NUL byte before a message (a torn write)
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    elif lines:
        raise NavigationLogError("%s:%d: the last line has no end (the log was cut short): %r"
                                 % (source, len(lines), lines[-1][:60]))
    if not lines:
        raise NavigationLogError("%s:1: empty file, not a navigation log" % source)
    first = _MESSAGE.match(lines[0])
    if first is None or first.lastgroup != "map":
        raise NavigationLogError("%s:1: does not start with 'Using Map: <map>' (not a 2022 navigation log, or "
                                 "another framework version): %r" % (source, lines[0][:60]))
    map_name = first.group("mapname")
    try:
        grid_map = load_map(map_name)
    except MapError as err:
        raise NavigationLogError("%s:1: %s" % (source, err)) from None
    cells = grid_map.cells.copy()
    explorable = grid_map.explorable_count
    explored = 0
    target_reached = False
    topics = None
    commands: List[LoggedCommand] = []
    pending_move: Optional[Cell] = None
    last_message = None
    last_line = 0
    completed_at: Optional[int] = None
    for number, line in enumerate(lines, start=1):
        where = "%s:%d" % (source, number)
        for match in split_messages(line.rstrip("\r"), where):
            kind = match.lastgroup
            last_message, last_line = kind, number
            if completed_at is not None:
                continue  # after the stop (see below) nothing counts
            current = commands[-1] if commands else None
            if current is not None and kind in STEP_EVENTS \
                    and (kind != "skipped" or match.group("where") == "explore_state"):
                current.steps.append(STEP_EVENTS[kind])
            if kind == "topics":
                topics = MODE_LINES[match.group("topicsname")]
            elif kind == "command":
                commands.append(LoggedCommand(len(commands), COMMAND_WORDS[match.group("word")], number, explored))
            elif kind == "move":
                pending_move = (int(match.group("mr")), int(match.group("mc")))
                if current is not None:
                    current.moves.append(pending_move)
            elif kind == "reached":
                cell = _cell_of_waypoint(float(match.group("rx")), float(match.group("ry")), grid_map)
                if not (0 <= cell[0] < cells.shape[0] and 0 <= cell[1] < cells.shape[1]):
                    raise NavigationLogError("%s: reached cell %s is outside %s" % (where, list(cell), map_name))
                if current is not None:
                    current.reached.append(cell)
                if cells[cell] > 0:
                    target_reached = target_reached or int(cells[cell]) == 2
                    cells[cell] = -1
                    explored += 1
                    if current is not None:
                        current.newly_explored.append(cell)
            elif kind == "takeoff" and current is not None:
                current.takeoffs += 1
            elif kind == "landed" and current is not None:
                current.landings += 1
            elif kind == "skipped" and current is not None and match.group("where") == "explore_state":
                current.skipped_goals += 1
            elif kind == "completed" and explored == explorable:
                # The original post-processing stopped reading here (original-framework.md 6.5): the node had
                # explored everything and landed; later commands only repeated the landing.
                completed_at = number
    if topics is None:
        raise NavigationLogError("%s:%d: no 'Simulator topics loaded' or 'Mavros topics loaded' start-up line up to "
                                 "here (not a 2022 navigation log?)" % (source, len(lines)))
    if completed_at is None and last_message != "stopped":
        raise NavigationLogError("%s:%d: the log ends without 'Navigation stopped' (cut short before the run's end)"
                                 % (source, last_line))
    if not commands:
        raise NavigationLogError("%s:%d: no command was received up to the end (no 'received:' line)"
                                 % (source, len(lines)))
    return LoggedRun(source, map_name, topics, explorable, commands, explored, explored == explorable,
                     target_reached, len(lines))


def decode_log(data: bytes, name: str) -> str:
    """The text of a log file's bytes (gzip-compressed or not)."""
    if data[:2] == b"\x1f\x8b":
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError) as err:
            raise NavigationLogError("%s: damaged gzip file: %s" % (name, err)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise NavigationLogError("%s:%d: not UTF-8 text (not a navigation log)" % (name, line)) from None


def read_log(path: Union[str, Path], name: Optional[str] = None) -> LoggedRun:
    """One log file (``.txt`` or ``.txt.gz``)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise NavigationLogError("%s: cannot read: %s" % (path, err.strerror)) from None
    return parse_log_text(decode_log(data, name or str(path)), name or str(path))


LOG_SUFFIXES = (".txt", ".txt.gz")
ARCHIVE_SUFFIXES = (".tar.gz", ".tgz", ".tar")


def _is_log_name(name: str) -> bool:
    base = name.rsplit("/", 1)[-1]
    return base.endswith(LOG_SUFFIXES) and not base.startswith(("times.", "."))


def iter_log_sources(paths: Sequence[Union[str, Path]], select: Optional[str] = None
                     ) -> Iterator[Tuple[str, Callable[[], str]]]:
    """(name, text reader) of every navigation log in ``paths``: log files (``.txt``, ``.txt.gz``), folders
    (searched recursively; ``times.txt`` left out) and tar archives of the original tree (read as a stream, the
    name is the member's path). ``select`` is a glob on the names (e.g. ``*simulation/conf7.1/*``). A path that
    does not exist or an archive that cannot be read raises :class:`NavigationLogError`."""
    def wanted(name: str) -> bool:
        return select is None or fnmatch.fnmatch(name, select)

    for item in paths:
        path = Path(item)
        if not path.exists():
            raise NavigationLogError("%s: no such file or folder" % path)
        if path.is_dir():
            for log in sorted(p for p in path.rglob("*") if p.is_file() and _is_log_name(p.name)):
                name = str(log)
                if wanted(name):
                    yield name, lambda log=log, name=name: decode_log(log.read_bytes(), name)
        elif path.name.endswith(ARCHIVE_SUFFIXES):
            try:
                archive = tarfile.open(path, mode="r|*")
            except (tarfile.TarError, OSError) as err:
                raise NavigationLogError("%s: cannot open as a tar archive: %s" % (path, err)) from None
            with archive:
                for member in archive:
                    name = "%s:%s" % (path, member.name)
                    if member.isfile() and _is_log_name(member.name) and wanted(name):
                        data = archive.extractfile(member).read()
                        yield name, lambda data=data, name=name: decode_log(data, name)
        else:
            name = str(path)
            if wanted(name):
                yield name, lambda path=path, name=name: decode_log(path.read_bytes(), name)
