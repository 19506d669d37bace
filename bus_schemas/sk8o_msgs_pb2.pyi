import datetime

from google.protobuf import timestamp_pb2 as _timestamp_pb2
from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class Vector3(_message.Message):
    __slots__ = ("x", "y", "z")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    z: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ...) -> None: ...

class Quaternion(_message.Message):
    __slots__ = ("x", "y", "z", "w")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    W_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    z: float
    w: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ..., w: _Optional[float] = ...) -> None: ...

class Transform(_message.Message):
    __slots__ = ("translation", "rotation")
    TRANSLATION_FIELD_NUMBER: _ClassVar[int]
    ROTATION_FIELD_NUMBER: _ClassVar[int]
    translation: Vector3
    rotation: Quaternion
    def __init__(self, translation: _Optional[_Union[Vector3, _Mapping]] = ..., rotation: _Optional[_Union[Quaternion, _Mapping]] = ...) -> None: ...

class Point2(_message.Message):
    __slots__ = ("x", "y")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ...) -> None: ...

class Pose2D(_message.Message):
    __slots__ = ("x_m", "y_m", "yaw_rad")
    X_M_FIELD_NUMBER: _ClassVar[int]
    Y_M_FIELD_NUMBER: _ClassVar[int]
    YAW_RAD_FIELD_NUMBER: _ClassVar[int]
    x_m: float
    y_m: float
    yaw_rad: float
    def __init__(self, x_m: _Optional[float] = ..., y_m: _Optional[float] = ..., yaw_rad: _Optional[float] = ...) -> None: ...

class CameraIntrinsics(_message.Message):
    __slots__ = ("width", "height", "fx", "fy", "cx", "cy", "distortion")
    WIDTH_FIELD_NUMBER: _ClassVar[int]
    HEIGHT_FIELD_NUMBER: _ClassVar[int]
    FX_FIELD_NUMBER: _ClassVar[int]
    FY_FIELD_NUMBER: _ClassVar[int]
    CX_FIELD_NUMBER: _ClassVar[int]
    CY_FIELD_NUMBER: _ClassVar[int]
    DISTORTION_FIELD_NUMBER: _ClassVar[int]
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, width: _Optional[int] = ..., height: _Optional[int] = ..., fx: _Optional[float] = ..., fy: _Optional[float] = ..., cx: _Optional[float] = ..., cy: _Optional[float] = ..., distortion: _Optional[_Iterable[float]] = ...) -> None: ...

class RgbdFrame(_message.Message):
    __slots__ = ("timestamp", "frame_id", "intrinsics", "colour_rgb8", "depth_u16", "depth_scale_m", "frame_index", "source")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    FRAME_ID_FIELD_NUMBER: _ClassVar[int]
    INTRINSICS_FIELD_NUMBER: _ClassVar[int]
    COLOUR_RGB8_FIELD_NUMBER: _ClassVar[int]
    DEPTH_U16_FIELD_NUMBER: _ClassVar[int]
    DEPTH_SCALE_M_FIELD_NUMBER: _ClassVar[int]
    FRAME_INDEX_FIELD_NUMBER: _ClassVar[int]
    SOURCE_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    frame_id: str
    intrinsics: CameraIntrinsics
    colour_rgb8: bytes
    depth_u16: bytes
    depth_scale_m: float
    frame_index: int
    source: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., frame_id: _Optional[str] = ..., intrinsics: _Optional[_Union[CameraIntrinsics, _Mapping]] = ..., colour_rgb8: _Optional[bytes] = ..., depth_u16: _Optional[bytes] = ..., depth_scale_m: _Optional[float] = ..., frame_index: _Optional[int] = ..., source: _Optional[str] = ...) -> None: ...

