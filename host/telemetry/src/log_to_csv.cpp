#include "laprob/telemetry/log_to_csv.hpp"

#include <sys/types.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <fmt/format.h>
#include <lcm/lcm-cpp.hpp>

#include "laprob/telemetry/csv.hpp"
#include "laprob/telemetry/lcmt_fields.hpp"

namespace laprob::telemetry {

namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kLogMagic = 0xEDA1DA01u;       // LCM log sync word
constexpr std::int64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;  // magic, eventnum, utime, lengths
constexpr std::int32_t kMaxChannelBytes = 1000;        // LCM's reader refuses longer names

/// What the converter needs of one laprob type.
struct TypeOps {
  std::int64_t hash;
  const char* name;
  std::vector<std::string> (*columns)();
  bool (*row)(const void* data, int len, std::string& out, bool first);
};

template <typename Msg>
bool row_of(const void* data, int len, std::string& out, bool first) {
  Msg m{};
  int n = -1;
  try {
    n = m.decode(data, 0, len);  // lcm-gen's decoder can throw on a garbled string length
  } catch (...) {
    n = -1;
  }
  if (n != len) return false;
  append_csv_row(out, m, first);
  return true;
}

template <std::size_t... I>
std::array<TypeOps, kLcmTypeCount> make_ops(std::index_sequence<I...>) {
  return {TypeOps{std::tuple_element_t<I, LcmTypes>::getHash(),
                  std::tuple_element_t<I, LcmTypes>::getTypeName(),
                  &csv_columns<std::tuple_element_t<I, LcmTypes>>,
                  &row_of<std::tuple_element_t<I, LcmTypes>>}...};
}

const std::array<TypeOps, kLcmTypeCount>& type_ops() {
  static const auto ops = make_ops(std::make_index_sequence<kLcmTypeCount>{});
  return ops;
}

std::uint64_t be(const std::uint8_t* p, int n) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

/// Reads exactly n bytes at `offset`; false on a short read.
bool read_at(std::FILE* f, std::int64_t offset, void* buf, std::size_t n) {
  if (fseeko(f, static_cast<off_t>(offset), SEEK_SET) != 0) return false;
  return std::fread(buf, 1, n, f) == n;
}

/// Offset of the first sync word at or after `from`, or -1.
std::int64_t find_magic(std::FILE* f, std::int64_t from, std::int64_t size) {
  if (fseeko(f, static_cast<off_t>(from), SEEK_SET) != 0) return -1;
  std::uint32_t window = 0;
  for (std::int64_t pos = from; pos < size; ++pos) {
    const int ch = std::fgetc(f);
    if (ch == EOF) return -1;
    window = (window << 8) | static_cast<std::uint32_t>(ch);
    if (pos - from >= 3 && window == kLogMagic) return pos - 3;
  }
  return -1;
}

/// The text with bytes outside printable ASCII as \xNN (channel names of a garbled log).
std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char ch : text) {
    if (ch >= 0x20 && ch < 0x7f && ch != '\\') {
      out.push_back(static_cast<char>(ch));
    } else {
      out += fmt::format("\\x{:02x}", ch);
    }
  }
  return out;
}

std::string file_name_for(const std::string& channel, std::set<std::string>& used) {
  std::string base;
  for (char ch : channel) {
    const bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
                    ch == '_' || ch == '-' || ch == '.';
    base.push_back(ok ? ch : '_');
  }
  if (base.empty() || base == "." || base == "..") base = "_";
  std::string name = base + ".csv";
  for (int i = 2; used.count(name) != 0; ++i) name = fmt::format("{}_{}.csv", base, i);
  used.insert(name);
  return name;
}

/// One channel's CSV.
struct Sink {
  std::size_t type = 0;
  std::size_t summary = 0;  // index into report.files
  std::unique_ptr<std::ofstream> out;
};

class Converter {
 public:
  Converter(const std::string& out_dir, const LogToCsvOptions& options, LogToCsvReport& report)
      : dir_(out_dir), options_(options), report_(report) {}

  void problem(std::string text) {
    if (report_.problems.size() < options_.max_problems) report_.problems.push_back(std::move(text));
  }

