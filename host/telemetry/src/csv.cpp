#include "laprob/telemetry/csv.hpp"

#include <fmt/format.h>

namespace laprob::telemetry {

void append_csv_value(std::string& out, double v) { fmt::format_to(std::back_inserter(out), "{}", v); }
void append_csv_value(std::string& out, float v) { fmt::format_to(std::back_inserter(out), "{}", v); }
void append_csv_value(std::string& out, std::int8_t v) {
  fmt::format_to(std::back_inserter(out), "{}", static_cast<int>(v));
}
void append_csv_value(std::string& out, std::uint8_t v) {
  fmt::format_to(std::back_inserter(out), "{}", static_cast<unsigned>(v));
}
void append_csv_value(std::string& out, std::int16_t v) { fmt::format_to(std::back_inserter(out), "{}", v); }
void append_csv_value(std::string& out, std::int32_t v) { fmt::format_to(std::back_inserter(out), "{}", v); }
void append_csv_value(std::string& out, std::int64_t v) { fmt::format_to(std::back_inserter(out), "{}", v); }

void append_csv_value(std::string& out, const std::string& v) {
  if (v.find_first_of(",\"\r\n") == std::string::npos) {
    out += v;
    return;
  }
  out.push_back('"');
  for (char ch : v) {
    if (ch == '"') out.push_back('"');
    out.push_back(ch);
  }
  out.push_back('"');
}

std::string csv_header_line(const std::vector<std::string>& columns) {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) out.push_back(',');
    out += columns[i];
  }
  return out;
}

}  // namespace laprob::telemetry
