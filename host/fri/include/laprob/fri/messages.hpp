#pragma once
/// @file
/// FRI 1.x messages (design.md sect. 7) as fixed-size structs: FRIMonitoringMessage (robot -> client)
/// and FRICommandMessage (client -> robot), with the field numbers, types and enums of the robot
/// controller's proto2 schema (encoded by nanopb on the robot side).
///
/// Optional proto2 fields are `std::optional`; repeated fields are fixed-capacity arrays with a
/// count. Nothing here allocates. Field numbers are given in the `///` comment of each member
/// (`#n`); codec.hpp encodes and decodes these structs.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace laprob::fri {

/// Largest datagram either side sends or accepts (the FRI buffers).
inline constexpr std::size_t kMaxDatagramBytes = 1500;
/// Capacity of a JointValues array (the LBR has 7 joints).
inline constexpr std::size_t kMaxJoints = 7;
/// Capacity of a Transformation list (requestedTransformations, commandedTransformations).
inline constexpr std::size_t kMaxTransformations = 5;
/// Capacity of Transformation.name, characters (nanopb max_size 64 including the terminator).
inline constexpr std::size_t kMaxTransformationNameChars = 63;
/// Entries of Transformation.matrix (a 3x4 homogeneous matrix, row-major).
inline constexpr std::size_t kTransformationMatrixEntries = 12;
/// Entries of CartesianVector (a wrench: force xyz, torque xyz).
inline constexpr std::size_t kCartesianVectorEntries = 6;

/// MessageHeader.messageIdentifier of an LBR monitoring message.
inline constexpr std::uint32_t kMonitoringMessageId = 0x245142;
/// MessageHeader.messageIdentifier of an LBR command message.
inline constexpr std::uint32_t kCommandMessageId = 0x34001;

/// FRISessionState. Legal robot-side transitions: IDLE -> MONITORING_WAIT <-> MONITORING_READY ->
/// COMMANDING_WAIT -> COMMANDING_ACTIVE; any state -> IDLE (session closed); COMMANDING_* ->
/// MONITORING_* (commanding stopped or aborted: quality, safety).
enum class SessionState : std::uint8_t {
  kIdle = 0,              ///< IDLE: no session; the client sends nothing
  kMonitoringWait = 1,    ///< MONITORING_WAIT: connected, quality not yet sufficient for commanding
  kMonitoringReady = 2,   ///< MONITORING_READY: quality sufficient, commanding may start
  kCommandingWait = 3,    ///< COMMANDING_WAIT: the robot waits for the client to echo the IPO position
  kCommandingActive = 4,  ///< COMMANDING_ACTIVE: the robot follows the client's commands
};
/// Number of SessionState values.
inline constexpr int kSessionStateCount = 5;

/// FRIConnectionQuality.
enum class ConnectionQuality : std::uint8_t {
  kPoor = 0,       ///< POOR
  kFair = 1,       ///< FAIR
  kGood = 2,       ///< GOOD: the least quality commanding needs
  kExcellent = 3,  ///< EXCELLENT
};
/// Number of ConnectionQuality values.
inline constexpr int kConnectionQualityCount = 4;

/// SafetyState.
enum class SafetyState : std::uint8_t {
  kNormalOperation = 0,  ///< NORMAL_OPERATION
  kSafetyStop0 = 1,      ///< SAFETY_STOP_LEVEL_0 (STOP 0: drives off at once)
  kSafetyStop1 = 2,      ///< SAFETY_STOP_LEVEL_1 (STOP 1: braking ramp, then drives off)
  kSafetyStop2 = 3,      ///< SAFETY_STOP_LEVEL_2 (STOP 2: braking ramp, drives stay on)
};

/// OperationMode.
enum class OperationMode : std::uint8_t {
  kTestMode1 = 0,      ///< TEST_MODE_1 (T1)
  kTestMode2 = 1,      ///< TEST_MODE_2 (T2)
  kAutomaticMode = 2,  ///< AUTOMATIC_MODE (AUT)
};

/// DriveState.
enum class DriveState : std::uint8_t {
  kOff = 0,            ///< OFF
  kTransitioning = 1,  ///< TRANSITIONING
  kActive = 2,         ///< ACTIVE
};

