#include "tangible/io/ini_file.h"

#include <cmath>

#include "tangible/io/text_scan.h"

namespace tangible {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && io_detail::is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && io_detail::is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string make_key(std::string_view section, std::string_view key) {
  std::string out(section);
  out += '\n';
  out += key;
  return out;
}

std::string line_of(std::uint32_t line) { return "line " + std::to_string(line); }

}  // namespace

Expected<IniFile> IniFile::parse(std::string_view text, const std::string& path) {
  IniFile ini;
  ini.path_ = path;
  std::string section;
  std::uint32_t line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.empty() || line.front() == '#' || line.front() == ';') continue;
    if (line.front() == '[') {
      if (line.back() != ']' || line.size() < 3)
        return Error{path, line_of(line_number),
                     "expected a section header like [camera], found " + io_detail::quoted(line)};
      section = std::string(trim(line.substr(1, line.size() - 2)));
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos || trim(line.substr(0, eq)).empty())
      return Error{path, line_of(line_number), "expected 'key = value', found " + io_detail::quoted(line)};
    ini.values_[make_key(section, trim(line.substr(0, eq)))] =
        Value{std::string(trim(line.substr(eq + 1))), line_number};
  }
  return ini;
}

const IniFile::Value* IniFile::find(std::string_view section, std::string_view key) const {
  const auto it = values_.find(make_key(section, key));
  return it == values_.end() ? nullptr : &it->second;
}

Error IniFile::missing(std::string_view section, std::string_view key) const {
  std::string reason = "missing key '";
  reason.append(key).append("' in [").append(section).append("]");
  return Error{path_, {}, reason};
}

Expected<std::vector<double>> IniFile::numbers(std::string_view section, std::string_view key,
                                               std::size_t count) const {
  const Value* value = find(section, key);
  if (value == nullptr) return missing(section, key);
  std::string what = "[";
  what.append(section).append("] ").append(key).append(": ");
  std::vector<double> out;
  std::string_view rest = value->text;
  while (true) {
    rest = trim(rest);
    if (rest.empty()) break;
    std::size_t n = 0;
    while (n < rest.size() && !io_detail::is_blank(rest[n])) ++n;
    const std::string_view token = rest.substr(0, n);
    rest.remove_prefix(n);
    double x = 0;
    if (!io_detail::parse_number(token, x) || !std::isfinite(x))
      return Error{path_, line_of(value->line), what + io_detail::quoted(token) + " is not a finite number"};
    out.push_back(x);
  }
  if (out.size() != count)
    return Error{path_, line_of(value->line),
                 what + "expected " + std::to_string(count) + (count == 1 ? " number" : " numbers") + ", found " +
                     std::to_string(out.size())};
  return out;
}

Expected<double> IniFile::number(std::string_view section, std::string_view key) const {
  Expected<std::vector<double>> values = numbers(section, key, 1);
  if (!values) return values.error();
  return (*values)[0];
}

Expected<std::string> IniFile::string(std::string_view section, std::string_view key) const {
  const Value* value = find(section, key);
  if (value == nullptr) return missing(section, key);
  return value->text;
}

}  // namespace tangible
