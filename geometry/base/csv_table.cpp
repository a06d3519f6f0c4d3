// CSV texts read by column name (geometry/base/csv_table.hpp). Thread-safety: immutable values.
#include "geometry/base/csv_table.hpp"

#include <cstdlib>
#include <sstream>
#include <utility>

#include "geometry/base/error.hpp"

namespace qsphere {

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string>& row = rows.emplace_back();
    std::size_t start = 0;
    for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1)
      row.push_back(line.substr(start, comma - start));
    row.push_back(line.substr(start));
  }
  return rows;
}

CsvTable::CsvTable(const std::string& text, std::string source) : source_(std::move(source)) {
  rows_ = parse_csv(text);
  if (rows_.empty()) throw InputError(source_, "", "no header row");
  header_ = std::move(rows_.front());
  rows_.erase(rows_.begin());
}

std::size_t CsvTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  throw InputError(source_, "header", "no column \"" + std::string(name) + "\"");
}

const std::string& CsvTable::cell(std::size_t row, std::size_t column) const {
  static const std::string empty;
  const auto& r = rows_.at(row);
  return column < r.size() ? r[column] : empty;
}

double CsvTable::number(std::size_t row, std::size_t column) const {
  const std::string& c = cell(row, column);
  char* end = nullptr;
  const double v = std::strtod(c.c_str(), &end);
  if (c.empty() || end != c.c_str() + c.size())
    throw InputError(source_, "row " + std::to_string(row + 2) + ", column " + header_.at(column), "not a number: \"" + c + "\"");
  return v;
}

}  // namespace qsphere
