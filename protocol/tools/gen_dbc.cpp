// laprob_gen_dbc: prints the DBC file of the laprob CAN protocol, generated from the message table.
//
//   laprob_gen_dbc [--node N] [--output FILE]   write the DBC for node N (default 1) to FILE or stdout
//   laprob_gen_dbc [--node N] --check FILE      exit 0 if FILE equals the generated text, else 1
//
// protocol/laprob.dbc is this program's output for node 1 (scripts/gen-dbc regenerates it).

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>

#include "dbc_writer.hpp"
#include "laprob/protocol/ids.hpp"

namespace {

int usage(const char* argv0) {
  std::cerr << "usage: " << argv0 << " [--node N] [--output FILE | --check FILE]\n"
            << "  N: node ID " << int{laprob::protocol::kMinNodeId} << ".."
            << int{laprob::protocol::kMaxNodeId} << ", default "
            << int{laprob::protocol::kDefaultNodeId} << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  long node = laprob::protocol::kDefaultNodeId;
  std::string output;
  std::string check;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--node" || a == "-n") && i + 1 < argc) {
      char* end = nullptr;
      node = std::strtol(argv[++i], &end, 10);
      if (end == nullptr || *end != '\0') {
        return usage(argv[0]);
      }
    } else if ((a == "--output" || a == "-o") && i + 1 < argc) {
      output = argv[++i];
    } else if (a == "--check" && i + 1 < argc) {
      check = argv[++i];
    } else {
      return usage(argv[0]);
    }
  }
  if (node < laprob::protocol::kMinNodeId || node > laprob::protocol::kMaxNodeId) {
    return usage(argv[0]);
  }
  const std::string text = laprob::protocol::dbc::dbc_text(static_cast<std::uint8_t>(node));
  if (!check.empty()) {
    std::ifstream in(check, std::ios::binary);
    if (!in) {
      std::cerr << "laprob_gen_dbc: cannot read " << check << "\n";
      return 1;
    }
    const std::string committed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (committed != text) {
      std::cerr << "laprob_gen_dbc: " << check
                << " differs from the message table; regenerate it with scripts/gen-dbc\n";
      return 1;
    }
    return 0;
  }
  if (!output.empty()) {
    std::ofstream out(output, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) {
      std::cerr << "laprob_gen_dbc: cannot write " << output << "\n";
      return 1;
    }
    return 0;
  }
  std::cout << text;
  return std::cout ? 0 : 1;
}