class SlamPose(_message.Message):
    __slots__ = ("timestamp", "frame_id", "t_map_camera", "robot", "yaw_rad", "pitch_rad", "roll_rad", "yaw_rate_rps", "pitch_rate_rps", "roll_rate_rps", "source", "map_id")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    FRAME_ID_FIELD_NUMBER: _ClassVar[int]
    T_MAP_CAMERA_FIELD_NUMBER: _ClassVar[int]
    ROBOT_FIELD_NUMBER: _ClassVar[int]
    YAW_RAD_FIELD_NUMBER: _ClassVar[int]
    PITCH_RAD_FIELD_NUMBER: _ClassVar[int]
    ROLL_RAD_FIELD_NUMBER: _ClassVar[int]
    YAW_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    PITCH_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    ROLL_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    SOURCE_FIELD_NUMBER: _ClassVar[int]
    MAP_ID_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    frame_id: str
    t_map_camera: Transform
    robot: Pose2D
    yaw_rad: float
    pitch_rad: float
    roll_rad: float
    yaw_rate_rps: float
    pitch_rate_rps: float
    roll_rate_rps: float
    source: str
    map_id: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., frame_id: _Optional[str] = ..., t_map_camera: _Optional[_Union[Transform, _Mapping]] = ..., robot: _Optional[_Union[Pose2D, _Mapping]] = ..., yaw_rad: _Optional[float] = ..., pitch_rad: _Optional[float] = ..., roll_rad: _Optional[float] = ..., yaw_rate_rps: _Optional[float] = ..., pitch_rate_rps: _Optional[float] = ..., roll_rate_rps: _Optional[float] = ..., source: _Optional[str] = ..., map_id: _Optional[str] = ...) -> None: ...

class TrackingStatus(_message.Message):
    __slots__ = ("timestamp", "state", "inliers", "matches", "reason", "backend", "keyframes", "loop_closures", "relocalisations")
    class State(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        UNKNOWN: _ClassVar[TrackingStatus.State]
        INITIALISING: _ClassVar[TrackingStatus.State]
        OK: _ClassVar[TrackingStatus.State]
        LOST: _ClassVar[TrackingStatus.State]
        RELOCALISED: _ClassVar[TrackingStatus.State]
    UNKNOWN: TrackingStatus.State
    INITIALISING: TrackingStatus.State
    OK: TrackingStatus.State
    LOST: TrackingStatus.State
    RELOCALISED: TrackingStatus.State
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    INLIERS_FIELD_NUMBER: _ClassVar[int]
    MATCHES_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    BACKEND_FIELD_NUMBER: _ClassVar[int]
    KEYFRAMES_FIELD_NUMBER: _ClassVar[int]
    LOOP_CLOSURES_FIELD_NUMBER: _ClassVar[int]
    RELOCALISATIONS_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    state: TrackingStatus.State
    inliers: int
    matches: int
    reason: str
    backend: str
    keyframes: int
    loop_closures: int
    relocalisations: int
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., state: _Optional[_Union[TrackingStatus.State, str]] = ..., inliers: _Optional[int] = ..., matches: _Optional[int] = ..., reason: _Optional[str] = ..., backend: _Optional[str] = ..., keyframes: _Optional[int] = ..., loop_closures: _Optional[int] = ..., relocalisations: _Optional[int] = ...) -> None: ...

class FloorPlane(_message.Message):
    __slots__ = ("timestamp", "valid", "reason", "normal_camera", "camera_height_m", "camera_pitch_rad", "camera_roll_rad", "r_floor_camera", "method")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    VALID_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    NORMAL_CAMERA_FIELD_NUMBER: _ClassVar[int]
    CAMERA_HEIGHT_M_FIELD_NUMBER: _ClassVar[int]
    CAMERA_PITCH_RAD_FIELD_NUMBER: _ClassVar[int]
    CAMERA_ROLL_RAD_FIELD_NUMBER: _ClassVar[int]
    R_FLOOR_CAMERA_FIELD_NUMBER: _ClassVar[int]
    METHOD_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    valid: bool
    reason: str
    normal_camera: Vector3
    camera_height_m: float
    camera_pitch_rad: float
    camera_roll_rad: float
    r_floor_camera: Quaternion
    method: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., valid: _Optional[bool] = ..., reason: _Optional[str] = ..., normal_camera: _Optional[_Union[Vector3, _Mapping]] = ..., camera_height_m: _Optional[float] = ..., camera_pitch_rad: _Optional[float] = ..., camera_roll_rad: _Optional[float] = ..., r_floor_camera: _Optional[_Union[Quaternion, _Mapping]] = ..., method: _Optional[str] = ...) -> None: ...

