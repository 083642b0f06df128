"""Generative POMDPs whose step function is compiled with numba, so that POMCP runs them in its compiled kernel.

A Python generative model (a `pomdp.POMDP` subclass with a ``step(state, action, rng)`` method) runs on the
generic, pure-Python POMCP. For the compiled path write the step as a numba-jitted function

    @numba.njit(cache=True)
    def step(state, action, params, rng_state):       # int, int, float64[:], uint64[4]
        ...                                            # random numbers: numba_random.uniform(rng_state)
        return next_state, observation, reward         # int, int, float

and wrap it in a `CompiledGenerativePOMDP` with the names of its spaces, its initial belief and its parameter
array. States, actions and observations are indices 0..n-1 into the name tuples, as for every `POMDP`. The model
checker (`pomdp.check_model`) draws steps through the same function and rejects values outside the spaces.
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from .pomdp import POMDP, ModelError


def is_jitted(function) -> bool:
    """Whether `function` is a numba-compiled (``@njit``) function."""
    try:
        from numba.core.dispatcher import Dispatcher
    except ImportError:  # pragma: no cover - numba is a pinned dependency
        return False
    return isinstance(function, Dispatcher)


class CompiledGenerativePOMDP(POMDP):
    """A generative POMDP given by a numba-jitted ``step(state, action, params, rng_state)``.

    `params` is a float64 array handed to every call (the formulation's numbers); `terminal` an optional boolean
    mask over the states; `b0` the initial belief (a probability vector over the states)."""

    def __init__(self, name: str, state_names: Sequence[str], action_names: Sequence[str],
                 observation_names: Sequence[str], discount: float, b0, step_function, params=(),
                 terminal: Optional[Sequence[bool]] = None):
        if not is_jitted(step_function):
            raise ModelError("%s: the step function %r is not numba-jitted (decorate it with @numba.njit)"
                             % (name, getattr(step_function, "__name__", step_function)))
        self.name = name
        self.state_names = tuple(state_names)
        self.action_names = tuple(action_names)
        self.observation_names = tuple(observation_names)
        self.discount = float(discount)
        self.b0 = np.asarray(b0, dtype=np.float64)
        self.step_function = step_function
        self.params = np.ascontiguousarray(np.asarray(params, dtype=np.float64).reshape(-1))
        mask = np.zeros(len(self.state_names), dtype=bool) if terminal is None else terminal
        self.terminal = np.ascontiguousarray(np.asarray(mask, dtype=np.bool_))
        if self.terminal.shape != (len(self.state_names),):
            raise ModelError("%s: terminal mask has shape %s, expected (%d,)"
                             % (name, self.terminal.shape, len(self.state_names)))

    def step(self, state, action, rng):
        from . import _generative_kernel
        next_states = np.zeros(1, dtype=np.int64)
        observations = np.zeros(1, dtype=np.int64)
        rewards = np.zeros(1, dtype=np.float64)
        _generative_kernel.sample_steps(self.step_function, self.params, int(state), int(action), 1,
                                        seed_words(rng), next_states, observations, rewards)
        return int(next_states[0]), int(observations[0]), float(rewards[0])

    def initial_belief(self):
        return self.b0.copy()

    def is_terminal(self, state):
        return bool(self.terminal[state])


def seed_words(rng: np.random.Generator) -> np.ndarray:
    """Four xoshiro256 state words from the Generator (splitmix64 of one 64-bit draw; never all zero)."""
    mask = (1 << 64) - 1
    x = int(rng.integers(0, 2 ** 63)) | 1
    words = []
    for _ in range(4):
        x = (x + 0x9E3779B97F4A7C15) & mask
        z = x
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        words.append(z ^ (z >> 31))
    return np.array(words, dtype=np.uint64)
