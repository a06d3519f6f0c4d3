// Simple CSV texts (commas, no quoting) read by column name, so readers do not depend on column
// positions: impacts.csv and the study's tables. Thread-safety: immutable values.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace qsphere {

/// The rows of a simple CSV text (commas, no quoting), the header row first; empty lines are
/// skipped and an empty last cell is kept ("a,b," has three cells).
std::vector<std::vector<std::string>> parse_csv(const std::string& text);

/// A CSV text read by column name (the header row names them), so readers do not depend on
/// column positions. Empty last cells are kept.
class CsvTable {
 public:
  /// `source` names the text in errors (its file).
  CsvTable(const std::string& text, std::string source);
  /// The position of column `name`; InputError naming the source when the header has none.
  std::size_t column(std::string_view name) const;
  std::size_t rows() const { return rows_.size(); }
  /// Data row `row` (0: the first after the header), column `column`; "" past a short row's end.
  const std::string& cell(std::size_t row, std::size_t column) const;
  const std::string& cell(std::size_t row, std::string_view name) const { return cell(row, column(name)); }
  /// The cell as a number; InputError naming the source, row and column when it is not one.
  double number(std::size_t row, std::size_t column) const;
  double number(std::size_t row, std::string_view name) const { return number(row, column(name)); }

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace qsphere
