"""``explore-until-low``: Explore while the belief's expected battery is above a threshold, then Land."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from uav4pe_environments.vocabulary import Action

from uav4pe_mission_planner.policy import DecisionInfo, FormulationPolicy, make_belief_updater
from uav4pe_mission_planner.registry import ParameterError, PolicyPlugin


@dataclass(frozen=True)
class ExploreUntilLowParameters:
    land_below_fraction: float = 0.3

    def __post_init__(self):
        if not 0.0 <= self.land_below_fraction <= 1.0:
            raise ParameterError("land_below_fraction", "must be a fraction, got %r" % (self.land_below_fraction,))


class ExploreUntilLowPolicy(FormulationPolicy):
    name = "explore-until-low"

    def __init__(self, config, parameters, seed, clock):
        super().__init__(config, seed, clock)
        self.parameters = parameters
        self.levels = getattr(self.model, "p").battery_levels
        self.reset()

    def _reset_belief(self):
        self.updater = make_belief_updater(self.config, self.model, np.random.default_rng(self.seed))
        self.belief = self.updater.initial()

    def _decide(self):
        start = self.clock()
        probs = self.belief.probabilities(self.model.n_states)
        battery = float(probs @ (np.arange(self.model.n_states) % self.levels)) / (self.levels - 1)
        command = Action.EXPLORE if battery > self.parameters.land_below_fraction else Action.LAND
        belief, log_fields = self._summary(probs)
        log_fields["expected_battery"] = round(battery, 4)
        info = DecisionInfo(step=self.step, tree_queries=0, planning_time_s=self.clock() - start,
                            root_values=(math.nan,) * self.model.n_actions, root_visits=(0,) * self.model.n_actions,
                            belief=belief, policy=self.name, belief_depletions=self.updater.depletions,
                            log_fields=log_fields)
        return self.formulation.action_for_command(int(command)), info

    def _update(self, action, observation):
        self.belief = self.updater.update(self.belief, action, observation)


PLUGIN = PolicyPlugin(name="explore-until-low", parameters=ExploreUntilLowParameters,
                      build=lambda formulation, parameters, config, seed, clock:
                      ExploreUntilLowPolicy(config, parameters, seed, clock),
                      description="example: Explore until the expected battery is low, then Land")
