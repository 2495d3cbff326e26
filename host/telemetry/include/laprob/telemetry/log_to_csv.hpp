#pragma once
/// @file
/// Converts an LCM log (lcm-logger, or file:// with mode=w) to one CSV per laprob channel: the
/// engine of laprob_log2csv.
///
/// Events are read with lcm::LogFile. Each event's type is found from its fingerprint (the first 8
/// bytes), so renamed channels decode too; events of other (non-laprob) types are counted, not
/// converted. A laprob event that does not decode is counted as undecodable. The framing of each
/// event is checked against the file size before LCM reads it: a truncated tail, or garbage between
/// events, is reported (offset, bytes skipped) and reading resumes at the next event header found,
/// so everything readable is converted.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace laprob::telemetry {

/// Options of log_to_csv().
struct LogToCsvOptions {
  bool with_log_utime = false;  ///< prepend a "log_utime" column (the logger's receive time, us)
  std::size_t max_problems = 20;  ///< problems kept in the report's text list
};

/// One CSV written.
struct CsvFileSummary {
  std::string channel;   ///< LCM channel
  std::string type;      ///< laprob type name
  std::string path;      ///< file written
  std::uint64_t rows = 0;  ///< data rows
};

/// What log_to_csv() found.
struct LogToCsvReport {
  std::uint64_t events = 0;          ///< events read from the log
  std::uint64_t decoded = 0;         ///< laprob events written to a CSV
  std::uint64_t undecodable = 0;     ///< laprob fingerprint, but the payload did not decode
  std::uint64_t other_type = 0;      ///< events of non-laprob types (not converted)
  std::uint64_t damaged_regions = 0;  ///< truncated or garbled stretches of the file
  std::uint64_t skipped_bytes = 0;   ///< bytes in them
  std::vector<CsvFileSummary> files;              ///< in order of first appearance
  std::map<std::string, std::uint64_t> other_channels;  ///< non-laprob channels and their events
  std::vector<std::string> problems;              ///< the first problems, in words

  /// True when the log was truncated or garbled, or a laprob event did not decode.
  bool damaged() const noexcept { return damaged_regions != 0 || undecodable != 0; }
};

/// Converts `log_path` into `<out_dir>/<channel>.csv` files (the directory is created). Throws
/// std::runtime_error when the log cannot be opened or a CSV cannot be written; damage inside the log
/// is reported, not thrown.
LogToCsvReport log_to_csv(const std::string& log_path, const std::string& out_dir,
                          const LogToCsvOptions& options = LogToCsvOptions{});

/// Human-readable summary of a report (several lines).
std::string format_report(const LogToCsvReport& report);

}  // namespace laprob::telemetry
