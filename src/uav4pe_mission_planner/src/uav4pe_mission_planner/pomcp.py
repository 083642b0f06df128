"""POMCP (PO-UCT) with BasicPOMCP.jl's semantics, in two implementations of one algorithm.

* compiled (`backend="compiled"`): for a `TabularPOMDP`, the numba kernel in `_pomcp_kernel`, and for a
  `generative.CompiledGenerativePOMDP` (a numba-jitted step function) the kernel in `_generative_kernel`, both over
  flat arrays preallocated once per planner and sized by the query budget (memory does not grow across decisions);
* generic (`backend="python"`): pure Python for any `POMDP` with a generative `step`.

After a decision, `POMCPPlanner.tree_snapshot(depth)` returns the search tree down to `depth` action levels (visit
counts and values, JSON-ready) for the run log.

Semantics (BasicPOMCP.jl v0.3.12, src/solver.jl):
* a fresh tree for every decision, no reuse; each query samples a root state from the belief (terminal samples
  are skipped); the descent uses UCB1 ``v + c*sqrt(log(N)/n)``; an unvisited action scores +inf, except while
  ``log(N) <= 0`` when it scores its value (0); ties are broken uniformly at random;
* one new observation node per query, inserted with all actions as children, then valued by a rollout (random
  by default) of the remaining steps; ``max_depth`` counts tree and rollout steps together; no eps cut-off;
* backups are incremental means of the discounted return; the final action is the root action of highest value
  (the last one wins among equal values; unvisited actions keep the value 0, as in BasicPOMCP), or with
  ``final_action="visits"`` the most visited one (an option for formulations with very noisy returns);
* the search stops after `tree_queries` queries or when `max_time_s` has run out (checked before every query
  in the generic path, before every chunk of `time_check_every` queries in the compiled path);
* if every sampled root state is terminal, `AllSamplesTerminal` is raised; that and any other error during the
  search (a failing model, say) return `default_action` instead when one is set (``info.default_action_used``,
  ``info.error``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Optional, Tuple

import numpy as np

from .generative import CompiledGenerativePOMDP, seed_words
from .pomdp import POMDP, TabularPOMDP


#: how the planner picks its action from the root's statistics
FINAL_ACTIONS = ("value", "visits")


class PlanningError(RuntimeError):
    """Planning could not produce an action."""


class AllSamplesTerminal(PlanningError):
    """Every state sampled from the belief was terminal."""


@dataclass(frozen=True)
class POMCPSettings:
    """Solver settings; the defaults are BasicPOMCP's."""
    tree_queries: int = 1000
    exploration_constant: float = 1.0
    max_depth: int = 20
    max_time_s: Optional[float] = None
    #: None = uniformly random rollout; otherwise an action index used at every rollout step, or an (S, A)
    #: matrix of action probabilities per state (a fully observable rollout policy).
    rollout_policy: object = None
    #: action returned when planning fails; None re-raises the error (BasicPOMCP's ExceptionRethrow)
    default_action: Optional[int] = None
    #: compiled path only: queries between two clock checks when max_time_s is set
    time_check_every: int = 32
    #: the action returned: "value" (the root action of highest value, BasicPOMCP's rule) or "visits" (the most
    #: visited root action)
    final_action: str = "value"

    def __post_init__(self):
        if not (isinstance(self.tree_queries, (int, np.integer)) and self.tree_queries >= 1):
            raise ValueError("tree_queries must be an integer >= 1, got %r" % (self.tree_queries,))
        if not (isinstance(self.max_depth, (int, np.integer)) and self.max_depth >= 1):
            raise ValueError("max_depth must be an integer >= 1, got %r" % (self.max_depth,))
        if not (math.isfinite(self.exploration_constant) and self.exploration_constant >= 0):
            raise ValueError("exploration_constant must be finite and >= 0, got %r" % (self.exploration_constant,))
        if self.max_time_s is not None and not self.max_time_s > 0:
            raise ValueError("max_time_s must be > 0 or None, got %r" % (self.max_time_s,))
        if self.final_action not in FINAL_ACTIONS:
            raise ValueError("final_action must be one of %s, got %r" % (", ".join(FINAL_ACTIONS), self.final_action))


