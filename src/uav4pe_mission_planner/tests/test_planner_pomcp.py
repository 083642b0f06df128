"""POMCP semantics, determinism, budgets, failure handling and bounded memory (both backends)."""
import math

import numpy as np
import pytest

from uav4pe_mission_planner.belief import CategoricalBelief, ParticleBelief
from uav4pe_mission_planner.config import load_config
from uav4pe_mission_planner.pomcp import AllSamplesTerminal, POMCPPlanner, POMCPSettings
from uav4pe_mission_planner.pomdp import TabularPOMDP
from uav4pe_mission_planner.tiger import build_tiger_pomdp
from uav4pe_mission_planner.uav4pe_model import Action, FlightState

BACKENDS = ("compiled", "python")


@pytest.fixture(scope="module")
def uav_model():
    return load_config("conf7.1").model()


def _b0(model):
    return CategoricalBelief(model.initial_belief())


@pytest.mark.parametrize("backend", BACKENDS)
def test_same_seed_same_decisions_and_values(uav_model, backend):
    settings = POMCPSettings(tree_queries=300)
    runs = []
    for _ in range(2):
        planner = POMCPPlanner(uav_model, settings, rng=np.random.default_rng(42), backend=backend)
        runs.append([planner.plan(_b0(uav_model)) for _ in range(4)])
    for (a1, i1), (a2, i2) in zip(*runs):
        assert a1 == a2
        assert i1.root_visits == i2.root_visits
        assert i1.root_values == i2.root_values
    other = POMCPPlanner(uav_model, settings, rng=np.random.default_rng(43), backend=backend)
    assert [other.plan(_b0(uav_model))[1].root_values for _ in range(4)] != [i.root_values for _a, i in runs[0]]


@pytest.mark.parametrize("backend", BACKENDS)
def test_depth_one_values_are_the_immediate_rewards(uav_model, backend):
    # max_depth counts tree + rollout steps: with 1 step each query returns R(s, a) alone
    planner = POMCPPlanner(uav_model, POMCPSettings(tree_queries=200, max_depth=1), rng=np.random.default_rng(0),
                           backend=backend)
    action, info = planner.plan(_b0(uav_model))
    assert info.tree_queries == 200 and sum(info.root_visits) == 200
    assert info.root_values == pytest.approx(tuple(uav_model.R[FlightState.LANDED]))
    assert action == Action.INSPECT  # -2 beats -10 and -15; Hover, Explore, Inspect tie: the last one wins


@pytest.mark.parametrize("backend", BACKENDS)
def test_depth_two_values_match_the_exact_expectation(backend):
    # Tiger from the uniform belief, depth 2: Q(listen) = -1 + 0.95 * E[R(s', a_rollout)] with a random rollout
    model = build_tiger_pomdp()
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=6000, max_depth=2, exploration_constant=1e6),
                           rng=np.random.default_rng(1), backend=backend)
    _action, info = planner.plan(CategoricalBelief(model.initial_belief()))
    # a huge c makes the root visit actions almost uniformly; second steps are new nodes (rollouts) or tree steps,
    # both with uniformly random second actions: E[R(s', a)] = (-1 - 100 + 10) / 3
    expected_second = (-1 - 100 + 10) / 3
    expected = [-1 + 0.95 * expected_second, -45 + 0.95 * expected_second, -45 + 0.95 * expected_second]
    n = np.array(info.root_visits)
    assert n.min() > 1500
    assert np.allclose(info.root_values, expected, atol=6.0)


def test_ucb_semantics_on_a_fresh_node():
    # one query: the root picks a uniformly random action (all values 0, log N <= 0); the second query while
    # log(N) = 0 prefers the visited action only if its value beats 0
    model = load_config("conf7.1").model()
    firsts = set()
    for seed in range(40):
        planner = POMCPPlanner(model, POMCPSettings(tree_queries=1, max_depth=1), rng=np.random.default_rng(seed))
        _a, info = planner.plan(_b0(model))
        assert sum(info.root_visits) == 1
        firsts.add(int(np.argmax(info.root_visits)))
    assert firsts == {0, 1, 2, 3, 4}


@pytest.mark.parametrize("backend", BACKENDS)
def test_unvisited_actions_are_tried_before_any_is_repeated(uav_model, backend):
    planner = POMCPPlanner(uav_model, POMCPSettings(tree_queries=7), rng=np.random.default_rng(5), backend=backend)
    _a, info = planner.plan(_b0(uav_model))
    assert min(info.root_visits) >= 1 and sum(info.root_visits) == 7
    assert all(not math.isnan(v) for v in info.root_values)


def test_unvisited_root_actions_report_nan(uav_model):
    planner = POMCPPlanner(uav_model, POMCPSettings(tree_queries=2), rng=np.random.default_rng(0))
    _a, info = planner.plan(_b0(uav_model))
    assert sum(1 for v in info.root_values if math.isnan(v)) >= 3


def test_time_budget_with_an_injected_clock(uav_model):
    ticks = iter(range(10 ** 6))
    for backend in BACKENDS:
        planner = POMCPPlanner(uav_model, POMCPSettings(tree_queries=100000, max_time_s=5.0, time_check_every=8),
                               rng=np.random.default_rng(0), backend=backend, clock=lambda: float(next(ticks)))
        _a, info = planner.plan(_b0(uav_model))
        assert 1 <= info.tree_queries <= 64, backend