class PerceptionControl(_message.Message):
    __slots__ = ("timestamp", "action", "reason", "requester", "centre_x_m", "centre_y_m", "radius_m")
    class Action(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        NONE: _ClassVar[PerceptionControl.Action]
        PAUSE_MAPPING: _ClassVar[PerceptionControl.Action]
        RESUME_MAPPING: _ClassVar[PerceptionControl.Action]
        INIT_FLOOR: _ClassVar[PerceptionControl.Action]
        RESET_MAP: _ClassVar[PerceptionControl.Action]
        CLEAR_REGION: _ClassVar[PerceptionControl.Action]
    NONE: PerceptionControl.Action
    PAUSE_MAPPING: PerceptionControl.Action
    RESUME_MAPPING: PerceptionControl.Action
    INIT_FLOOR: PerceptionControl.Action
    RESET_MAP: PerceptionControl.Action
    CLEAR_REGION: PerceptionControl.Action
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    ACTION_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    REQUESTER_FIELD_NUMBER: _ClassVar[int]
    CENTRE_X_M_FIELD_NUMBER: _ClassVar[int]
    CENTRE_Y_M_FIELD_NUMBER: _ClassVar[int]
    RADIUS_M_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    action: PerceptionControl.Action
    reason: str
    requester: str
    centre_x_m: float
    centre_y_m: float
    radius_m: float
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., action: _Optional[_Union[PerceptionControl.Action, str]] = ..., reason: _Optional[str] = ..., requester: _Optional[str] = ..., centre_x_m: _Optional[float] = ..., centre_y_m: _Optional[float] = ..., radius_m: _Optional[float] = ...) -> None: ...

class PerceptionStatus(_message.Message):
    __slots__ = ("timestamp", "mapping_enabled", "pause_reason", "frames_integrated", "known_cells", "integrate_ms")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    MAPPING_ENABLED_FIELD_NUMBER: _ClassVar[int]
    PAUSE_REASON_FIELD_NUMBER: _ClassVar[int]
    FRAMES_INTEGRATED_FIELD_NUMBER: _ClassVar[int]
    KNOWN_CELLS_FIELD_NUMBER: _ClassVar[int]
    INTEGRATE_MS_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    mapping_enabled: bool
    pause_reason: str
    frames_integrated: int
    known_cells: int
    integrate_ms: float
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., mapping_enabled: _Optional[bool] = ..., pause_reason: _Optional[str] = ..., frames_integrated: _Optional[int] = ..., known_cells: _Optional[int] = ..., integrate_ms: _Optional[float] = ...) -> None: ...

class PlannedPath(_message.Message):
    __slots__ = ("timestamp", "frame_id", "ok", "reason", "points", "start", "goal", "planner", "search_pass", "length_m", "plan_id", "trigger")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    FRAME_ID_FIELD_NUMBER: _ClassVar[int]
    OK_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    POINTS_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    PLANNER_FIELD_NUMBER: _ClassVar[int]
    SEARCH_PASS_FIELD_NUMBER: _ClassVar[int]
    LENGTH_M_FIELD_NUMBER: _ClassVar[int]
    PLAN_ID_FIELD_NUMBER: _ClassVar[int]
    TRIGGER_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    frame_id: str
    ok: bool
    reason: str
    points: _containers.RepeatedCompositeFieldContainer[Point2]
    start: Point2
    goal: Point2
    planner: str
    search_pass: str
    length_m: float
    plan_id: int
    trigger: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., frame_id: _Optional[str] = ..., ok: _Optional[bool] = ..., reason: _Optional[str] = ..., points: _Optional[_Iterable[_Union[Point2, _Mapping]]] = ..., start: _Optional[_Union[Point2, _Mapping]] = ..., goal: _Optional[_Union[Point2, _Mapping]] = ..., planner: _Optional[str] = ..., search_pass: _Optional[str] = ..., length_m: _Optional[float] = ..., plan_id: _Optional[int] = ..., trigger: _Optional[str] = ...) -> None: ...

