"""The energy- and target-aware formulation: its shipped parameters, the step's dynamics, observations and
rewards, the mapping from the navigation's report, and the policy's battery-aware decisions."""
import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uav4pe_mission_planner.config import ConfigError, load_config
from uav4pe_mission_planner.energy import decode, encode, encode_observation, energy_step
from uav4pe_mission_planner.formulation import NavigationReport
from uav4pe_mission_planner.generative import CompiledGenerativePOMDP
from uav4pe_mission_planner.policy import POMCPPolicy, make_policy
from uav4pe_mission_planner.generative import seed_words
from uav4pe_mission_planner.pomdp import check_model

LANDED, HOVERING, EXPLORING, INSPECTING, LANDING = range(5)
STAY, HOVER, EXPLORE, INSPECT, LAND = range(5)


@pytest.fixture(scope="module")
def energy():
    return load_config("uav4pe-energy").formulation


def _levels(f):
    return f.parameters.battery_levels, f.parameters.explored_levels


def _steps(f, state, action, count=2000, seed=0):
    rng_state = seed_words(np.random.default_rng(seed))
    out = [energy_step(state, action, f.model.params, rng_state) for _ in range(count)]
    nb, ne = _levels(f)
    return [(decode(s, nb, ne), o, r) for s, o, r in out]


def test_the_shipped_configuration_loads_and_passes_the_model_checker(energy):
    m = energy.model
    assert isinstance(m, CompiledGenerativePOMDP) and m.n_states == 5 * 61 * 11 * 2 * 2
    assert m.n_observations == 5 * 61 * 2 * 11 and m.action_names[2] == "Explore"
    check_model(m, n_samples=2000)
    nb, ne = _levels(energy)
    assert np.flatnonzero(m.b0).tolist() == [encode(LANDED, nb - 1, ne - 1, 0, 0, nb, ne)]
    assert m.terminal.sum() == 61 * 2 * 2  # landed with the map explored


@given(st.integers(0, 4), st.integers(0, 60), st.integers(0, 10), st.integers(0, 1), st.integers(0, 1))
def test_state_indices_round_trip(f, b, e, t, lock):
    s = encode(f, b, e, t, lock, 61, 11)
    assert 0 <= s < 13420 and decode(s, 61, 11) == (f, b, e, t, lock)


def test_flying_drains_one_level_per_period_and_the_ground_charges(energy):
    nb, ne = _levels(energy)
    for action in (HOVER, EXPLORE, INSPECT):
        for (f, b, e, t, lock), _o, _r in _steps(energy, encode(HOVERING, 40, 5, 1, 0, nb, ne), action, 200):
            assert b == 39  # 10 s of the 600 s endurance is exactly one of 60 levels
    charged = [b for (f, b, *_), _o, _r in _steps(energy, encode(LANDED, 40, 5, 1, 0, nb, ne), STAY, 4000)]
    assert set(charged) == {40, 41} and np.mean(np.array(charged) == 41) == pytest.approx(0.5, abs=0.03)


def test_the_navigation_lands_at_the_critical_level_and_refuses_take_off_while_locked(energy):
    nb, ne = _levels(energy)
    crit = energy.parameters.critical_level
    for (f, b, e, t, lock), _o, reward in _steps(energy, encode(EXPLORING, crit + 1, 5, 1, 0, nb, ne), EXPLORE, 200):
        assert b == crit and lock == 1 and reward <= energy.parameters.penalty_emergency_landing + 20
    for (f, *_rest), _o, _r in _steps(energy, encode(EXPLORING, crit, 5, 1, 1, nb, ne), EXPLORE, 200):
        assert f in (LANDED, LANDING)  # the emergency landing goes on whatever the action
    for (f, *_rest), _o, _r in _steps(energy, encode(LANDED, crit + 5, 5, 1, 1, nb, ne), EXPLORE, 200):
        assert f == LANDED  # locked until above the resume level
    states = {s[0] for s, _o, _r in _steps(energy, encode(LANDED, 40, 5, 1, 0, nb, ne), EXPLORE, 200)}
    assert states == {EXPLORING}


def test_exploring_completes_levels_at_the_measured_rate_finds_the_target_and_lands_at_the_end(energy):
    nb, ne = _levels(energy)
    p = energy.parameters
    samples = _steps(energy, encode(EXPLORING, 50, 10, 0, 0, nb, ne), EXPLORE, 20000)
    done = np.mean([s[2] == 9 for s, _o, _r in samples])
    assert done == pytest.approx(p.decision_period_s / p.level_exploration_time_s[0], abs=0.015)
    found = np.mean([s[3] == 1 for s, _o, _r in samples])
    assert found == pytest.approx(p.detection_probability * done / 10, abs=0.005)
    last = _steps(energy, encode(EXPLORING, 50, 1, 1, 0, nb, ne), EXPLORE, 4000)
    assert all(s[0] == LANDING for s, _o, _r in last if s[2] == 0)
    rewards = {round(r, 6) for _s, _o, r in last}
    expected = p.reward_step + (p.decision_period_s / p.level_exploration_time_s[-1]) * (
        p.reward_explored_level + p.reward_full_exploration)
    assert rewards == {round(expected, 6)}  # progress is rewarded as its expectation, whatever the sample