  void event(std::int64_t eventnum, std::int64_t utime, const std::string& channel,
             const std::uint8_t* data, std::int32_t len) {
    ++report_.events;
    const auto& ops = type_ops();
    std::size_t type = ops.size();
    if (len >= 8) {
      const auto hash = static_cast<std::int64_t>(be(data, 8));
      for (std::size_t i = 0; i < ops.size(); ++i) {
        if (ops[i].hash == hash) type = i;
      }
    }
    if (type == ops.size()) {
      ++report_.other_type;
      ++report_.other_channels[channel];
      return;
    }
    auto it = sinks_.find(channel);
    if (it == sinks_.end()) it = open(channel, type);
    Sink& sink = it->second;
    if (sink.type != type) {
      ++report_.undecodable;
      problem(fmt::format("event {} on {} is a {}, but the channel's CSV holds {}: skipped", eventnum,
                          printable(channel), ops[type].name, ops[sink.type].name));
      return;
    }
    line_.clear();
    if (options_.with_log_utime) append_csv_value(line_, utime);
    if (!ops[type].row(data, len, line_, !options_.with_log_utime)) {
      ++report_.undecodable;
      problem(fmt::format("event {} on {} ({} bytes) does not decode as {}", eventnum,
                          printable(channel), len, ops[type].name));
      return;
    }
    line_.push_back('\n');
    sink.out->write(line_.data(), static_cast<std::streamsize>(line_.size()));
    if (!*sink.out) {
      throw std::runtime_error(fmt::format("cannot write {}", report_.files[sink.summary].path));
    }
    ++report_.files[sink.summary].rows;
    ++report_.decoded;
  }

  void finish() {
    for (auto& [channel, sink] : sinks_) {
      sink.out->flush();
      if (!*sink.out) {
        throw std::runtime_error(fmt::format("cannot write {}", report_.files[sink.summary].path));
      }
    }
  }

 private:
  std::map<std::string, Sink>::iterator open(const std::string& channel, std::size_t type) {
    const auto& ops = type_ops();
    const std::string path = (fs::path(dir_) / file_name_for(channel, used_names_)).string();
    Sink sink;
    sink.type = type;
    sink.out = std::make_unique<std::ofstream>(path, std::ios::out | std::ios::trunc | std::ios::binary);
    if (!*sink.out) throw std::runtime_error(fmt::format("cannot create {}", path));
    std::vector<std::string> cols = ops[type].columns();
    if (options_.with_log_utime) cols.insert(cols.begin(), "log_utime");
    *sink.out << csv_header_line(cols) << '\n';
    sink.summary = report_.files.size();
    report_.files.push_back(CsvFileSummary{channel, ops[type].name, path, 0});
    return sinks_.emplace(channel, std::move(sink)).first;
  }

  std::string dir_;
  const LogToCsvOptions& options_;
  LogToCsvReport& report_;
  std::map<std::string, Sink> sinks_;
  std::set<std::string> used_names_;
  std::string line_;
};

}  // namespace

