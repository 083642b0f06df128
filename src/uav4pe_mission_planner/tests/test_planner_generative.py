"""The compiled generative path: POMCP calling a numba-jitted step, its semantics against the tabular kernel's
exact values, bad steps, bounded memory, the disk cache, the compiled particle filter and the tree snapshot."""
import math
import subprocess
import sys

import numpy as np
import pytest
from numba import njit

from uav4pe_mission_planner.belief import CategoricalBelief, CompiledParticleFilter, ParticleBelief
from uav4pe_mission_planner.generative import CompiledGenerativePOMDP
from uav4pe_mission_planner.numba_random import categorical, uniform
from uav4pe_mission_planner.pomcp import AllSamplesTerminal, POMCPPlanner, POMCPSettings
from uav4pe_mission_planner.pomdp import ModelError, TabularPOMDP, check_model
from uav4pe_mission_planner.tiger import build_tiger_pomdp


@njit(cache=True)
def tabular_step(s, a, p, rng_state):
    """A tabular model as a generative step: p = [S, A, O, T_cum..., Z_cum..., R...] (row-major)."""
    n_s, n_a, n_o = np.int64(p[0]), np.int64(p[1]), np.int64(p[2])
    t0 = 3
    z0 = t0 + n_s * n_a * n_s
    r0 = z0 + n_a * n_s * n_o
    row = t0 + (s * n_a + a) * n_s
    sp = categorical(p[row:row + n_s], uniform(rng_state))
    zrow = z0 + (a * n_s + sp) * n_o
    o = categorical(p[zrow:zrow + n_o], uniform(rng_state))
    return sp, o, p[r0 + s * n_a + a]


@njit(cache=True)
def escaping_step(s, a, p, rng_state):
    """A broken step: action 1 leads to a state the model does not have."""
    if a == 1:
        return 7, 0, 0.0
    return s, 0, 1.0


def as_generative(model: TabularPOMDP) -> CompiledGenerativePOMDP:
    params = np.concatenate([[model.n_states, model.n_actions, model.n_observations],
                             np.cumsum(model.T, axis=2).ravel(), np.cumsum(model.Z, axis=2).ravel(), model.R.ravel()])
    return CompiledGenerativePOMDP(model.name, model.state_names, model.action_names, model.observation_names,
                                   model.discount, model.b0, tabular_step, params, model.terminal)


@pytest.fixture(scope="module")
def tiger():
    return as_generative(build_tiger_pomdp())


def test_depth_one_values_are_the_immediate_rewards(tiger):
    planner = POMCPPlanner(tiger, POMCPSettings(tree_queries=300, max_depth=1), rng=np.random.default_rng(0))
    assert planner.backend == "compiled"
    b = np.zeros(2)
    b[0] = 1.0  # tiger left
    action, info = planner.plan(CategoricalBelief(b))
    assert info.root_values == pytest.approx((-1.0, -100.0, 10.0)) and sum(info.root_visits) == 300
    assert action == 2


def test_depth_two_values_match_the_exact_expectation(tiger):
    # as the tabular kernel's test: a huge c visits the root actions about uniformly; the second action is random
    planner = POMCPPlanner(tiger, POMCPSettings(tree_queries=6000, max_depth=2, exploration_constant=1e6),
                           rng=np.random.default_rng(1))
    _action, info = planner.plan(CategoricalBelief(tiger.initial_belief()))
    second = 0.95 * (-1 - 100 + 10) / 3
    expected = (-1 + second, -45 + second, -45 + second)
    for value, visits, exact in zip(info.root_values, info.root_visits, expected):
        # returns take 3 values spread over about 110: a 4.5-sigma band of the sample mean
        assert abs(value - exact) < 4.5 * 60 / math.sqrt(visits)


def test_the_generative_kernel_agrees_with_the_tabular_kernel():
    model = build_tiger_pomdp()
    settings = POMCPSettings(tree_queries=2000, max_depth=6, exploration_constant=50.0)
    b = CategoricalBelief(np.array([0.8, 0.2]))
    tab = POMCPPlanner(model, settings, rng=np.random.default_rng(3))
    gen = POMCPPlanner(as_generative(model), settings, rng=np.random.default_rng(3))
    tab_values = np.array([tab.plan(b)[1].root_values for _ in range(30)])
    gen_values = np.array([gen.plan(b)[1].root_values for _ in range(30)])
    # listening is the most visited action in both; its mean value agrees within 4 standard errors
    sd = np.sqrt(tab_values[:, 0].var(ddof=1) / 30 + gen_values[:, 0].var(ddof=1) / 30)
    assert abs(tab_values[:, 0].mean() - gen_values[:, 0].mean()) < 4 * sd + 1e-9


def test_the_python_path_runs_the_same_compiled_model(tiger):
    planner = POMCPPlanner(tiger, POMCPSettings(tree_queries=200, max_depth=1), rng=np.random.default_rng(0),
                           backend="python")
    _action, info = planner.plan(CategoricalBelief(np.array([0.0, 1.0])))
    assert info.root_values == pytest.approx((-1.0, 10.0, -100.0))


def test_same_seed_same_decisions_and_different_seeds_differ(tiger):
    def decisions(seed):
        planner = POMCPPlanner(tiger, POMCPSettings(tree_queries=300), rng=np.random.default_rng(seed))
        return [planner.plan(CategoricalBelief(tiger.initial_belief()))[1].root_values for _ in range(3)]
    assert decisions(5) == decisions(5) and decisions(5) != decisions(6)


