// The DBC file: the committed protocol/laprob.dbc equals the generator's output, and the text parses
// back (a small DBC parser written for this test) into exactly the message table.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dbc_writer.hpp"
#include "laprob/protocol/protocol.hpp"

#ifndef LAPROB_PROTOCOL_DBC_PATH
#error "LAPROB_PROTOCOL_DBC_PATH must name protocol/laprob.dbc"
#endif

namespace laprob::protocol {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Dbc, CommittedFileEqualsGeneratorOutput) {
  const std::string committed = read_file(LAPROB_PROTOCOL_DBC_PATH);
  ASSERT_FALSE(committed.empty()) << "cannot read " << LAPROB_PROTOCOL_DBC_PATH;
  const std::string generated = dbc::dbc_text(kDefaultNodeId);
  if (committed != generated) {
    std::istringstream a(committed);
    std::istringstream b(generated);
    std::string la;
    std::string lb;
    int line = 0;
    while (true) {
      ++line;
      const bool ga = static_cast<bool>(std::getline(a, la));
      const bool gb = static_cast<bool>(std::getline(b, lb));
      if (!ga && !gb) {
        break;
      }
      if (la != lb || ga != gb) {
        ADD_FAILURE() << "protocol/laprob.dbc differs from the table at line " << line
                      << "; regenerate it with scripts/gen-dbc\n  committed: " << la
                      << "\n  generated: " << lb;
        break;
      }
    }
  }
  EXPECT_EQ(committed, generated);
}

TEST(Dbc, GeneratorIsDeterministicAndNodeSpecific) {
  EXPECT_EQ(dbc::dbc_text(1), dbc::dbc_text(1));
  EXPECT_NE(dbc::dbc_text(1), dbc::dbc_text(2));
  EXPECT_EQ(dbc::dbc_text(), dbc::dbc_text(kDefaultNodeId));
}

TEST(Dbc, NumberFormattingIsShortestExact) {
  EXPECT_EQ(dbc::format_number(0.0002), "0.0002");
  EXPECT_EQ(dbc::format_number(0.000001), "0.000001");
  EXPECT_EQ(dbc::format_number(-1.5708), "-1.5708");
  EXPECT_EQ(dbc::format_number(16777215.0), "16777215");
  EXPECT_EQ(dbc::format_number(-0.0), "0");
  EXPECT_EQ(dbc::format_number(0.02f), "0.02");
  for (double v : {0.0002, 0.000002, 1e-6, 0.016383, -8.192, 32.767, 1.6382}) {
    EXPECT_EQ(std::strtod(dbc::format_number(v).c_str(), nullptr), v);
  }
}

// ---- A small DBC parser: the subset this project writes, strictly. ----

struct ParsedSignal {
  std::string name;
  unsigned start = 0;
  unsigned length = 0;
  bool little_endian = false;
  bool is_signed = false;
  double scale = 0;
  double offset = 0;
  double min = 0;
  double max = 0;
  std::string unit;
  std::vector<std::string> receivers;
};

struct ParsedMessage {
  std::uint32_t id = 0;
  std::string name;
  unsigned dlc = 0;
  std::string sender;
  std::vector<ParsedSignal> signals;
};

struct ParsedDbc {
  std::string version;
  std::vector<std::string> nodes;
  std::vector<ParsedMessage> messages;
  bool db_comment = false;
  std::set<std::string> node_comments;
  std::set<std::uint32_t> message_comments;
  std::set<std::pair<std::uint32_t, std::string>> signal_comments;
  std::map<std::uint32_t, unsigned> cycle_time_ms;
  std::map<std::pair<std::uint32_t, std::string>, std::vector<std::pair<unsigned, std::string>>> values;
  std::set<std::pair<std::uint32_t, std::string>> float_signals;
  std::vector<std::string> errors;
};

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  std::string w;
  while (in >> w) {
    out.push_back(w);
  }
  return out;
}

