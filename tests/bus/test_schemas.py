"""The committed generated modules describe the same messages as the .proto sources."""

from __future__ import annotations

from google.protobuf import descriptor_pb2

from bus_schemas import generate, sk8o_msgs_pb2
from bus_schemas.registry import TOPICS, Rate, UnknownTopicError, topic


def test_generated_python_matches_proto_sources():
    compiled = descriptor_pb2.FileDescriptorSet.FromString(generate.compile_descriptor_set())
    by_name = {f.name: f for f in compiled.file}
    committed = descriptor_pb2.FileDescriptorProto.FromString(sk8o_msgs_pb2.DESCRIPTOR.serialized_pb)
    fresh = by_name["sk8o_msgs.proto"]
    fresh.ClearField("source_code_info")
    for proto in (committed, fresh):  # json_name is filled in by protoc only in descriptor sets
        for msg in proto.message_type:
            for f in msg.field:
                f.ClearField("json_name")
    assert committed == fresh, "bus_schemas/*_pb2.py is stale: run python3 -m bus_schemas.generate"


def test_every_design_topic_is_in_the_registry_with_a_protobuf_type():
    design = {"camera/rgbd", "slam/pose", "slam/tracking", "perception/floor", "map/grid",
              "perception/control", "plan/path", "cmd/auto", "cmd/manual", "cmd/motors",
              "executive/tree", "executive/status", "executive/command", "sim/truth"}
    assert design <= set(TOPICS)
    assert TOPICS["map/grid"].type_name == "foxglove.Grid"
    assert TOPICS["slam/pose"].rate is Rate.LATEST
    for t in TOPICS.values():
        assert t.message_type().SerializeToString() == b""


def test_unknown_topic_suggests_the_nearest_name():
    try:
        topic("slam/pos")
    except UnknownTopicError as exc:
        assert "did you mean slam/pose?" in str(exc)
    else:
        raise AssertionError("unknown topic accepted")
