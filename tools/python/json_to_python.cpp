// JSON records → Python objects (tools/python/json_to_python.hpp). Thread-safety: with the GIL.
#include "tools/python/json_to_python.hpp"

#include <pybind11/numpy.h>

#include <algorithm>
#include <cstdint>

#include <vector>

namespace py = pybind11;

namespace qsphere::python {

namespace {
bool numeric(const nlohmann::json& j) { return j.is_number(); }
}  // namespace

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return d;
    }
    case nlohmann::json::value_t::array: {
      const bool flat = !j.empty() && std::all_of(j.begin(), j.end(), numeric);
      const bool table = !j.empty() && j[0].is_array() && !j[0].empty() &&
                         std::all_of(j.begin(), j.end(), [&](const nlohmann::json& row) {
                           return row.is_array() && row.size() == j[0].size() && std::all_of(row.begin(), row.end(), numeric);
                         });
      if (flat || table) {
        bool integers = true;
        const auto check = [&](const nlohmann::json& v) { integers = integers && !v.is_number_float(); };
        std::vector<ssize_t> shape{ssize_t(j.size())};
        if (table) shape.push_back(ssize_t(j[0].size()));
        if (flat) for (const auto& v : j) check(v);
        else for (const auto& row : j) for (const auto& v : row) check(v);
        if (integers) {
          py::array_t<std::int64_t> a(shape);
          auto* out = a.mutable_data();
          if (flat) for (const auto& v : j) *out++ = v.get<std::int64_t>();
          else for (const auto& row : j) for (const auto& v : row) *out++ = v.get<std::int64_t>();
          return a;
        }
        py::array_t<double> a(shape);
        auto* out = a.mutable_data();
        if (flat) for (const auto& v : j) *out++ = v.get<double>();
        else for (const auto& row : j) for (const auto& v : row) *out++ = v.get<double>();
        return a;
      }
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return l;
    }
    default: return py::none();
  }
}

}  // namespace qsphere::python
