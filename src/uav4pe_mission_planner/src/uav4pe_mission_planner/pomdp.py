"""The POMDP interface (the problem, declared apart from any solver) and the model checker.

A `POMDP` has finite, named states, actions and observations (indices 0..n-1 into the name tuples), a discount, an
initial belief and a generative step ``(state, action, rng) -> (next_state, observation, reward)``. A
`TabularPOMDP` also carries the arrays ``T[s, a, s']``, ``Z[a, s', o]`` and ``R[s, a]``; the compiled POMCP path and
the exact Bayes filter need them. `check_model` rejects malformed models with a message naming the offending row.
"""
from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from typing import Sequence, Tuple

import numpy as np

#: tolerance on probability rows summing to 1
PROBABILITY_TOLERANCE = 1e-9


class ModelError(ValueError):
    """A POMDP model is malformed (shape, probability row, discount or reward)."""


class POMDP(abc.ABC):
    """A finite POMDP given by a generative model. Subclasses set the attributes `name` (str), `state_names`,
    `action_names`, `observation_names` (tuples of str) and `discount` (float in (0, 1])."""

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_actions(self) -> int:
        return len(self.action_names)

    @property
    def n_observations(self) -> int:
        return len(self.observation_names)

    @abc.abstractmethod
    def step(self, state: int, action: int, rng: np.random.Generator) -> Tuple[int, int, float]:
        """Sample ``(next_state, observation, reward)`` for taking `action` in `state`."""

    @abc.abstractmethod
    def initial_belief(self) -> np.ndarray:
        """The initial belief b0 as a probability vector over the states."""

    def is_terminal(self, state: int) -> bool:
        """Whether `state` ends the problem (no further rewards). Default: no terminal states."""
        return False

    def sample_initial_state(self, rng: np.random.Generator) -> int:
        return int(rng.choice(self.n_states, p=self.initial_belief()))


@dataclass
class TabularPOMDP(POMDP):
    """A POMDP given by its arrays. ``T[s, a, s'] = P(s' | s, a)``, ``Z[a, s', o] = P(o | s', a)``,
    ``R[s, a]`` the expected immediate reward, `b0` the initial belief, `terminal` an optional boolean mask."""

    name: str
    state_names: Tuple[str, ...]
    action_names: Tuple[str, ...]
    observation_names: Tuple[str, ...]
    T: np.ndarray
    Z: np.ndarray
    R: np.ndarray
    b0: np.ndarray
    discount: float
    terminal: np.ndarray = field(default=None)

    def __post_init__(self):
        self.state_names = tuple(self.state_names)
        self.action_names = tuple(self.action_names)
        self.observation_names = tuple(self.observation_names)
        self.T = np.asarray(self.T, dtype=np.float64)
        self.Z = np.asarray(self.Z, dtype=np.float64)
        self.R = np.asarray(self.R, dtype=np.float64)
        self.b0 = np.asarray(self.b0, dtype=np.float64)
        if self.terminal is None:
            self.terminal = np.zeros(len(self.state_names), dtype=bool)
        self.terminal = np.asarray(self.terminal, dtype=bool)
        self.discount = float(self.discount)
        self._T_cum = None
        self._Z_cum = None

    def _cumulative(self):
        if self._T_cum is None:
            self._T_cum = np.cumsum(self.T, axis=2)
            self._Z_cum = np.cumsum(self.Z, axis=2)
        return self._T_cum, self._Z_cum

    def step(self, state, action, rng):
        t_cum, z_cum = self._cumulative()
        next_state = _sample_cumulative(t_cum[state, action], rng.random())
        observation = _sample_cumulative(z_cum[action, next_state], rng.random())
        return next_state, observation, float(self.R[state, action])

    def initial_belief(self):
        return self.b0.copy()

    def is_terminal(self, state):
        return bool(self.terminal[state])


def _sample_cumulative(cum_row: np.ndarray, u: float) -> int:
    """Index i with cum[i-1] <= u < cum[i]; the last index absorbs rounding (cum[-1] slightly below 1)."""
    index = int(np.searchsorted(cum_row, u, side="right"))
    return min(index, len(cum_row) - 1)


