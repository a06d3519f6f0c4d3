// impacts.csv formatting. SI units. Thread-safety: pure functions.
#include "dem/impact_table.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "geometry/base/csv_table.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/files.hpp"

namespace qsphere::dem {

double impact_value(std::size_t column, std::size_t i, const Eigen::Quaterniond& q, const ImpactResult& x) {
  switch (column) {
    case 0: return double(i);
    case 1: return q.w();
    case 2: return q.x();
    case 3: return q.y();
    case 4: return q.z();
    case 5: return x.contacts_max;
    case 6: return x.contacts_distinct;
    case 7: return x.f_max;
    case 8: return x.t_contact;
    case 9: return x.t_in_contact;
    case 10: return x.contact_phases;
    case 11: return x.v.x();
    case 12: return x.v.y();
    case 13: return x.v.z();
    case 14: return x.w.x();
    case 15: return x.w.y();
    case 16: return x.w.z();
    case 17: return x.restitution;
    case 18: return x.rotational_energy_fraction;
    case 19: return x.energy_error;
    case 20: return double(x.steps);
    case 21: return x.complete ? 1.0 : 0.0;
    case 22: return x.first_subsphere;
    case 23: return x.f_max_single;
    case 24: return x.t_contact_single;
    case 25: return x.multi_contact_predicted ? 1.0 : 0.0;
  }
  throw std::logic_error("impact_value: no column " + std::to_string(column));
}

namespace {
void put(std::string& out, double v) {
  v += 0.0;  // −0 prints as 0
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void put(std::string& out, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
}  // namespace

std::string impacts_csv(std::span<const Eigen::Quaterniond> q, std::span<const ImpactResult> r) {
  std::string out;
  for (std::size_t c = 0; c < kImpactColumns.size(); ++c) {
    if (c) out += ',';
    out.append(kImpactColumns[c]);
  }
  out += '\n';
  out.reserve(out.size() + r.size() * 300);
  // Every row from the schema: counts as integers, the rest as shortest round-trip doubles.
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t c = 0; c < kImpactColumns.size(); ++c) {
      const double v = impact_value(c, i, q[i], r[i]);
      if (kImpactIntegerColumns[c]) put(out, std::uint64_t(v));
      else put(out, v);
      out += c + 1 < kImpactColumns.size() ? ',' : '\n';
    }
  return out;
}

bool ImpactTable::complete(std::size_t i) const { return rows.at(i)[impact_column("complete")] == 1.0; }

std::size_t ImpactTable::complete_count() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) n += complete(i);
  return n;
}

std::vector<double> ImpactTable::column(std::string_view name, bool complete_only) const {
  const std::size_t c = impact_column(name);
  if (c == kImpactColumns.size() || !present[c]) throw InputError(source, "header", "no column \"" + std::string(name) + "\"");
  std::vector<double> v(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) v[i] = complete_only && !complete(i) ? NAN : rows[i][c];
  return v;
}

ImpactTable parse_impacts_csv(const std::string& text, const std::string& source) {
  const CsvTable t(text, source);
  ImpactTable out;
  out.source = source;
  std::array<std::size_t, kImpactColumns.size()> at{};
  for (std::size_t c = 0; c < kImpactColumns.size(); ++c) {
    try {
      at[c] = t.column(kImpactColumns[c]);
      out.present[c] = true;
    } catch (const InputError&) {
      if (kImpactColumns[c] == "index" || kImpactColumns[c] == "complete") throw;
    }
  }
  out.rows.resize(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i)
    for (std::size_t c = 0; c < kImpactColumns.size(); ++c) out.rows[i][c] = out.present[c] ? t.number(i, at[c]) : NAN;
  return out;
}

ImpactTable read_impacts_csv(const std::string& path) { return parse_impacts_csv(read_text(path), path); }

}  // namespace qsphere::dem