def test_memory_is_preallocated_and_constant(tiger):
    planner = POMCPPlanner(tiger, POMCPSettings(tree_queries=500), rng=np.random.default_rng(0))
    arrays = [(id(a), a.nbytes) for a in planner.tree_arrays]
    for _ in range(5):
        _a, info = planner.plan(CategoricalBelief(tiger.initial_belief()))
        assert info.nodes <= 501
    assert [(id(a), a.nbytes) for a in planner.tree_arrays] == arrays and len(planner.tree_arrays[0]) == 501


def test_a_step_leaving_the_state_space_is_an_error_not_a_crash():
    model = CompiledGenerativePOMDP("escape", ("a", "b"), ("stay", "jump"), ("o",), 0.9, [1.0, 0.0],
                                    escaping_step)
    with pytest.raises(ModelError, match="returned next state 7 outside 0..1"):
        check_model(model)
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=50), rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="outside the model's spaces"):
        planner.plan(CategoricalBelief(model.initial_belief()))
    planner = POMCPPlanner(model, POMCPSettings(tree_queries=50, default_action=0), rng=np.random.default_rng(0))
    action, info = planner.plan(CategoricalBelief(model.initial_belief()))
    assert action == 0 and info.default_action_used and "outside the model's spaces" in info.error


def test_a_step_that_is_not_jitted_is_refused():
    with pytest.raises(ModelError, match="the step function 'step' is not numba-jitted"):
        def step(s, a, p, rng_state):
            return s, 0, 0.0
        CompiledGenerativePOMDP("plain", ("a",), ("x",), ("o",), 0.9, [1.0], step)


def test_all_terminal_samples(tiger):
    terminal = CompiledGenerativePOMDP("t", tiger.state_names, tiger.action_names, tiger.observation_names, 0.95,
                                       tiger.b0, tabular_step, tiger.params, terminal=[True, True])
    planner = POMCPPlanner(terminal, POMCPSettings(tree_queries=10), rng=np.random.default_rng(0))
    with pytest.raises(AllSamplesTerminal):
        planner.plan(CategoricalBelief(terminal.initial_belief()))


def test_the_kernels_load_from_the_disk_cache_in_a_fresh_process():
    """The step is a first-class function argument of one explicit signature, so a fresh process loads the
    compiled kernels from numba's cache instead of compiling them for every formulation again."""
    code = ("from uav4pe_mission_planner import _generative_kernel as k\n"
            "for f in (k.run_queries, k.filter_particles, k.sample_steps):\n"
            "    print(len(f.signatures), sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values()))")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)  # fill the cache if needed
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["1", "1", "0"] * 3


def test_compiled_particle_filter_keeps_the_successors_that_explain_the_observation(tiger):
    filt = CompiledParticleFilter(tiger, 400, np.random.default_rng(0))
    belief = ParticleBelief(np.zeros(400, dtype=np.int64))  # tiger left for sure
    after = filt.update(belief, 0, 0)  # listen, hear left: listening does not move the tiger
    assert len(after.particles) > 250 and set(after.particles.tolist()) == {0} and filt.depletions == 0


def test_compiled_particle_filter_recovers_or_keeps_the_prediction_after_a_depletion():
    model = as_generative(TabularPOMDP("det", ("a", "b"), ("x",), ("oa", "ob"), T=np.array([[[1.0, 0]], [[0, 1.0]]]),
                                       Z=np.array([[[1.0, 0], [0, 1.0]]]), R=np.zeros((2, 1)), b0=[1.0, 0],
                                       discount=0.9))
    belief = ParticleBelief(np.zeros(50, dtype=np.int64))
    plain = CompiledParticleFilter(model, 50, np.random.default_rng(0))
    kept = plain.update(belief, 0, 1)  # "ob" is impossible from state a
    assert plain.depletions == 1 and set(kept.particles.tolist()) == {0} and len(kept.particles) == 50
    recovering = CompiledParticleFilter(model, 50, np.random.default_rng(0),
                                        recover=lambda action, observation: np.array([0.0, 1.0]))
    after = recovering.update(belief, 0, 1)
    assert recovering.depletions == 1 and set(after.particles.tolist()) == {1}


@pytest.mark.parametrize("backend", ("compiled", "python"))
def test_tree_snapshot_has_visits_and_values_down_to_the_depth(tiger, backend):
    planner = POMCPPlanner(tiger, POMCPSettings(tree_queries=400, max_depth=5, exploration_constant=100.0),
                           rng=np.random.default_rng(2),
                           backend=backend)
    _action, info = planner.plan(CategoricalBelief(tiger.initial_belief()))
    tree = planner.tree_snapshot(2, max_children=1)
    assert tree["visits"] == 400 and [a["action"] for a in tree["actions"]] == list(tiger.action_names)
    assert [a["visits"] for a in tree["actions"]] == list(info.root_visits)
    listen = tree["actions"][0]
    assert listen["value"] == pytest.approx(info.root_values[0], abs=1e-6)
    assert len(listen["children"]) == 1 and listen["more_children"] == 1  # hear-left and hear-right, one kept
    child = listen["children"][0]
    assert child["observation"] in tiger.observation_names and child["visits"] <= listen["visits"]
    assert all("children" not in a for a in child["actions"])  # depth 2: the children's actions, no deeper
    assert sum(a["visits"] for a in child["actions"]) == child["visits"]
    assert "children" not in planner.tree_snapshot(1)["actions"][0]
