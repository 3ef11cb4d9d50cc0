#include "markdown_table.h"

#include <sstream>
#include <stdexcept>
#include <utility>

namespace tangible::bench {
namespace {

void print_line(std::ostream& out, const std::vector<std::string>& cells) {
  out << '|';
  for (const std::string& cell : cells) out << ' ' << cell << (cell.empty() ? "|" : " |");
  out << '\n';
}

// Empty cells up to `columns`; more cells than that is the caller's mistake.
void pad(std::vector<std::string>& cells, std::size_t columns) {
  if (cells.size() > columns) {
    throw std::invalid_argument("MarkdownTable: a row of " + std::to_string(cells.size()) + " cells in a table of " +
                                std::to_string(columns) + " columns");
  }
  cells.resize(columns);
}

}  // namespace

MarkdownTable::MarkdownTable(std::vector<Column> columns) : columns_(std::move(columns)) {}

void MarkdownTable::add_row(std::vector<std::string> cells) {
  pad(cells, columns_.size());
  rows_.push_back(std::move(cells));
}

void MarkdownTable::print_header(std::ostream& out) const {
  std::vector<std::string> headers;
  headers.reserve(columns_.size());
  for (const Column& c : columns_) headers.push_back(c.header);
  print_line(out, headers);
  out << '|';
  for (const Column& c : columns_) out << (c.align == Align::kRight ? "---:|" : "---|");
  out << '\n';
}

void MarkdownTable::print_row(std::ostream& out, std::vector<std::string> cells) const {
  pad(cells, columns_.size());
  print_line(out, cells);
}

void MarkdownTable::print(std::ostream& out) const {
  print_header(out);
  for (const auto& row : rows_) print_line(out, row);
}

std::string MarkdownTable::str() const {
  std::ostringstream out;
  print(out);
  return out.str();
}

}  // namespace tangible::bench
