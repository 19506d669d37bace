"""The mission language: YAML files -> a validated NodeSpec tree, plus the JSON Schema of the format.

loader (the public entry points and the order of work) reads the file with yamlsource, then declarations
(header, parameters, subtree definitions), overrides (--set), nodes (each node against its kind or skill
and its parameters) and references ($name); report collects the errors, budget counts the bounds of limits.
kinds declares the composites and decorators, with the factory that builds each one.
"""

from executive.mission.errors import MissionError, MissionErrors
from executive.mission.loader import load_mission, load_mission_text, validate_file, validate_text
from executive.mission.model import Mission, NodeSpec

__all__ = [
    "Mission",
    "MissionError",
    "MissionErrors",
    "NodeSpec",
    "load_mission",
    "load_mission_text",
    "validate_file",
    "validate_text",
]