ParsedDbc parse_dbc(const std::string& text) {
  static const std::string kId = R"([A-Za-z_][A-Za-z0-9_]*)";
  static const std::string kNum = R"([-+]?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)";
  static const std::string kStr = R"x("([^"\\]*)")x";
  static const std::regex version_re("^VERSION " + kStr + "$");
  static const std::regex bu_re("^BU_:((?: " + kId + ")*)$");
  static const std::regex bo_re("^BO_ ([0-9]+) (" + kId + "): ([0-9]+) (" + kId + ")$");
  static const std::regex sg_re("^ SG_ (" + kId + R"() : ([0-9]+)\|([0-9]+)@([01])([+-]) \(()" +
                                kNum + "),(" + kNum + R"()\) \[()" + kNum + R"()\|()" + kNum +
                                R"()\] )" + kStr + " (" + kId + "(?:," + kId + ")*)$");
  static const std::regex cm_db_re("^CM_ " + kStr + ";$");
  static const std::regex cm_bu_re("^CM_ BU_ (" + kId + ") " + kStr + ";$");
  static const std::regex cm_bo_re("^CM_ BO_ ([0-9]+) " + kStr + ";$");
  static const std::regex cm_sg_re("^CM_ SG_ ([0-9]+) (" + kId + ") " + kStr + ";$");
  static const std::regex ba_def_re("^BA_DEF_ BO_ " + kStr + " INT (" + kNum + ") (" + kNum + ");$");
  static const std::regex ba_def_def_re("^BA_DEF_DEF_ " + kStr + " (" + kNum + ");$");
  static const std::regex ba_re("^BA_ " + kStr + " BO_ ([0-9]+) (" + kNum + ");$");
  static const std::regex val_re("^VAL_ ([0-9]+) (" + kId + ")((?: [0-9]+ " + kStr + ")+) ;$");
  static const std::regex val_item_re(" ([0-9]+) " + kStr);
  static const std::regex valtype_re("^SIG_VALTYPE_ ([0-9]+) (" + kId + ") : ([12]);$");

  ParsedDbc d;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  enum class Section { kTop, kNs, kMessage } section = Section::kTop;
  std::smatch m;
  while (std::getline(in, line)) {
    ++n;
    if (section == Section::kNs) {
      if (!line.empty() && line[0] == '\t') {
        if (!std::regex_match(line.substr(1), std::regex(kId))) {
          d.errors.push_back("line " + std::to_string(n) + ": bad NS_ entry");
        }
        continue;
      }
      section = Section::kTop;
    }
    if (section == Section::kMessage && std::regex_match(line, m, sg_re)) {
      ParsedSignal s;
      s.name = m[1];
      s.start = static_cast<unsigned>(std::stoul(m[2]));
      s.length = static_cast<unsigned>(std::stoul(m[3]));
      s.little_endian = m[4] == "1";
      s.is_signed = m[5] == "-";
      s.scale = std::strtod(m[6].str().c_str(), nullptr);
      s.offset = std::strtod(m[7].str().c_str(), nullptr);
      s.min = std::strtod(m[8].str().c_str(), nullptr);
      s.max = std::strtod(m[9].str().c_str(), nullptr);
      s.unit = m[10];
      std::string rx = m[11];
      std::replace(rx.begin(), rx.end(), ',', ' ');
      s.receivers = split_ws(rx);
      d.messages.back().signals.push_back(s);
      continue;
    }
    section = Section::kTop;
    if (line.empty()) {
      continue;
    }
    if (std::regex_match(line, m, version_re)) {
      d.version = m[1];
    } else if (line == "NS_ :") {
      section = Section::kNs;
    } else if (line == "BS_:") {
    } else if (std::regex_match(line, m, bu_re)) {
      d.nodes = split_ws(m[1]);
    } else if (std::regex_match(line, m, bo_re)) {
      ParsedMessage msg;
      msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      msg.name = m[2];
      msg.dlc = static_cast<unsigned>(std::stoul(m[3]));
      msg.sender = m[4];
      d.messages.push_back(msg);
      section = Section::kMessage;
    } else if (std::regex_match(line, m, cm_db_re)) {
      d.db_comment = true;
    } else if (std::regex_match(line, m, cm_bu_re)) {
      d.node_comments.insert(m[1]);
    } else if (std::regex_match(line, m, cm_bo_re)) {
      d.message_comments.insert(static_cast<std::uint32_t>(std::stoul(m[1])));
    } else if (std::regex_match(line, m, cm_sg_re)) {
      d.signal_comments.insert({static_cast<std::uint32_t>(std::stoul(m[1])), m[2]});
    } else if (std::regex_match(line, m, ba_def_re)) {
      if (m[1] != "GenMsgCycleTime") {
        d.errors.push_back("unexpected attribute " + m[1].str());
      }
    } else if (std::regex_match(line, m, ba_def_def_re)) {
    } else if (std::regex_match(line, m, ba_re)) {
      d.cycle_time_ms[static_cast<std::uint32_t>(std::stoul(m[2]))] =
          static_cast<unsigned>(std::stoul(m[3]));
    } else if (std::regex_match(line, m, val_re)) {
      auto& v = d.values[{static_cast<std::uint32_t>(std::stoul(m[1])), m[2]}];
      const std::string items = m[3];
      for (auto it = std::sregex_iterator(items.begin(), items.end(), val_item_re);
           it != std::sregex_iterator(); ++it) {
        v.emplace_back(static_cast<unsigned>(std::stoul((*it)[1])), (*it)[2]);
      }
    } else if (std::regex_match(line, m, valtype_re)) {
      d.float_signals.insert({static_cast<std::uint32_t>(std::stoul(m[1])), m[2]});
    } else {
      d.errors.push_back("line " + std::to_string(n) + ": not DBC: " + line);
    }
  }
  return d;
}

void expect_matches_table(const ParsedDbc& d, std::uint8_t node_id) {
  SCOPED_TRACE("node " + std::to_string(node_id));
  for (const std::string& e : d.errors) {
    ADD_FAILURE() << e;
  }
  EXPECT_EQ(d.version, "laprob-protocol " + std::to_string(kProtocolVersionMajor) + "." +
                           std::to_string(kProtocolVersionMinor));
  const std::string node = "Wrist" + std::to_string(node_id);
  EXPECT_EQ(d.nodes, (std::vector<std::string>{"Host", node}));
  EXPECT_TRUE(d.db_comment);
  EXPECT_EQ(d.node_comments, (std::set<std::string>{"Host", node}));
  ASSERT_EQ(d.messages.size(), kMessageCount);
  std::set<std::string> names;
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    const MessageDef& t = kMessages[i];
    const ParsedMessage& p = d.messages[i];
    SCOPED_TRACE(t.name);
    const std::uint32_t id = make_can_id(t.id, node_id);
    EXPECT_EQ(p.id, id);
    EXPECT_EQ(p.name, node + "_" + t.name);
    EXPECT_LE(p.name.size(), 32u);
    EXPECT_TRUE(names.insert(p.name).second);
    EXPECT_EQ(p.dlc, t.dlc);
    EXPECT_EQ(p.sender, t.sender == Role::kHost ? "Host" : node);
    EXPECT_EQ(d.message_comments.count(id), 1u);
    if (t.tx == TxKind::kCyclic) {
      ASSERT_EQ(d.cycle_time_ms.count(id), 1u);
      EXPECT_EQ(d.cycle_time_ms.at(id) * 1000u, t.period_us);
    } else {
      EXPECT_EQ(d.cycle_time_ms.count(id), 0u);
    }
    ASSERT_EQ(p.signals.size(), t.signal_count);
    std::uint64_t used = 0;
    for (std::uint8_t k = 0; k < t.signal_count; ++k) {
      const SignalDef& ts = t.signals[k];
      const ParsedSignal& ps = p.signals[k];
      SCOPED_TRACE(ts.name);
      EXPECT_EQ(ps.name, ts.name);
      EXPECT_EQ(ps.start, ts.start_bit);
      EXPECT_EQ(ps.length, ts.length);
      EXPECT_TRUE(ps.little_endian);
      EXPECT_EQ(ps.is_signed, ts.is_signed);
      EXPECT_EQ(ps.scale, ts.scale);  // exact: the writer prints shortest round-trip decimals
      EXPECT_EQ(ps.offset, ts.offset);
      EXPECT_EQ(ps.unit, ts.unit);
      EXPECT_EQ(ps.receivers, (std::vector<std::string>{t.sender == Role::kHost ? node : "Host"}));
      EXPECT_EQ(d.signal_comments.count({id, ts.name}), 1u);
      const bool is_float = ts.kind == SignalKind::kFloat32;
      EXPECT_EQ(d.float_signals.count({id, ts.name}), is_float ? 1u : 0u);
      if (!is_float) {
        EXPECT_EQ(ps.min, ts.min);
        EXPECT_EQ(ps.max, ts.max);
      }
      // Physical range inside what the bits can hold (as cantools would check).
      const int bits = static_cast<int>(ps.length);
      const double raw_lo = ts.is_signed ? -std::ldexp(1.0, bits - 1) : 0.0;
      const double raw_hi = ts.is_signed ? std::ldexp(1.0, bits - 1) - 1 : std::ldexp(1.0, bits) - 1;
      if (!is_float) {
        EXPECT_GE(ps.min, raw_lo * ps.scale + ps.offset - 1e-12);
        EXPECT_LE(ps.max, raw_hi * ps.scale + ps.offset + 1e-12);
      }
      const std::uint64_t mask = (ps.length == 64 ? ~0ull : ((1ull << ps.length) - 1)) << ps.start;
      EXPECT_EQ(used & mask, 0u) << "overlap";
      used |= mask;
      EXPECT_LE(ps.start + ps.length, 8u * p.dlc);
      const auto v = d.values.find({id, ts.name});
      if (ts.kind == SignalKind::kEnum) {
        ASSERT_NE(v, d.values.end());
        ASSERT_EQ(v->second.size(), ts.value_count);
        for (std::uint8_t e = 0; e < ts.value_count; ++e) {
          EXPECT_EQ(v->second[e].first, ts.values[e].value);
          EXPECT_EQ(v->second[e].second, ts.values[e].name);
        }
      } else if (ts.kind == SignalKind::kParamId) {
        ASSERT_NE(v, d.values.end());
        ASSERT_EQ(v->second.size(), kParameterCount);
        for (std::uint8_t e = 0; e < kParameterCount; ++e) {
          EXPECT_EQ(v->second[e].first, static_cast<unsigned>(kParameters[e].id));
          EXPECT_EQ(v->second[e].second, kParameters[e].name);
        }
      } else {
        EXPECT_EQ(v, d.values.end());
      }
    }
  }
}