class VelocityCommand(_message.Message):
    __slots__ = ("timestamp", "speed_mps", "yaw_rate_rps", "source", "active", "frame_stamp")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    SPEED_MPS_FIELD_NUMBER: _ClassVar[int]
    YAW_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    SOURCE_FIELD_NUMBER: _ClassVar[int]
    ACTIVE_FIELD_NUMBER: _ClassVar[int]
    FRAME_STAMP_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    speed_mps: float
    yaw_rate_rps: float
    source: str
    active: bool
    frame_stamp: _timestamp_pb2.Timestamp
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., speed_mps: _Optional[float] = ..., yaw_rate_rps: _Optional[float] = ..., source: _Optional[str] = ..., active: _Optional[bool] = ..., frame_stamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class EStop(_message.Message):
    __slots__ = ("timestamp", "engaged", "reason", "source")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    ENGAGED_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    SOURCE_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    engaged: bool
    reason: str
    source: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., engaged: _Optional[bool] = ..., reason: _Optional[str] = ..., source: _Optional[str] = ...) -> None: ...

class MotorCommand(_message.Message):
    __slots__ = ("timestamp", "speed_mps", "yaw_rate_rps", "mode", "reason", "limited", "frame_stamp")
    class Mode(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        ZERO: _ClassVar[MotorCommand.Mode]
        AUTO: _ClassVar[MotorCommand.Mode]
        MANUAL: _ClassVar[MotorCommand.Mode]
        ESTOP: _ClassVar[MotorCommand.Mode]
        WATCHDOG: _ClassVar[MotorCommand.Mode]
    ZERO: MotorCommand.Mode
    AUTO: MotorCommand.Mode
    MANUAL: MotorCommand.Mode
    ESTOP: MotorCommand.Mode
    WATCHDOG: MotorCommand.Mode
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    SPEED_MPS_FIELD_NUMBER: _ClassVar[int]
    YAW_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    MODE_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    LIMITED_FIELD_NUMBER: _ClassVar[int]
    FRAME_STAMP_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    speed_mps: float
    yaw_rate_rps: float
    mode: MotorCommand.Mode
    reason: str
    limited: bool
    frame_stamp: _timestamp_pb2.Timestamp
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., speed_mps: _Optional[float] = ..., yaw_rate_rps: _Optional[float] = ..., mode: _Optional[_Union[MotorCommand.Mode, str]] = ..., reason: _Optional[str] = ..., limited: _Optional[bool] = ..., frame_stamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ...) -> None: ...

class RobotState(_message.Message):
    __slots__ = ("timestamp", "battery_v", "balance_mode", "balancing", "measured_speed_mps", "measured_yaw_rate_rps", "odometry_valid")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    BATTERY_V_FIELD_NUMBER: _ClassVar[int]
    BALANCE_MODE_FIELD_NUMBER: _ClassVar[int]
    BALANCING_FIELD_NUMBER: _ClassVar[int]
    MEASURED_SPEED_MPS_FIELD_NUMBER: _ClassVar[int]
    MEASURED_YAW_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    ODOMETRY_VALID_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    battery_v: float
    balance_mode: str
    balancing: bool
    measured_speed_mps: float
    measured_yaw_rate_rps: float
    odometry_valid: bool
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., battery_v: _Optional[float] = ..., balance_mode: _Optional[str] = ..., balancing: _Optional[bool] = ..., measured_speed_mps: _Optional[float] = ..., measured_yaw_rate_rps: _Optional[float] = ..., odometry_valid: _Optional[bool] = ...) -> None: ...