@dataclass
class PlanInfo:
    """What one planning call did."""
    action: int
    tree_queries: int
    planning_time_s: float
    root_values: Tuple[float, ...]
    root_visits: Tuple[int, ...]
    nodes: int
    default_action_used: bool = False
    error: str = ""

    @property
    def sims_per_s(self) -> float:
        return self.tree_queries / self.planning_time_s if self.planning_time_s > 0 else float("nan")


def _rollout_matrix(model: POMDP, rollout_policy) -> np.ndarray:
    """The rollout policy as an (S, A) matrix of action probabilities."""
    n_s, n_a = model.n_states, model.n_actions
    if rollout_policy is None:
        return np.full((n_s, n_a), 1.0 / n_a)
    if isinstance(rollout_policy, (int, np.integer)):
        if not 0 <= rollout_policy < n_a:
            raise ValueError("rollout action %r outside 0..%d" % (rollout_policy, n_a - 1))
        matrix = np.zeros((n_s, n_a))
        matrix[:, int(rollout_policy)] = 1.0
        return matrix
    matrix = np.asarray(rollout_policy, dtype=np.float64)
    if matrix.shape != (n_s, n_a) or np.any(matrix < 0) or np.any(np.abs(matrix.sum(axis=1) - 1) > 1e-9):
        raise ValueError("rollout policy matrix must be (%d, %d) with rows summing to 1" % (n_s, n_a))
    return matrix


