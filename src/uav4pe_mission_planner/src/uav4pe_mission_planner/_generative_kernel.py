"""The compiled POMCP hot loop for generative models whose step is a numba-jitted function (cached on disk).

The step function has the signature `STEP_SIGNATURE`: ``step(state, action, params, rng_state) -> (next_state,
observation, reward)`` (int64, int64, float64[::1], uint64[::1] -> int64, int64, float64). The kernels take it as a
first-class function of that type (numba compiles the step for it on first use and calls it through a pointer),
so each kernel is compiled once for every formulation and its machine code is cached on disk; a kernel that took
the step as a plain dispatcher argument would be specialised per step function and, since numba cannot find such
a specialisation in its cache from another process, compiled again in every new process.

The tree has the same per-node arrays as the tabular kernel (``node_n``, ``act_n``, ``act_v``), but the children of
an action node are a linked list, because a generative model's observation space can be large (thousands of
observations would make the tabular kernel's ``child[h, a, o]`` table too big to clear for every new node):

* ``first_child[h*A + a]``  the most recently created observation node under (h, a), or -1
* ``next_sibling[k]``       the next observation node under the same action node, or -1
* ``node_obs[k]``           the observation that leads to node k

A lookup walks the list (its length is the number of distinct observations seen after (h, a), usually short);
BasicPOMCP keeps a dictionary for the same job. Semantics are those of the tabular kernel (pomcp.py lists them);
the root state is drawn from the belief's support (`root_states`, cumulative weights `root_cum`), and rollouts
take the sampled rewards of the step function. The loop is the tabular kernel's with these differences; both
share the UCB1 selection and the backup, but not the loop itself: the tabular kernel's rollouts read the expected
reward R[s, a] and draw no observation, and keeping its loop as it is keeps the published planner's random
stream, and so its decisions, exactly as before.
"""
from __future__ import annotations

import numpy as np
from numba import njit, types

from ._pomcp_kernel import backup, ucb_action
from .numba_random import categorical, uniform

_I64, _F64 = types.int64, types.float64
_I64V, _F64V, _U64V = types.int64[::1], types.float64[::1], types.uint64[::1]
#: the type of a compiled generative formulation's step function
STEP_SIGNATURE = types.Tuple((_I64, _I64, _F64))(_I64, _I64, _F64V, _U64V)
STEP_TYPE = types.FunctionType(STEP_SIGNATURE)


@njit(cache=True, inline="always")
def _draw_root(root_states, root_cum, u):
    """A state of the belief's support, by binary search of the cumulative weights."""
    lo = 0
    hi = root_cum.shape[0] - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if u < root_cum[mid]:
            hi = mid
        else:
            lo = mid + 1
    return root_states[lo]


@njit(_I64(_I64, STEP_TYPE, _F64V, _I64, _I64V, _F64V, types.boolean[::1], types.float64[:, ::1], _F64, _F64, _I64,
           _I64V, _I64V, _F64V, _I64V, _I64V, _I64V, _I64V, _U64V, _I64V, _I64V, _F64V), cache=True)