@pytest.mark.parametrize("backend", BACKENDS)
def test_tree_memory_is_bounded_by_the_budget(uav_model, backend):
    queries = 250
    planner = POMCPPlanner(uav_model, POMCPSettings(tree_queries=queries), rng=np.random.default_rng(0),
                           backend=backend)
    if backend == "compiled":
        arrays = [(id(a), a.nbytes) for a in planner.tree_arrays]
    belief = ParticleBelief(np.array([0, 1, 2, 3, 4] * 20))
    for _ in range(30 if backend == "compiled" else 8):
        _a, info = planner.plan(belief)
        assert info.nodes <= queries + 1
    if backend == "compiled":
        assert [(id(a), a.nbytes) for a in planner.tree_arrays] == arrays
        assert len(planner.tree_arrays[0]) == queries + 1


def _terminal_tiger():
    m = build_tiger_pomdp()
    return TabularPOMDP(name="t", state_names=m.state_names, action_names=m.action_names,
                        observation_names=m.observation_names, T=m.T, Z=m.Z, R=m.R, b0=m.b0, discount=m.discount,
                        terminal=np.array([True, True]))


@pytest.mark.parametrize("backend", BACKENDS)
def test_all_samples_terminal_raises_or_uses_the_default_action(backend):
    model = _terminal_tiger()
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=10), rng=np.random.default_rng(0), backend=backend)
    with pytest.raises(AllSamplesTerminal):
        planner.plan(CategoricalBelief(model.b0))
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=10, default_action=0), rng=np.random.default_rng(0),
                           backend=backend)
    action, info = planner.plan(CategoricalBelief(model.b0))
    assert action == 0 and info.default_action_used and "terminal" in info.error


class _FailingTiger(TabularPOMDP):
    def step(self, state, action, rng):
        raise RuntimeError("sensor model exploded")


def test_a_failing_model_falls_back_to_the_default_action():
    m = build_tiger_pomdp()
    model = _FailingTiger(name="f", state_names=m.state_names, action_names=m.action_names,
                          observation_names=m.observation_names, T=m.T, Z=m.Z, R=m.R, b0=m.b0, discount=m.discount)
    belief = CategoricalBelief(model.b0)
    with pytest.raises(RuntimeError, match="exploded"):
        POMCPPlanner(model, POMCPSettings(tree_queries=5), rng=np.random.default_rng(0), backend="python").plan(belief)
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=5, default_action=2), rng=np.random.default_rng(0),
                           backend="python")
    action, info = planner.plan(belief)
    assert (action, info.default_action_used, info.tree_queries) == (2, True, 0)
    assert info.error == "RuntimeError: sensor model exploded"


@pytest.mark.parametrize("backend", BACKENDS)
def test_rollout_policy_is_settable(uav_model, backend):
    # with depth 2 and a rollout that always lands, Q(root, a) = R(Landed, a) + 0.9 * E[R(s', Land)]
    planner = POMCPPlanner(uav_model, POMCPSettings(tree_queries=500, max_depth=2, rollout_policy=int(Action.LAND),
                                                    exploration_constant=1e6),
                           rng=np.random.default_rng(2), backend=backend)
    _a, info = planner.plan(_b0(uav_model))
    T, R = uav_model.T, uav_model.R
    for a in range(5):
        exact = R[0, a] + 0.9 * T[0, a] @ R[:, Action.LAND]
        assert info.root_values[a] == pytest.approx(exact, abs=8.0)


def test_compiled_and_generic_paths_agree_statistically(uav_model):
    """Same algorithm, two implementations: the root values over seeds agree (Welch z-test, |z| < 4.5)."""
    settings = POMCPSettings(tree_queries=100, max_depth=10)
    samples = {}
    for backend, seeds in (("compiled", 600), ("python", 120)):
        planner = POMCPPlanner(uav_model, settings, rng=np.random.default_rng(9), backend=backend)
        samples[backend] = np.array([planner.plan(_b0(uav_model))[1].root_values for _ in range(seeds)])
    for a in range(5):
        x, y = samples["compiled"][:, a], samples["python"][:, a]
        x, y = x[~np.isnan(x)], y[~np.isnan(y)]
        z = (x.mean() - y.mean()) / math.sqrt(x.var(ddof=1) / len(x) + y.var(ddof=1) / len(y))
        assert abs(z) < 4.5, (a, x.mean(), y.mean(), z)


def test_planner_needs_an_explicit_generator(uav_model):
    with pytest.raises(ValueError, match="explicit numpy Generator"):
        POMCPPlanner(uav_model, POMCPSettings())
    with pytest.raises(ValueError, match="tree_queries"):
        POMCPSettings(tree_queries=0)


def test_kernel_has_one_signature_and_loads_from_the_disk_cache():
    """Every planner call uses the one specialisation warm_up() builds, and a fresh process loads it from
    numba's on-disk cache instead of compiling (compile once, cheap first call)."""
    import subprocess
    import sys

    from uav4pe_mission_planner import _pomcp_kernel
    _pomcp_kernel.warm_up()
    for model in (load_config("conf7.1").model(), build_tiger_pomdp()):
        POMCPPlanner(model, POMCPSettings(tree_queries=20), rng=np.random.default_rng(0)).plan(
            CategoricalBelief(model.initial_belief()))
    assert len(_pomcp_kernel.run_queries.signatures) == 1
    code = ("from uav4pe_mission_planner import _pomcp_kernel as k; k.warm_up(); "
            "print(sum(k.run_queries.stats.cache_hits.values()), sum(k.run_queries.stats.cache_misses.values()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["1", "0"]
