"""QMDP (Littman, Cassandra & Kaelbling 1995): an offline baseline for any tabular formulation.

Value iteration on the underlying MDP (the POMDP with its state known) gives ``Q[s, a] = R[s, a] + discount *
sum_s' T[s, a, s'] max_a' Q[s', a']`` (zero in terminal states); at run time the policy takes the action of
highest belief-weighted value ``sum_s b(s) Q[s, a]`` (the first such action among equals) and tracks the belief
with the exact Bayes filter. QMDP assumes that all uncertainty disappears after one step, so it never acts to
gather information; for the published formulation, whose observations carry no information, that costs nothing.

Configuration::

    policy:
      name: qmdp
      parameters: {tolerance: 1.0e-6, max_iterations: 100000}    # both optional
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Tuple

import numpy as np

from .belief import ExactBayesFilter
from .config import MissionConfig
from .formulation import FormulationError
from .policy import DecisionInfo, FormulationPolicy
from .pomdp import TabularPOMDP
from .registry import ParameterError, PolicyPlugin


@dataclass(frozen=True)
class QMDPParameters:
    #: value iteration stops when no state's value changes by more than this between two sweeps
    tolerance: float = 1e-6
    max_iterations: int = 100000

    def __post_init__(self):
        if not self.tolerance > 0:
            raise ParameterError("tolerance", "must be positive, got %r" % (self.tolerance,))
        if self.max_iterations < 1:
            raise ParameterError("max_iterations", "must be at least 1, got %r" % (self.max_iterations,))


@dataclass(frozen=True)
class QMDPSolution:
    Q: np.ndarray          # (S, A)
    iterations: int
    residual: float        # the last sweep's largest change of a state's value
    solve_time_s: float


def solve_qmdp(model: TabularPOMDP, tolerance: float = 1e-6, max_iterations: int = 100000,
               clock: Callable[[], float] = time.perf_counter) -> QMDPSolution:
    """Value iteration on the underlying MDP of `model`; raises FormulationError if it does not converge."""
    if not isinstance(model, TabularPOMDP):
        raise FormulationError("QMDP needs a tabular formulation (T, Z and R arrays); %s is %s"
                               % (getattr(model, "name", "the model"), type(model).__name__))
    start = clock()
    live = ~model.terminal
    value = np.zeros(model.n_states)
    Q = np.zeros((model.n_states, model.n_actions))
    residual = math.inf
    for iteration in range(1, max_iterations + 1):
        Q = model.R + model.discount * np.einsum("sap,p->sa", model.T, value)
        Q[~live] = 0.0
        new_value = Q.max(axis=1)
        residual = float(np.max(np.abs(new_value - value)))
        value = new_value
        if residual <= tolerance:
            return QMDPSolution(Q, iteration, residual, clock() - start)
    raise FormulationError("QMDP on %s: value iteration did not converge in %d sweeps (last change %.3g > "
                           "tolerance %g); with discount %g it needs terminal states that every policy reaches, or "
                           "a discount below 1" % (model.name, max_iterations, residual, tolerance, model.discount))


class QMDPPolicy(FormulationPolicy):
    """The QMDP policy on a tabular formulation (module docstring)."""

    name = "qmdp"

    def __init__(self, config: MissionConfig, parameters: QMDPParameters, seed: int,
                 clock: Callable[[], float] = time.perf_counter):
        super().__init__(config, seed, clock)
        parameters = parameters or QMDPParameters()
        self.solution = solve_qmdp(self.model, parameters.tolerance, parameters.max_iterations, clock)
        self.reset()

    def _reset_belief(self) -> None:
        self.updater = ExactBayesFilter(self.model)
        self.belief = self.updater.initial()

    def _decide(self) -> Tuple[int, DecisionInfo]:
        start = self.clock()
        probs = self.belief.probabilities(self.model.n_states)
        values = probs @ self.solution.Q
        action = int(np.argmax(values))
        belief, log_fields = self._summary(probs)
        info = DecisionInfo(step=self.step, tree_queries=0, planning_time_s=self.clock() - start,
                            root_values=tuple(float(v) for v in values), root_visits=(0,) * self.model.n_actions,
                            belief=belief, policy=self.name, belief_depletions=self.updater.depletions,
                            log_fields=log_fields)
        return action, info

    def _update(self, action: int, observation: int) -> None:
        self.belief = self.updater.update(self.belief, action, observation)


def _build(formulation, parameters, config, seed, clock):
    return QMDPPolicy(config, parameters, seed, clock=clock)


QMDP_PLUGIN = PolicyPlugin(name="qmdp", build=_build, parameters=QMDPParameters,
                           description="QMDP: value iteration on the underlying MDP, belief-weighted Q (tabular)")
