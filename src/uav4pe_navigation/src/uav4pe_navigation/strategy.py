"""The exploration strategy (which cell to fly to next) and the navigation's bookkeeping of the explored map.

Two variants, chosen by name (``make_strategy``):

``paper``  (the paper's section 3.4) probe the cell at distance n = 1, 2, ... in the order north, west, south,
           east of the printed grid (row - 1, col - 1, row + 1, col + 1); at the first explorable one, step one
           cell in that direction. If no straight line holds an explorable cell, step one cell (possibly
           diagonally) towards the first explorable cell in scan order (left to right, top to bottom).
``as_run`` (what the 2022 code actually did, original-framework.md 2.4) probe only the four adjacent cells, in
           the code's order (row + 1, col + 1, row - 1, col - 1), then the same scan-order fallback step.

"Explorable" is a U or T cell; "valid" is any non-X cell (flying over R, G and S cells is allowed). A step is
never onto an X cell nor across an X corner: when the direct step towards the fallback cell is blocked (maps
with interior X cells), the first step of a shortest path is taken instead. With nothing left to explore, the
current cell is returned.
"""
from __future__ import annotations

from collections import deque
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from uav4pe_environments.maps import (BOUNDARY, CODE_TO_LOG_CHAR, DANGEROUS, EXPLORED, NEIGHBOURS_8, TARGET, GridMap,
                                      step_allowed)

Cell = Tuple[int, int]

PAPER_DIRECTIONS: Tuple[Cell, ...] = ((-1, 0), (0, -1), (1, 0), (0, 1))
AS_RUN_DIRECTIONS: Tuple[Cell, ...] = ((1, 0), (0, 1), (-1, 0), (0, -1))
STRATEGY_VARIANTS = ("paper", "as_run")