class TreeNode(_message.Message):
    __slots__ = ("id", "parent_id", "name", "kind", "status", "feedback")
    ID_FIELD_NUMBER: _ClassVar[int]
    PARENT_ID_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    KIND_FIELD_NUMBER: _ClassVar[int]
    STATUS_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    id: int
    parent_id: int
    name: str
    kind: str
    status: str
    feedback: str
    def __init__(self, id: _Optional[int] = ..., parent_id: _Optional[int] = ..., name: _Optional[str] = ..., kind: _Optional[str] = ..., status: _Optional[str] = ..., feedback: _Optional[str] = ...) -> None: ...

class KeyValue(_message.Message):
    __slots__ = ("key", "value")
    KEY_FIELD_NUMBER: _ClassVar[int]
    VALUE_FIELD_NUMBER: _ClassVar[int]
    key: str
    value: str
    def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...

class InputRef(_message.Message):
    __slots__ = ("topic", "seq", "stamp_ns", "received_ns", "sender")
    TOPIC_FIELD_NUMBER: _ClassVar[int]
    SEQ_FIELD_NUMBER: _ClassVar[int]
    STAMP_NS_FIELD_NUMBER: _ClassVar[int]
    RECEIVED_NS_FIELD_NUMBER: _ClassVar[int]
    SENDER_FIELD_NUMBER: _ClassVar[int]
    topic: str
    seq: int
    stamp_ns: int
    received_ns: int
    sender: str
    def __init__(self, topic: _Optional[str] = ..., seq: _Optional[int] = ..., stamp_ns: _Optional[int] = ..., received_ns: _Optional[int] = ..., sender: _Optional[str] = ...) -> None: ...

class TreeSnapshot(_message.Message):
    __slots__ = ("timestamp", "tick", "mission", "nodes", "blackboard_changes", "inputs", "command", "root_status")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    TICK_FIELD_NUMBER: _ClassVar[int]
    MISSION_FIELD_NUMBER: _ClassVar[int]
    NODES_FIELD_NUMBER: _ClassVar[int]
    BLACKBOARD_CHANGES_FIELD_NUMBER: _ClassVar[int]
    INPUTS_FIELD_NUMBER: _ClassVar[int]
    COMMAND_FIELD_NUMBER: _ClassVar[int]
    ROOT_STATUS_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    tick: int
    mission: str
    nodes: _containers.RepeatedCompositeFieldContainer[TreeNode]
    blackboard_changes: _containers.RepeatedCompositeFieldContainer[KeyValue]
    inputs: _containers.RepeatedCompositeFieldContainer[InputRef]
    command: VelocityCommand
    root_status: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., tick: _Optional[int] = ..., mission: _Optional[str] = ..., nodes: _Optional[_Iterable[_Union[TreeNode, _Mapping]]] = ..., blackboard_changes: _Optional[_Iterable[_Union[KeyValue, _Mapping]]] = ..., inputs: _Optional[_Iterable[_Union[InputRef, _Mapping]]] = ..., command: _Optional[_Union[VelocityCommand, _Mapping]] = ..., root_status: _Optional[str] = ...) -> None: ...

