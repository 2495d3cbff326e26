// laprob_log2csv: converts an LCM log (lcm-logger) into one CSV per laprob channel.
//
//   laprob_log2csv [--log-utime] [--quiet] LOGFILE OUTDIR
//
// Writes OUTDIR/<CHANNEL>.csv for every channel carrying a laprob type (found by fingerprint), with a
// header row of field names (arrays expanded as name_0, name_1, ...); --log-utime prepends the
// logger's receive time as column "log_utime". Prints a summary (rows per channel, events of other
// types, undecodable events, damaged regions) to stderr unless --quiet.
// Exit status: 0 clean; 1 the log is truncated or garbled or holds undecodable laprob events (the
// CSVs hold everything that could be read); 2 usage error, or the log or a CSV cannot be opened.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "laprob/telemetry/log_to_csv.hpp"

namespace {

int usage() {
  std::fprintf(stderr, "usage: laprob_log2csv [--log-utime] [--quiet] LOGFILE OUTDIR\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  laprob::telemetry::LogToCsvOptions options;
  bool quiet = false;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--log-utime") {
      options.with_log_utime = true;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "laprob_log2csv: unknown option '%s'\n", a.c_str());
      return usage();
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) return usage();
  try {
    const auto report = laprob::telemetry::log_to_csv(positional[0], positional[1], options);
    if (!quiet || report.damaged()) {
      std::fprintf(stderr, "laprob_log2csv: %s: %s", positional[0].c_str(),
                   laprob::telemetry::format_report(report).c_str());
    }
    if (report.damaged()) {
      std::fprintf(stderr,
                   "laprob_log2csv: %s is damaged (%llu undecodable events, %llu damaged regions); "
                   "the CSVs hold what could be read\n",
                   positional[0].c_str(), static_cast<unsigned long long>(report.undecodable),
                   static_cast<unsigned long long>(report.damaged_regions));
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "laprob_log2csv: %s\n", e.what());
    return 2;
  }
}