def run_queries(n_queries, step, params, n_observations, root_states, root_cum, terminal, rollout_cum, discount, c,
                max_depth, node_n, act_n, act_v, first_child, next_sibling, node_obs, counters, rng_state, path_h,
                path_an, path_r):
    """Run up to `n_queries` POMCP queries on the tree in the arrays (which persist between calls).

    `rollout_cum` is (1, A) (one action distribution for every state) or (S, A). counters[0] = nodes in use,
    counters[1] = queries run, counters[2] = queries whose root state was not terminal, counters[3] = the
    tree-node capacity. Returns the number of queries run in this call. A step that returns a state or an
    observation outside the model's spaces raises ValueError (a wrong index would corrupt memory)."""
    n_actions = rollout_cum.shape[1]
    n_states = terminal.shape[0]
    per_state_rollout = rollout_cum.shape[0] > 1
    n_nodes = counters[0]
    capacity = counters[3]
    ran = 0
    for _q in range(n_queries):
        if n_nodes >= capacity:
            break
        s = _draw_root(root_states, root_cum, uniform(rng_state))
        counters[1] += 1
        ran += 1
        if terminal[s]:
            continue
        counters[2] += 1
        h = 0
        steps = max_depth
        depth = 0
        leaf_value = 0.0
        while True:
            if steps == 0 or terminal[s]:
                leaf_value = 0.0
                break
            a = ucb_action(h, n_actions, node_n, act_n, act_v, c, rng_state)
            an = h * n_actions + a
            sp, o, r = step(s, a, params, rng_state)
            if sp < 0 or sp >= n_states or o < 0 or o >= n_observations:
                raise ValueError("the step function returned a state or an observation outside the model's spaces")
            path_h[depth] = h
            path_an[depth] = an
            path_r[depth] = r
            depth += 1
            hao = first_child[an]
            while hao >= 0 and node_obs[hao] != o:
                hao = next_sibling[hao]
            if hao < 0:
                # new observation node with all its action children, then a rollout of steps-1 steps
                hao = n_nodes
                n_nodes += 1
                node_obs[hao] = o
                next_sibling[hao] = first_child[an]
                first_child[an] = hao
                node_n[hao] = 0
                for k in range(n_actions):
                    act_n[hao * n_actions + k] = 0
                    act_v[hao * n_actions + k] = 0.0
                    first_child[hao * n_actions + k] = -1
                value = 0.0
                disc = 1.0
                rs = sp
                for _k in range(steps - 1):
                    if terminal[rs]:
                        break
                    row = rs if per_state_rollout else 0
                    ra = categorical(rollout_cum[row], uniform(rng_state))
                    rs, ro, rr = step(rs, ra, params, rng_state)
                    if rs < 0 or rs >= n_states or ro < 0 or ro >= n_observations:
                        raise ValueError("the step function returned a state or an observation outside the model's "
                                         "spaces")
                    value += disc * rr
                    disc *= discount
                leaf_value = value
                break
            h = hao
            s = sp
            steps -= 1
        backup(depth, leaf_value, discount, node_n, act_n, act_v, path_h, path_an, path_r)
    counters[0] = n_nodes
    return ran


@njit(types.UniTuple(_I64, 2)(STEP_TYPE, _F64V, _I64, _I64V, _I64, _I64, _I64, _I64, _U64V, _I64V, _I64V),
      cache=True)
def filter_particles(step, params, n_states, particles, action, observation, n_tries, max_tries, rng_state, kept,
                     predicted):
    """BasicPOMCP's unweighted rejection filter on the compiled step: `n_tries` times take the next particle
    (cycling), simulate it and keep the successor when its observation equals `observation`. If none is kept
    after `n_tries`, go on (up to `max_tries` in all) until one is. Fills `kept` and `predicted` (the first
    `n_tries` successors); returns (number kept, tries made)."""
    n = particles.shape[0]
    n_kept = 0
    i = 0
    while i < max_tries:
        if i >= n_tries and n_kept > 0:
            break
        sp, o, _r = step(particles[i % n], action, params, rng_state)
        if sp < 0 or sp >= n_states:
            raise ValueError("the step function returned a state outside the model's states")
        if i < n_tries:
            predicted[i] = sp
        if o == observation:
            kept[n_kept] = sp
            n_kept += 1
        i += 1
    return n_kept, i


@njit(types.void(STEP_TYPE, _F64V, _I64, _I64, _I64, _U64V, _I64V, _I64V, _F64V), cache=True)
def sample_steps(step, params, state, action, count, rng_state, next_states, observations, rewards):
    """`count` independent steps from (state, action), for the model checker and the Python-side step."""
    for i in range(count):
        sp, o, r = step(state, action, params, rng_state)
        next_states[i] = sp
        observations[i] = o
        rewards[i] = r


def empty_tree(capacity: int, n_actions: int):
    """The preallocated tree arrays for `capacity` observation nodes."""
    return {"node_n": np.zeros(capacity, dtype=np.int64), "act_n": np.zeros(capacity * n_actions, dtype=np.int64),
            "act_v": np.zeros(capacity * n_actions, dtype=np.float64),
            "first_child": np.full(capacity * n_actions, -1, dtype=np.int64),
            "next_sibling": np.full(capacity, -1, dtype=np.int64), "node_obs": np.full(capacity, -1, dtype=np.int64)}
