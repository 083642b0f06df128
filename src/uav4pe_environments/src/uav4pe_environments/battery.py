"""Battery models of the emulated UAV (state of charge as a fraction 0..1).

``draining`` (the default for new experiments): drains linearly while armed, from full to empty in
``flight_endurance_s`` (600 s, the paper's 10 minutes of flight), and charges linearly while disarmed on the
ground, from empty to full in ``charge_time_s``. ``constant``: never changes (the original simulation, whose
uavasr battery never discharged; 0.58 is the mean of its random 0.40..0.76 readings).
"""
from __future__ import annotations

import dataclasses

BATTERY_MODELS = ("draining", "constant")


@dataclasses.dataclass(frozen=True)
class BatteryParams:
    model: str = "draining"
    initial_fraction: float = 1.0
    flight_endurance_s: float = 600.0
    charge_time_s: float = 1200.0
    constant_fraction: float = 0.58

    def __post_init__(self):
        if self.model not in BATTERY_MODELS:
            raise ValueError("unknown battery model '%s' (known: %s)" % (self.model, ", ".join(BATTERY_MODELS)))
        for name in ("initial_fraction", "constant_fraction"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError("battery %s must be in 0..1, got %r" % (name, getattr(self, name)))
        for name in ("flight_endurance_s", "charge_time_s"):
            if not getattr(self, name) > 0:
                raise ValueError("battery %s must be positive, got %r" % (name, getattr(self, name)))


class DrainingBattery:
    def __init__(self, params: BatteryParams):
        self.params = params
        self.fraction = params.initial_fraction

    def update(self, armed_s: float, grounded_disarmed_s: float) -> float:
        """Account ``armed_s`` seconds of flight and ``grounded_disarmed_s`` seconds on the ground, disarmed."""
        f = self.fraction - armed_s / self.params.flight_endurance_s \
            + grounded_disarmed_s / self.params.charge_time_s
        self.fraction = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
        return self.fraction


class ConstantBattery:
    def __init__(self, params: BatteryParams):
        self.params = params
        self.fraction = params.constant_fraction

    def update(self, armed_s: float, grounded_disarmed_s: float) -> float:
        return self.fraction


def make_battery(params: BatteryParams):
    return DrainingBattery(params) if params.model == "draining" else ConstantBattery(params)
