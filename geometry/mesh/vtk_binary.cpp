// Compressed VTK XML data arrays (vtk_binary.hpp). Thread-safety: pure functions.
#include "geometry/mesh/vtk_binary.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace qsphere {

std::string base64(const unsigned char* b, std::size_t n) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = std::uint32_t(b[i]) << 16 | (i + 1 < n ? std::uint32_t(b[i + 1]) << 8 : 0) | (i + 2 < n ? b[i + 2] : 0);
    out += a[v >> 18 & 63];
    out += a[v >> 12 & 63];
    out += i + 1 < n ? a[v >> 6 & 63] : '=';
    out += i + 2 < n ? a[v & 63] : '=';
  }
  return out;
}

std::string vtk_compressed_array(const void* data, std::size_t bytes) {
  constexpr std::size_t kBlock = 32768;
  const auto* p = static_cast<const unsigned char*>(data);
  const std::size_t blocks = (bytes + kBlock - 1) / kBlock;
  std::vector<std::uint32_t> header = {std::uint32_t(blocks), std::uint32_t(kBlock), std::uint32_t(bytes % kBlock)};
  std::vector<unsigned char> packed;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t n = std::min(kBlock, bytes - b * kBlock);
    uLongf size = compressBound(uLong(n));
    std::vector<unsigned char> c(size);
    if (compress2(c.data(), &size, p + b * kBlock, uLong(n), Z_BEST_SPEED) != Z_OK) throw std::runtime_error("zlib compress2 failed");
    header.push_back(std::uint32_t(size));
    packed.insert(packed.end(), c.begin(), c.begin() + std::ptrdiff_t(size));
  }
  // Little-endian on every machine qsphere builds for (x86-64, aarch64); the file says so.
  static_assert(sizeof(std::uint32_t) == 4);
  std::vector<unsigned char> h(header.size() * 4);
  std::memcpy(h.data(), header.data(), h.size());
  return base64(h.data(), h.size()) + base64(packed.data(), packed.size());
}

}  // namespace qsphere