class MissionStatus(_message.Message):
    __slots__ = ("timestamp", "mission", "state", "reason", "tick", "active_skill", "distance_to_goal_m", "replans", "tick_overruns", "goal", "command_id", "command_accepted", "command_reply")
    class State(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        IDLE: _ClassVar[MissionStatus.State]
        RUNNING: _ClassVar[MissionStatus.State]
        PAUSED: _ClassVar[MissionStatus.State]
        SUCCEEDED: _ClassVar[MissionStatus.State]
        FAILED: _ClassVar[MissionStatus.State]
        ABORTED: _ClassVar[MissionStatus.State]
    IDLE: MissionStatus.State
    RUNNING: MissionStatus.State
    PAUSED: MissionStatus.State
    SUCCEEDED: MissionStatus.State
    FAILED: MissionStatus.State
    ABORTED: MissionStatus.State
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    MISSION_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    TICK_FIELD_NUMBER: _ClassVar[int]
    ACTIVE_SKILL_FIELD_NUMBER: _ClassVar[int]
    DISTANCE_TO_GOAL_M_FIELD_NUMBER: _ClassVar[int]
    REPLANS_FIELD_NUMBER: _ClassVar[int]
    TICK_OVERRUNS_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    COMMAND_ID_FIELD_NUMBER: _ClassVar[int]
    COMMAND_ACCEPTED_FIELD_NUMBER: _ClassVar[int]
    COMMAND_REPLY_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    mission: str
    state: MissionStatus.State
    reason: str
    tick: int
    active_skill: str
    distance_to_goal_m: float
    replans: int
    tick_overruns: int
    goal: Point2
    command_id: str
    command_accepted: bool
    command_reply: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., mission: _Optional[str] = ..., state: _Optional[_Union[MissionStatus.State, str]] = ..., reason: _Optional[str] = ..., tick: _Optional[int] = ..., active_skill: _Optional[str] = ..., distance_to_goal_m: _Optional[float] = ..., replans: _Optional[int] = ..., tick_overruns: _Optional[int] = ..., goal: _Optional[_Union[Point2, _Mapping]] = ..., command_id: _Optional[str] = ..., command_accepted: _Optional[bool] = ..., command_reply: _Optional[str] = ...) -> None: ...

class OperatorCommand(_message.Message):
    __slots__ = ("timestamp", "action", "goal", "reason", "sender", "request_id")
    class Action(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        NONE: _ClassVar[OperatorCommand.Action]
        START: _ClassVar[OperatorCommand.Action]
        PAUSE: _ClassVar[OperatorCommand.Action]
        RESUME: _ClassVar[OperatorCommand.Action]
        ABORT: _ClassVar[OperatorCommand.Action]
        SET_GOAL: _ClassVar[OperatorCommand.Action]
    NONE: OperatorCommand.Action
    START: OperatorCommand.Action
    PAUSE: OperatorCommand.Action
    RESUME: OperatorCommand.Action
    ABORT: OperatorCommand.Action
    SET_GOAL: OperatorCommand.Action
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    ACTION_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    SENDER_FIELD_NUMBER: _ClassVar[int]
    REQUEST_ID_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    action: OperatorCommand.Action
    goal: Point2
    reason: str
    sender: str
    request_id: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., action: _Optional[_Union[OperatorCommand.Action, str]] = ..., goal: _Optional[_Union[Point2, _Mapping]] = ..., reason: _Optional[str] = ..., sender: _Optional[str] = ..., request_id: _Optional[str] = ...) -> None: ...

