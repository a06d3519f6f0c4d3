// Whole files: atomic output (a temporary beside the target, synced and renamed into place, so a
// failed or interrupted run leaves nothing half-written) and whole-file input. Thread-safety: pure
// functions of the file system.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace qsphere {

/// Writes `content` to a temporary file beside `path`, syncs it and renames it into place, so
/// `path` is either untouched or complete. A target that exists and is not a regular file (a
/// device, a pipe, /dev/stdout) is written in place instead. Mode 0666 less the umask. Throws
/// InputError naming `path` when it cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);

/// Writes the files (name, content) into `dir` all or none: each goes to a temporary file first,
/// and only when every one is complete are they renamed into place; on failure the temporaries
/// are removed, and `dir` too if this call created it. Throws InputError naming the file.
void write_files_atomic(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files);

/// The extension of the path's last component, lower case with its dot (".stl"; "" when none).
std::string file_extension(const std::string& path);

/// Reads a whole file ("-" for stdin). Throws InputError naming `path` when it cannot be read.
std::string read_text(const std::string& path);

}  // namespace qsphere
