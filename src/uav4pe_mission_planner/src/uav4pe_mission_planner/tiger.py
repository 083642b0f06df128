"""The classic Tiger problem (Kaelbling, Littman & Cassandra 1998), the solver's toy test problem.

States: tiger behind the left or right door. Actions: listen, open left, open right. Listening hears the tiger on
its side with probability `listen_accuracy`; opening a door pays +10 (no tiger) or -100 (tiger) and resets the
problem (tiger placed uniformly at random, uninformative observation)."""
from __future__ import annotations

import numpy as np

from .pomdp import TabularPOMDP

TIGER_LEFT, TIGER_RIGHT = 0, 1
LISTEN, OPEN_LEFT, OPEN_RIGHT = 0, 1, 2
HEAR_LEFT, HEAR_RIGHT = 0, 1


def build_tiger_pomdp(listen_accuracy: float = 0.85, listen_reward: float = -1.0, correct_door_reward: float = 10.0,
                      wrong_door_reward: float = -100.0, discount: float = 0.95) -> TabularPOMDP:
    T = np.zeros((2, 3, 2))
    T[:, LISTEN, :] = np.eye(2)          # listening does not move the tiger
    T[:, OPEN_LEFT, :] = 0.5             # opening a door resets the problem
    T[:, OPEN_RIGHT, :] = 0.5
    Z = np.zeros((3, 2, 2))
    Z[LISTEN] = [[listen_accuracy, 1 - listen_accuracy], [1 - listen_accuracy, listen_accuracy]]
    Z[OPEN_LEFT] = 0.5
    Z[OPEN_RIGHT] = 0.5
    R = np.array([
        [listen_reward, wrong_door_reward, correct_door_reward],   # tiger left: opening left meets it
        [listen_reward, correct_door_reward, wrong_door_reward],   # tiger right
    ])
    return TabularPOMDP(name="tiger", state_names=("tiger-left", "tiger-right"),
                        action_names=("listen", "open-left", "open-right"),
                        observation_names=("hear-left", "hear-right"),
                        T=T, Z=Z, R=R, b0=np.array([0.5, 0.5]), discount=discount)
