"""``uav4pe-energy``: an energy- and target-aware, partially observable mission formulation (the paper's section 7).

The published formulation's observation does not depend on the state, so its planner runs open loop. This one
models what the mission is about: the battery, the exploration and the target.

State (one index over the product, `encode`): the flight state f (the navigation's five), the battery level b
(``battery_levels`` levels from empty to full), the unexplored level e (``explored_levels`` levels; 0 = the map is
fully explored), whether the target has been found t, and whether take-off is locked l (the navigation refuses
take-off after the battery reached its critical level, until it is above the resume level again).

Actions: the five navigation commands. Per decision period (``decision_period_s``), after action a:

* flight state: Stay on ground and Land land (Landed with ``landing_probability``, else still Landing); Explore on
  an explored map lands too (the navigation does); Hover, Explore and Inspect take off if landed (refused while
  locked: the UAV stays Landed) and then hold, explore or inspect. While the battery is at or below its critical
  level in the air, the navigation lands whatever the action (an emergency landing).
* battery: while armed it drops one level with probability period / (endurance x level width) (the simulator's
  linear drain); landed it rises one level with probability period / (charge time x level width).
* exploration: while Exploring the current level of the map is completed with probability period / (that level's
  exploration time, ``level_exploration_time_s``: the last cells of a map take longest to reach), less in a period
  that starts with the take-off; the navigation lands when the map is explored.
* target: while Exploring and the target is not found yet, it is found with probability
  ``detection_probability`` x (the share of the map explored in a period) / (the unexplored share, e levels): the
  target lies anywhere in the unexplored part alike, and the camera misses it with the false-negative rate
  1 - detection_probability.
* rewards: ``reward_step`` every period until the mission ends, ``reward_explored_level`` per level explored,
  ``reward_full_exploration`` when the map becomes fully explored, ``reward_target_found`` (these three as their
  expectations over the period's level completion and detection), and the penalties
  ``penalty_emergency_landing`` (the battery reaches its critical level in the air) and ``penalty_unsafe_landing``
  (it runs empty in the air). States with the map explored and the UAV landed are terminal (the mission is over).
* rollout policy (``solver.rollout_policy: formulation``): Explore while the map is not explored and the battery
  is above ``rollout_land_below_fraction``, else land and stay.

Observation: the reported flight state (wrong with probability ``flight_state_error``, spread over the other
four), a battery reading (one level low with probability ``battery_reading_error``, one level high with the same
probability), whether the camera has detected the target (a false detection with
``false_detection_probability``), and the unexplored level. The battery level and whether the target was missed
are hidden: the belief is over them.

The step is a numba-jitted function, so POMCP runs this formulation in its compiled generative kernel; the
parameters and their sources are in the shipped configuration ``config/uav4pe-energy.yaml``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List

import numpy as np
from numba import njit
from uav4pe_environments.vocabulary import FLIGHT_STATE_NAMES, N_FLIGHT_STATES, Action, FlightState

from .formulation import Formulation, NavigationReport
from .generative import CompiledGenerativePOMDP
from .numba_random import uniform
from .registry import FormulationPlugin, ParameterError

NAME = "uav4pe-energy"

# indices into the parameter array the step function reads
_B, _E, _P_DRAIN, _P_CHARGE, _CRIT, _RESUME, _READ_ERR, _TAKEOFF_SHARE, _P_LAND, _P_DETECT, _P_FALSE_DETECT, \
    _FLIGHT_ERR, _R_STEP, _R_LEVEL, _R_FULL, _R_TARGET, _R_EMERGENCY, _R_UNSAFE, _LEVELS = range(19)

_LANDED = int(FlightState.LANDED)
_HOVERING = int(FlightState.HOVERING)
_EXPLORING = int(FlightState.EXPLORING)
_INSPECTING = int(FlightState.INSPECTING)
_LANDING = int(FlightState.LANDING)
_STAY, _HOVER, _EXPLORE, _INSPECT, _LAND = (int(a) for a in (Action.STAY_ON_GROUND, Action.HOVER, Action.EXPLORE,
                                                               Action.INSPECT, Action.LAND))


@dataclass(frozen=True)
class EnergyParameters:
    """The formulation's numbers (the shipped configuration gives each one's source)."""
    decision_period_s: float
    battery_levels: int
    flight_endurance_s: float
    charge_time_s: float
    critical_fraction: float
    resume_fraction: float
    initial_battery_fraction: float
    battery_reading_error: float
    explored_levels: int
    level_exploration_time_s: List[float]
    takeoff_time_s: float
    landing_probability: float
    detection_probability: float
    false_detection_probability: float
    flight_state_error: float
    reward_step: float
    reward_explored_level: float
    reward_full_exploration: float
    reward_target_found: float
    penalty_emergency_landing: float
    penalty_unsafe_landing: float
    rollout_land_below_fraction: float

    def __post_init__(self):
        for name, low in (("battery_levels", 3), ("explored_levels", 2)):
            if getattr(self, name) < low:
                raise ParameterError(name, "must be at least %d, got %d" % (low, getattr(self, name)))
        for name in ("decision_period_s", "flight_endurance_s", "charge_time_s"):
            if not getattr(self, name) > 0:
                raise ParameterError(name, "must be positive, got %r" % (getattr(self, name),))
        if len(self.level_exploration_time_s) != self.explored_levels - 1:
            raise ParameterError("level_exploration_time_s", "needs one time per level, %d (explored_levels - 1), got "
                                                             "%d" % (self.explored_levels - 1,
                                                                     len(self.level_exploration_time_s)))
        for time_s in self.level_exploration_time_s:
            if not time_s >= self.decision_period_s:
                raise ParameterError("level_exploration_time_s", "each level takes at least one decision period "
                                                                 "(%g s) in this model, got %r"
                                     % (self.decision_period_s, time_s))
        for name in ("critical_fraction", "resume_fraction", "initial_battery_fraction", "landing_probability",
                     "detection_probability", "false_detection_probability", "rollout_land_below_fraction"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ParameterError(name, "must be a probability or fraction in 0..1, got %r" % (getattr(self, name),))
        if not 0.0 <= self.battery_reading_error <= 0.5:
            raise ParameterError("battery_reading_error", "must be in 0..0.5 (one level low and one level high "
                                                          "each have this probability), got %r"
                                 % (self.battery_reading_error,))
        if not 0.0 <= self.flight_state_error < 1.0:
            raise ParameterError("flight_state_error", "must be in 0..1, got %r" % (self.flight_state_error,))
        if not 0.0 <= self.takeoff_time_s < self.decision_period_s:
            raise ParameterError("takeoff_time_s", "must be in 0..decision_period_s, got %r" % (self.takeoff_time_s,))
        if self.resume_fraction < self.critical_fraction:
            raise ParameterError("resume_fraction", "must be at least critical_fraction")
        for name, value in (("flight_endurance_s", self.drain_probability), ("charge_time_s", self.charge_probability)):
            if value > 1.0:
                raise ParameterError(name, "is too short for one level per decision period (%.3g levels per period); "
                                           "use fewer levels or a longer time" % value)

    @property
    def battery_step(self) -> float:
        return 1.0 / (self.battery_levels - 1)

    @property
    def explored_step(self) -> float:
        return 1.0 / (self.explored_levels - 1)

    @property
    def drain_probability(self) -> float:
        return self.decision_period_s / (self.flight_endurance_s * self.battery_step)

    @property
    def charge_probability(self) -> float:
        return self.decision_period_s / (self.charge_time_s * self.battery_step)

    def explore_probability(self, unexplored_level: int) -> float:
        """The chance to complete the current level in one period of Explore flight, at unexplored level e >= 1
        (the first level explored is e = explored_levels - 1, the last e = 1)."""
        return self.decision_period_s / self.level_exploration_time_s[self.explored_levels - 1 - unexplored_level]

    def battery_level(self, fraction: float) -> int:
        """The battery level nearest to a charge fraction."""
        return int(min(self.battery_levels - 1, max(0, round(fraction / self.battery_step))))

    def unexplored_level(self, explored_fraction: float) -> int:
        """Level k holds an unexplored share in ((k-1)/(E-1), k/(E-1)]; 0 = fully explored."""
        level = math.ceil((1.0 - explored_fraction) / self.explored_step - 1e-9)
        return int(min(self.explored_levels - 1, max(0, level)))

    def as_array(self) -> np.ndarray:
        """The step function's parameter array: the scalars at the `_...` indices, then for each unexplored level e
        = 1 .. E-1 the chance to complete it in a period (at ``_LEVELS + e - 1``)."""
        values = [0.0] * _LEVELS
        values[_B] = self.battery_levels
        values[_E] = self.explored_levels
        values[_P_DRAIN] = self.drain_probability
        values[_P_CHARGE] = self.charge_probability
        # the navigation acts at "at or below critical" and unlocks "above resume": levels at or below these
        values[_CRIT] = self.critical_level
        values[_RESUME] = math.floor(self.resume_fraction / self.battery_step + 1e-9)
        values[_READ_ERR] = self.battery_reading_error
        values[_TAKEOFF_SHARE] = 1.0 - self.takeoff_time_s / self.decision_period_s
        values[_P_LAND] = self.landing_probability
        values[_P_DETECT] = self.detection_probability
        values[_P_FALSE_DETECT] = self.false_detection_probability
        values[_FLIGHT_ERR] = self.flight_state_error
        values[_R_STEP] = self.reward_step
        values[_R_LEVEL] = self.reward_explored_level
        values[_R_FULL] = self.reward_full_exploration
        values[_R_TARGET] = self.reward_target_found
        values[_R_EMERGENCY] = self.penalty_emergency_landing
        values[_R_UNSAFE] = self.penalty_unsafe_landing
        values += [self.explore_probability(e) for e in range(1, self.explored_levels)]
        return np.array(values, dtype=np.float64)

    @property
    def critical_level(self) -> int:
        return math.floor(self.critical_fraction / self.battery_step + 1e-9)


# ------------------------------------------------------------------------------------------ index arithmetic
@njit(cache=True, inline="always")
def encode(f, b, e, t, lock, n_battery, n_explored):
    """State index of (flight state, battery level, unexplored level, target found, take-off locked)."""
    return (((f * n_battery + b) * n_explored + e) * 2 + t) * 2 + lock


@njit(cache=True, inline="always")
def decode(s, n_battery, n_explored):
    lock = s % 2
    s //= 2
    t = s % 2
    s //= 2
    e = s % n_explored
    s //= n_explored
    b = s % n_battery
    f = s // n_battery
    return f, b, e, t, lock


@njit(cache=True, inline="always")
def encode_observation(f, reading, seen, e, n_battery, n_explored):
    """Observation index of (reported flight state, battery reading, target detected, unexplored level)."""
    return ((f * n_battery + reading) * 2 + seen) * n_explored + e


@njit(cache=True, inline="always")
def _land(airborne, p_land, rng_state):
    if not airborne or uniform(rng_state) < p_land:
        return _LANDED
    return _LANDING


@njit(cache=True)
def energy_step(s, a, p, rng_state):
    """One decision period of the formulation (see the module docstring): (next state, observation, reward)."""
    n_battery = np.int64(p[_B])
    n_explored = np.int64(p[_E])
    crit = np.int64(p[_CRIT])
    f, b, e, t, lock = decode(s, n_battery, n_explored)
    airborne = f != _LANDED
    emergency = airborne and b <= crit
    # flight state
    if emergency or a == _STAY or a == _LAND or (a == _EXPLORE and e == 0):
        fn = _land(airborne, p[_P_LAND], rng_state)
    elif not airborne and (lock == 1 or b <= crit):
        fn = _LANDED  # take-off refused
    elif a == _HOVER:
        fn = _HOVERING
    elif a == _EXPLORE:
        fn = _EXPLORING
    else:
        fn = _INSPECTING
    flew = airborne or fn != _LANDED
    # battery
    bn = b
    if flew:
        if bn > 0 and uniform(rng_state) < p[_P_DRAIN]:
            bn -= 1
    elif bn < n_battery - 1 and uniform(rng_state) < p[_P_CHARGE]:
        bn += 1
    # exploration, and the target in the part explored in this period
    # The rewards of progress are their expectations over this period's level completion and detection (R(s, a)
    # as a POMDP defines it): sampled 0-or-100 rewards would spread the returns so much that POMCP could not tell
    # one period of progress from none with a thousand simulations.
    reward = p[_R_STEP]
    en = e
    tn = t
    if fn == _EXPLORING and e > 0:
        chance = p[_LEVELS + e - 1]
        if not airborne:
            chance *= p[_TAKEOFF_SHARE]  # the take-off takes part of the period
        # the share explored in this period over the unexplored share (at most e levels): the chance that the
        # target lay in what the camera just saw, independent of whether a whole level was completed
        found = p[_P_DETECT] * chance / e
        reward += chance * p[_R_LEVEL]
        if e == 1:
            reward += chance * p[_R_FULL]
        if t == 0:
            reward += found * p[_R_TARGET]
            if uniform(rng_state) < found:
                tn = 1
        if uniform(rng_state) < chance:
            en = e - 1
            if en == 0:
                fn = _LANDING  # the navigation lands once the map is explored
    lockn = lock
    if bn <= crit:
        lockn = 1
    elif bn > np.int64(p[_RESUME]):
        lockn = 0
    if flew and bn <= crit < b:
        reward += p[_R_EMERGENCY]
    if flew and bn == 0 and b > 0:
        reward += p[_R_UNSAFE]
    # observation
    reported = fn
    if uniform(rng_state) < p[_FLIGHT_ERR]:
        reported = (fn + 1 + np.int64(uniform(rng_state) * 4.0)) % 5
    reading = bn
    u = uniform(rng_state)
    if u < p[_READ_ERR]:
        reading = max(bn - 1, 0)
    elif u < 2.0 * p[_READ_ERR]:
        reading = min(bn + 1, n_battery - 1)
    seen = tn
    if tn == 0 and uniform(rng_state) < p[_P_FALSE_DETECT]:
        seen = 1
    o = encode_observation(reported, reading, seen, en, n_battery, n_explored)
    sn = encode(fn, bn, en, tn, lockn, n_battery, n_explored)
    return sn, o, reward


# ------------------------------------------------------------------------------------------ the formulation
class EnergyFormulation(Formulation):
    """The formulation object: the compiled model and the navigation mappings (module docstring)."""

    def __init__(self, parameters: EnergyParameters, discount: float, source: str = ""):
        self.parameters = parameters
        nb, ne = parameters.battery_levels, parameters.explored_levels
        self._levels = (nb, ne)
        battery_pct = ["%g%%" % round(100.0 * b * parameters.battery_step, 2) for b in range(nb)]
        unexplored_pct = ["%g%%" % round(100.0 * e * parameters.explored_step, 2) for e in range(ne)]
        states, flight, terminal = [], [], []
        for f in range(N_FLIGHT_STATES):
            for b in range(nb):
                for e in range(ne):
                    for t in range(2):
                        for lock in range(2):
                            states.append("%s|battery %s|unexplored %s|target %s|%s"
                                          % (FLIGHT_STATE_NAMES[f], battery_pct[b], unexplored_pct[e],
                                             "found" if t else "not found", "locked" if lock else "free"))
                            flight.append(f)
                            terminal.append(e == 0 and f == _LANDED)
        observations = ["%s|battery reads %s|target %s|unexplored %s"
                        % (FLIGHT_STATE_NAMES[f], battery_pct[r], "seen" if d else "not seen", unexplored_pct[e])
                        for f in range(N_FLIGHT_STATES) for r in range(nb) for d in range(2) for e in range(ne)]
        b0 = np.zeros(len(states))
        start_level = parameters.battery_level(parameters.initial_battery_fraction)
        start_lock = 1 if start_level <= parameters.critical_level else 0
        b0[encode(_LANDED, start_level, ne - 1, 0, start_lock, nb, ne)] = 1.0
        model = CompiledGenerativePOMDP(NAME, states, ("StayOnGround", "Hover", "Explore", "Inspect", "Land"),
                                        observations, discount, b0, energy_step, parameters.as_array(), terminal)
        super().__init__(NAME, model, state_flight_states=flight, source=source)
        self._states = np.array([decode(s, nb, ne) for s in range(len(states))], dtype=np.int64)

    def observation(self, report: NavigationReport) -> int:
        p = self.parameters
        battery = report.require("battery_fraction", self.name)
        explored = report.require("explored_fraction", self.name)
        seen = 1 if report.require("target_found", self.name) else 0
        nb, ne = self._levels
        return ((int(report.flight_state) * nb + p.battery_level(battery)) * 2 + seen) * ne \
            + p.unexplored_level(explored)

    def rollout_policy(self) -> np.ndarray:
        """POMCP's rollouts fly the plain mission: Explore while the map is not explored and the battery is above
        ``rollout_land_below_fraction``, else land (Land in the air, Stay on ground once landed)."""
        f, b, e, _t, _lock = self._states.T
        low = b <= math.floor(self.parameters.rollout_land_below_fraction / self.parameters.battery_step + 1e-9)
        policy = np.zeros((len(f), 5))
        explore = (e > 0) & ~low
        policy[explore, _EXPLORE] = 1.0
        policy[~explore & (f != _LANDED), _LAND] = 1.0
        policy[~explore & (f == _LANDED), _STAY] = 1.0
        return policy

    def recover_belief(self, action: int, observation: int) -> np.ndarray:
        """The states the observation allows, alike: the reported flight state, a battery level within one of the
        reading, the reported unexplored level and target; take-off locked as the battery level implies (both
        when it lies between the critical and the resume level)."""
        nb, ne = self._levels
        e_obs = observation % ne
        rest = observation // ne
        seen = rest % 2
        rest //= 2
        reading = rest % nb
        flight = rest // nb
        f, b, e, t, lock = self._states.T
        crit = self.parameters.critical_level
        resume = math.floor(self.parameters.resume_fraction / self.parameters.battery_step + 1e-9)
        lock_ok = np.where(b <= crit, lock == 1, np.where(b > resume, lock == 0, True))
        allowed = (f == flight) & (np.abs(b - reading) <= 1) & (e == e_obs) & (t == seen) & lock_ok
        return allowed.astype(np.float64)

    def belief_detail(self, probs) -> Dict[str, object]:
        probs = np.asarray(probs, dtype=np.float64)
        _f, b, e, t, lock = self._states.T
        p = self.parameters
        return {"battery_mean": round(float(probs @ b) * p.battery_step, 4),
                "battery_sd": round(float(np.sqrt(max(0.0, probs @ (b * b) - (probs @ b) ** 2))) * p.battery_step, 4),
                "explored_mean": round(1.0 - float(probs @ e) * p.explored_step, 4),
                "target_found": round(float(probs @ t), 4), "takeoff_locked": round(float(probs @ lock), 4)}


def _build(parameters: EnergyParameters, config) -> EnergyFormulation:
    return EnergyFormulation(parameters, config.discount, source=config.source)


FORMULATION_PLUGIN = FormulationPlugin(
    name=NAME, build=_build, parameters=EnergyParameters,
    description="energy- and target-aware, partially observable (battery level and target hidden); compiled step")
