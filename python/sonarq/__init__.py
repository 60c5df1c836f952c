"""sonarq: fast reinforcement learning of reactive obstacle avoidance.

A Kohonen winner-take-all layer turns coarse-coded sonar ranges into one discrete state, and a
Q-table with replacing eligibility traces learns which move to make (Macek, Petrovic & Peric).
"""

from sonarq._sonarq import (
    Agent,
    Env,
    GoalTask,
    Mapper,
    MultiEnv,
    VecEnv,
    World,
    __version__,
    coarse_code,
    config,
    evaluate,
    train,
)
from sonarq.render import render_gif

__all__ = [
    "Agent",
    "Env",
    "GoalTask",
    "Mapper",
    "MultiEnv",
    "VecEnv",
    "World",
    "__version__",
    "coarse_code",
    "config",
    "evaluate",
    "render_gif",
    "train",
]