class SimTruth(_message.Message):
    __slots__ = ("timestamp", "world", "step", "robot_world", "t_world_camera", "robot_map", "t_map_camera", "speed_mps", "yaw_rate_rps", "pitch_rad", "pitch_rate_rps", "roll_rad", "in_collision", "collisions", "min_clearance_m", "contact_obstacle", "objects")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    WORLD_FIELD_NUMBER: _ClassVar[int]
    STEP_FIELD_NUMBER: _ClassVar[int]
    ROBOT_WORLD_FIELD_NUMBER: _ClassVar[int]
    T_WORLD_CAMERA_FIELD_NUMBER: _ClassVar[int]
    ROBOT_MAP_FIELD_NUMBER: _ClassVar[int]
    T_MAP_CAMERA_FIELD_NUMBER: _ClassVar[int]
    SPEED_MPS_FIELD_NUMBER: _ClassVar[int]
    YAW_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    PITCH_RAD_FIELD_NUMBER: _ClassVar[int]
    PITCH_RATE_RPS_FIELD_NUMBER: _ClassVar[int]
    ROLL_RAD_FIELD_NUMBER: _ClassVar[int]
    IN_COLLISION_FIELD_NUMBER: _ClassVar[int]
    COLLISIONS_FIELD_NUMBER: _ClassVar[int]
    MIN_CLEARANCE_M_FIELD_NUMBER: _ClassVar[int]
    CONTACT_OBSTACLE_FIELD_NUMBER: _ClassVar[int]
    OBJECTS_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    world: str
    step: int
    robot_world: Pose2D
    t_world_camera: Transform
    robot_map: Pose2D
    t_map_camera: Transform
    speed_mps: float
    yaw_rate_rps: float
    pitch_rad: float
    pitch_rate_rps: float
    roll_rad: float
    in_collision: bool
    collisions: int
    min_clearance_m: float
    contact_obstacle: str
    objects: _containers.RepeatedCompositeFieldContainer[SimObject]
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., world: _Optional[str] = ..., step: _Optional[int] = ..., robot_world: _Optional[_Union[Pose2D, _Mapping]] = ..., t_world_camera: _Optional[_Union[Transform, _Mapping]] = ..., robot_map: _Optional[_Union[Pose2D, _Mapping]] = ..., t_map_camera: _Optional[_Union[Transform, _Mapping]] = ..., speed_mps: _Optional[float] = ..., yaw_rate_rps: _Optional[float] = ..., pitch_rad: _Optional[float] = ..., pitch_rate_rps: _Optional[float] = ..., roll_rad: _Optional[float] = ..., in_collision: _Optional[bool] = ..., collisions: _Optional[int] = ..., min_clearance_m: _Optional[float] = ..., contact_obstacle: _Optional[str] = ..., objects: _Optional[_Iterable[_Union[SimObject, _Mapping]]] = ...) -> None: ...

class SimObject(_message.Message):
    __slots__ = ("name", "kind", "pose_map", "radius_m", "size_x_m", "size_y_m", "height_m", "z_min_m")
    NAME_FIELD_NUMBER: _ClassVar[int]
    KIND_FIELD_NUMBER: _ClassVar[int]
    POSE_MAP_FIELD_NUMBER: _ClassVar[int]
    RADIUS_M_FIELD_NUMBER: _ClassVar[int]
    SIZE_X_M_FIELD_NUMBER: _ClassVar[int]
    SIZE_Y_M_FIELD_NUMBER: _ClassVar[int]
    HEIGHT_M_FIELD_NUMBER: _ClassVar[int]
    Z_MIN_M_FIELD_NUMBER: _ClassVar[int]
    name: str
    kind: str
    pose_map: Pose2D
    radius_m: float
    size_x_m: float
    size_y_m: float
    height_m: float
    z_min_m: float
    def __init__(self, name: _Optional[str] = ..., kind: _Optional[str] = ..., pose_map: _Optional[_Union[Pose2D, _Mapping]] = ..., radius_m: _Optional[float] = ..., size_x_m: _Optional[float] = ..., size_y_m: _Optional[float] = ..., height_m: _Optional[float] = ..., z_min_m: _Optional[float] = ...) -> None: ...

class ClockTick(_message.Message):
    __slots__ = ("now", "rate", "paused")
    NOW_FIELD_NUMBER: _ClassVar[int]
    RATE_FIELD_NUMBER: _ClassVar[int]
    PAUSED_FIELD_NUMBER: _ClassVar[int]
    now: _timestamp_pb2.Timestamp
    rate: float
    paused: bool
    def __init__(self, now: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., rate: _Optional[float] = ..., paused: _Optional[bool] = ...) -> None: ...

