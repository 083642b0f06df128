"""QMDP: value iteration on the underlying MDP and belief-weighted Q, through the policy registry."""
import numpy as np
import pytest

from uav4pe_mission_planner.belief import CategoricalBelief, ExactBayesFilter
from uav4pe_mission_planner.config import ConfigError, load_config
from uav4pe_mission_planner.formulation import FormulationError
from uav4pe_mission_planner.policy import make_policy
from uav4pe_mission_planner.pomdp import TabularPOMDP
from uav4pe_mission_planner.qmdp import QMDPParameters, QMDPPolicy, solve_qmdp
from uav4pe_mission_planner.tiger import LISTEN, OPEN_LEFT, OPEN_RIGHT, build_tiger_pomdp


def _qmdp_config(tmp_path, base="conf7.1", policy="policy: qmdp"):
    text = open(load_config(base).source).read().replace("policy: pomcp", policy)
    path = tmp_path / "q.yaml"
    path.write_text(text)
    return load_config(path)


def test_the_solution_satisfies_the_bellman_optimality_equation():
    for model in (build_tiger_pomdp(), load_config("conf7.1").model()):
        solution = solve_qmdp(model, tolerance=1e-10)
        backed_up = model.R + model.discount * np.einsum("sap,p->sa", model.T, solution.Q.max(axis=1))
        assert np.max(np.abs(backed_up - solution.Q)) < 1e-8 and solution.iterations > 1


def test_tiger_listens_when_unsure_and_opens_the_other_door_after_hearing_twice():
    model = build_tiger_pomdp()
    Q = solve_qmdp(model).Q
    # with the state known the best is to open the door without the tiger: 10 now, then the reset problem
    assert np.argmax(Q[0]) == OPEN_RIGHT and np.argmax(Q[1]) == OPEN_LEFT
    filt = ExactBayesFilter(model)
    belief = filt.initial()
    assert np.argmax(belief.probs @ Q) == LISTEN
    for _ in range(2):
        belief = filt.update(belief, LISTEN, 0)  # hear the tiger on the left
    assert np.argmax(belief.probs @ Q) == OPEN_RIGHT


def test_the_policy_from_the_registry_explores_the_published_formulation(tmp_path):
    config = _qmdp_config(tmp_path)
    policy = make_policy(config, seed=0)
    assert isinstance(policy, QMDPPolicy) and config.policy_parameters == QMDPParameters()
    for observation in (0, 2, 2):
        command, info = policy.act()
        assert command == 2 and info.tree_queries == 0 and info.root_visits == (0,) * 5
        assert max(info.root_values) == info.root_values[2]
        policy.observe(command, observation)


def test_parameters_and_failures_are_clear(tmp_path):
    with pytest.raises(ConfigError, match="key 'policy.parameters.tolerance': must be positive"):
        _qmdp_config(tmp_path, policy="policy: {name: qmdp, parameters: {tolerance: -1}}")
    with pytest.raises(FormulationError, match="QMDP needs a tabular formulation"):
        make_policy(_qmdp_config(tmp_path, base="uav4pe-energy"), seed=0)
    # discount 1 and no terminal state: the values grow without bound
    model = build_tiger_pomdp(discount=1.0)
    with pytest.raises(FormulationError, match="did not converge in 50 sweeps"):
        solve_qmdp(model, max_iterations=50)
    terminal = TabularPOMDP("end", ("a", "done"), ("go",), ("o",), T=np.array([[[0.0, 1.0]], [[0.0, 1.0]]]),
                            Z=np.ones((1, 2, 1)), R=np.array([[3.0], [5.0]]), b0=[1.0, 0.0], discount=1.0,
                            terminal=[False, True])
    assert solve_qmdp(terminal).Q.tolist() == [[3.0], [0.0]]  # no reward after a terminal state
    assert CategoricalBelief(terminal.b0).probs @ solve_qmdp(terminal).Q == pytest.approx([3.0])
