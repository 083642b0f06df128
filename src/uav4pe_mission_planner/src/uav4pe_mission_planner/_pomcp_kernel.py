"""The compiled POMCP hot loop for tabular models (numba, cached on disk) over flat, preallocated arrays.

The tree of one decision lives in arrays sized by the query budget (one new observation node per query, so at
most ``tree_queries + 1`` nodes):

* ``node_n[h]``            visits of observation node h (BasicPOMCP's ``total_n``)
* ``act_n[h*A + a]``       visits of action node (h, a), ``act_v[h*A + a]`` its mean discounted return
* ``child[(h*A + a)*O + o]`` the observation node reached by (h, a, o), or -1

Random numbers come from xoshiro256+ (`numba_random`) whose four-word state is seeded from the planner's NumPy
Generator, so the same seed gives the same tree. Semantics follow BasicPOMCP.jl (see pomcp.py for the list). The
UCB1 selection and the backup are shared with the generative kernel (`_generative_kernel`).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .numba_random import categorical, uniform


@njit(cache=True, inline="always")
def ucb_action(h, n_actions, node_n, act_n, act_v, c, rng_state):
    """UCB1 over the action children of node h, BasicPOMCP's rule: an unvisited child scores its value while
    log(N) <= 0, else +inf; ties are broken uniformly at random (reservoir sampling)."""
    ltn = np.log(np.float64(node_n[h]))
    base = h * n_actions
    best_a = 0
    best_crit = -np.inf
    n_ties = 0
    for a in range(n_actions):
        n = act_n[base + a]
        v = act_v[base + a]
        if n == 0:
            if ltn <= 0.0:
                crit = v
            else:
                crit = np.inf
        else:
            crit = v + c * np.sqrt(ltn / n)
        if crit > best_crit:
            best_crit = crit
            best_a = a
            n_ties = 1
        elif crit == best_crit:
            n_ties += 1
            if uniform(rng_state) * n_ties < 1.0:
                best_a = a
    return best_a


@njit(cache=True, inline="always")
def backup(depth, leaf_value, discount, node_n, act_n, act_v, path_h, path_an, path_r):
    """Incremental-mean backup of the discounted return along the query's path."""
    ret = leaf_value
    for d in range(depth - 1, -1, -1):
        ret = path_r[d] + discount * ret
        node_n[path_h[d]] += 1
        an = path_an[d]
        act_n[an] += 1
        act_v[an] += (ret - act_v[an]) / act_n[an]


@njit(cache=True)
def run_queries(n_queries, belief_cum, t_cum, z_cum, reward, terminal, rollout_cum, discount, c, max_depth,
                node_n, act_n, act_v, child, counters, rng_state, path_h, path_an, path_r):
    """Run up to `n_queries` POMCP queries on the tree in the arrays (which persist between calls).

    counters[0] = nodes in use, counters[1] = queries run, counters[2] = queries whose root state was not
    terminal, counters[3] = the tree-node capacity. Returns the number of queries run in this call."""
    n_actions = t_cum.shape[1]
    n_obs = z_cum.shape[2]
    n_nodes = counters[0]
    capacity = counters[3]
    ran = 0
    for _q in range(n_queries):
        if n_nodes >= capacity:
            break
        s = categorical(belief_cum, uniform(rng_state))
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
            sp = categorical(t_cum[s, a], uniform(rng_state))
            o = categorical(z_cum[a, sp], uniform(rng_state))
            path_h[depth] = h
            path_an[depth] = an
            path_r[depth] = reward[s, a]
            depth += 1
            slot = an * n_obs + o
            hao = child[slot]
            if hao < 0:
                # new observation node with all its action children, then a rollout of steps-1 steps
                hao = n_nodes
                n_nodes += 1
                child[slot] = hao
                node_n[hao] = 0
                for k in range(n_actions):
                    act_n[hao * n_actions + k] = 0
                    act_v[hao * n_actions + k] = 0.0
                for k in range(n_actions * n_obs):
                    child[hao * n_actions * n_obs + k] = -1
                value = 0.0
                disc = 1.0
                rs = sp
                for _k in range(steps - 1):
                    if terminal[rs]:
                        break
                    ra = categorical(rollout_cum[rs], uniform(rng_state))
                    value += disc * reward[rs, ra]
                    disc *= discount
                    rs = categorical(t_cum[rs, ra], uniform(rng_state))
                leaf_value = value
                break
            h = hao
            s = sp
            steps -= 1
        backup(depth, leaf_value, discount, node_n, act_n, act_v, path_h, path_an, path_r)
    counters[0] = n_nodes
    return ran


def warm_up():
    """Compile (or load from the on-disk cache) the kernel with the dtypes the planner uses."""
    n_s, n_a, n_o = 2, 2, 2
    t_cum = np.cumsum(np.full((n_s, n_a, n_s), 0.5), axis=2)
    z_cum = np.cumsum(np.full((n_a, n_s, n_o), 0.5), axis=2)
    capacity = 4
    counters = np.array([1, 0, 0, capacity], dtype=np.int64)
    child = np.full(capacity * n_a * n_o, -1, dtype=np.int64)
    run_queries(2, np.array([0.5, 1.0]), t_cum, z_cum, np.zeros((n_s, n_a)), np.zeros(n_s, dtype=np.bool_),
                np.cumsum(np.full((n_s, n_a), 0.5), axis=1), 0.9, 1.0, 3,
                np.zeros(capacity, dtype=np.int64), np.zeros(capacity * n_a, dtype=np.int64),
                np.zeros(capacity * n_a), child, counters, np.array([1, 2, 3, 4], dtype=np.uint64),
                np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64), np.zeros(3))