class TopicCounters(_message.Message):
    __slots__ = ("topic", "published", "received", "malformed", "wrong_type", "future_stamp", "refused", "callback_errors", "last_error", "skipped")
    TOPIC_FIELD_NUMBER: _ClassVar[int]
    PUBLISHED_FIELD_NUMBER: _ClassVar[int]
    RECEIVED_FIELD_NUMBER: _ClassVar[int]
    MALFORMED_FIELD_NUMBER: _ClassVar[int]
    WRONG_TYPE_FIELD_NUMBER: _ClassVar[int]
    FUTURE_STAMP_FIELD_NUMBER: _ClassVar[int]
    REFUSED_FIELD_NUMBER: _ClassVar[int]
    CALLBACK_ERRORS_FIELD_NUMBER: _ClassVar[int]
    LAST_ERROR_FIELD_NUMBER: _ClassVar[int]
    SKIPPED_FIELD_NUMBER: _ClassVar[int]
    topic: str
    published: int
    received: int
    malformed: int
    wrong_type: int
    future_stamp: int
    refused: int
    callback_errors: int
    last_error: str
    skipped: int
    def __init__(self, topic: _Optional[str] = ..., published: _Optional[int] = ..., received: _Optional[int] = ..., malformed: _Optional[int] = ..., wrong_type: _Optional[int] = ..., future_stamp: _Optional[int] = ..., refused: _Optional[int] = ..., callback_errors: _Optional[int] = ..., last_error: _Optional[str] = ..., skipped: _Optional[int] = ...) -> None: ...

class SenderSkew(_message.Message):
    __slots__ = ("sender", "skew_s", "samples")
    SENDER_FIELD_NUMBER: _ClassVar[int]
    SKEW_S_FIELD_NUMBER: _ClassVar[int]
    SAMPLES_FIELD_NUMBER: _ClassVar[int]
    sender: str
    skew_s: float
    samples: int
    def __init__(self, sender: _Optional[str] = ..., skew_s: _Optional[float] = ..., samples: _Optional[int] = ...) -> None: ...

class NodeDiagnostics(_message.Message):
    __slots__ = ("timestamp", "node", "uptime_s", "topics", "tick_overruns", "skews", "max_abs_skew_s", "warnings")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    NODE_FIELD_NUMBER: _ClassVar[int]
    UPTIME_S_FIELD_NUMBER: _ClassVar[int]
    TOPICS_FIELD_NUMBER: _ClassVar[int]
    TICK_OVERRUNS_FIELD_NUMBER: _ClassVar[int]
    SKEWS_FIELD_NUMBER: _ClassVar[int]
    MAX_ABS_SKEW_S_FIELD_NUMBER: _ClassVar[int]
    WARNINGS_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    node: str
    uptime_s: float
    topics: _containers.RepeatedCompositeFieldContainer[TopicCounters]
    tick_overruns: int
    skews: _containers.RepeatedCompositeFieldContainer[SenderSkew]
    max_abs_skew_s: float
    warnings: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., node: _Optional[str] = ..., uptime_s: _Optional[float] = ..., topics: _Optional[_Iterable[_Union[TopicCounters, _Mapping]]] = ..., tick_overruns: _Optional[int] = ..., skews: _Optional[_Iterable[_Union[SenderSkew, _Mapping]]] = ..., max_abs_skew_s: _Optional[float] = ..., warnings: _Optional[_Iterable[str]] = ...) -> None: ...

class TreeText(_message.Message):
    __slots__ = ("timestamp", "tick", "root", "command", "lines", "text")
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    TICK_FIELD_NUMBER: _ClassVar[int]
    ROOT_FIELD_NUMBER: _ClassVar[int]
    COMMAND_FIELD_NUMBER: _ClassVar[int]
    LINES_FIELD_NUMBER: _ClassVar[int]
    TEXT_FIELD_NUMBER: _ClassVar[int]
    timestamp: _timestamp_pb2.Timestamp
    tick: int
    root: str
    command: str
    lines: _containers.RepeatedScalarFieldContainer[str]
    text: str
    def __init__(self, timestamp: _Optional[_Union[datetime.datetime, _timestamp_pb2.Timestamp, _Mapping]] = ..., tick: _Optional[int] = ..., root: _Optional[str] = ..., command: _Optional[str] = ..., lines: _Optional[_Iterable[str]] = ..., text: _Optional[str] = ...) -> None: ...
