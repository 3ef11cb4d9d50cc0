// Token scanning shared by the ascii PLY and the OBJ parsers (internal to io/).
// Numbers go through std::from_chars on whole tokens: no locale, no iostream, no allocation.
#pragma once

#include <charconv>
#include <string>
#include <string_view>
#include <system_error>

namespace tangible::io_detail {

// Spaces inside a line; '\r' counts as one so CRLF files read like LF files.
inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The whole token as a number of type T. A leading '+' is accepted (from_chars rejects it).
template <typename T>
bool parse_number(std::string_view token, T& out) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), last, out);
  return ec == std::errc() && ptr == last && !token.empty();
}

// A token quoted for an error message, cut to a readable length.
inline std::string quoted(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (const char c : token.substr(0, kMax)) out += (c >= ' ' && c <= '~') ? c : '?';
  if (token.size() > kMax) out += "...";
  out += "'";
  return out;
}

}  // namespace tangible::io_detail
