#pragma once
/// @file
/// The command line and the log loading that the bus-log checks share (laprob_wrist_log_check,
/// laprob_daemon_bus_check): `TOOL COMMAND LOG [options]`, parsed with CLI11. Exit status as the
/// tools document it: 0 for --help, 2 for a usage error or an unreadable log.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "can_log.hpp"

namespace laprob::hil {

/// The positional COMMAND and LOG, and the wrist node's id.
struct CheckArgs {
  std::string command;
  std::string log;
  int node = 1;
};

/// Adds COMMAND (one of `commands`), LOG and --node N (1..15) to `app`.
inline void add_check_args(CLI::App& app, CheckArgs& args, const std::vector<std::string>& commands) {
  app.add_option("command", args.command, "the check to run")->required()->check(CLI::IsMember(commands));
  app.add_option("log", args.log, "the bus log (candump -L format)")->required();
  app.add_option("--node", args.node, "the wrist node's id")->check(CLI::Range(1, 15))->capture_default_str();
}

/// Parses the command line: nothing when it is good; otherwise the exit status (0 after --help, 2
/// after a usage error, whose message CLI11 has printed).
inline std::optional<int> parse_check_args(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

/// Reads the log; on failure prints "TOOL: why" and returns false (the tools exit 2).
inline bool load_check_log(const char* tool, const std::string& path, CanLog& log) {
  std::string error;
  if (read_can_log(path, log, error)) return true;
  std::fprintf(stderr, "%s: %s\n", tool, error.c_str());
  return false;
}

}  // namespace laprob::hil
