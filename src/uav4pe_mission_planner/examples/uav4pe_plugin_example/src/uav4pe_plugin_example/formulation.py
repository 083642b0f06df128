"""``battery-return``: a small generative formulation written in plain Python (it runs on the generic POMCP).

State: the navigation's flight state and a battery level (0 .. levels-1). Actions: the five navigation commands.
Each decision period the battery drops one level in the air with probability `drain_probability` and rises one on
the ground with `charge_probability`; Hover, Explore and Inspect take off (not at the lowest level), Stay on
ground and Land land. Rewards: `explore_reward` per period of Explore, `low_battery_penalty` for each period in
the air at the lowest level. Observation: the flight state and the battery reading (one level off with
`reading_error`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from uav4pe_environments.vocabulary import ACTION_NAMES, FLIGHT_STATE_NAMES, Action, FlightState

from uav4pe_mission_planner.formulation import Formulation, NavigationReport
from uav4pe_mission_planner.pomdp import POMDP
from uav4pe_mission_planner.registry import FormulationPlugin, ParameterError


@dataclass(frozen=True)
class BatteryReturnParameters:
    battery_levels: int = 11
    drain_probability: float = 0.2
    charge_probability: float = 0.1
    reading_error: float = 0.1
    explore_reward: float = 10.0
    low_battery_penalty: float = -100.0

    def __post_init__(self):
        if self.battery_levels < 2:
            raise ParameterError("battery_levels", "must be at least 2, got %d" % self.battery_levels)
        for name in ("drain_probability", "charge_probability", "reading_error"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ParameterError(name, "must be a probability, got %r" % (getattr(self, name),))


class BatteryReturnPOMDP(POMDP):
    """The generative model: ``step(state, action, rng)`` in Python."""

    def __init__(self, parameters: BatteryReturnParameters, discount: float):
        self.p = parameters
        levels = parameters.battery_levels
        self.name = "battery-return"
        self.discount = discount
        self.state_names = tuple("%s|battery %d" % (f, b) for f in FLIGHT_STATE_NAMES for b in range(levels))
        self.action_names = ACTION_NAMES
        self.observation_names = tuple("%s|reads %d" % (f, b) for f in FLIGHT_STATE_NAMES for b in range(levels))

    def step(self, state, action, rng):
        levels = self.p.battery_levels
        flight, battery = divmod(int(state), levels)
        if action in (Action.STAY_ON_GROUND, Action.LAND):
            next_flight = FlightState.LANDED
        elif flight == FlightState.LANDED and battery == 0:
            next_flight = FlightState.LANDED  # take-off refused on an empty battery
        else:
            next_flight = {Action.HOVER: FlightState.HOVERING, Action.EXPLORE: FlightState.EXPLORING,
                           Action.INSPECT: FlightState.INSPECTING}[Action(action)]
        airborne = next_flight != FlightState.LANDED
        if airborne and battery > 0 and rng.random() < self.p.drain_probability:
            battery -= 1
        elif not airborne and battery < levels - 1 and rng.random() < self.p.charge_probability:
            battery += 1
        reward = self.p.explore_reward if next_flight == FlightState.EXPLORING else 0.0
        if airborne and battery == 0:
            reward += self.p.low_battery_penalty
        reading = battery
        u = rng.random()
        if u < self.p.reading_error:
            reading = max(0, battery - 1)
        elif u < 2 * self.p.reading_error:
            reading = min(levels - 1, battery + 1)
        return int(next_flight) * levels + battery, int(next_flight) * levels + reading, reward

    def initial_belief(self):
        b0 = np.zeros(self.n_states)
        b0[self.p.battery_levels - 1] = 1.0  # landed, full
        return b0


class BatteryReturnFormulation(Formulation):
    def __init__(self, parameters: BatteryReturnParameters, discount: float):
        model = BatteryReturnPOMDP(parameters, discount)
        super().__init__("battery-return", model,
                         state_flight_states=[s // parameters.battery_levels for s in range(model.n_states)])

    def observation(self, report: NavigationReport) -> int:
        levels = self.model.p.battery_levels
        battery = report.require("battery_fraction", self.name)
        return int(report.flight_state) * levels + int(round(battery * (levels - 1)))

    def recover_belief(self, action: int, observation: int):
        """After a particle depletion (a reading no particle explains): the reported flight state, the battery
        within one level of the reading."""
        levels = self.model.p.battery_levels
        flight, reading = divmod(observation, levels)
        states = np.arange(self.model.n_states)
        return ((states // levels == flight) & (np.abs(states % levels - reading) <= 1)).astype(float)


PLUGIN = FormulationPlugin(
    name="battery-return", parameters=BatteryReturnParameters,
    build=lambda parameters, config: BatteryReturnFormulation(parameters, config.discount),
    description="example: flight state and battery level, Python generative step")
