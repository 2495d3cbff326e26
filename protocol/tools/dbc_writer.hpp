#pragma once
/// @file
/// Host-only: prints the DBC file of the message set for one node from message_table.hpp and
/// parameters.hpp. Used by `laprob_gen_dbc` and by the test that keeps protocol/laprob.dbc equal to
/// its output. Not freestanding (std::string); the firmware never includes it.

#include <charconv>
#include <cstdint>
#include <string>
#include <system_error>

#include "laprob/protocol/bus_load.hpp"
#include "laprob/protocol/e2e.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/protocol/message_table.hpp"
#include "laprob/protocol/parameters.hpp"
#include "laprob/protocol/version.hpp"

namespace laprob::protocol::dbc {

/// Shortest decimal text that reads back as exactly `v` (fixed notation, no exponent).
inline std::string format_number(double v) {
  if (v == 0.0) {
    return "0";  // also turns -0 into 0
  }
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  return r.ec == std::errc{} ? std::string(buf, r.ptr) : std::string("0");
}

/// Shortest decimal text that reads back as exactly the float `v`.
inline std::string format_number(float v) {
  if (v == 0.0f) {
    return "0";
  }
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  return r.ec == std::errc{} ? std::string(buf, r.ptr) : std::string("0");
}

/// DBC node name of wrist node `node_id` (e.g. "Wrist1").
inline std::string node_name(std::uint8_t node_id) { return "Wrist" + std::to_string(node_id); }

/// DBC name of the host.
inline const char* host_name() { return "Host"; }

/// DBC message name of table entry `m` for node `node_id` (e.g. "Wrist1_Setpoint").
inline std::string message_name(const MessageDef& m, std::uint8_t node_id) {
  return node_name(node_id) + "_" + m.name;
}

/// Human-readable period of a message ("1 ms", "1 s").
inline std::string period_text(std::uint32_t period_us) {
  if (period_us % 1000000u == 0) {
    return std::to_string(period_us / 1000000u) + " s";
  }
  if (period_us % 1000u == 0) {
    return std::to_string(period_us / 1000u) + " ms";
  }
  return std::to_string(period_us) + " us";
}

/// The comment of a message: direction, schedule, protection, then the table's comment.
inline std::string message_comment(const MessageDef& m, std::uint8_t node_id) {
  std::string c = m.sender == Role::kHost ? "host to node" : "node to host";
  c += m.tx == TxKind::kCyclic ? ", cyclic every " + period_text(m.period_us)
                               : ", on event, at most one per " + period_text(m.period_us);
  c += ", " + std::to_string(m.dlc) + (m.dlc == 1 ? " byte" : " bytes");
  if (m.e2e) {
    char hex[8];
    const std::uint16_t data_id = e2e_data_id(make_can_id(m.id, node_id));
    const auto r = std::to_chars(hex, hex + sizeof hex, data_id, 16);
    const std::string digits(hex, r.ptr);
    c += ", E2E data ID 0x" + std::string(4 - digits.size(), '0') + digits;
  }
  c += ": ";
  c += m.comment;
  if (m.id == MsgId::kParamWrite) {
    c += ". Parameters (ID name unit default min..max):";
    for (const ParamDef& p : kParameters) {
      c += " " + std::to_string(static_cast<unsigned>(p.id)) + " " + p.name + " [" + p.unit + "] " +
           format_number(p.default_value) + " " + format_number(p.min) + ".." +
           format_number(p.max) + (p.writable ? "" : " read-only") + ";";
    }
    c.pop_back();
  }
  return c;
}

/// The whole DBC file for node `node_id` (1..15).
inline std::string dbc_text(std::uint8_t node_id = kDefaultNodeId) {
  const std::string node = node_name(node_id);
  std::string out;
  out += "VERSION \"laprob-protocol " + std::to_string(kProtocolVersionMajor) + "." +
         std::to_string(kProtocolVersionMinor) + "\"\n\n\n";
  out += "NS_ :\n";
  for (const char* ns :
       {"NS_DESC_", "CM_", "BA_DEF_", "BA_", "VAL_", "CAT_DEF_", "CAT_", "FILTER", "BA_DEF_DEF_",
        "EV_DATA_", "ENVVAR_DATA_", "SGTYPE_", "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_",
        "SIG_TYPE_REF_", "VAL_TABLE_", "SIG_GROUP_", "SIG_VALTYPE_", "SIGTYPE_VALTYPE_",
        "BO_TX_BU_", "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_", "BU_SG_REL_", "BU_EV_REL_",
        "BU_BO_REL_", "SG_MUL_VAL_"}) {
    out += "\t";
    out += ns;
    out += "\n";
  }
  out += "\nBS_:\n\n";
  out += "BU_: " + std::string(host_name()) + " " + node + "\n\n";

  for (const MessageDef& m : kMessages) {
    const std::uint32_t id = make_can_id(m.id, node_id);
    const std::string receiver = m.sender == Role::kHost ? node : std::string(host_name());
    const std::string sender = m.sender == Role::kHost ? std::string(host_name()) : node;
    out += "\nBO_ " + std::to_string(id) + " " + message_name(m, node_id) + ": " +
           std::to_string(m.dlc) + " " + sender + "\n";
    for (std::uint8_t i = 0; i < m.signal_count; ++i) {
      const SignalDef& s = m.signals[i];
      const bool is_float = s.kind == SignalKind::kFloat32;
      out += " SG_ " + std::string(s.name) + " : " + std::to_string(s.start_bit) + "|" +
             std::to_string(s.length) + "@1" + (s.is_signed ? "-" : "+") + " (" +
             format_number(s.scale) + "," + format_number(s.offset) + ") [" +
             (is_float ? std::string("0") : format_number(s.min)) + "|" +
             (is_float ? std::string("0") : format_number(s.max)) + "] \"" + s.unit + "\" " +
             receiver + "\n";
    }
  }
  out += "\n\n";

  out += "CM_ \"laprob wrist CAN protocol " + std::to_string(kProtocolVersionMajor) + "." +
         std::to_string(kProtocolVersionMinor) + " for node " + std::to_string(node_id) +
         ". GENERATED by laprob_gen_dbc from protocol/include/laprob/protocol/message_table.hpp, "
         "do not edit. Classic CAN at 1 Mbit/s, 11-bit ID = msg_id << 4 | node_id (node 1..15). "
         "E2E frames: byte 0 CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor 0xFF) over the data ID "
         "(protocol major << 11 | CAN ID, low byte first) and bytes 1..DLC-1; 4-bit rolling counter "
         "in the low nibble of byte 1.\";\n";
  out += "CM_ BU_ " + std::string(host_name()) + " \"host daemon\";\n";
  out += "CM_ BU_ " + node + " \"wrist node " + std::to_string(node_id) + "\";\n";
  for (const MessageDef& m : kMessages) {
    const std::uint32_t id = make_can_id(m.id, node_id);
    out += "CM_ BO_ " + std::to_string(id) + " \"" + message_comment(m, node_id) + "\";\n";
    for (std::uint8_t i = 0; i < m.signal_count; ++i) {
      const SignalDef& s = m.signals[i];
      out += "CM_ SG_ " + std::to_string(id) + " " + s.name + " \"" + s.comment + "\";\n";
    }
  }

  out += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n";
  out += "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  for (const MessageDef& m : kMessages) {
    if (m.tx == TxKind::kCyclic) {
      out += "BA_ \"GenMsgCycleTime\" BO_ " + std::to_string(make_can_id(m.id, node_id)) + " " +
             std::to_string(m.period_us / 1000u) + ";\n";
    }
  }