TEST(Dbc, CommittedFileParsesBackIntoTheTable) {
  const ParsedDbc d = parse_dbc(read_file(LAPROB_PROTOCOL_DBC_PATH));
  expect_matches_table(d, kDefaultNodeId);
}

TEST(Dbc, EveryNodesDbcParsesBackIntoTheTable) {
  for (std::uint8_t node = kMinNodeId; node <= kMaxNodeId; ++node) {
    expect_matches_table(parse_dbc(dbc::dbc_text(node)), node);
  }
}

TEST(Dbc, ParserRejectsMalformedLines) {
  const std::string good = dbc::dbc_text(1);
  EXPECT_TRUE(parse_dbc(good).errors.empty());
  for (const std::string& bad :
       {std::string("BO_ 65 Wrist1_Setpoint 8 Host\n"),                          // missing colon
        std::string("BO_ 65 X: 8 Host\n SG_ A : 0|8@1+ (1,0) [0|255] \"\" \n"),  // no receiver
        std::string("BO_ 65 X: 8 Host\n SG_ A : 0|8@1* (1,0) [0|255] \"\" Host\n"),
        std::string("VAL_ 65 Command 1 \"Disable\";\n"),                          // missing space
        std::string("CM_ SG_ 65 Pitch \"unterminated;\n")}) {
    EXPECT_FALSE(parse_dbc(bad).errors.empty()) << bad;
  }
}

}  // namespace
}  // namespace laprob::protocol
