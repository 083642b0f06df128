"""Beliefs and belief updaters.

* `CategoricalBelief` + `ExactBayesFilter`: b'(s') ∝ Z[a, s', o] · Σ_s T[s, a, s'] b(s), for tabular models.
* `ParticleBelief` + `UnweightedParticleFilter`: BasicPOMCP's default updater (ParticleFilters.jl's unweighted
  rejection filter): `n_tries` times, take the next particle (cycling), simulate it, keep the successor when the
  generated observation equals the real one.
* `CompiledParticleFilter`: the same filter on a `generative.CompiledGenerativePOMDP`'s jitted step (in the
  compiled kernel); when no particle survives the `n_tries` it goes on trying, up to `extra_tries_factor` times
  as many, before it falls back (large observation spaces make exact matches rare).

Depletion fallback (all filters): when the observation is impossible under the model (Bayes normaliser 0) or no
particle survives, the update keeps the *prediction*, i.e. the belief propagated through the transition with the
observation ignored, and counts the event in ``updater.depletions`` (the policies report it in their info). This
never raises, so a node that receives a surprising observation keeps planning. A particle filter given a
formulation's ``recover(action, observation)`` (``Formulation.recover_belief``) draws the particles from the belief
it returns instead, when it returns one.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from .generative import CompiledGenerativePOMDP, seed_words
from .pomdp import POMDP, TabularPOMDP

_LOG = logging.getLogger(__name__)


@dataclass
class CategoricalBelief:
    """A probability vector over the states."""
    probs: np.ndarray

    def probabilities(self, n_states: int) -> np.ndarray:
        return self.probs

    def sample(self, rng: np.random.Generator) -> int:
        cum = np.cumsum(self.probs)
        return min(int(np.searchsorted(cum, rng.random(), side="right")), len(cum) - 1)


@dataclass
class ParticleBelief:
    """An unweighted collection of state particles (int array)."""
    particles: np.ndarray

    def probabilities(self, n_states: int) -> np.ndarray:
        return np.bincount(self.particles, minlength=n_states).astype(np.float64) / len(self.particles)

    def sample(self, rng: np.random.Generator) -> int:
        return int(self.particles[rng.integers(len(self.particles))])


class ExactBayesFilter:
    """Exact Bayes filter for a `TabularPOMDP`."""

    def __init__(self, model: TabularPOMDP):
        if not isinstance(model, TabularPOMDP):
            raise TypeError("ExactBayesFilter needs a TabularPOMDP, got %s" % type(model).__name__)
        self.model = model
        self.depletions = 0

    def initial(self) -> CategoricalBelief:
        return CategoricalBelief(self.model.initial_belief())

    def update(self, belief: CategoricalBelief, action: int, observation: int) -> CategoricalBelief:
        predicted = belief.probs @ self.model.T[:, action, :]
        posterior = predicted * self.model.Z[action, :, observation]
        total = posterior.sum()
        if total <= 0.0:
            self.depletions += 1
            _LOG.warning("observation %s is impossible after action %s under the model: keeping the prediction",
                         self.model.observation_names[observation], self.model.action_names[action])
            return CategoricalBelief(predicted / predicted.sum())
        return CategoricalBelief(posterior / total)


class UnweightedParticleFilter:
    """BasicPOMCP's default updater: rejection filtering with `n_tries` simulations per update."""

    def __init__(self, model: POMDP, n_tries: int, rng: np.random.Generator, recover=None):
        if n_tries < 1:
            raise ValueError("n_tries must be >= 1, got %r" % (n_tries,))
        self.model = model
        self.n_tries = int(n_tries)
        self.rng = rng
        self.recover = recover
        self.depletions = 0

    def initial(self) -> ParticleBelief:
        return _draw_particles(self.model.initial_belief(), self.n_tries, self.rng)

    def update(self, belief: ParticleBelief, action: int, observation: int) -> ParticleBelief:
        particles = belief.particles
        n = len(particles)
        if isinstance(self.model, TabularPOMDP):
            kept, predicted = self._update_tabular(particles, action, observation)
        else:
            kept, predicted = [], []
            for i in range(self.n_tries):
                next_state, generated, _reward = self.model.step(int(particles[i % n]), action, self.rng)
                predicted.append(next_state)
                if generated == observation:
                    kept.append(next_state)
            kept, predicted = np.asarray(kept, dtype=np.int64), np.asarray(predicted, dtype=np.int64)
        if len(kept) == 0:
            self.depletions += 1
            recovered = _recovered(self.recover, action, observation, self.n_tries, self.rng)
            if recovered is not None:
                _LOG.warning("particle depletion: no particle explains observation %s after action %s; drawing %d "
                             "particles from the states it allows", self.model.observation_names[observation],
                             self.model.action_names[action], self.n_tries)
                return recovered
            _LOG.warning("particle depletion: no particle explains observation %s after action %s; keeping the "
                         "%d predicted particles", self.model.observation_names[observation],
                         self.model.action_names[action], len(predicted))
            return ParticleBelief(predicted)
        return ParticleBelief(kept)

    def _update_tabular(self, particles, action, observation):
        """Vectorised form of the same rejection loop for tabular models (same distribution of results)."""
        t_cum = np.cumsum(self.model.T[:, action, :], axis=1)
        z_cum = np.cumsum(self.model.Z[action], axis=1)
        states = particles[np.arange(self.n_tries) % len(particles)]
        u = self.rng.random((2, self.n_tries))
        last = self.model.n_states - 1
        next_states = np.minimum((u[0][:, None] >= t_cum[states]).sum(axis=1), last)
        generated = np.minimum((u[1][:, None] >= z_cum[next_states]).sum(axis=1), self.model.n_observations - 1)
        return next_states[generated == observation].astype(np.int64), next_states.astype(np.int64)