  for (const MessageDef& m : kMessages) {
    const std::uint32_t id = make_can_id(m.id, node_id);
    for (std::uint8_t i = 0; i < m.signal_count; ++i) {
      const SignalDef& s = m.signals[i];
      if (s.kind == SignalKind::kEnum) {
        out += "VAL_ " + std::to_string(id) + " " + s.name;
        for (std::uint8_t k = 0; k < s.value_count; ++k) {
          out += " " + std::to_string(s.values[k].value) + " \"" + s.values[k].name + "\"";
        }
        out += " ;\n";
      } else if (s.kind == SignalKind::kParamId) {
        out += "VAL_ " + std::to_string(id) + " " + s.name;
        for (const ParamDef& p : kParameters) {
          out += " " + std::to_string(static_cast<unsigned>(p.id)) + " \"" + p.name + "\"";
        }
        out += " ;\n";
      }
    }
  }

  for (const MessageDef& m : kMessages) {
    for (std::uint8_t i = 0; i < m.signal_count; ++i) {
      if (m.signals[i].kind == SignalKind::kFloat32) {
        out += "SIG_VALTYPE_ " + std::to_string(make_can_id(m.id, node_id)) + " " +
               m.signals[i].name + " : 1;\n";
      }
    }
  }
  return out;
}

}  // namespace laprob::protocol::dbc
