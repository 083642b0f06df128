"""Exact Bayes filter and BasicPOMCP's unweighted particle filter, including the depletion fallback."""
import numpy as np
import pytest

from uav4pe_mission_planner.belief import (CategoricalBelief, ExactBayesFilter, ParticleBelief,
                                           UnweightedParticleFilter)
from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.pomdp import POMDP, TabularPOMDP
from uav4pe_mission_planner.tiger import HEAR_LEFT, HEAR_RIGHT, LISTEN, OPEN_LEFT, build_tiger_pomdp
from uav4pe_mission_planner.uav4pe_model import TABLE2_TRANSITION, Action, FlightState


def test_exact_filter_on_tiger():
    model = build_tiger_pomdp()
    bayes = ExactBayesFilter(model)
    b = bayes.update(bayes.initial(), LISTEN, HEAR_LEFT)
    assert b.probs == pytest.approx([0.85, 0.15])
    b = bayes.update(b, LISTEN, HEAR_LEFT)
    assert b.probs[0] == pytest.approx(0.85 ** 2 / (0.85 ** 2 + 0.15 ** 2))
    b = bayes.update(b, OPEN_LEFT, HEAR_RIGHT)  # opening resets: uniform
    assert b.probs == pytest.approx([0.5, 0.5])


def test_exact_filter_on_uav4pe_is_table_2_row_of_the_action():
    model = load_config("conf7.1").model()
    bayes = ExactBayesFilter(model)
    b = bayes.update(bayes.initial(), Action.EXPLORE, FlightState.HOVERING)
    assert b.probs == pytest.approx(TABLE2_TRANSITION[Action.EXPLORE])


def test_particle_filter_matches_the_exact_filter():
    model = build_tiger_pomdp()
    pf = UnweightedParticleFilter(model, 20000, np.random.default_rng(0))
    bayes = ExactBayesFilter(model)
    p, b = pf.initial(), bayes.initial()
    for action, obs in ((LISTEN, HEAR_LEFT), (LISTEN, HEAR_LEFT), (LISTEN, HEAR_RIGHT)):
        p_obs = float((b.probs @ model.T[:, action, :]) @ model.Z[action, :, obs])
        p, b = pf.update(p, action, obs), bayes.update(b, action, obs)
        assert p.probabilities(2) == pytest.approx(b.probs, abs=0.02)
        # rejection filter: about n_tries * P(observation) particles survive
        assert len(p.particles) == pytest.approx(20000 * p_obs, rel=0.1)
    assert pf.depletions == 0


def _deterministic_tiger():
    m = build_tiger_pomdp(listen_accuracy=1.0)
    return TabularPOMDP(name="t1", state_names=m.state_names, action_names=m.action_names,
                        observation_names=m.observation_names, T=m.T, Z=m.Z, R=m.R, b0=m.b0, discount=m.discount)


def test_particle_depletion_falls_back_to_the_prediction_and_is_counted():
    model = _deterministic_tiger()
    pf = UnweightedParticleFilter(model, 100, np.random.default_rng(0))
    belief = ParticleBelief(np.zeros(50, dtype=np.int64))       # certain: tiger left
    after = pf.update(belief, LISTEN, HEAR_RIGHT)                # impossible under the model
    assert pf.depletions == 1
    assert len(after.particles) == 100 and set(after.particles.tolist()) == {0}
    bayes = ExactBayesFilter(model)
    after = bayes.update(CategoricalBelief(np.array([1.0, 0.0])), LISTEN, HEAR_RIGHT)
    assert bayes.depletions == 1 and after.probs.tolist() == [1.0, 0.0]


class _GenerativeTiger(POMDP):
    """Tiger seen only through its generative step (not tabular): exercises the filter's generic loop."""

    def __init__(self):
        self._tabular = build_tiger_pomdp()
        self.name = "generative-tiger"
        self.state_names = self._tabular.state_names
        self.action_names = self._tabular.action_names
        self.observation_names = self._tabular.observation_names
        self.discount = self._tabular.discount

    def step(self, state, action, rng):
        return self._tabular.step(state, action, rng)

    def initial_belief(self):
        return self._tabular.initial_belief()


def test_particle_filter_generic_loop():
    pf = UnweightedParticleFilter(_GenerativeTiger(), 4000, np.random.default_rng(1))
    belief = pf.update(ParticleBelief(np.array([0, 1] * 100)), LISTEN, HEAR_LEFT)
    assert belief.probabilities(2) == pytest.approx([0.85, 0.15], abs=0.04)


def test_same_seed_same_particles():
    model = build_tiger_pomdp()
    runs = []
    for _ in range(2):
        pf = UnweightedParticleFilter(model, 500, np.random.default_rng(7))
        runs.append(pf.update(pf.initial(), LISTEN, HEAR_LEFT).particles.tolist())
    assert runs[0] == runs[1]
