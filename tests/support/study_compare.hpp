// Compares study directories file by file: the same files with the same bytes, JSON files
// without their wall-time fields (wall_time_s, time_s, run); the step manifests (.steps/) and
// temporary files are not outputs. Units: none. Thread-safety: pure functions over files.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "test_support.hpp"

namespace qsphere::test {

/// j without the fields that hold wall times, at any depth.
inline void strip_wall_times(nlohmann::json& j) {
  if (j.is_object()) {
    for (const char* k : {"wall_time_s", "time_s", "run"}) j.erase(k);
    for (auto& [k, v] : j.items()) strip_wall_times(v);
  } else if (j.is_array()) {
    for (auto& v : j) strip_wall_times(v);
  }
}

/// Expects every output file of `one` in each of `others` with the same contents (JSON without
/// wall times) and no output file in `others` that `one` lacks; returns the files compared.
inline std::size_t expect_same_study(const std::filesystem::path& one, const std::vector<std::filesystem::path>& others) {
  namespace fs = std::filesystem;
  auto outputs = [](const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      // A temporary file (NAME.tmp.XXXXXX) that a killed run left behind is not an output.
      if (e.is_regular_file() && e.path().string().find("/.steps/") == std::string::npos &&
          e.path().filename().string().find(".tmp.") == std::string::npos)
        files.push_back(fs::relative(e.path(), dir));
    std::sort(files.begin(), files.end());
    return files;
  };
  const auto files = outputs(one);
  for (const fs::path& other : others) {
    EXPECT_EQ(outputs(other), files) << other << ": not the same files as " << one;
    for (const auto& rel : files) {
      if (!fs::exists(other / rel)) continue;  // reported above
      const std::string x = slurp(one / rel), y = slurp(other / rel);
      if (rel.extension() == ".json") {
        auto jx = nlohmann::json::parse(x), jy = nlohmann::json::parse(y);
        strip_wall_times(jx);
        strip_wall_times(jy);
        EXPECT_EQ(jx, jy) << other / rel;
      } else {
        EXPECT_TRUE(x == y) << other / rel << " differs";
      }
    }
  }
  return files.size();
}

}  // namespace qsphere::test
