"""make_policy and the reset/act/observe protocol other packages rely on."""
import dataclasses
import math

import numpy as np
import pytest

from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.policy import AlwaysExplorePolicy, DecisionInfo, POMCPPolicy, make_policy
from uav4pe_mission_planner.uav4pe_model import Action, FlightState


def _episode(policy, model, steps, seed):
    rng = np.random.default_rng(seed)
    state = 0
    out = []
    policy.reset()
    for _ in range(steps):
        action, info = policy.act()
        state, observation, _r = model.step(state, action, rng)
        policy.observe(action, observation)
        out.append((action, info.root_values, info.belief))
    return out


def test_conf0_always_explores():
    config = load_config("conf0")
    policy = make_policy(config, seed=1)
    assert isinstance(policy, AlwaysExplorePolicy)
    policy.reset()
    for obs in (FlightState.LANDED, FlightState.EXPLORING, FlightState.LANDING):
        action, info = policy.act()
        assert action == Action.EXPLORE and isinstance(action, int)
        assert info.tree_queries == 0 and all(math.isnan(v) for v in info.root_values)
        policy.observe(action, int(obs))
    assert info.step == 2


@pytest.mark.parametrize("belief", ["particle", "exact"])
def test_pomcp_policy_protocol_and_info(belief):
    config = load_config("conf7.1")
    config = dataclasses.replace(config, solver=dataclasses.replace(config.solver, belief=belief, tree_queries=200))
    policy = make_policy(config, seed=3)
    assert isinstance(policy, POMCPPolicy)
    policy.reset()
    action, info = policy.act()
    assert isinstance(info, DecisionInfo) and isinstance(action, int) and 0 <= action <= 4
    assert info.tree_queries == 200 and info.planning_time_s > 0
    assert len(info.root_values) == 5 and len(info.root_visits) == 5 and sum(info.root_visits) == 200
    assert info.belief == pytest.approx((1.0, 0.0, 0.0, 0.0, 0.0))
    policy.observe(action, FlightState.HOVERING)
    _a, info = policy.act()
    assert sum(info.belief) == pytest.approx(1.0) and info.step == 1
    assert set(info.as_dict()) >= {"tree_queries", "planning_time_s", "root_values", "root_visits", "belief"}


def test_pomcp_policy_is_deterministic_per_seed_and_reset_replays():
    config = load_config("conf7.1")
    config = dataclasses.replace(config, solver=dataclasses.replace(config.solver, tree_queries=300))
    model = config.model()
    a = make_policy(config, seed=11)
    first = _episode(a, model, 8, seed=5)
    assert _episode(a, model, 8, seed=5) == first                       # reset() replays the seed
    assert _episode(make_policy(config, seed=11), model, 8, seed=5) == first
    assert _episode(make_policy(config, seed=12), model, 8, seed=5) != first


def test_observe_rejects_bad_input():
    policy = make_policy(load_config("conf7.1"), seed=0)
    for action, obs in ((5, 0), (0, -1), (0, 1.5), (True, 0)):
        with pytest.raises(ValueError, match="must be an int in 0..4"):
            policy.observe(action, obs)


def test_default_action_and_rollout_from_the_config():
    config = load_config("conf8")
    config = dataclasses.replace(config, solver=dataclasses.replace(config.solver, rollout_policy="explore",
                                                                    default_action="land"))
    policy = make_policy(config, seed=0)
    assert policy.settings.rollout_policy == Action.EXPLORE and policy.settings.default_action == Action.LAND
