"""Grid maps of the exploration area: the map file format, loading with validation, and the four published maps.

Map file format (``*.map``, UTF-8 text, one file per map, shipped in the package's ``maps/`` folder)::

    # comment lines start with '#'; blank lines are ignored before the grid
    name: map-16A
    cell_size_m: 0.25
    start_cell: 8 8          # row column, 0-based; must be a safe (G) cell
    grid:
    XXXXXXXXXXXXXXXX
    XUUUUUUUUUUUUUUX
    ...

After the line ``grid:`` every line is one map row (row 0 first, the top of the printed map), one symbol per
column, until the end of the file (trailing blank lines are allowed). The symbols and the integer codes they
stand for are the original framework's:

    T target (2), U unexplored (1), G safe (0), S explored (-1), X boundary / outside the area (-2),
    R dangerous (-3)

Loading checks: the three header keys (no unknown or repeated key), a cell size of 0.1 to 2 m
(``CELL_SIZE_RANGE_M``), a rectangular grid of known symbols of 3x3 to 100x100 cells, a closed boundary (every
cell of the outer frame is X), a start cell inside the grid on a G cell,
at least one safe (G) cell and one explorable (U or T) cell, and that every explorable cell can be reached from
the start cell (moves between the 8 neighbours over non-X cells, never cutting the corner of an X cell).
Errors are :class:`MapError` with ``file:line:column`` in the message.
"""
from __future__ import annotations

import dataclasses
import os
import pathlib
from collections import deque
from typing import Dict, List, Tuple, Union

import numpy as np

from uav4pe_environments import resources
from uav4pe_environments.vocabulary import Cell

# The cell codes as plain ints (they index numpy arrays and go into logs): the vocabulary's Cell values.
TARGET = int(Cell.TARGET)
UNEXPLORED = int(Cell.UNEXPLORED)
SAFE = int(Cell.SAFE)
EXPLORED = int(Cell.EXPLORED)
BOUNDARY = int(Cell.BOUNDARY)
DANGEROUS = int(Cell.DANGEROUS)

SYMBOL_TO_CODE: Dict[str, int] = {"T": TARGET, "U": UNEXPLORED, "G": SAFE, "S": EXPLORED, "X": BOUNDARY,
                                  "R": DANGEROUS}
CODE_TO_SYMBOL: Dict[int, str] = {code: symbol for symbol, code in SYMBOL_TO_CODE.items()}
# The characters the original navigation printed in its log (explored is 'x', unexplored '.').
CODE_TO_LOG_CHAR: Dict[int, str] = {TARGET: "T", UNEXPLORED: ".", SAFE: "G", EXPLORED: "x", BOUNDARY: "X",
                                    DANGEROUS: "R"}

PUBLISHED_MAPS = ("map-16A", "map-16AD", "map-16B", "map-16BD")
#: cell_size_m, inclusive: smaller cells are smaller than the reference UAV (a 300 mm quadrotor); larger ones make a
#: 16-cell area over 32 m wide, where flights between cells take a good part of a 10-minute battery
CELL_SIZE_RANGE_M = (0.1, 2.0)
#: rows and columns at most (the navigation plans paths over every cell of the grid)
MAX_GRID_CELLS = 100
_HEADER_KEYS = ("name", "cell_size_m", "start_cell")

# The 8 neighbour offsets, orthogonal first.
NEIGHBOURS_8 = ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))


class MapError(ValueError):
    """A map file or name that cannot be used; the message names the file, line and column."""


@dataclasses.dataclass(frozen=True)
class GridMap:
    """An exploration area: ``cells[row, col]`` holds the codes above. Treat ``cells`` as read-only."""

    name: str
    cells: np.ndarray
    cell_size_m: float = 0.25
    start_cell: Tuple[int, int] = (8, 8)
    source: str = "<memory>"

    @property
    def shape(self) -> Tuple[int, int]:
        return (int(self.cells.shape[0]), int(self.cells.shape[1]))

    @property
    def explorable_count(self) -> int:
        """Cells that exploration has to visit (U and T)."""
        return int(np.count_nonzero(self.cells > 0))

    def count(self, code: int) -> int:
        return int(np.count_nonzero(self.cells == code))

    def target_cells(self) -> List[Tuple[int, int]]:
        return [(int(r), int(c)) for r, c in zip(*np.nonzero(self.cells == TARGET))]

    def to_text(self) -> str:
        """The grid as symbol lines (the map file's grid section)."""
        return "\n".join("".join(CODE_TO_SYMBOL[int(v)] for v in row) for row in self.cells)


