// Where the qsphere command finds its data (scenes, particles, the paper's tables, the plotting
// scripts): QSPHERE_DATA when set; else DIR/share/qsphere/data beside an installed binary
// (DIR/bin/qsphere); else the source tree it was built from. Thread-safety: pure function.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace qsphere::cli {

/// The data folder (see above); its parent holds tools/plot_study.py.
inline std::filesystem::path data_dir() {
  namespace fs = std::filesystem;
  if (const char* e = std::getenv("QSPHERE_DATA"); e && *e) return fs::path(e);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "qsphere" / "data";
    if (fs::is_directory(installed / "scenes", ec)) return installed;
  }
  return fs::path(QSPHERE_DATA_DIR);
}

}  // namespace qsphere::cli
