// Decoding of the FRI messages: a recursive-descent proto2 reader over the fixed-size structs.

#include <cstring>
#include <limits>

#include "laprob/fri/codec.hpp"
#include "wire.hpp"

namespace laprob::fri {

namespace {

using wire::Reader;
using wire::WireType;

// Evaluates a DecodeStatus expression and returns it from the enclosing function unless kOk.
// (The local's name is unique per expansion: expansions nest through lambdas.)
#define LAPROB_FRI_CAT2(a, b) a##b
#define LAPROB_FRI_CAT(a, b) LAPROB_FRI_CAT2(a, b)
#define LAPROB_FRI_TRY(expr) LAPROB_FRI_TRY_N(expr, LAPROB_FRI_CAT(status_, __COUNTER__))
#define LAPROB_FRI_TRY_N(expr, name)           \
  do {                                         \
    const DecodeStatus name = (expr);          \
    if (name != DecodeStatus::kOk) {           \
      return name;                             \
    }                                          \
  } while (false)

DecodeStatus expect(WireType actual, WireType wanted) {
  return actual == wanted ? DecodeStatus::kOk : DecodeStatus::kWrongWireType;
}

DecodeStatus read_uint32(Reader& r, WireType type, std::uint32_t* out) {
  LAPROB_FRI_TRY(expect(type, WireType::kVarint));
  std::uint64_t v = 0;
  LAPROB_FRI_TRY(r.varint(&v));
  if (v > std::numeric_limits<std::uint32_t>::max()) {
    return DecodeStatus::kValueOutOfRange;
  }
  *out = static_cast<std::uint32_t>(v);
  return DecodeStatus::kOk;
}

// int32 (and enums): protobuf writes negatives sign-extended to 64 bits; a varint that is neither
// a non-negative int32 nor a sign-extended negative one is out of range.
DecodeStatus read_int32(Reader& r, WireType type, std::int32_t* out) {
  LAPROB_FRI_TRY(expect(type, WireType::kVarint));
  std::uint64_t v = 0;
  LAPROB_FRI_TRY(r.varint(&v));
  const auto s = static_cast<std::int64_t>(v);
  if (s < std::numeric_limits<std::int32_t>::min() || s > std::numeric_limits<std::int32_t>::max()) {
    return DecodeStatus::kValueOutOfRange;
  }
  *out = static_cast<std::int32_t>(s);
  return DecodeStatus::kOk;
}

template <typename Enum>
DecodeStatus read_enum(Reader& r, WireType type, std::int32_t max_value, Enum* out) {
  std::int32_t v = 0;
  LAPROB_FRI_TRY(read_int32(r, type, &v));
  if (v < 0 || v > max_value) {
    return DecodeStatus::kInvalidEnumValue;
  }
  *out = static_cast<Enum>(v);
  return DecodeStatus::kOk;
}

template <typename Enum>
DecodeStatus read_enum(Reader& r, WireType type, std::int32_t max_value, std::optional<Enum>* out) {
  Enum e{};
  LAPROB_FRI_TRY(read_enum(r, type, max_value, &e));
  *out = e;
  return DecodeStatus::kOk;
}

DecodeStatus read_double(Reader& r, WireType type, double* out) {
  LAPROB_FRI_TRY(expect(type, WireType::kFixed64));
  return r.double_value(out);
}

// One occurrence of a repeated double: unpacked (fixed64) or a packed run (length-delimited).
template <std::size_t N>
DecodeStatus read_repeated_double(Reader& r, WireType type, DoubleArray<N>* out) {
  if (type == WireType::kFixed64) {
    if (out->count >= N) {
      return DecodeStatus::kTooManyValues;
    }
    LAPROB_FRI_TRY(r.double_value(&out->value[out->count]));
    ++out->count;
    return DecodeStatus::kOk;
  }
  if (type != WireType::kLengthDelimited) {
    return DecodeStatus::kWrongWireType;
  }
  Reader packed(nullptr, nullptr, nullptr);
  LAPROB_FRI_TRY(r.length_delimited(&packed));
  while (!packed.at_end()) {
    if (out->count >= N) {
      return DecodeStatus::kTooManyValues;
    }
    const DecodeStatus s = packed.double_value(&out->value[out->count]);
    if (s != DecodeStatus::kOk) {
      return DecodeStatus::kMalformedPacked;
    }
    ++out->count;
  }
  return DecodeStatus::kOk;
}

// Opens a submessage field: checks the wire type, hands back its content.
DecodeStatus open(Reader& r, WireType type, Reader* sub) {
  LAPROB_FRI_TRY(expect(type, WireType::kLengthDelimited));
  return r.length_delimited(sub);
}

// The field loop of one message: `on_field(reader, number, type)` returns kOk after consuming a
// known field, or skips it itself; unknown fields go through `skip_unknown`.
template <typename OnField>
DecodeStatus for_each_field(Reader& r, OnField&& on_field) {
  while (!r.at_end()) {
    std::uint32_t number = 0;
    WireType type = WireType::kVarint;
    LAPROB_FRI_TRY(r.tag(&number, &type));
    if (type == WireType::kEndGroup) {
      return DecodeStatus::kInvalidWireType;
    }
    LAPROB_FRI_TRY(on_field(r, number, type));
  }
  return DecodeStatus::kOk;
}

template <std::size_t N>
DecodeStatus read_double_message(Reader& r, WireType type, std::optional<DoubleArray<N>>* out) {
  Reader sub(nullptr, nullptr, nullptr);
  LAPROB_FRI_TRY(open(r, type, &sub));
  if (!*out) {
    *out = DoubleArray<N>{};
  }
  DoubleArray<N>& a = **out;
  return for_each_field(sub, [&](Reader& s, std::uint32_t number, WireType t) {
    if (number == 1) {
      return read_repeated_double(s, t, &a);
    }
    return s.skip(number, t);
  });
}

DecodeStatus read_header_fields(Reader& sub, MessageHeader* out, unsigned* seen) {
  return for_each_field(sub, [&](Reader& s, std::uint32_t number, WireType t) {
    switch (number) {
      case 1:
        *seen |= 1u;
        return read_uint32(s, t, &out->message_identifier);
      case 2:
        *seen |= 2u;
        return read_uint32(s, t, &out->sequence_counter);
      case 3:
        *seen |= 4u;
        return read_uint32(s, t, &out->reflected_sequence_counter);
      default:
        return s.skip(number, t);
    }
  });
}

// The header; a wrong identifier ends the decode at once (a datagram of another message type would
// otherwise fail later with a less telling status).
DecodeStatus read_header(Reader& r, WireType type, MessageHeader* out, unsigned* seen,
                         std::uint32_t expected_identifier) {
  Reader sub(nullptr, nullptr, nullptr);
  LAPROB_FRI_TRY(open(r, type, &sub));
  LAPROB_FRI_TRY(read_header_fields(sub, out, seen));
  if ((*seen & 1u) != 0 && out->message_identifier != expected_identifier) {
    return DecodeStatus::kWrongIdentifier;
  }
  return DecodeStatus::kOk;
}

DecodeStatus read_timestamp(Reader& r, WireType type, std::optional<TimeStamp>* out) {
  Reader sub(nullptr, nullptr, nullptr);
  LAPROB_FRI_TRY(open(r, type, &sub));
  if (!*out) {
    *out = TimeStamp{};
  }
  unsigned seen = 0;
  LAPROB_FRI_TRY(for_each_field(sub, [&](Reader& s, std::uint32_t number, WireType t) {
    switch (number) {
      case 1:
        seen |= 1u;
        return read_uint32(s, t, &(*out)->sec);
      case 2:
        seen |= 2u;
        return read_uint32(s, t, &(*out)->nanosec);
      default:
        return s.skip(number, t);
    }
  }));
  return seen == 3u ? DecodeStatus::kOk : DecodeStatus::kMissingRequiredField;
}

DecodeStatus read_transformation(Reader& r, WireType type, Transformation* out) {
  Reader sub(nullptr, nullptr, nullptr);
  LAPROB_FRI_TRY(open(r, type, &sub));
  bool has_name = false;
  LAPROB_FRI_TRY(for_each_field(sub, [&](Reader& s, std::uint32_t number, WireType t) {
    switch (number) {
      case 1: {
        Reader text(nullptr, nullptr, nullptr);
        LAPROB_FRI_TRY(open(s, t, &text));
        const std::size_t size = static_cast<std::size_t>(s.position() - text.position());
        if (size > kMaxTransformationNameChars) {
          return DecodeStatus::kStringTooLong;
        }
        out->name.chars.fill('\0');
        std::memcpy(out->name.chars.data(), text.position(), size);
        out->name.size = static_cast<std::uint8_t>(size);
        has_name = true;
        return DecodeStatus::kOk;
      }
      case 2:
        return read_repeated_double(s, t, &out->matrix);
      case 3:
        return read_timestamp(s, t, &out->timestamp);
      default:
        return s.skip(number, t);
    }
  }));
  return has_name ? DecodeStatus::kOk : DecodeStatus::kMissingRequiredField;
}

DecodeStatus read_transformation_list(Reader& r, WireType type,
                                      std::array<Transformation, kMaxTransformations>* list,
                                      std::uint8_t* count) {
  if (*count >= kMaxTransformations) {
    return DecodeStatus::kTooManyValues;
  }
  LAPROB_FRI_TRY(read_transformation(r, type, &(*list)[*count]));
  ++*count;
  return DecodeStatus::kOk;
}

// Where the endOfMessageData field started, for the length / checksum check.
struct EndOfInfo {
  const std::uint8_t* field_start = nullptr;
};

DecodeStatus read_end_of(Reader& r, WireType type, std::optional<MessageEndOf>* out) {
  Reader sub(nullptr, nullptr, nullptr);
  LAPROB_FRI_TRY(open(r, type, &sub));
  if (!*out) {
    *out = MessageEndOf{};
  }
  return for_each_field(sub, [&](Reader& s, std::uint32_t number, WireType t) {
    switch (number) {
      case 1: {
        std::int32_t v = 0;
        LAPROB_FRI_TRY(read_int32(s, t, &v));
        (*out)->message_length = v;
        return DecodeStatus::kOk;
      }
      case 2: {
        Reader cs(nullptr, nullptr, nullptr);
        LAPROB_FRI_TRY(open(s, t, &cs));
        if (!(*out)->message_checksum) {
          (*out)->message_checksum = Checksum{};
        }
        return for_each_field(cs, [&](Reader& c, std::uint32_t n, WireType ct) {
          if (n == 1) {
            std::int32_t v = 0;
            LAPROB_FRI_TRY(read_int32(c, ct, &v));
            (*out)->message_checksum->crc32 = v;
            return DecodeStatus::kOk;
          }
          return c.skip(n, ct);
        });
      }
      default:
        return s.skip(number, t);
    }
  });
}

DecodeStatus check_end_of(const std::uint8_t* data, const std::optional<MessageEndOf>& end_of,
                          const EndOfInfo& info, const DecodeOptions& options) {
  const bool complete = end_of && end_of->message_length && end_of->message_checksum &&
                        end_of->message_checksum->crc32 && info.field_start != nullptr;
  if (options.require_end_of_message && !complete) {
    return DecodeStatus::kMissingEndOfMessage;
  }
  if (!(options.verify_end_of_message || options.require_end_of_message) || !end_of) {
    return DecodeStatus::kOk;
  }
  const auto covered = static_cast<std::size_t>(info.field_start - data);
  if (end_of->message_length && *end_of->message_length != static_cast<std::int64_t>(covered)) {
    return DecodeStatus::kLengthMismatch;
  }
  if (end_of->message_checksum && end_of->message_checksum->crc32 &&
      static_cast<std::uint32_t>(*end_of->message_checksum->crc32) != crc32_ieee(data, covered)) {
    return DecodeStatus::kChecksumMismatch;
  }
  return DecodeStatus::kOk;
}

DecodeStatus precheck(std::size_t size) {
  if (size == 0) {
    return DecodeStatus::kEmpty;
  }
  if (size > kMaxDatagramBytes) {
    return DecodeStatus::kOversized;
  }
  return DecodeStatus::kOk;
}

DecodeStatus decode_monitoring(const std::uint8_t* data, std::size_t size, MonitoringMessage* m,
                               const DecodeOptions& options) {
  LAPROB_FRI_TRY(precheck(size));
  *m = MonitoringMessage{};
  Reader r(data, data + size, data + size);
  unsigned header_seen = 0;
  bool has_header = false;
  EndOfInfo end_of_info;
  LAPROB_FRI_TRY(for_each_field(r, [&](Reader& s, std::uint32_t number, WireType t) {
    switch (number) {
      case 1:
        has_header = true;
        return read_header(s, t, &m->header, &header_seen, kMonitoringMessageId);
      case 2: {
        Reader sub(nullptr, nullptr, nullptr);
        LAPROB_FRI_TRY(open(s, t, &sub));
        if (!m->robot_info) {
          m->robot_info = RobotInfo{};
        }
        RobotInfo& ri = *m->robot_info;
        return for_each_field(sub, [&](Reader& f, std::uint32_t n, WireType ft) {
          switch (n) {
            case 1: {
              std::int32_t v = 0;
              LAPROB_FRI_TRY(read_int32(f, ft, &v));
              ri.number_of_joints = v;
              return DecodeStatus::kOk;
            }
            case 2:
              return read_enum(f, ft, 3, &ri.safety_state);
            case 5: {
              // Repeated enum: unpacked (nanopb default), or packed.
              if (ft == WireType::kLengthDelimited) {
                Reader packed(nullptr, nullptr, nullptr);
                LAPROB_FRI_TRY(f.length_delimited(&packed));
                while (!packed.at_end()) {
                  if (ri.drive_state_count >= kMaxJoints) {
                    return DecodeStatus::kTooManyValues;
                  }
                  LAPROB_FRI_TRY(read_enum(packed, WireType::kVarint, 2,
                                           &ri.drive_state[ri.drive_state_count]));
                  ++ri.drive_state_count;
                }
                return DecodeStatus::kOk;
              }
              if (ri.drive_state_count >= kMaxJoints) {
                return DecodeStatus::kTooManyValues;
              }
              LAPROB_FRI_TRY(read_enum(f, ft, 2, &ri.drive_state[ri.drive_state_count]));
              ++ri.drive_state_count;
              return DecodeStatus::kOk;
            }
            case 6:
              return read_enum(f, ft, 2, &ri.operation_mode);
            case 7:
              return read_enum(f, ft, 3, &ri.control_mode);
            default:
              return f.skip(n, ft);
          }
        });
      }
      case 3: {
        Reader sub(nullptr, nullptr, nullptr);
        LAPROB_FRI_TRY(open(s, t, &sub));
        if (!m->monitor_data) {
          m->monitor_data = MonitorData{};
        }
        MonitorData& md = *m->monitor_data;
        return for_each_field(sub, [&](Reader& f, std::uint32_t n, WireType ft) {
          switch (n) {
            case 1:
              return read_double_message(f, ft, &md.measured_joint_position);
            case 2:
              return read_double_message(f, ft, &md.measured_torque);
            case 3:
              return read_double_message(f, ft, &md.commanded_joint_position);
            case 4:
              return read_double_message(f, ft, &md.commanded_torque);
            case 5:
              return read_double_message(f, ft, &md.external_torque);
            case 15:
              return read_timestamp(f, ft, &md.timestamp);
            default:
              return f.skip(n, ft);
          }
        });
      }
      case 4: {
        Reader sub(nullptr, nullptr, nullptr);
        LAPROB_FRI_TRY(open(s, t, &sub));
        if (!m->connection_info) {
          m->connection_info = ConnectionInfo{};
        }
        ConnectionInfo& ci = *m->connection_info;
        unsigned seen = 0;
        LAPROB_FRI_TRY(for_each_field(sub, [&](Reader& f, std::uint32_t n, WireType ft) {
          switch (n) {
            case 1:
              seen |= 1u;
              return read_enum(f, ft, 4, &ci.session_state);
            case 2:
              seen |= 2u;
              return read_enum(f, ft, 3, &ci.quality);
            case 3: {
              std::uint32_t v = 0;
              LAPROB_FRI_TRY(read_uint32(f, ft, &v));
              ci.send_period_ms = v;
              return DecodeStatus::kOk;
            }
            case 4: {
              std::uint32_t v = 0;
              LAPROB_FRI_TRY(read_uint32(f, ft, &v));
              ci.receive_multiplier = v;
              return DecodeStatus::kOk;
            }
            default:
              return f.skip(n, ft);
          }
        }));
        return seen == 3u ? DecodeStatus::kOk : DecodeStatus::kMissingRequiredField;
      }
      case 5: {
        Reader sub(nullptr, nullptr, nullptr);
        LAPROB_FRI_TRY(open(s, t, &sub));
        if (!m->ipo_data) {
          m->ipo_data = IpoData{};
        }
        IpoData& ipo = *m->ipo_data;
        return for_each_field(sub, [&](Reader& f, std::uint32_t n, WireType ft) {
          switch (n) {
            case 1:
              return read_double_message(f, ft, &ipo.joint_position);
            case 10:
              return read_enum(f, ft, 3, &ipo.client_command_mode);
            case 11:
              return read_enum(f, ft, 2, &ipo.overlay_type);
            case 12: {
              double v = 0.0;
              LAPROB_FRI_TRY(read_double(f, ft, &v));
              ipo.tracking_performance = v;
              return DecodeStatus::kOk;
            }
            default:
              return f.skip(n, ft);
          }
        });
      }
      case 6:
        return read_transformation_list(s, t, &m->requested_transformations,
                                        &m->requested_transformations_count);
      case 15:
        end_of_info.field_start = s.last_tag_start();
        return read_end_of(s, t, &m->end_of_message_data);
      default:
        return s.skip(number, t);
    }
  }));
  if (!has_header || header_seen != 7u) {
    return DecodeStatus::kMissingRequiredField;
  }
  if (m->header.message_identifier != kMonitoringMessageId) {
    return DecodeStatus::kWrongIdentifier;
  }
  return check_end_of(data, m->end_of_message_data, end_of_info, options);
}

DecodeStatus decode_command(const std::uint8_t* data, std::size_t size, CommandMessage* m,
                            const DecodeOptions& options) {
  LAPROB_FRI_TRY(precheck(size));
  *m = CommandMessage{};
  Reader r(data, data + size, data + size);
  unsigned header_seen = 0;
  bool has_header = false;
  EndOfInfo end_of_info;
  LAPROB_FRI_TRY(for_each_field(r, [&](Reader& s, std::uint32_t number, WireType t) {
    switch (number) {
      case 1:
        has_header = true;
        return read_header(s, t, &m->header, &header_seen, kCommandMessageId);
      case 2: {
        Reader sub(nullptr, nullptr, nullptr);
        LAPROB_FRI_TRY(open(s, t, &sub));
        if (!m->command_data) {
          m->command_data = CommandData{};
        }
        CommandData& cd = *m->command_data;
        return for_each_field(sub, [&](Reader& f, std::uint32_t n, WireType ft) {
          switch (n) {
            case 1:
              return read_double_message(f, ft, &cd.joint_position);
            case 2:
              return read_double_message(f, ft, &cd.cartesian_wrench_feed_forward);
            case 3:
              return read_double_message(f, ft, &cd.joint_torque);
            case 4:
              return read_transformation_list(f, ft, &cd.commanded_transformations,
                                              &cd.commanded_transformations_count);
            default:
              return f.skip(n, ft);
          }
        });
      }
      case 15:
        end_of_info.field_start = s.last_tag_start();
        return read_end_of(s, t, &m->end_of_message_data);
      default:
        return s.skip(number, t);
    }
  }));
  if (!has_header || header_seen != 7u) {
    return DecodeStatus::kMissingRequiredField;
  }
  if (m->header.message_identifier != kCommandMessageId) {
    return DecodeStatus::kWrongIdentifier;
  }
  return check_end_of(data, m->end_of_message_data, end_of_info, options);
}

#undef LAPROB_FRI_TRY
#undef LAPROB_FRI_TRY_N
#undef LAPROB_FRI_CAT
#undef LAPROB_FRI_CAT2

}  // namespace

DecodeStatus decode(const std::uint8_t* data, std::size_t size, MonitoringMessage* out,
                    const DecodeOptions& options, DecodeCounters* counters) noexcept {
  const DecodeStatus status = decode_monitoring(data, size, out, options);
  if (counters != nullptr) {
    counters->count(status);
  }
  return status;
}

DecodeStatus decode(const std::uint8_t* data, std::size_t size, CommandMessage* out,
                    const DecodeOptions& options, DecodeCounters* counters) noexcept {
  const DecodeStatus status = decode_command(data, size, out, options);
  if (counters != nullptr) {
    counters->count(status);
  }
  return status;
}

}  // namespace laprob::fri