def _draw_particles(weights, count: int, rng: np.random.Generator) -> ParticleBelief:
    """`count` particles drawn from the (not necessarily normalised) `weights` over the states."""
    cum = np.cumsum(np.asarray(weights, dtype=np.float64))
    draws = np.searchsorted(cum, cum[-1] * rng.random(count), side="right")
    return ParticleBelief(np.minimum(draws, len(cum) - 1).astype(np.int64))


def _recovered(recover, action: int, observation: int, count: int, rng: np.random.Generator):
    """`count` particles drawn from the belief a formulation's ``recover(action, observation)`` gives, or None
    when there is no such function or it allows no state."""
    weights = None if recover is None else recover(int(action), int(observation))
    if weights is None or not np.sum(weights) > 0:
        return None
    return _draw_particles(weights, count, rng)


class CompiledParticleFilter:
    """The unweighted rejection filter on a compiled generative model (see the module docstring)."""

    def __init__(self, model: CompiledGenerativePOMDP, n_tries: int, rng: np.random.Generator,
                 extra_tries_factor: int = 10, recover=None):
        if not isinstance(model, CompiledGenerativePOMDP):
            raise TypeError("CompiledParticleFilter needs a CompiledGenerativePOMDP, got %s" % type(model).__name__)
        if n_tries < 1 or extra_tries_factor < 1:
            raise ValueError("n_tries and extra_tries_factor must be >= 1, got %r, %r" % (n_tries, extra_tries_factor))
        from . import _generative_kernel
        self._filter = _generative_kernel.filter_particles
        self.model = model
        self.n_tries = int(n_tries)
        self.max_tries = int(n_tries) * int(extra_tries_factor)
        self.rng = rng
        self.recover = recover
        self.depletions = 0
        self._kept = np.zeros(self.max_tries, dtype=np.int64)
        self._predicted = np.zeros(self.n_tries, dtype=np.int64)

    def initial(self) -> ParticleBelief:
        return _draw_particles(self.model.initial_belief(), self.n_tries, self.rng)

    def update(self, belief: ParticleBelief, action: int, observation: int) -> ParticleBelief:
        m = self.model
        kept, _tries = self._filter(m.step_function, m.params, m.n_states,
                                    np.ascontiguousarray(belief.particles, dtype=np.int64),
                                    int(action), int(observation), self.n_tries, self.max_tries, seed_words(self.rng),
                                    self._kept, self._predicted)
        if kept == 0:
            self.depletions += 1
            recovered = _recovered(self.recover, action, observation, self.n_tries, self.rng)
            if recovered is not None:
                _LOG.warning("particle depletion: no particle explains observation %s after action %s in %d tries; "
                             "drawing %d particles from the states it allows", m.observation_names[observation],
                             m.action_names[action], self.max_tries, self.n_tries)
                return recovered
            _LOG.warning("particle depletion: no particle explains observation %s after action %s in %d tries; "
                         "keeping the %d predicted particles", m.observation_names[observation],
                         m.action_names[action], self.max_tries, self.n_tries)
            return ParticleBelief(self._predicted.copy())
        return ParticleBelief(self._kept[:kept].copy())