def test_observations_are_a_noisy_battery_reading_and_the_detection(energy):
    nb, ne = _levels(energy)
    samples = _steps(energy, encode(HOVERING, 30, 4, 1, 0, nb, ne), HOVER, 20000)
    readings = {}
    for (f, b, e, t, lock), o, _r in samples:
        rest, e_obs = divmod(o, ne)
        rest, seen = divmod(rest, 2)
        flight, reading = divmod(rest, nb)
        assert e_obs == e and seen == 1
        readings[reading - b] = readings.get(reading - b, 0) + 1
        assert o == encode_observation(flight, reading, seen, e_obs, nb, ne)
    error = energy.parameters.battery_reading_error
    assert set(readings) == {-1, 0, 1}
    assert readings[-1] / 20000 == pytest.approx(error, abs=0.01) and readings[1] / 20000 == pytest.approx(error, abs=0.01)


def test_the_report_maps_to_the_observation_and_needs_the_battery(energy):
    nb, ne = _levels(energy)
    report = NavigationReport(flight_state=EXPLORING, battery_fraction=0.5, explored_fraction=0.35,
                              surface_type=0, target_found=True, mission_time_s=100.0)
    assert energy.observation(report) == encode_observation(EXPLORING, 30, 1, 7, nb, ne)
    assert energy.observation(dataclasses.replace(report, explored_fraction=1.0)) % ne == 0
    assert energy.observation(dataclasses.replace(report, explored_fraction=0.0)) % ne == 10
    with pytest.raises(ValueError, match="needs the navigation's battery_fraction"):
        energy.observation(NavigationReport(flight_state=EXPLORING))


def test_recovery_gives_the_states_the_observation_allows(energy):
    nb, ne = _levels(energy)
    o = encode_observation(HOVERING, 30, 1, 4, nb, ne)
    allowed = np.flatnonzero(energy.recover_belief(HOVER, o))
    assert sorted({decode(int(s), nb, ne)[1] for s in allowed}) == [29, 30, 31]
    assert {decode(int(s), nb, ne)[0:3:2] for s in allowed} == {(HOVERING, 4)}


def test_the_rollout_policy_explores_until_the_battery_is_low(energy):
    nb, ne = _levels(energy)
    policy = energy.rollout_policy()
    assert np.allclose(policy.sum(axis=1), 1.0)
    assert policy[encode(EXPLORING, 40, 5, 0, 0, nb, ne), EXPLORE] == 1.0
    assert policy[encode(EXPLORING, 9, 5, 0, 0, nb, ne), LAND] == 1.0
    assert policy[encode(LANDED, 9, 5, 0, 0, nb, ne), STAY] == 1.0


def test_the_policy_explores_from_the_start_and_lands_before_the_battery_runs_out():
    config = load_config("uav4pe-energy")
    policy = make_policy(config, seed=0)
    assert isinstance(policy, POMCPPolicy) and policy._planner.backend == "compiled"
    command, info = policy.act()
    assert command == EXPLORE and info.tree_queries == 1000 and info.belief == (1.0, 0.0, 0.0, 0.0, 0.0)
    assert info.log_fields["belief_detail"]["battery_mean"] == 1.0
    report = dict(explored_fraction=0.3, surface_type=0, target_found=True)
    for battery in (0.8, 0.78, 0.77):
        policy.observe_report(command, NavigationReport(flight_state=EXPLORING, battery_fraction=battery,
                                                        mission_time_s=60.0, **report))
        command, info = policy.act()
    assert command == EXPLORE
    # the battery drops to 13 %: the observation is far from the belief, which is rebuilt from it; landing now
    # avoids the emergency landing at 10 %
    depletions = info.belief_depletions
    policy.observe_report(command, NavigationReport(flight_state=EXPLORING, battery_fraction=0.13,
                                                    mission_time_s=80.0, **report))
    command, info = policy.act()
    assert command in (STAY, LAND) and info.belief_depletions == depletions + 1
    assert info.log_fields["belief_detail"]["battery_mean"] == pytest.approx(0.13, abs=0.02)


@pytest.mark.parametrize("old,new,expected", [
    ("    battery_levels: 61", "    battery_levels: 2", "key 'formulation.parameters.battery_levels': must be at least 3"),
    ("    flight_endurance_s: 600.0", "    flight_endurance_s: 5.0",
     "key 'formulation.parameters.flight_endurance_s': is too short for one level per decision period"),
    ("    detection_probability: 0.98", "    detection_probability: 1.5",
     "key 'formulation.parameters.detection_probability': must be a probability or fraction in 0..1"),
    ("[30.2, 26.5, 24.6, 29.8, 24.5, 29.9, 27.8, 25.6, 28.7, 143.8]", "[30.2, 26.5]",
     "key 'formulation.parameters.level_exploration_time_s': needs one time per level, 10"),
    ("    reward_step: -1.0\n", "", "key 'formulation.parameters.reward_step': missing required key"),
    ("    takeoff_time_s: 5.0", "    takeoff_time_s: 5.0\n    hover_cost: 1", "hover_cost': unknown key"),
])
def test_bad_parameters_name_file_line_and_key(tmp_path, old, new, expected):
    text = open(load_config("uav4pe-energy").source).read()
    assert old in text
    path = tmp_path / "energy.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(ConfigError) as error:
        load_config(path)
    message = str(error.value)
    assert expected in message and message.startswith("%s:" % path) and "\n" not in message, message
