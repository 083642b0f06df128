"""The POMDP interface, the model checker, the UAV4PE formulation and Tiger."""
import numpy as np
import pytest

from planner_testutils import original_config_files
from uav4pe_mission_planner.config import Rewards, load_config, shipped_config_paths
from uav4pe_mission_planner.pomdp import POMDP, ModelError, TabularPOMDP, check_model
from uav4pe_mission_planner.tiger import build_tiger_pomdp
from uav4pe_mission_planner.uav4pe_model import (ACTION_NAMES, STATE_NAMES, TABLE1_OBSERVATION, TABLE2_TRANSITION,
                                                 Action, FlightState, build_uav4pe_pomdp)


@pytest.mark.parametrize("path", shipped_config_paths(), ids=lambda p: p.stem)
def test_model_checker_accepts_every_shipped_configuration(path):
    check_model(load_config(path).model())


def test_model_checker_accepts_every_original_configuration():
    for path in original_config_files():
        check_model(load_config(path).model())


def test_tables_as_published():
    model = load_config("conf7.1").model()
    assert model.state_names == STATE_NAMES == ("Landed", "Hovering", "Exploring", "Inspecting", "Landing")
    assert model.action_names == ACTION_NAMES
    # Table 2, row Explore: 0.01 Landed, 0.05 Hovering, 0.9 Exploring, 0.01 Inspecting, 0.03 Landing
    assert TABLE2_TRANSITION[Action.EXPLORE].tolist() == [0.01, 0.05, 0.9, 0.01, 0.03]
    assert TABLE1_OBSERVATION[Action.LAND].tolist() == [0.05, 0.03, 0.01, 0.01, 0.9]
    for s in range(5):
        for a in range(5):
            assert model.T[s, a].tolist() == TABLE2_TRANSITION[a].tolist()
            assert model.Z[a, s].tolist() == TABLE1_OBSERVATION[a].tolist()
    assert model.b0.tolist() == [1.0, 0.0, 0.0, 0.0, 0.0]


def test_reward_is_algorithm_1():
    rewards = Rewards(inspecting=3.0, exploring=5.0, landed=7.0, landing=-11.0, hovering=-13.0,
                      illegal_move_penalty=-17.0)
    R = build_uav4pe_pomdp(rewards, 0.9).R
    landed = FlightState.LANDED
    assert R[landed, Action.STAY_ON_GROUND] == 7.0
    assert R[landed, Action.LAND] == -11.0
    for action in (Action.HOVER, Action.EXPLORE, Action.INSPECT):   # Algorithm 1's default branch
        assert R[landed, action] == -17.0
    for state, value in ((FlightState.HOVERING, -13.0), (FlightState.EXPLORING, 5.0),
                         (FlightState.INSPECTING, 3.0), (FlightState.LANDING, -11.0)):
        assert R[state].tolist() == [value] * 5


def _tiger_arrays():
    m = build_tiger_pomdp()
    return dict(name="t", state_names=m.state_names, action_names=m.action_names,
                observation_names=m.observation_names, T=m.T.copy(), Z=m.Z.copy(), R=m.R.copy(), b0=m.b0.copy(),
                discount=m.discount)


def test_model_checker_rejects_bad_models_naming_the_row():
    check_model(TabularPOMDP(**_tiger_arrays()))
    bad = _tiger_arrays()
    bad["T"][1, 2] = [0.7, 0.2]
    with pytest.raises(ModelError, match=r"T\[s=1\(tiger-right\), a=2\(open-right\), :\] sums to 0.9"):
        check_model(TabularPOMDP(**bad))
    bad = _tiger_arrays()
    bad["Z"][0, 0] = [1.2, -0.2]
    with pytest.raises(ModelError, match=r"Z\[a=0\(listen\), s'=0\(tiger-left\), o=1\(hear-right\)\] = -0.2 is "
                                         r"negative"):
        check_model(TabularPOMDP(**bad))
    bad = _tiger_arrays()
    bad["R"][0, 1] = np.nan
    with pytest.raises(ModelError, match=r"R\[s=0\(tiger-left\), a=1\(open-left\)\] = nan is not finite"):
        check_model(TabularPOMDP(**bad))
    bad = _tiger_arrays()
    bad["Z"] = np.full((3, 2, 3), 1 / 3)
    with pytest.raises(ModelError, match=r"Z has shape \(3, 2, 3\), expected \(3, 2, 2\)"):
        check_model(TabularPOMDP(**bad))
    for discount in (0.0, 1.5, -1.0):
        bad = _tiger_arrays()
        bad["discount"] = discount
        with pytest.raises(ModelError, match="discount .* outside"):
            check_model(TabularPOMDP(**bad))
    bad = _tiger_arrays()
    bad["b0"] = np.array([0.6, 0.6])
    with pytest.raises(ModelError, match="b0"):
        check_model(TabularPOMDP(**bad))
    bad = _tiger_arrays()
    bad["T"][0, 0] = [1 - 1e-8, 0.0]
    with pytest.raises(ModelError, match="tolerance 1e-09"):
        check_model(TabularPOMDP(**bad))
    ok = _tiger_arrays()
    ok["T"][0, 0] = [1 - 1e-10, 0.0]
    check_model(TabularPOMDP(**ok))


class _BrokenGenerative(POMDP):
    """A generative model whose observations fall outside the declared space."""
    name = "broken"
    state_names = ("a", "b")
    action_names = ("x",)
    observation_names = ("o",)
    discount = 0.9

    def step(self, state, action, rng):
        return 1 - state, 3, 0.0

    def initial_belief(self):
        return np.array([1.0, 0.0])


def test_model_checker_samples_generative_models():
    with pytest.raises(ModelError, match="observation 3 outside 0..0"):
        check_model(_BrokenGenerative())


def test_tiger_is_the_classic_problem():
    m = build_tiger_pomdp()
    check_model(m)
    assert m.discount == 0.95
    assert m.Z[0, 0].tolist() == pytest.approx([0.85, 0.15])
    assert m.R.tolist() == [[-1, -100, 10], [-1, 10, -100]]


def test_generative_step_follows_the_tables():
    model = load_config("conf7.1").model()
    rng = np.random.default_rng(3)
    counts = np.zeros(5)
    for _ in range(20000):
        next_state, _obs, reward = model.step(FlightState.LANDED, Action.HOVER, rng)
        counts[next_state] += 1
        assert reward == -2.0
    expected = TABLE2_TRANSITION[Action.HOVER] * 20000
    chi2 = (((counts - expected) ** 2) / expected).sum()
    assert chi2 < 25.0  # 4 degrees of freedom: p < 1e-4 only if sampling is wrong