/// ControlMode.
enum class ControlMode : std::uint8_t {
  kPosition = 0,             ///< POSITION_CONTROLMODE
  kCartesianImpedance = 1,   ///< CARTESIAN_IMPEDANCE_CONTROLMODE
  kJointImpedance = 2,       ///< JOINT_IMPEDANCE_CONTROLMODE
  kNone = 3,                 ///< NO_CONTROLMODE
};

/// ClientCommandMode.
enum class ClientCommandMode : std::uint8_t {
  kNone = 0,      ///< NO_COMMAND_MODE
  kPosition = 1,  ///< POSITION
  kWrench = 2,    ///< WRENCH
  kTorque = 3,    ///< TORQUE
};

/// OverlayType.
enum class OverlayType : std::uint8_t {
  kNone = 0,       ///< NO_OVERLAY
  kJoint = 1,      ///< JOINT
  kCartesian = 2,  ///< CARTESIAN
};

/// A fixed-capacity array of doubles with a count (a repeated double field).
template <std::size_t N>
struct DoubleArray {
  std::array<double, N> value{};  ///< the first `count` entries are valid
  std::uint8_t count = 0;         ///< number of entries
  /// Number of entries the array can hold.
  static constexpr std::size_t capacity() { return N; }
};

/// JointValues: #1 repeated double value (unpacked on the wire).
using JointValues = DoubleArray<kMaxJoints>;

/// CartesianVector: #1 repeated double element.
using CartesianVector = DoubleArray<kCartesianVectorEntries>;

/// TimeStamp: #1 required uint32 sec, #2 required uint32 nanosec.
struct TimeStamp {
  std::uint32_t sec = 0;      ///< #1 seconds
  std::uint32_t nanosec = 0;  ///< #2 nanoseconds
};

/// Checksum: #1 optional int32 crc32.
struct Checksum {
  std::optional<std::int32_t> crc32;  ///< #1
};

/// A bounded string (Transformation.name).
struct TransformationName {
  std::array<char, kMaxTransformationNameChars + 1> chars{};  ///< NUL-terminated
  std::uint8_t size = 0;                                      ///< characters, <= 63
};

/// Transformation: #1 required string name, #2 repeated double matrix, #3 optional TimeStamp.
struct Transformation {
  TransformationName name;                              ///< #1 (required)
  DoubleArray<kTransformationMatrixEntries> matrix;     ///< #2 3x4, row-major
  std::optional<TimeStamp> timestamp;                   ///< #3
};

/// MessageHeader: #1 messageIdentifier, #2 sequenceCounter, #3 reflectedSequenceCounter (all
/// required uint32, varint on the wire).
struct MessageHeader {
  std::uint32_t message_identifier = 0;          ///< #1 kMonitoringMessageId / kCommandMessageId
  std::uint32_t sequence_counter = 0;            ///< #2 sender's own counter, +1 per message
  std::uint32_t reflected_sequence_counter = 0;  ///< #3 the peer's last sequenceCounter seen
};

/// ConnectionInfo: #1 required sessionState, #2 required quality, #3 optional uint32 sendPeriod
/// (ms), #4 optional uint32 receiveMultiplier.
struct ConnectionInfo {
  SessionState session_state = SessionState::kIdle;      ///< #1
  ConnectionQuality quality = ConnectionQuality::kPoor;  ///< #2
  std::optional<std::uint32_t> send_period_ms;           ///< #3
  std::optional<std::uint32_t> receive_multiplier;       ///< #4 answers every n-th message
};

/// RobotInfo: #1 optional int32 numberOfJoints, #2 optional safetyState, #5 repeated driveState
/// (unpacked), #6 optional operationMode, #7 optional controlMode.
struct RobotInfo {
  std::optional<std::int32_t> number_of_joints;   ///< #1
  std::optional<SafetyState> safety_state;        ///< #2
  std::array<DriveState, kMaxJoints> drive_state{};  ///< #5, the first drive_state_count valid
  std::uint8_t drive_state_count = 0;             ///< entries of drive_state
  std::optional<OperationMode> operation_mode;    ///< #6
  std::optional<ControlMode> control_mode;        ///< #7
};