LogToCsvReport log_to_csv(const std::string& log_path, const std::string& out_dir,
                          const LogToCsvOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(log_path, ec)) {
    throw std::runtime_error(fmt::format("cannot read log '{}': no such file", log_path));
  }
  const auto size = static_cast<std::int64_t>(fs::file_size(log_path, ec));
  if (ec) throw std::runtime_error(fmt::format("cannot read log '{}': {}", log_path, ec.message()));
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw std::runtime_error(fmt::format("cannot open log '{}'", log_path));
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create '{}': {}", out_dir, ec.message()));

  LogToCsvReport report;
  Converter conv(out_dir, options, report);
  std::FILE* f = log.getFilePtr();

  // A damaged stretch starts where reading first failed and ends at the next event read.
  std::int64_t bad_start = -1;
  std::string bad_reason;
  auto mark_bad = [&](std::int64_t at, std::string reason) {
    if (bad_start < 0) {
      bad_start = at;
      bad_reason = std::move(reason);
    }
  };
  auto close_bad = [&](std::int64_t end) {
    if (bad_start < 0) return;
    ++report.damaged_regions;
    report.skipped_bytes += static_cast<std::uint64_t>(end - bad_start);
    conv.problem(fmt::format("{} bytes skipped at offset {}: {}", end - bad_start, bad_start, bad_reason));
    bad_start = -1;
  };

  std::int64_t pos = 0;
  std::vector<std::uint8_t> manual;
  while (pos < size) {
    const std::int64_t at = find_magic(f, pos, size);
    if (at < 0) {
      mark_bad(pos, "no event header after it (garbled or truncated)");
      break;
    }
    if (at > pos) mark_bad(pos, fmt::format("no event header before offset {} (garbled)", at));
    std::uint8_t h[kEventHeaderBytes];
    if (size - at < kEventHeaderBytes || !read_at(f, at, h, sizeof h)) {
      mark_bad(at, fmt::format("event header at offset {} cut short: log truncated", at));
      break;
    }
    const auto eventnum = static_cast<std::int64_t>(be(h + 4, 8));
    const auto utime = static_cast<std::int64_t>(be(h + 12, 8));
    const auto chlen = static_cast<std::int32_t>(static_cast<std::uint32_t>(be(h + 20, 4)));
    const auto dlen = static_cast<std::int32_t>(static_cast<std::uint32_t>(be(h + 24, 4)));
    if (chlen <= 0 || chlen >= kMaxChannelBytes || dlen < 0) {
      mark_bad(at, fmt::format("event header at offset {} has impossible lengths (channel {}, data {})",
                               at, chlen, dlen));
      pos = at + 1;
      continue;
    }
    const std::int64_t end = at + kEventHeaderBytes + chlen + dlen;
    if (end > size) {
      mark_bad(at, fmt::format("event {} at offset {} needs {} bytes, {} left: log truncated", eventnum,
                               at, end - at, size - at));
      pos = at + 1;
      continue;
    }
    bool followed_by_garbage = false;
    if (size - end >= 4) {
      std::uint8_t next[4];
      followed_by_garbage = !read_at(f, end, next, 4) || be(next, 4) != kLogMagic;
    }
    if (!followed_by_garbage) {
      if (fseeko(f, static_cast<off_t>(at), SEEK_SET) != 0) break;
      const lcm::LogEvent* ev = log.readNextEvent();
      if (ev == nullptr) {
        mark_bad(at, fmt::format("LCM could not read the event at offset {}", at));
        pos = at + 1;
        continue;
      }
      close_bad(at);
      conv.event(ev->eventnum, ev->timestamp, ev->channel, static_cast<const std::uint8_t*>(ev->data),
                 ev->datalen);
    } else {
      // LCM's reader refuses an event that is not followed by a sync word or the end of the file;
      // its framing checked out, so read it here and mark what follows as damaged.
      manual.resize(static_cast<std::size_t>(chlen) + static_cast<std::size_t>(dlen));
      if (!read_at(f, at + kEventHeaderBytes, manual.data(), manual.size())) break;
      close_bad(at);
      conv.event(eventnum, utime, std::string(reinterpret_cast<const char*>(manual.data()), chlen),
                 manual.data() + chlen, dlen);
      mark_bad(end, fmt::format("no event header after the event at offset {} (garbled)", at));
    }
    pos = end;
  }
  close_bad(size);
  conv.finish();
  return report;
}

std::string format_report(const LogToCsvReport& r) {
  std::string out = fmt::format("{} events: {} decoded, {} undecodable, {} of other types\n", r.events,
                                r.decoded, r.undecodable, r.other_type);
  for (const auto& file : r.files) {
    out += fmt::format("  {} ({}): {} rows -> {}\n", printable(file.channel), file.type, file.rows,
                       printable(file.path));
  }
  for (const auto& [channel, n] : r.other_channels) {
    out += fmt::format("  {}: {} events of a non-laprob type, not converted\n", printable(channel), n);
  }
  if (r.damaged_regions != 0) {
    out += fmt::format("log damaged: {} truncated or garbled region(s), {} bytes skipped\n",
                       r.damaged_regions, r.skipped_bytes);
  }
  for (const auto& p : r.problems) out += fmt::format("  - {}\n", p);
  return out;
}

}  // namespace laprob::telemetry
