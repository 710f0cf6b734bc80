"""``tetherlift schema``: the JSON Schema of a scenario file, for editors to complete and check
YAML scenarios (for example with ``# yaml-language-server: $schema=scenario.schema.json``)."""

from __future__ import annotations

import json

from tetherlift.scenarios.config import Scenario


def scenario_schema() -> dict:
    """The JSON Schema of :class:`~tetherlift.scenarios.config.Scenario`."""
    schema = Scenario.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "tetherlift scenario"
    return schema


def run() -> int:
    """Print the schema. Returns the exit code (0)."""
    print(json.dumps(scenario_schema(), indent=2))
    return 0
