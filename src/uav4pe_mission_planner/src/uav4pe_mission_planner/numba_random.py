"""Random numbers inside numba-compiled code: what the compiled POMCP kernels use and what a compiled generative
formulation's step function calls (see the planner README, "write your own formulation").

The generator is xoshiro256+ on a ``uint64[4]`` state array that the caller owns and that is updated in place; the
planner seeds it from its NumPy Generator (`generative.seed_words`), so one planner seed gives one sequence of
decisions.

    from uav4pe_mission_planner.numba_random import uniform, categorical

    @numba.njit(cache=True)
    def step(state, action, params, rng_state):
        u = uniform(rng_state)               # a double in [0, 1)
        ...
"""
from __future__ import annotations

import numpy as np
from numba import njit

_U11 = np.uint64(11)
_U17 = np.uint64(17)
_U45 = np.uint64(45)
_U19 = np.uint64(19)
_TWO_M53 = 1.0 / 9007199254740992.0


@njit(cache=True, inline="always")
def uniform(rng_state):
    """xoshiro256+ next double in [0, 1); `rng_state` is a uint64[4] state, updated in place."""
    s0 = rng_state[0]
    s1 = rng_state[1]
    s2 = rng_state[2]
    s3 = rng_state[3]
    result = s0 + s3
    t = s1 << _U17
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << _U45) | (s3 >> _U19)
    rng_state[0] = s0
    rng_state[1] = s1
    rng_state[2] = s2
    rng_state[3] = s3
    return np.float64(result >> _U11) * _TWO_M53


@njit(cache=True, inline="always")
def categorical(cum, u):
    """Index of the categorical distribution with cumulative sums `cum` (1-D) for the uniform draw `u`; the last
    index absorbs rounding (a row whose sum is a hair below 1)."""
    last = cum.shape[0] - 1
    i = 0
    while i < last and u >= cum[i]:
        i += 1
    return i
