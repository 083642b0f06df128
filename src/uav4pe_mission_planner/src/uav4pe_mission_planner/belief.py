"""Beliefs and belief updaters.

* `CategoricalBelief` + `ExactBayesFilter`: b'(s') ∝ Z[a, s', o] · Σ_s T[s, a, s'] b(s), for tabular models.
* `ParticleBelief` + `UnweightedParticleFilter`: BasicPOMCP's default updater (ParticleFilters.jl's unweighted
  rejection filter): `n_tries` times, take the next particle (cycling), simulate it, keep the successor when the
  generated observation equals the real one.

Depletion fallback (both filters): when the observation is impossible under the model (Bayes normaliser 0) or no
particle survives, the update keeps the *prediction*, i.e. the belief propagated through the transition with the
observation ignored, and counts the event in ``updater.depletions`` (the policies report it in their info). This
never raises, so a node that receives a surprising observation keeps planning.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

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

    def __init__(self, model: POMDP, n_tries: int, rng: np.random.Generator):
        if n_tries < 1:
            raise ValueError("n_tries must be >= 1, got %r" % (n_tries,))
        self.model = model
        self.n_tries = int(n_tries)
        self.rng = rng
        self.depletions = 0

    def initial(self) -> ParticleBelief:
        b0 = self.model.initial_belief()
        cum = np.cumsum(b0)
        draws = np.minimum(np.searchsorted(cum, self.rng.random(self.n_tries), side="right"), len(b0) - 1)
        return ParticleBelief(draws.astype(np.int64))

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
