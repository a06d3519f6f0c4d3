// JSON records (the CLI's --json output, built by the library) as Python objects. Units as the
// record's. Thread-safety: call with the GIL held.
#pragma once

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

namespace qsphere::python {

/// A JSON record as Python: objects as dicts, numbers as int/float, and arrays of numbers (or of
/// equal-length arrays of numbers) as numpy arrays, float64 unless every entry is an integer.
pybind11::object to_python(const nlohmann::json& j);

}  // namespace qsphere::python
