// INI files as MVE writes its view meta data (meta.ini): [section] headers, key = value lines,
// '#' and ';' comments. Values keep their line numbers so errors can name them.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "tangible/core/expected.h"

namespace tangible {

class IniFile {
 public:
  struct Value {
    std::string text;  // trimmed
    std::uint32_t line = 0;
  };

  // `path` only names the file in errors. A line that is neither a comment, a section header
  // nor "key = value" is an error naming that line.
  static Expected<IniFile> parse(std::string_view text, const std::string& path);

  const std::string& path() const { return path_; }
  // nullptr when [section] has no such key.
  const Value* find(std::string_view section, std::string_view key) const;

  // The value as exactly `count` numbers separated by blanks. Errors name the file, the line
  // and the key: "meta.ini: line 7: [camera] rotation: expected 9 numbers, found 8".
  Expected<std::vector<double>> numbers(std::string_view section, std::string_view key, std::size_t count) const;
  Expected<double> number(std::string_view section, std::string_view key) const;
  Expected<std::string> string(std::string_view section, std::string_view key) const;

 private:
  Error missing(std::string_view section, std::string_view key) const;
  std::string path_;
  std::map<std::string, Value, std::less<>> values_;  // "section\nkey"
};

}  // namespace tangible
