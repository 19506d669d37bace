"""The mission language: YAML files -> a validated NodeSpec tree, plus the JSON Schema of the format."""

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
