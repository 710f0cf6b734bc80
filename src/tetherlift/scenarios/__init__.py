"""Scenarios: the YAML schema (:mod:`.config`), its parts and the planner and controller kinds
(:mod:`.parts`, :mod:`.kinds`), the built-in missions, the random generator
(:mod:`.generate`) and how a scenario becomes a loop (:mod:`.mission`)."""
