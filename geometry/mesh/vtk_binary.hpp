// VTK XML inline binary data arrays, zlib-compressed (vtkZLibDataCompressor, UInt32 headers):
// what ParaView reads from `<DataArray format="binary">` in a file whose VTKFile element names the
// compressor. Units: bytes. Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace qsphere {

/// Standard base64 (RFC 4648, with '=' padding) of `bytes`.
std::string base64(const unsigned char* bytes, std::size_t n);

/// The text of one compressed inline data array: the header [blocks, block size, last partial
/// block size, compressed size of each block] (UInt32, little-endian) in base64, then the
/// compressed blocks in base64, as VTK writes them. Blocks of 32 KiB.
std::string vtk_compressed_array(const void* data, std::size_t bytes);

template <class T>
std::string vtk_compressed_array(const std::vector<T>& v) {
  return vtk_compressed_array(v.data(), v.size() * sizeof(T));
}

}  // namespace qsphere
