// The bench's tables: a header row with each column's alignment, then rows of cells, printed
// as a GitHub markdown table ("| a | b |" over "|---|---:|"), one line each.
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace tangible::bench {

enum class Align { kLeft, kRight };

struct Column {
  std::string header;
  Align align = Align::kLeft;
};

class MarkdownTable {
 public:
  explicit MarkdownTable(std::vector<Column> columns);

  // A row with fewer cells than columns gets empty ones at its end; more cells than columns
  // is a mistake in the caller (std::invalid_argument).
  void add_row(std::vector<std::string> cells);

  std::size_t columns() const noexcept { return columns_.size(); }
  std::size_t rows() const noexcept { return rows_.size(); }
  bool empty() const noexcept { return rows_.empty(); }

  // The header, its rule and the rows, each line ending in '\n'. Cells are written as given
  // (a '|' in one is not escaped).
  void print(std::ostream& out) const;
  std::string str() const;

  // For a table printed while it is measured: the header and its rule, then each row as it
  // comes (padded as add_row pads it), none of them kept.
  void print_header(std::ostream& out) const;
  void print_row(std::ostream& out, std::vector<std::string> cells) const;

 private:
  std::vector<Column> columns_;
  std::vector<std::vector<std::string>> rows_;
};

inline std::ostream& operator<<(std::ostream& out, const MarkdownTable& table) {
  table.print(out);
  return out;
}

}  // namespace tangible::bench