def _check_rows(array: np.ndarray, label: str, axis_names: Sequence[Sequence[str]]):
    """Every row over the last axis must be non-negative and sum to 1 within PROBABILITY_TOLERANCE."""
    if not np.all(np.isfinite(array)):
        index = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
        raise ModelError("%s%s is not finite" % (label, _index_text(index, axis_names)))
    negative = np.argwhere(array < 0)
    if len(negative):
        index = tuple(int(i) for i in negative[0])
        raise ModelError("%s%s = %g is negative" % (label, _index_text(index, axis_names), array[index]))
    sums = array.sum(axis=-1)
    bad = np.argwhere(np.abs(sums - 1.0) > PROBABILITY_TOLERANCE)
    if len(bad):
        index = tuple(int(i) for i in bad[0])
        raise ModelError("%s%s sums to %.12g, not 1 (tolerance %g)"
                         % (label, _index_text(index + (None,), axis_names), sums[index], PROBABILITY_TOLERANCE))


def _index_text(index, axis_names) -> str:
    parts = []
    for i, names in zip(index, axis_names):
        if i is None:
            parts.append(":")
        else:
            parts.append("%s=%d(%s)" % (names[0], i, names[1][i]) if names[1] else str(i))
    return "[" + ", ".join(parts) + "]"


def check_model(model: POMDP, n_samples: int = 200, seed: int = 0) -> None:
    """Raise `ModelError` if `model` is malformed; return None if it is fine.

    Checks the discount (in (0, 1]), the name tuples, the initial belief, and for a `TabularPOMDP` the shapes of
    T, Z and R, every probability row (non-negative, sums to 1 within 1e-9) and finite rewards. For every model it
    also draws `n_samples` generative steps and checks that each sample lies in its declared space."""
    if not (isinstance(model.discount, (int, float)) and 0.0 < float(model.discount) <= 1.0):
        raise ModelError("discount %r is outside (0, 1]" % (model.discount,))
    for label, names in (("state", model.state_names), ("action", model.action_names),
                         ("observation", model.observation_names)):
        if len(names) == 0:
            raise ModelError("the model has no %s names" % label)
        if len(set(names)) != len(names):
            raise ModelError("duplicate %s names in %r" % (label, tuple(names)))
    n_s, n_a, n_o = model.n_states, model.n_actions, model.n_observations
    states = ("s", model.state_names)
    actions = ("a", model.action_names)
    observations = ("o", model.observation_names)
    b0 = np.asarray(model.initial_belief(), dtype=np.float64)
    if b0.shape != (n_s,):
        raise ModelError("initial belief has shape %s, expected (%d,)" % (b0.shape, n_s))
    _check_rows(b0[None, :], "b0", [("", None), states])
    if isinstance(model, TabularPOMDP):
        for label, array, shape in (("T", model.T, (n_s, n_a, n_s)), ("Z", model.Z, (n_a, n_s, n_o)),
                                    ("R", model.R, (n_s, n_a))):
            if array.shape != shape:
                raise ModelError("%s has shape %s, expected %s from %d states, %d actions, %d observations"
                                 % (label, array.shape, shape, n_s, n_a, n_o))
        _check_rows(model.T, "T", [states, actions, ("s'", model.state_names)])
        _check_rows(model.Z, "Z", [actions, ("s'", model.state_names), observations])
        if not np.all(np.isfinite(model.R)):
            index = tuple(int(i) for i in np.argwhere(~np.isfinite(model.R))[0])
            raise ModelError("R%s = %r is not finite" % (_index_text(index, [states, actions]), model.R[index]))
        if model.terminal.shape != (n_s,):
            raise ModelError("terminal mask has shape %s, expected (%d,)" % (model.terminal.shape, n_s))
    rng = np.random.default_rng(seed)
    for i in range(n_samples):
        state = int(rng.integers(n_s))
        action = int(rng.integers(n_a))
        next_state, observation, reward = model.step(state, action, rng)
        if not (isinstance(next_state, (int, np.integer)) and 0 <= next_state < n_s):
            raise ModelError("step(%d, %d) returned next state %r outside 0..%d" % (state, action, next_state, n_s - 1))
        if not (isinstance(observation, (int, np.integer)) and 0 <= observation < n_o):
            raise ModelError("step(%d, %d) returned observation %r outside 0..%d"
                             % (state, action, observation, n_o - 1))
        if not math.isfinite(float(reward)):
            raise ModelError("step(%d, %d) returned a non-finite reward %r" % (state, action, reward))
