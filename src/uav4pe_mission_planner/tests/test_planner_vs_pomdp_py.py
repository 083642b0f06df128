"""Cross-implementation checks against pomdp-py 1.3.5.1's POMCP (skipped, with the install command, without it).

Statistical tests (each at significance 0.001, so a correct implementation fails one by chance with probability
of the order of 1e-3):
* Tiger: the mean discounted return over seeded episodes equals pomdp-py's (two-sided Welch z-test) and beats a
  uniformly random policy by more than 100 (the random policy loses about 200 over the same 8 steps).
* UAV4PE (conf7.1, 1000 queries, depth 20, c = 1): first-decision root values per action (Welch t-tests) and the
  chosen-action frequencies (chi-square test of homogeneity) agree with pomdp-py's over many seeds.
"""
import math

import numpy as np
import pytest

from planner_testutils import require_pomdp_py
from uav4pe_mission_planner.belief import CategoricalBelief, ExactBayesFilter
from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.pomcp import POMCPPlanner, POMCPSettings
from uav4pe_mission_planner.tiger import build_tiger_pomdp

ALPHA = 1e-3
Z_CRIT = 3.29  # two-sided normal quantile for ALPHA

# Tiger budget: the same for both solvers. c = 100 is of the order of Tiger's reward range; BasicPOMCP's default
# c = 1 is almost greedy on rewards of +-100 (both solvers then score about -76 instead of about -22).
TIGER = dict(tree_queries=200, max_depth=20, exploration_constant=100.0, steps=8)


def _our_tiger_return(model, seed):
    env = np.random.default_rng(10_000 + seed)
    state = int(env.random() >= 0.5)
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=TIGER["tree_queries"], max_depth=TIGER["max_depth"],
                                                exploration_constant=TIGER["exploration_constant"]),
                           rng=np.random.default_rng(seed))
    bayes = ExactBayesFilter(model)
    belief = bayes.initial()
    total, discount = 0.0, 1.0
    for _ in range(TIGER["steps"]):
        action, _info = planner.plan(belief)
        state, observation, reward = model.step(state, action, env)
        total += discount * reward
        discount *= model.discount
        belief = bayes.update(belief, action, observation)
    return total


def _random_tiger_return(model, seed):
    env = np.random.default_rng(10_000 + seed)
    state = int(env.random() >= 0.5)
    chooser = np.random.default_rng(seed)
    total, discount = 0.0, 1.0
    for _ in range(TIGER["steps"]):
        state, _o, reward = model.step(state, int(chooser.integers(3)), env)
        total += discount * reward
        discount *= model.discount
    return total


def _mean_se(x):
    x = np.asarray(x, dtype=float)
    return x.mean(), x.std(ddof=1) / math.sqrt(len(x))


def test_tiger_return_matches_pomdp_py_and_beats_random():
    require_pomdp_py()
    from uav4pe_mission_planner import pomdp_py_bridge
    model = build_tiger_pomdp()
    ours = [_our_tiger_return(model, seed) for seed in range(200)]
    factory = pomdp_py_bridge.TabularAgentFactory(model)
    theirs = [pomdp_py_bridge.run_episode(factory, TIGER["steps"], TIGER["tree_queries"], TIGER["max_depth"],
                                          TIGER["exploration_constant"], np.random.default_rng(10_000 + seed), seed)
              for seed in range(20)]
    rand = [_random_tiger_return(model, seed) for seed in range(200)]
    (m1, s1), (m2, s2), (m3, s3) = _mean_se(ours), _mean_se(theirs), _mean_se(rand)
    z = (m1 - m2) / math.hypot(s1, s2)
    assert abs(z) < Z_CRIT, "ours %.1f +- %.1f vs pomdp-py %.1f +- %.1f (z = %.2f)" % (m1, s1, m2, s2, z)
    assert m1 - m3 > 100.0 and (m1 - m3) / math.hypot(s1, s3) > 8, (m1, m3)


@pytest.fixture(scope="module")
def uav_samples():
    require_pomdp_py()
    from uav4pe_mission_planner import pomdp_py_bridge
    model = load_config("conf7.1").model()
    queries, depth, c = 1000, 20, 1.0
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=queries, max_depth=depth, exploration_constant=c),
                           rng=np.random.default_rng(2024))
    belief = CategoricalBelief(model.initial_belief())
    ours = [planner.plan(belief) for _ in range(1000)]
    factory = pomdp_py_bridge.TabularAgentFactory(model)
    pomdp_py_bridge.seed_everything(2024)
    particles = [0] * queries  # b0: Landed with certainty
    theirs = [factory.plan_fresh(particles, queries, depth, c) for _ in range(40)]
    return ours, theirs


def test_uav4pe_root_values_agree_with_pomdp_py(uav_samples):
    stats = require_pomdp_py()
    ours, theirs = uav_samples
    our_values = np.array([info.root_values for _a, info in ours])
    their_values = np.array([r.root_values for r in theirs])
    for action in range(5):
        x = our_values[:, action][~np.isnan(our_values[:, action])]
        y = their_values[:, action][~np.isnan(their_values[:, action])]
        p = stats.ttest_ind(x, y, equal_var=False).pvalue
        assert p > ALPHA, "action %d: ours %.1f, pomdp-py %.1f, Welch p = %.2g" % (action, x.mean(), y.mean(), p)
    chosen_ours = np.array([info.root_values[a] for a, info in ours])
    chosen_theirs = np.array([r.root_values[r.action] for r in theirs])
    assert stats.ttest_ind(chosen_ours, chosen_theirs, equal_var=False).pvalue > ALPHA


def test_uav4pe_action_frequencies_agree_with_pomdp_py(uav_samples):
    stats = require_pomdp_py()
    ours, theirs = uav_samples
    counts = np.array([np.bincount([a for a, _i in ours], minlength=5),
                       np.bincount([r.action for r in theirs], minlength=5)])
    # merge the actions rarely chosen by either (expected counts below 5) into one category
    expected = counts.sum(axis=1, keepdims=True) * counts.sum(axis=0) / counts.sum()
    frequent = expected.min(axis=0) >= 5
    table = np.column_stack([counts[:, frequent], counts[:, ~frequent].sum(axis=1)])
    table = table[:, table.sum(axis=0) > 0]
    if table.shape[1] < 2:
        assert counts[:, frequent].shape[1] == 1  # both always chose the same action
        return
    p = stats.chi2_contingency(table).pvalue
    assert p > ALPHA, "chosen-action counts ours %s vs pomdp-py %s (chi-square p = %.2g)" % (
        counts[0].tolist(), counts[1].tolist(), p)
