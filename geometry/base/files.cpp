// Atomic file output and whole-file input (geometry/base/files.hpp). Thread-safety: pure functions
// of the file system (two writers of one path race as any two renames do).
#include "geometry/base/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "geometry/base/error.hpp"

namespace qsphere {

namespace {
void write_all(int fd, const std::string& content, const std::string& path) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w <= 0) throw InputError(path, "", std::string("write failed: ") + std::strerror(errno));
    p += w;
    left -= static_cast<std::size_t>(w);
  }
}
// Mode 0666 less the umask, then fsync: a temporary file made complete before it is renamed.
void finish_file(int fd, const std::string& path) {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0 || ::fsync(fd) != 0)
    throw InputError(path, "", std::string("cannot finish the file: ") + std::strerror(errno));
}
}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  const auto st = fs::status(target, ec);
  if (!ec && fs::exists(st) && !fs::is_regular_file(st)) {
    if (fs::is_directory(st)) throw InputError(path, "", "is a directory");
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC);
    if (fd < 0) throw InputError(path, "", std::string("cannot open: ") + std::strerror(errno));
    try {
      write_all(fd, content, path);
    } catch (...) {
      ::close(fd);
      throw;
    }
    ::close(fd);
    return;
  }
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // Built by appends: GCC 12 flags `"." + string` with a false -Wrestrict positive.
  std::string name = ".";
  name += target.filename().string();
  name += ".tmp.XXXXXX";
  std::string tmpl = (dir / name).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0)
    throw InputError(path, "", "cannot create a temporary file in " + dir.string() + ": " +
                                   std::strerror(errno));
  try {
    write_all(fd, content, path);
    finish_file(fd, path);
  } catch (...) {
    ::close(fd);
    ::unlink(tmpl.c_str());
    throw;
  }
  if (::close(fd) != 0 || std::rename(tmpl.c_str(), path.c_str()) != 0) {
    ::unlink(tmpl.c_str());
    throw InputError(path, "", "cannot move the finished file into place");
  }
}

void write_files_atomic(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool created = fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "", "cannot create the directory: " + ec.message());
  std::vector<std::pair<std::string, std::string>> staged;  // temporary → target
  auto discard = [&] {
    for (const auto& [tmp, target] : staged) ::unlink(tmp.c_str());
    if (created) fs::remove(dir, ec);  // only if still empty: nothing of ours is left in it
  };
  try {
    for (const auto& [name, content] : files) {
      const std::string path = (fs::path(dir) / name).string();
      std::string tmpl = (fs::path(dir) / ("." + name + ".tmp.XXXXXX")).string();
      const int fd = ::mkstemp(tmpl.data());
      if (fd < 0) throw InputError(path, "", "cannot create a temporary file in " + dir + ": " + std::strerror(errno));
      staged.push_back({tmpl, path});
      try {
        write_all(fd, content, path);
        finish_file(fd, path);
      } catch (...) {
        ::close(fd);
        throw;
      }
      if (::close(fd) != 0) throw InputError(path, "", std::string("cannot finish the file: ") + std::strerror(errno));
    }
  } catch (...) {
    discard();
    throw;
  }
  for (const auto& [tmp, target] : staged)
    if (std::rename(tmp.c_str(), target.c_str()) != 0) {
      discard();
      throw InputError(target, "", "cannot move the finished file into place");
    }
}

std::string file_extension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string read_text(const std::string& path) {
  if (path == "-") {
    std::ostringstream s;
    s << std::cin.rdbuf();
    return s.str();
  }
  if (std::filesystem::is_directory(path)) throw InputError(path, "", "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file for reading");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace qsphere
