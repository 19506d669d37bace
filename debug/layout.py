"""The Foxglove layout shipped in docs/foxglove-layout.json, built with foxglove-sdk's layout model.

One layout serves both ways of looking at a run: a recording opened in the app and `sk8o view` have
the same channels under the same names (the bus topics and the Foxglove channels derived from them,
common/foxglove_channels.py), so every panel names each topic once. Regenerate with
`python3 -m debug.layout docs/foxglove-layout.json`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import foxglove.layouts as fl

from common.foxglove_channels import (
    BASE_FRAME,
    CALIBRATION_TOPIC,
    COLOUR_TOPIC,
    DEPTH_TOPIC,
    LOG_TOPIC,
    MAP_FRAME,
    MARKERS_TOPIC,
    OBJECTS_TOPIC,
    POSE_TOPIC,
    TREE_TEXT_TOPIC,
    TRUTH_TOPIC,
)
from common.gridmap import LOGODDS_MAX, LOGODDS_MIN


def _grid_settings() -> fl.BaseRendererGridTopicSettings:
    return fl.BaseRendererGridTopicSettings(visible=True, color_mode="colormap", color_map="turbo",
                                            color_field="log_odds", min_value=LOGODDS_MIN, max_value=LOGODDS_MAX)


def build_layout() -> fl.Layout:
    scene = fl.ThreeDeePanel(title="map, pose, path", config=fl.ThreeDeeConfig(
        fixed_frame=MAP_FRAME, follow_tf=BASE_FRAME, follow_mode="follow-position",
        topics={
            "map/grid": _grid_settings(),
            POSE_TOPIC: fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#1f5ac8"),
            TRUTH_TOPIC: fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#28a028"),
            MARKERS_TOPIC: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            OBJECTS_TOPIC: fl.BaseRendererSceneUpdateTopicSettings(visible=True),  # in runs with people
        }))
    colour = fl.ImagePanel(title="camera colour", config=fl.ImageConfig(
        image_mode=fl.ImageModeConfig(image_topic=COLOUR_TOPIC, calibration_topic=CALIBRATION_TOPIC)))
    depth = fl.ImagePanel(title="camera depth", config=fl.ImageConfig(
        image_mode=fl.ImageModeConfig(image_topic=DEPTH_TOPIC, color_mode="colormap", color_map="turbo",
                                      min_value=0.0, max_value=6000.0)))
    tree = fl.RawMessagesPanel(title="tree status", config=fl.RawMessagesConfig(
        topic_path=f"{TREE_TEXT_TOPIC}.lines", expansion="all"))
    status = fl.RawMessagesPanel(title="mission status", config=fl.RawMessagesConfig(
        topic_path="executive/status", expansion="all"))
    decisions = fl.LogPanel(title="decisions", config=fl.LogConfig(topic_to_render=LOG_TOPIC))
    right = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=1, content=fl.SplitContainer(direction="row", items=[
            fl.SplitItem(proportion=1, content=colour), fl.SplitItem(proportion=1, content=depth)])),
        fl.SplitItem(proportion=2, content=tree),
        fl.SplitItem(proportion=1, content=fl.SplitContainer(direction="row", items=[
            fl.SplitItem(proportion=1, content=status), fl.SplitItem(proportion=1, content=decisions)])),
    ])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=scene), fl.SplitItem(proportion=2, content=right)]))


def layout_json() -> str:
    """Indented, key-sorted JSON so the committed file diffs readably."""
    return json.dumps(json.loads(build_layout().to_json()), indent=2, sort_keys=True) + "\n"


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else Path("docs/foxglove-layout.json")
    out.write_text(layout_json())
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
