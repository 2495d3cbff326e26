#pragma once
/// @file
/// CSV rows of laprob LCM messages, from the generated field visitors (lcmt_fields.hpp): one column
/// per scalar member, arrays expanded as name_0, name_1, ... (name_i_j for two dimensions), in
/// declaration order. Numbers are written exactly (shortest round-trip form; int8_t and booleans as
/// integers); strings are quoted as RFC 4180 asks when they hold a comma, quote or line break.

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "laprob/telemetry/lcmt_fields.hpp"

namespace laprob::telemetry {

/// @name Appends one CSV value.
/// @{
void append_csv_value(std::string& out, double v);
void append_csv_value(std::string& out, float v);
void append_csv_value(std::string& out, std::int8_t v);
void append_csv_value(std::string& out, std::uint8_t v);
void append_csv_value(std::string& out, std::int16_t v);
void append_csv_value(std::string& out, std::int32_t v);
void append_csv_value(std::string& out, std::int64_t v);
void append_csv_value(std::string& out, const std::string& v);
/// @}

namespace detail {

template <typename T>
void add_columns(std::vector<std::string>& cols, const std::string& name, const T& member) {
  if constexpr (std::is_array_v<T>) {
    for (std::size_t i = 0; i < std::extent_v<T>; ++i) {
      add_columns(cols, name + "_" + std::to_string(i), member[i]);
    }
  } else {
    cols.push_back(name);
  }
}

template <typename T>
void add_values(std::string& out, bool& first, const T& member) {
  if constexpr (std::is_array_v<T>) {
    for (std::size_t i = 0; i < std::extent_v<T>; ++i) add_values(out, first, member[i]);
  } else {
    if (!first) out.push_back(',');
    first = false;
    append_csv_value(out, member);
  }
}

}  // namespace detail

/// Column names of a message type.
template <typename Msg>
std::vector<std::string> csv_columns() {
  std::vector<std::string> cols;
  const Msg m{};
  visit_fields(m, [&cols](const char* name, const auto& member) {
    detail::add_columns(cols, name, member);
  });
  return cols;
}

/// The columns joined by commas (no line break).
std::string csv_header_line(const std::vector<std::string>& columns);

/// Appends the CSV values of `m` (no line break); `first` false prepends a comma.
template <typename Msg>
void append_csv_row(std::string& out, const Msg& m, bool first = true) {
  visit_fields(m, [&out, &first](const char*, const auto& member) {
    detail::add_values(out, first, member);
  });
}

}  // namespace laprob::telemetry
