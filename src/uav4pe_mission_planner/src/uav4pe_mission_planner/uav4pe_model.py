"""The UAV4PE mission-planning POMDP exactly as published (paper section 3.1, Tables 1 and 2, Algorithm 1).

States (flight state): Landed, Hovering, Exploring, Inspecting, Landing (0..4).
Actions: Stay on ground, Hover, Explore, Inspect, Land (0..4).
Observations: the observed flight state (same five names, 0..4).

Both tables are printed per *action* only: row a is the distribution over the next (observed) state after action
a, whatever the current state. So ``T[s, a, :] = TABLE2[a]`` for every s and ``Z[a, s', :] = TABLE1[a]`` for
every s'. Taken as printed, the observation therefore does not depend on the true next state (it carries no
information beyond the action taken); we keep the formulation exactly as published rather than guess a different
one, and the planner's belief after an action is Table 2's row for that action.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from uav4pe_environments.vocabulary import ACTION_NAMES, Action, FLIGHT_STATE_NAMES, FlightState

from .formulation import Formulation
from .pomdp import TabularPOMDP
from .registry import FormulationPlugin

__all__ = ["Action", "FlightState", "Rewards", "STATE_NAMES", "ACTION_NAMES", "OBSERVATION_NAMES",
           "TABLE1_OBSERVATION", "TABLE2_TRANSITION", "reward_algorithm1", "build_uav4pe_pomdp",
           "FORMULATION_PLUGIN"]

STATE_NAMES = FLIGHT_STATE_NAMES
OBSERVATION_NAMES = FLIGHT_STATE_NAMES


@dataclass(frozen=True)
class Rewards:
    """The six reward parameters of Algorithm 1."""
    inspecting: float
    exploring: float
    landed: float
    landing: float
    hovering: float
    illegal_move_penalty: float

#: Table 1: observation probability of each (observed) state after action a_t; rows = actions, columns = states.
TABLE1_OBSERVATION = np.array([
    # Landed Hovering Exploring Inspecting Landing
    [0.90, 0.03, 0.01, 0.01, 0.05],  # Stay on ground
    [0.05, 0.90, 0.01, 0.01, 0.03],  # Hover
    [0.01, 0.05, 0.90, 0.01, 0.03],  # Explore
    [0.01, 0.05, 0.01, 0.90, 0.03],  # Inspect
    [0.05, 0.03, 0.01, 0.01, 0.90],  # Land
])

#: Table 2: transition probability to each state after action a_t; rows = actions, columns = states.
TABLE2_TRANSITION = np.array([
    [0.90, 0.03, 0.01, 0.01, 0.05],  # Stay on ground
    [0.05, 0.90, 0.01, 0.01, 0.03],  # Hover
    [0.01, 0.05, 0.90, 0.01, 0.03],  # Explore
    [0.01, 0.05, 0.01, 0.90, 0.03],  # Inspect
    [0.05, 0.03, 0.01, 0.01, 0.90],  # Land
])


def reward_algorithm1(state: int, action: int, rewards: Rewards) -> float:
    """Algorithm 1 of the paper: the reward is chosen by the current state.

    Landed: Stay on ground -> landed reward, Land -> landing reward. Algorithm 1 is silent for Landed with Hover,
    Explore or Inspect; those fall through to its default branch, the illegal-move penalty. Hovering, Exploring,
    Inspecting and Landing return their own reward for every action."""
    if state == FlightState.LANDED:
        if action == Action.STAY_ON_GROUND:
            return float(rewards.landed)
        if action == Action.LAND:
            return float(rewards.landing)
        return float(rewards.illegal_move_penalty)  # Algorithm 1's default branch (line 16)
    if state == FlightState.HOVERING:
        return float(rewards.hovering)
    if state == FlightState.EXPLORING:
        return float(rewards.exploring)
    if state == FlightState.INSPECTING:
        return float(rewards.inspecting)
    if state == FlightState.LANDING:
        return float(rewards.landing)
    return float(rewards.illegal_move_penalty)


def build_uav4pe_pomdp(rewards: Rewards, discount: float, name: str = "uav4pe") -> TabularPOMDP:
    """The tabular UAV4PE POMDP for one configuration's rewards and discount; b0 = Landed with certainty."""
    n = len(STATE_NAMES)
    T = np.broadcast_to(TABLE2_TRANSITION[None, :, :], (n, n, n)).copy()
    Z = np.broadcast_to(TABLE1_OBSERVATION[:, None, :], (n, n, n)).copy()
    R = np.array([[reward_algorithm1(s, a, rewards) for a in range(n)] for s in range(n)], dtype=np.float64)
    b0 = np.zeros(n)
    b0[FlightState.LANDED] = 1.0
    return TabularPOMDP(name=name, state_names=STATE_NAMES, action_names=ACTION_NAMES,
                        observation_names=OBSERVATION_NAMES, T=T, Z=Z, R=R, b0=b0, discount=discount)


def _build_published(parameters, config) -> Formulation:
    """The registered ``uav4pe`` formulation: the published model with the rewards and discount of the
    configuration (a ``config.MissionConfig``); observation = the navigation's flight state, action = the
    navigation command of the same number."""
    model = build_uav4pe_pomdp(config.rewards, config.discount, name=config.name)
    return Formulation("uav4pe", model, source=config.source)


FORMULATION_PLUGIN = FormulationPlugin(
    name="uav4pe", build=_build_published,
    description="the UAV4PE formulation as published (Tables 1 and 2, Algorithm 1); rewards from rewards:")
