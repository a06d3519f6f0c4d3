// Direction lines ('x y z' or 'phi psi') parsed without locale or stream state. Particle frame.
// Thread-safety: pure function.
#include "geometry/model/direction_lines.hpp"

#include <charconv>
#include <cmath>

#include "geometry/model/direction_sampler.hpp"
#include "geometry/base/error.hpp"

namespace qsphere {

std::optional<Eigen::Vector3d> unit_direction(Eigen::Vector3d u) {
  const double big = u.cwiseAbs().maxCoeff();  // scale first: |u| of 1e300 or 1e-200 stays finite
  if (!(big > 0.0) || !std::isfinite(big)) return std::nullopt;
  u /= big;
  return u / u.norm();
}

std::vector<Eigen::Vector3d> parse_direction_lines(std::string_view text, const std::string& source, bool angles) {
  const int want = angles ? 2 : 3;
  const char* expected = angles ? "expected 2 numbers 'phi psi'" : "expected 3 numbers 'x y z'";
  std::vector<Eigen::Vector3d> dirs;
  std::size_t pos = 0, line_no = 0;
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == ','; };
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    double v[3] = {0, 0, 0};
    int n = 0;
    std::size_t i = 0;
    auto skip_blank = [&] {
      while (i < line.size() && blank(line[i])) ++i;
    };
    skip_blank();
    if (i == line.size() || line[i] == '#') continue;
    const std::string entry = "line " + std::to_string(line_no);
    // The quoted line is cut at 80 characters: a megabyte line must not make a megabyte message.
    auto quoted = [&] { return "'" + std::string(line.substr(0, 80)) + (line.size() > 80 ? "...'" : "'"); };
    while (i < line.size()) {
      if (n == want) throw InputError(source, entry, expected);
      const char* b = line.data() + i;
      if (*b == '+') ++b;
      auto [ptr, ec] = std::from_chars(b, line.data() + line.size(), v[n]);
      if (ec != std::errc() || !std::isfinite(v[n])) throw InputError(source, entry, "not a finite number: " + quoted());
      ++n;
      i = static_cast<std::size_t>(ptr - line.data());
      if (i < line.size() && !blank(line[i])) throw InputError(source, entry, "not a number: " + quoted());
      skip_blank();
    }
    if (n != want) throw InputError(source, entry, expected);
    Eigen::Vector3d u = angles ? DirectionSampler::angles_to_direction(v[0], v[1]) : Eigen::Vector3d(v[0], v[1], v[2]);
    const auto unit = unit_direction(u);
    if (!unit) throw InputError(source, entry, "direction must be a finite non-zero vector");
    dirs.push_back(*unit);
  }
  return dirs;
}

}  // namespace qsphere