class ExplorationMap:
    """The navigation's live copy of the grid: explored marks, the explored fraction and whether T was found."""

    def __init__(self, grid_map: GridMap):
        self.grid_map = grid_map
        self.cells = grid_map.cells.copy()
        self.explorable_total = grid_map.explorable_count
        self.explored_count = 0
        self.target_found = False
        # False when something else (the camera, see ActionExecutor.observe_vision) decides that T was found
        self.find_target_on_reach = True
        self._remaining = self.explorable_total
        self.has_interior_boundary = bool((self.cells[1:-1, 1:-1] == BOUNDARY).any())
        self._distance_cache: Dict[Cell, Dict[Cell, int]] = {}

    def distances_to(self, goal: Cell) -> Dict[Cell, int]:
        """Moves from every reachable cell to ``goal`` (the X layout never changes, so this is cached)."""
        if goal not in self._distance_cache:
            distances = {goal: 0}
            queue = deque([goal])
            while queue:
                r, c = queue.popleft()
                for dr, dc in NEIGHBOURS_8:
                    nxt = (r + dr, c + dc)
                    if nxt not in distances and step_allowed(self.cells, r, c, dr, dc):
                        distances[nxt] = distances[(r, c)] + 1
                        queue.append(nxt)
            self._distance_cache[goal] = distances
        return self._distance_cache[goal]

    @property
    def fraction(self) -> float:
        return self.explored_count / self.explorable_total

    @property
    def complete(self) -> bool:
        return self._remaining == 0

    def code(self, cell: Cell) -> int:
        return int(self.cells[cell])

    def inside(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.cells.shape[0] and 0 <= cell[1] < self.cells.shape[1]

    def mark_reached(self, cell: Cell) -> Tuple[bool, bool]:
        """Mark a reached cell explored; returns (newly_explored, is_target)."""
        if not self.inside(cell):
            return False, False
        code = self.cells[cell]
        if code <= 0:
            return False, False
        is_target = code == TARGET
        self.cells[cell] = EXPLORED
        self.explored_count += 1
        self._remaining -= 1
        if is_target and self.find_target_on_reach:
            self.target_found = True
        return True, bool(is_target)

    def log_text(self) -> str:
        """The grid printed as the original did (. unexplored, x explored)."""
        return "\n".join("".join(CODE_TO_LOG_CHAR[int(v)] for v in row) for row in self.cells)


class ExplorationStrategy:
    """Next-cell rule; ``directions`` is the probing order, ``ray_search`` probes n cells away (n = 1, 2, ...)."""

    def __init__(self, directions: Sequence[Cell], ray_search: bool, name: str = "custom"):
        self.directions = tuple(tuple(d) for d in directions)
        self.ray_search = ray_search
        self.name = name

    def next_cell(self, exploration: ExplorationMap, position: Cell) -> Cell:
        cells = exploration.cells
        n_rows, n_cols = cells.shape
        row, col = position
        if not (0 <= row < n_rows and 0 <= col < n_cols) or cells[row, col] == BOUNDARY:
            raise ValueError("position %s is not a valid cell of map %s" % (position, exploration.grid_map.name))
        max_distance = (n_rows + n_cols - 1) if self.ray_search else 1  # the original probed d = 1 .. 31
        blocked = [False] * len(self.directions)
        for distance in range(1, max_distance + 1):
            for k, (d_row, d_col) in enumerate(self.directions):
                if blocked[k]:
                    continue
                r, c = row + distance * d_row, col + distance * d_col
                if not (0 <= r < n_rows and 0 <= c < n_cols) or cells[r, c] == BOUNDARY:
                    blocked[k] = True  # a ray does not see through the boundary
                    continue
                if cells[r, c] > 0:
                    return (row + d_row, col + d_col)
        flat = np.flatnonzero(cells.ravel() > 0)
        if not len(flat):
            return position
        goal = divmod(int(flat[0]), n_cols)
        d_row = (goal[0] > row) - (goal[0] < row)
        d_col = (goal[1] > col) - (goal[1] < col)
        step = (row + d_row, col + d_col)
        if not exploration.has_interior_boundary:
            return step  # in a rectangular area the direct step is always on a shortest path
        distances = exploration.distances_to(goal)
        if step_allowed(cells, row, col, d_row, d_col) and distances.get(step, -1) == distances.get(position, 0) - 1:
            return step
        path = shortest_path(cells, position, [goal])
        return path[1] if path and len(path) > 1 else position


def make_strategy(variant: str) -> ExplorationStrategy:
    if variant == "paper":
        return ExplorationStrategy(PAPER_DIRECTIONS, ray_search=True, name="paper")
    if variant == "as_run":
        return ExplorationStrategy(AS_RUN_DIRECTIONS, ray_search=False, name="as_run")
    raise ValueError("unknown strategy variant '%s' (known: %s)" % (variant, ", ".join(STRATEGY_VARIANTS)))


def shortest_path(cells: np.ndarray, start: Cell, goals: Sequence[Cell]) -> Optional[List[Cell]]:
    """A shortest path of allowed one-cell moves from ``start`` to the nearest of ``goals`` (BFS, 8-connected).

    Among goals at the same number of moves the first one in ``goals`` order wins, so callers pass goals sorted
    by their own tie-break. Returns the list of cells from start to goal, or None if none is reachable.
    """
    goal_rank: Dict[Cell, int] = {tuple(g): i for i, g in enumerate(goals)}
    if start in goal_rank:
        return [start]
    parents: Dict[Cell, Cell] = {start: start}
    frontier = [start]
    while frontier:
        found: List[Cell] = []
        next_frontier: List[Cell] = []
        for r, c in frontier:
            for dr, dc in NEIGHBOURS_8:
                nxt = (r + dr, c + dc)
                if nxt in parents or not step_allowed(cells, r, c, dr, dc):
                    continue
                parents[nxt] = (r, c)
                next_frontier.append(nxt)
                if nxt in goal_rank:
                    found.append(nxt)
        if found:
            best = min(found, key=goal_rank.__getitem__)
            path = [best]
            while path[-1] != start:
                path.append(parents[path[-1]])
            return path[::-1]
        frontier = next_frontier
    return None


def nearest_safe_path(cells: np.ndarray, safe_cells: np.ndarray, position: Cell) -> Optional[List[Cell]]:
    """Path to the closest reachable safe (G) cell: fewest moves, then straight-line distance, then scan order."""
    candidates = [(int(r), int(c)) for r, c in zip(*np.nonzero(safe_cells))]
    candidates.sort(key=lambda rc: ((rc[0] - position[0]) ** 2 + (rc[1] - position[1]) ** 2, rc))
    return shortest_path(cells, position, candidates)


def ideal_exploration(grid_map: GridMap, strategy: ExplorationStrategy,
                      max_moves: int = 10000) -> Dict[str, object]:
    """Explore from the start cell with every move landing exactly on its cell (the strategy check).

    Returns ``moves`` (to 100 %), ``target_move`` (the move that reached T, or None), ``moves_over_dangerous``
    and the visited ``path``.
    """
    exploration = ExplorationMap(grid_map)
    position = grid_map.start_cell
    path = [position]
    target_move = None
    over_dangerous = 0
    moves = 0
    while not exploration.complete:
        if moves >= max_moves:
            raise RuntimeError("exploration of %s did not finish in %d moves" % (grid_map.name, max_moves))
        position = strategy.next_cell(exploration, position)
        moves += 1
        path.append(position)
        if grid_map.cells[position] == DANGEROUS:
            over_dangerous += 1
        _, is_target = exploration.mark_reached(position)
        if is_target:
            target_move = moves
    return {"moves": moves, "target_move": target_move, "moves_over_dangerous": over_dangerous, "path": path}


__all__ = ["AS_RUN_DIRECTIONS", "PAPER_DIRECTIONS", "STRATEGY_VARIANTS", "ExplorationMap", "ExplorationStrategy",
           "ideal_exploration", "make_strategy", "nearest_safe_path", "shortest_path"]