def maps_dir() -> pathlib.Path:
    """The package's folder of shipped map files (in its catkin share folder)."""
    return resources.find("uav4pe_environments", "maps")


def available_maps() -> List[str]:
    return sorted(p.stem for p in maps_dir().glob("*.map"))


def load_map(name_or_path: Union[str, os.PathLike]) -> GridMap:
    """Load a shipped map by name (``map-16A``) or any map file by path."""
    text_name = os.fspath(name_or_path)
    path = pathlib.Path(text_name)
    if not (text_name.endswith(".map") or os.sep in text_name):
        path = maps_dir() / (text_name + ".map")
        if not path.is_file():
            raise MapError("unknown map '%s': expected one of %s or a path to a .map file"
                           % (text_name, ", ".join(available_maps())))
    if not path.is_file():
        raise MapError("%s: map file not found" % path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise MapError("%s: cannot read map file: %s" % (path, err)) from err
    return parse_map(text, source=str(path))


def parse_map(text: str, source: str = "<string>") -> GridMap:
    """Parse and validate map file text; ``source`` names the file in error messages."""
    header: Dict[str, Tuple[str, int]] = {}
    grid_lines: List[Tuple[int, str]] = []
    in_grid = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.rstrip("\r")
        if in_grid:
            grid_lines.append((lineno, line.rstrip()))
            continue
        stripped = line.split("#", 1)[0].strip()
        if not stripped:
            continue
        if stripped == "grid:":
            in_grid = True
            continue
        if ":" not in stripped:
            raise MapError("%s:%d:1: expected 'key: value' or 'grid:', got %r" % (source, lineno, stripped))
        key, value = (part.strip() for part in stripped.split(":", 1))
        if key not in _HEADER_KEYS:
            raise MapError("%s:%d:1: unknown key '%s' (known: %s)" % (source, lineno, key, ", ".join(_HEADER_KEYS)))
        if key in header:
            raise MapError("%s:%d:1: key '%s' given twice" % (source, lineno, key))
        header[key] = (value, lineno)
    for key in _HEADER_KEYS:
        if key not in header:
            raise MapError("%s: missing key '%s'" % (source, key))
    if not in_grid:
        raise MapError("%s: missing 'grid:' section" % source)
    while grid_lines and not grid_lines[-1][1]:
        grid_lines.pop()
    if not grid_lines:
        raise MapError("%s: the grid is empty" % source)

    name, name_line = header["name"]
    if not name:
        raise MapError("%s:%d:1: empty map name" % (source, name_line))
    size_text, size_line = header["cell_size_m"]
    try:
        cell_size = float(size_text)
    except ValueError:
        raise MapError("%s:%d:1: cell_size_m must be a number, got %r" % (source, size_line, size_text)) from None
    if not CELL_SIZE_RANGE_M[0] <= cell_size <= CELL_SIZE_RANGE_M[1]:
        raise MapError("%s:%d:1: cell_size_m %s is out of range [%g, %g] m (cells the UAV can fly and land in)"
                       % ((source, size_line, size_text) + CELL_SIZE_RANGE_M))
    start_text, start_line = header["start_cell"]
    parts = start_text.replace(",", " ").split()
    try:
        start = (int(parts[0]), int(parts[1]))
        if len(parts) != 2:
            raise ValueError
    except (ValueError, IndexError):
        raise MapError("%s:%d:1: start_cell must be two integers 'row col', got %r"
                       % (source, start_line, start_text)) from None

    width = len(grid_lines[0][1])
    rows = []
    for lineno, line in grid_lines:
        if len(line) != width:
            raise MapError("%s:%d:%d: grid row has %d cells, the first row has %d (the grid must be rectangular)"
                           % (source, lineno, min(len(line), width) + 1, len(line), width))
        row = []
        for col, symbol in enumerate(line):
            if symbol not in SYMBOL_TO_CODE:
                raise MapError("%s:%d:%d: unknown cell symbol %r (known: %s)"
                               % (source, lineno, col + 1, symbol, " ".join(SYMBOL_TO_CODE)))
            row.append(SYMBOL_TO_CODE[symbol])
        rows.append(row)
    cells = np.array(rows, dtype=np.int8)
    first_grid_line = grid_lines[0][0]

    def where(r: int, c: int) -> str:
        return "%s:%d:%d" % (source, first_grid_line + r, c + 1)

    n_rows, n_cols = cells.shape
    if n_rows < 3 or n_cols < 3:
        raise MapError("%s: the grid must be at least 3x3 (a boundary frame around the area)" % where(0, 0))
    if n_rows > MAX_GRID_CELLS or n_cols > MAX_GRID_CELLS:
        raise MapError("%s: the grid is %dx%d, more than %dx%d cells" % (where(0, 0), n_rows, n_cols, MAX_GRID_CELLS,
                                                                       MAX_GRID_CELLS))
    for r in range(n_rows):
        for c in range(n_cols):
            if (r in (0, n_rows - 1) or c in (0, n_cols - 1)) and cells[r, c] != BOUNDARY:
                raise MapError("%s: the boundary is not closed: outer frame cell [%d, %d] is '%s', expected 'X'"
                               % (where(r, c), r, c, CODE_TO_SYMBOL[int(cells[r, c])]))
    sr, sc = start
    if not (0 <= sr < n_rows and 0 <= sc < n_cols):
        raise MapError("%s:%d:1: start_cell [%d, %d] is outside the %dx%d grid"
                       % (source, start_line, sr, sc, n_rows, n_cols))
    if cells[sr, sc] != SAFE:
        raise MapError("%s: start_cell [%d, %d] is '%s', it must be a safe cell 'G'"
                       % (where(sr, sc), sr, sc, CODE_TO_SYMBOL[int(cells[sr, sc])]))
    if not np.any(cells > 0):
        raise MapError("%s: the map has no explorable cell ('U' or 'T')" % source)
    reach = reachable_cells(cells, start)
    unreachable = np.argwhere((cells > 0) & ~reach)
    if len(unreachable):
        r, c = (int(v) for v in unreachable[0])
        raise MapError("%s: explorable cell [%d, %d] cannot be reached from the start cell" % (where(r, c), r, c))
    return GridMap(name=name, cells=cells, cell_size_m=cell_size, start_cell=start, source=source)


def step_allowed(cells: np.ndarray, row: int, col: int, d_row: int, d_col: int) -> bool:
    """Whether a one-cell move (orthogonal or diagonal) stays off X cells, without cutting an X corner."""
    n_rows, n_cols = cells.shape
    r2, c2 = row + d_row, col + d_col
    if not (0 <= r2 < n_rows and 0 <= c2 < n_cols) or cells[r2, c2] == BOUNDARY:
        return False
    if d_row and d_col:
        return cells[row + d_row, col] != BOUNDARY and cells[row, col + d_col] != BOUNDARY
    return True


def reachable_cells(cells: np.ndarray, start: Tuple[int, int]) -> np.ndarray:
    """Boolean mask of the cells reachable from ``start`` by allowed one-cell moves."""
    reach = np.zeros(cells.shape, dtype=bool)
    if cells[start] == BOUNDARY:
        return reach
    reach[start] = True
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for dr, dc in NEIGHBOURS_8:
            if step_allowed(cells, r, c, dr, dc) and not reach[r + dr, c + dc]:
                reach[r + dr, c + dc] = True
                queue.append((r + dr, c + dc))
    return reach


def format_map(grid_map: GridMap) -> str:
    """The map file text of ``grid_map`` (``parse_map(format_map(m))`` gives back the same map)."""
    return ("# UAV4PE map file (symbols: T target, U unexplored, G safe, S explored, X boundary, R dangerous)\n"
            "name: %s\ncell_size_m: %s\nstart_cell: %d %d\ngrid:\n%s\n"
            % (grid_map.name, repr(float(grid_map.cell_size_m)), grid_map.start_cell[0], grid_map.start_cell[1],
               grid_map.to_text()))


def map_from_symbols(name: str, lines: List[str], start_cell: Tuple[int, int] = (8, 8),
                     cell_size_m: float = 0.25) -> GridMap:
    """Build and validate a map from symbol lines (used by tests and generators)."""
    probe = GridMap(name=name, cells=np.zeros((1, 1), dtype=np.int8), cell_size_m=cell_size_m,
                    start_cell=start_cell)
    text = format_map(probe).split("grid:\n")[0] + "grid:\n" + "\n".join(lines) + "\n"
    return parse_map(text, source="<%s>" % name)