class POMCPPlanner:
    """Plans one action from a belief. ``planner.plan(belief) -> (action, PlanInfo)``.

    `belief` is anything with ``probabilities(n_states)`` (compiled path) or ``sample(rng)`` (generic path),
    e.g. `belief.CategoricalBelief` or `belief.ParticleBelief`. `rng` is the only source of randomness and
    `clock` the only clock (seconds, monotonic)."""

    def __init__(self, model: POMDP, settings: POMCPSettings = POMCPSettings(), rng: np.random.Generator = None,
                 backend: str = "auto", clock: Callable[[], float] = time.perf_counter):
        if rng is None:
            raise ValueError("POMCPPlanner needs an explicit numpy Generator (rng=np.random.default_rng(seed))")
        compilable = isinstance(model, (TabularPOMDP, CompiledGenerativePOMDP))
        if backend == "auto":
            backend = "compiled" if compilable else "python"
        if backend not in ("compiled", "python"):
            raise ValueError("backend must be 'auto', 'compiled' or 'python', got %r" % (backend,))
        if backend == "compiled" and not compilable:
            raise ValueError("the compiled backend needs a TabularPOMDP or a CompiledGenerativePOMDP (a numba-jitted "
                             "step function), got %s" % type(model).__name__)
        self.model = model
        self.settings = settings
        self.rng = rng
        self.backend = backend
        self.clock = clock
        self._rollout = _rollout_matrix(model, settings.rollout_policy)
        self._python_tree = None
        if backend == "compiled" and isinstance(model, TabularPOMDP):
            self._allocate()
        elif backend == "compiled":
            self._allocate_generative()

    # ------------------------------------------------------------------ compiled path
    def _allocate(self):
        from . import _pomcp_kernel  # imported here so the generic path works without numba
        self._kernel = _pomcp_kernel.run_queries
        m = self.model
        n_a, n_o = m.n_actions, m.n_observations
        capacity = self.settings.tree_queries + 1
        self._t_cum = np.ascontiguousarray(np.cumsum(m.T, axis=2))
        self._z_cum = np.ascontiguousarray(np.cumsum(m.Z, axis=2))
        self._reward = np.ascontiguousarray(m.R, dtype=np.float64)
        self._terminal = np.ascontiguousarray(m.terminal, dtype=np.bool_)
        self._rollout_cum = np.ascontiguousarray(np.cumsum(self._rollout, axis=1))
        self._node_n = np.zeros(capacity, dtype=np.int64)
        self._act_n = np.zeros(capacity * n_a, dtype=np.int64)
        self._act_v = np.zeros(capacity * n_a, dtype=np.float64)
        self._child = np.full(capacity * n_a * n_o, -1, dtype=np.int64)
        self._counters = np.zeros(4, dtype=np.int64)
        depth = self.settings.max_depth
        self._path_h = np.zeros(depth, dtype=np.int64)
        self._path_an = np.zeros(depth, dtype=np.int64)
        self._path_r = np.zeros(depth, dtype=np.float64)

    def _allocate_generative(self):
        from . import _generative_kernel
        self._kernel = _generative_kernel.run_queries
        m = self.model
        capacity = self.settings.tree_queries + 1
        tree = _generative_kernel.empty_tree(capacity, m.n_actions)
        self._node_n, self._act_n, self._act_v = tree["node_n"], tree["act_n"], tree["act_v"]
        self._first_child, self._next_sibling, self._node_obs = (tree["first_child"], tree["next_sibling"],
                                                                 tree["node_obs"])
        rollout = self._rollout
        if np.all(rollout == rollout[:1]):  # the same action distribution in every state: one row
            rollout = rollout[:1]
        self._rollout_cum = np.ascontiguousarray(np.cumsum(rollout, axis=1))
        self._counters = np.zeros(4, dtype=np.int64)
        depth = self.settings.max_depth
        self._path_h = np.zeros(depth, dtype=np.int64)
        self._path_an = np.zeros(depth, dtype=np.int64)
        self._path_r = np.zeros(depth, dtype=np.float64)

    @property
    def tree_arrays(self) -> Tuple[np.ndarray, ...]:
        """The preallocated tree arrays (compiled path), for memory checks."""
        if isinstance(self.model, TabularPOMDP):
            return (self._node_n, self._act_n, self._act_v, self._child)
        return (self._node_n, self._act_n, self._act_v, self._first_child, self._next_sibling, self._node_obs)

    def _search_compiled(self, belief) -> Tuple[np.ndarray, np.ndarray, int, int, int]:
        m = self.model
        n_a = m.n_actions
        # reset the root (node 0); other nodes are initialised when the kernel creates them
        self._node_n[0] = 0
        self._act_n[:n_a] = 0
        self._act_v[:n_a] = 0.0
        counters = self._counters
        counters[:] = (1, 0, 0, len(self._node_n))
        rng_state = seed_words(self.rng)
        s = self.settings
        tree = (float(m.discount), float(s.exploration_constant), int(s.max_depth), self._node_n, self._act_n,
                self._act_v)
        path = (counters, rng_state, self._path_h, self._path_an, self._path_r)
        if isinstance(m, TabularPOMDP):
            probs = np.asarray(belief.probabilities(m.n_states), dtype=np.float64)
            belief_cum = np.ascontiguousarray(np.cumsum(probs))
            self._child[:n_a * m.n_observations] = -1
            args = ((belief_cum, self._t_cum, self._z_cum, self._reward, self._terminal, self._rollout_cum) + tree
                    + (self._child,) + path)
        else:
            root_states, root_cum = _support(belief, m.n_states)
            self._first_child[:n_a] = -1
            args = ((m.step_function, m.params, m.n_observations, root_states, root_cum, m.terminal,
                     self._rollout_cum) + tree
                    + (self._first_child, self._next_sibling, self._node_obs) + path)
        if s.max_time_s is None:
            self._kernel(int(s.tree_queries), *args)
        else:
            start = self.clock()
            remaining = int(s.tree_queries)
            while remaining > 0 and self.clock() - start < s.max_time_s:
                ran = self._kernel(min(remaining, s.time_check_every), *args)
                if ran == 0:
                    break
                remaining -= ran
        return (self._act_v[:n_a].copy(), self._act_n[:n_a].copy(), int(counters[1]), int(counters[2]),
                int(counters[0]))

    # ------------------------------------------------------------------ generic path
    def _search_python(self, belief):
        m = self.model
        s = self.settings
        rng = self.rng
        n_a = m.n_actions
        gamma = m.discount
        c = s.exploration_constant
        rollout = self._rollout
        uniform_rollout = s.rollout_policy is None
        node_n = [0]
        act_n = [[0] * n_a]
        act_v = [[0.0] * n_a]
        child = {}
        nonterminal = 0
        queries = 0

        def select(h):
            ltn = math.log(node_n[h]) if node_n[h] > 0 else -math.inf
            best, best_crit, ties = 0, -math.inf, 0
            ns, vs = act_n[h], act_v[h]
            for a in range(n_a):
                n, v = ns[a], vs[a]
                if n == 0:
                    crit = v if ltn <= 0.0 else math.inf
                else:
                    crit = v + c * math.sqrt(ltn / n)
                if crit > best_crit:
                    best, best_crit, ties = a, crit, 1
                elif crit == best_crit:
                    ties += 1
                    if rng.random() * ties < 1.0:
                        best = a
            return best

        def estimate(state, steps):
            value, disc = 0.0, 1.0
            for _ in range(steps):
                if m.is_terminal(state):
                    break
                if uniform_rollout:
                    a = int(rng.integers(n_a))
                else:
                    a = int(np.searchsorted(np.cumsum(rollout[state]), rng.random(), side="right"))
                    a = min(a, n_a - 1)
                state, _o, r = m.step(state, a, rng)
                value += disc * r
                disc *= gamma
            return value

        def simulate(state, h, steps):
            if steps == 0 or m.is_terminal(state):
                return 0.0
            a = select(h)
            next_state, obs, r = m.step(state, a, rng)
            key = (h, a, obs)
            hao = child.get(key)
            if hao is None:
                hao = len(node_n)
                child[key] = hao
                node_n.append(0)
                act_n.append([0] * n_a)
                act_v.append([0.0] * n_a)
                ret = r + gamma * estimate(next_state, steps - 1)
            else:
                ret = r + gamma * simulate(next_state, hao, steps - 1)
            node_n[h] += 1
            act_n[h][a] += 1
            act_v[h][a] += (ret - act_v[h][a]) / act_n[h][a]
            return ret

        start = self.clock()
        for _ in range(s.tree_queries):
            if s.max_time_s is not None and self.clock() - start >= s.max_time_s:
                break
            queries += 1
            state = belief.sample(rng)
            if m.is_terminal(state):
                continue
            nonterminal += 1
            simulate(state, 0, s.max_depth)
        self._python_tree = (node_n, act_n, act_v, child)
        return (np.array(act_v[0]), np.array(act_n[0], dtype=np.int64), queries, nonterminal, len(node_n))

    # ------------------------------------------------------------------ common
    def plan(self, belief) -> Tuple[int, PlanInfo]:
        s = self.settings
        start = self.clock()
        try:
            if self.backend == "compiled":
                values, visits, queries, nonterminal, nodes = self._search_compiled(belief)
            else:
                values, visits, queries, nonterminal, nodes = self._search_python(belief)
            if nonterminal == 0:
                raise AllSamplesTerminal("all %d states sampled from the belief were terminal" % queries)
        except Exception as error:  # BasicPOMCP routes any failure to default_action; without one it re-raises
            if self.settings.default_action is None:
                raise
            elapsed = self.clock() - start
            n_a = self.model.n_actions
            info = PlanInfo(action=int(self.settings.default_action), tree_queries=0, planning_time_s=elapsed,
                            root_values=(math.nan,) * n_a, root_visits=(0,) * n_a, nodes=0,
                            default_action_used=True, error="%s: %s" % (type(error).__name__, error))
            return info.action, info
        elapsed = self.clock() - start
        # the root action of highest value, the last one among equals (BasicPOMCP), or with final_action "visits"
        # the most visited one (the highest value among equally visited ones): robust when returns are so noisy
        # that a rarely tried action's mean can be the highest by chance
        best = 0
        for a in range(1, len(values)):
            if s.final_action == "visits" and visits[a] != visits[best]:
                if visits[a] > visits[best]:
                    best = a
            elif values[a] >= values[best]:
                best = a
        root_values = tuple(float(v) if n > 0 else math.nan for v, n in zip(values, visits))
        info = PlanInfo(action=best, tree_queries=queries, planning_time_s=elapsed, root_values=root_values,
                        root_visits=tuple(int(n) for n in visits), nodes=nodes)
        return best, info

    # ------------------------------------------------------------------ introspection
    def tree_snapshot(self, depth: int, max_children: int = 10) -> dict:
        """The tree of the last decision down to `depth` action levels (1 = the root's actions only), JSON-ready:
        ``{"visits": N, "actions": [{"action": name, "visits": n, "value": v or None, "children": [{"observation":
        name, "visits": N', "actions": [...]}, ...], "more_children": k}, ...]}``. Under each action node the
        `max_children` most visited observation nodes are given; ``more_children`` counts the others."""
        if depth < 1:
            raise ValueError("tree depth must be >= 1, got %r" % (depth,))
        m = self.model
        if self.backend == "python":
            if self._python_tree is None:
                raise PlanningError("no decision has been planned yet")
            node_n, act_n, act_v, child = self._python_tree
            children_by_action = {}
            for (h, a, o), k in child.items():
                children_by_action.setdefault((h, a), []).append((o, k))

            def stats(h):
                return node_n[h], act_n[h], act_v[h]

            def children(h, a):
                return children_by_action.get((h, a), [])
        else:
            n_a = m.n_actions
            if isinstance(m, TabularPOMDP):
                n_o = m.n_observations

                def children(h, a):
                    row = self._child[(h * n_a + a) * n_o:(h * n_a + a + 1) * n_o]
                    return [(int(o), int(row[o])) for o in np.flatnonzero(row >= 0)]
            else:
                def children(h, a):
                    out, k = [], int(self._first_child[h * n_a + a])
                    while k >= 0:
                        out.append((int(self._node_obs[k]), k))
                        k = int(self._next_sibling[k])
                    return out

            def stats(h):
                return (int(self._node_n[h]), self._act_n[h * n_a:(h + 1) * n_a],
                        self._act_v[h * n_a:(h + 1) * n_a])

        def node(h, levels):
            visits, ns, vs = stats(h)
            actions = []
            for a in range(m.n_actions):
                n = int(ns[a])
                entry = {"action": m.action_names[a], "visits": n, "value": round(float(vs[a]), 6) if n else None}
                if levels > 1 and n:
                    kids = sorted(children(h, a), key=lambda item: -int(stats(item[1])[0]))
                    entry["children"] = [dict(observation=m.observation_names[o], **node(k, levels - 1))
                                         for o, k in kids[:max_children]]
                    entry["more_children"] = max(0, len(kids) - max_children)
                actions.append(entry)
            return {"visits": int(visits), "actions": actions}

        return node(0, depth)


def _support(belief, n_states: int) -> Tuple[np.ndarray, np.ndarray]:
    """(states, cumulative weights) of a belief's support, for the generative kernel's root sampling."""
    particles = getattr(belief, "particles", None)
    if particles is not None:
        states, counts = np.unique(np.asarray(particles, dtype=np.int64), return_counts=True)
        weights = counts.astype(np.float64)
    else:
        probs = np.asarray(belief.probabilities(n_states), dtype=np.float64)
        states = np.flatnonzero(probs > 0).astype(np.int64)
        weights = probs[states]
    cum = np.cumsum(weights)
    return np.ascontiguousarray(states), np.ascontiguousarray(cum / cum[-1])
