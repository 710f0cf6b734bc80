"""A planner that holds its start, or poisons the mission it flies: for campaign tests."""

import os

from pydantic import BaseModel

from tetherlift.plan.scripted import HoldPlanner


class Poison(HoldPlanner):
    """``action``: "hold" flies; "raise" raises when built; "die" kills its process."""

    class Config(BaseModel):
        action: str = "hold"

    def __init__(self, context, action: str = "hold") -> None:
        if action == "raise":
            raise RuntimeError("poisoned mission")
        if action == "die":
            os._exit(3)