/// MessageMonitorData: #1 measuredJointPosition, #2 measuredTorque, #3 commandedJointPosition,
/// #4 commandedTorque, #5 externalTorque (JointValues, rad / Nm), #15 timestamp.
struct MonitorData {
  std::optional<JointValues> measured_joint_position;   ///< #1 rad
  std::optional<JointValues> measured_torque;           ///< #2 Nm
  std::optional<JointValues> commanded_joint_position;  ///< #3 rad
  std::optional<JointValues> commanded_torque;          ///< #4 Nm
  std::optional<JointValues> external_torque;           ///< #5 Nm
  std::optional<TimeStamp> timestamp;                   ///< #15
};

/// MessageIpoData: #1 jointPosition, #10 clientCommandMode, #11 overlayType, #12 double
/// trackingPerformance.
struct IpoData {
  std::optional<JointValues> joint_position;              ///< #1 rad, the robot's interpolated position
  std::optional<ClientCommandMode> client_command_mode;   ///< #10
  std::optional<OverlayType> overlay_type;                ///< #11
  std::optional<double> tracking_performance;             ///< #12 0..1
};

/// MessageEndOf: #1 optional int32 messageLength, #2 optional Checksum messageChecksum.
///
/// This codec's convention (the FRI documentation does not define the values): messageLength is the
/// number of encoded bytes before the endOfMessageData field, messageChecksum.crc32 the CRC-32
/// (IEEE 802.3, reflected, init and xorout 0xffffffff) of those bytes, as int32.
struct MessageEndOf {
  std::optional<std::int32_t> message_length;  ///< #1
  std::optional<Checksum> message_checksum;    ///< #2
};

/// FRIMonitoringMessage: #1 required header, #2 robotInfo, #3 monitorData, #4 connectionInfo,
/// #5 ipoData, #6 repeated requestedTransformations, #15 endOfMessageData.
struct MonitoringMessage {
  MessageHeader header;                        ///< #1 (required)
  std::optional<RobotInfo> robot_info;         ///< #2
  std::optional<MonitorData> monitor_data;     ///< #3
  std::optional<ConnectionInfo> connection_info;  ///< #4
  std::optional<IpoData> ipo_data;             ///< #5
  std::array<Transformation, kMaxTransformations> requested_transformations{};  ///< #6
  std::uint8_t requested_transformations_count = 0;  ///< entries of requested_transformations
  std::optional<MessageEndOf> end_of_message_data;   ///< #15
};

/// MessageCommandData: #1 jointPosition, #2 cartesianWrenchFeedForward, #3 jointTorque,
/// #4 repeated commandedTransformations.
struct CommandData {
  std::optional<JointValues> joint_position;                   ///< #1 rad
  std::optional<CartesianVector> cartesian_wrench_feed_forward;  ///< #2 N, Nm
  std::optional<JointValues> joint_torque;                     ///< #3 Nm
  std::array<Transformation, kMaxTransformations> commanded_transformations{};  ///< #4
  std::uint8_t commanded_transformations_count = 0;  ///< entries of commanded_transformations
};

/// FRICommandMessage: #1 required header, #2 commandData, #15 endOfMessageData.
struct CommandMessage {
  MessageHeader header;                             ///< #1 (required)
  std::optional<CommandData> command_data;          ///< #2
  std::optional<MessageEndOf> end_of_message_data;  ///< #15
};

/// Name of an enum value ("COMMANDING_ACTIVE", "GOOD", ...); "?" for an out-of-range value.
const char* to_string(SessionState value) noexcept;
/// Name of a connection quality.
const char* to_string(ConnectionQuality value) noexcept;
/// Name of a safety state.
const char* to_string(SafetyState value) noexcept;
/// Name of a drive state.
const char* to_string(DriveState value) noexcept;

/// Builds a JointValues from a pointer to `count` doubles (count clamped to kMaxJoints).
JointValues make_joint_values(const double* values, std::size_t count) noexcept;

}  // namespace laprob::fri
