// NRRD, MetaImage and npy readers into solid flags (every size checked against the bytes before
// an allocation, a named header line or voxel for every refusal), and the voxel solid's exact
// boundary as merged rectangles. The file's unit and frame. Thread-safety: pure functions.
#include "geometry/shape/voxel_image.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <unordered_map>

#include "geometry/base/error.hpp"
#include "geometry/base/files.hpp"

namespace qsphere {

// Named, not anonymous: the room's unity build puts the mesh readers' helpers beside these.
namespace voxel_io {

constexpr std::size_t kMaxVoxels = std::size_t(1) << 30;
constexpr std::size_t kMaxFaces = 10'000'000;

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> words(std::string_view s, const char* separators = " \t\r") {
  std::vector<std::string_view> w;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::strchr(separators, s[i])) ++i;
    std::size_t j = i;
    while (j < s.size() && !std::strchr(separators, s[j])) ++j;
    if (j > i) w.push_back(s.substr(i, j - i));
    i = j;
  }
  return w;
}

// The element types of the three formats, and how many bytes each takes.
enum class Scalar { b1, i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };
std::size_t bytes_of(Scalar t) {
  switch (t) {
    case Scalar::b1: case Scalar::i8: case Scalar::u8: return 1;
    case Scalar::i16: case Scalar::u16: return 2;
    case Scalar::i32: case Scalar::u32: case Scalar::f32: return 4;
    default: return 8;
  }
}

// One header line's refusal: "source: line N: rule".
struct Where {
  std::string source;
  [[noreturn]] void fail(std::size_t line, const std::string& rule) const {
    throw InputError(source, line ? "line " + std::to_string(line) : "", rule);
  }
};

// Element values → solid flags, fed the data's bytes in pieces (an inflated stream arrives in
// chunks; an element may straddle two). `index(e)` maps the e-th element in file order to its
// voxel (x fastest). A NaN is refused, naming the voxel.
class Decoder {
 public:
  Decoder(VoxelImage& im, Scalar t, bool big_endian, bool c_order, std::string source)
      : im_(im), t_(t), big_(big_endian), c_order_(c_order), size_(bytes_of(t)), source_(std::move(source)) {
    total_ = im.size[0] * im.size[1] * im.size[2];
  }
  std::size_t expected_bytes() const { return total_ * size_; }
  std::size_t decoded() const { return done_; }
  /// Consumes bytes; returns how many bytes past the data it was given (0 while data is due).
  std::size_t feed(const unsigned char* p, std::size_t n) {
    std::size_t used = 0;
    while (used < n && done_ < total_) {
      if (carry_n_ || n - used < size_) {
        const std::size_t take = std::min(size_ - carry_n_, n - used);
        std::memcpy(carry_ + carry_n_, p + used, take);
        carry_n_ += take, used += take;
        if (carry_n_ == size_) put(carry_), carry_n_ = 0;
        continue;
      }
      put(p + used);
      used += size_;
    }
    return n - used;
  }
  /// One element's value from text (NRRD's ascii encoding).
  void put_value(double v) {
    if (done_ < total_) set(v);
  }

 private:
  void put(const unsigned char* q) {
    unsigned char b[8];
    std::memcpy(b, q, size_);
    if (big_ != (std::endian::native == std::endian::big)) std::reverse(b, b + size_);
    double v = 0;
    switch (t_) {
      case Scalar::b1: case Scalar::u8: v = b[0]; break;
      case Scalar::i8: v = double(std::int8_t(b[0])); break;
      case Scalar::i16: { std::int16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case Scalar::u16: { std::uint16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case Scalar::i32: { std::int32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case Scalar::u32: { std::uint32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case Scalar::i64: { std::int64_t x; std::memcpy(&x, b, 8); v = x != 0; break; }
      case Scalar::u64: { std::uint64_t x; std::memcpy(&x, b, 8); v = x != 0; break; }
      case Scalar::f32: { float x; std::memcpy(&x, b, 4); v = x; break; }
      case Scalar::f64: { std::memcpy(&v, b, 8); break; }
    }
    set(v);
  }
  void set(double v) {
    if (done_ == 0) im_.solid.assign(total_, 0);  // allocated once the data is known to be there
    const std::size_t nx = im_.size[0], ny = im_.size[1], nz = im_.size[2];
    std::size_t flat = done_;
    if (c_order_) {  // element (i ny + j) nz + k, the last index fastest
      const std::size_t k = done_ % nz, j = (done_ / nz) % ny, i = done_ / (nz * ny);
      flat = i + nx * (j + ny * k);
    }
    if (std::isnan(v)) {
      const std::size_t i = flat % nx, j = (flat / nx) % ny, k = flat / (nx * ny);
      throw InputError(source_, "voxel (" + std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) + ")",
                       "is NaN (a voxel is solid where its value is not 0)");
    }
    im_.solid[flat] = v != 0;
    ++done_;
  }
  VoxelImage& im_;
  Scalar t_;
  bool big_, c_order_;
  std::size_t size_, total_ = 0, done_ = 0, carry_n_ = 0;
  unsigned char carry_[8] = {};
  std::string source_;
};

// Checks the sizes (each ≥ 1, the product at most 2³⁰) before anything is allocated from them.
void check_sizes(const VoxelImage& im, const Where& w, std::size_t line) {
  std::size_t total = 1;
  for (std::size_t s : im.size) {
    if (s == 0) w.fail(line, "every size must be at least 1");
    if (s > kMaxVoxels || total > kMaxVoxels / s)
      w.fail(line, "more than 2^30 voxels (" + std::to_string(im.size[0]) + " x " + std::to_string(im.size[1]) + " x " +
                       std::to_string(im.size[2]) + "): crop or downsample the image");
    total *= s;
  }
}

// Raw bytes: exactly the data, nothing more or less.
void decode_raw(Decoder& d, std::string_view data, const Where& w) {
  if (data.size() != d.expected_bytes())
    w.fail(0, "the data has " + std::to_string(data.size()) + " bytes where the sizes and type need " +
                  std::to_string(d.expected_bytes()));
  d.feed(reinterpret_cast<const unsigned char*>(data.data()), data.size());
}

// A gzip or zlib stream (the header detected), inflated in chunks straight into the flags; the
// inflated length must be the data's exactly. A forged size cannot allocate more than the
// stream could hold: deflate expands at most 1032:1, checked first.
void decode_compressed(Decoder& d, std::string_view data, std::size_t skip, const Where& w) {
  if ((d.expected_bytes() + skip) / 1032 > data.size() + 64)
    w.fail(0, "the compressed data (" + std::to_string(data.size()) + " bytes) is too short for the sizes and type");
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) w.fail(0, "cannot start zlib");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&z};
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  std::size_t left = data.size();
  std::vector<unsigned char> out(1 << 16);
  std::size_t extra = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    if (z.avail_in == 0) {
      const uInt take = uInt(std::min<std::size_t>(left, 1u << 30));
      z.avail_in = take;
      left -= take;
    }
    z.next_out = out.data();
    z.avail_out = uInt(out.size());
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc == Z_BUF_ERROR) w.fail(0, "the compressed data ends before its stream does (truncated)");
    if (rc != Z_OK && rc != Z_STREAM_END)
      w.fail(0, std::string("the compressed data is corrupt (zlib: ") + (z.msg ? z.msg : "error") + ")");
    std::size_t got = out.size() - z.avail_out, at = 0;
    const std::size_t s = std::min(skip, got);
    skip -= s, at += s;
    extra += d.feed(out.data() + at, got - at);
    if (extra) break;
    if (rc != Z_STREAM_END && z.avail_in == 0 && left == 0 && z.avail_out != 0)
      w.fail(0, "the compressed data ends before its stream does (truncated)");
  }
  if (extra) w.fail(0, "the inflated data is longer than the sizes and type need (" + std::to_string(d.expected_bytes()) + " bytes)");
}

// Whether the decoder got every element (after a compressed stream, which may end early).
void expect_complete(const Decoder& d, const VoxelImage& im, const Where& w) {
  if (d.decoded() != im.size[0] * im.size[1] * im.size[2])
    w.fail(0, "the data holds " + std::to_string(d.decoded()) + " voxels where the sizes need " +
                  std::to_string(im.size[0] * im.size[1] * im.size[2]));
}

// The header line at `pos` without its '\n' (or "\r\n"), `pos` moved past it.
std::string_view next_line(std::string_view text, std::size_t& pos) {
  std::size_t end = text.find('\n', pos);
  const bool last = end == std::string_view::npos;
  if (last) end = text.size();
  std::string_view l = text.substr(pos, end - pos);
  pos = last ? text.size() : end + 1;
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  return l;
}

double number(std::string_view s, const Where& w, std::size_t line, const char* what) {
  s = trim(s);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    w.fail(line, std::string(what) + " must be a number, not '" + std::string(s.substr(0, 40)) + "'");
  return v;
}

std::size_t count(std::string_view s, const Where& w, std::size_t line, const char* what) {
  s = trim(s);
  std::size_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    w.fail(line, std::string(what) + " must be a whole number, not '" + std::string(s.substr(0, 40)) + "'");
  return v;
}

void check_spacing(const Eigen::Vector3d& h, const Where& w, std::size_t line) {
  for (int a = 0; a < 3; ++a)
    if (!(std::isfinite(h[a]) && h[a] > 0)) w.fail(line, "every voxel spacing must be finite and positive");
  if ((h.array() < 1e-60).any() || (h.array() > 1e60).any()) w.fail(line, "spacings from 1e-60 to 1e60 are supported");
}

// --- NRRD (teem's format, http://teem.sourceforge.net/nrrd/format.html) ---

// The one unit of NRRD's per-axis units ("mm" "mm" "mm", quoted, a unit may hold spaces; "???"
// or "none" for an axis without one): the axes that have one must agree.
std::string axis_units(std::string_view value, const Where& w, std::size_t line, const char* field) {
  std::vector<std::string> units;
  for (std::size_t i = 0; i < value.size();) {
    if (value[i] == '"') {
      const std::size_t j = value.find('"', i + 1);
      if (j == std::string_view::npos) w.fail(line, std::string(field) + ": an unclosed quote");
      units.emplace_back(value.substr(i + 1, j - i - 1));
      i = j + 1;
    } else if (std::isspace(static_cast<unsigned char>(value[i]))) {
      ++i;
    } else {
      std::size_t j = i;
      while (j < value.size() && !std::isspace(static_cast<unsigned char>(value[j]))) ++j;
      units.emplace_back(value.substr(i, j - i));
      i = j;
    }
  }
  std::string unit;
  for (const std::string& u : units) {
    if (u.empty() || u == "???" || u == "none") continue;
    if (!unit.empty() && u != unit) w.fail(line, std::string(field) + ": the axes' units must agree ('" + unit + "', '" + u + "')");
    unit = u;
  }
  return unit;
}

std::optional<Scalar> nrrd_type(std::string t) {
  t = lower(std::string(trim(t)));
  for (const char* s : {"signed char", "int8", "int8_t"}) if (t == s) return Scalar::i8;
  for (const char* s : {"uchar", "unsigned char", "uint8", "uint8_t"}) if (t == s) return Scalar::u8;
  for (const char* s : {"short", "short int", "signed short", "signed short int", "int16", "int16_t"}) if (t == s) return Scalar::i16;
  for (const char* s : {"ushort", "unsigned short", "unsigned short int", "uint16", "uint16_t"}) if (t == s) return Scalar::u16;
  for (const char* s : {"int", "signed int", "int32", "int32_t"}) if (t == s) return Scalar::i32;
  for (const char* s : {"uint", "unsigned int", "uint32", "uint32_t"}) if (t == s) return Scalar::u32;
  for (const char* s : {"longlong", "long long", "long long int", "signed long long", "signed long long int", "int64", "int64_t"})
    if (t == s) return Scalar::i64;
  for (const char* s : {"ulonglong", "unsigned long long", "unsigned long long int", "uint64", "uint64_t"}) if (t == s) return Scalar::u64;
  if (t == "float") return Scalar::f32;
  if (t == "double") return Scalar::f64;
  return std::nullopt;
}

// "(a,b,c)" → three numbers; "none" → nullopt.
std::optional<Eigen::Vector3d> nrrd_vector(std::string_view s, const Where& w, std::size_t line) {
  s = trim(s);
  if (s == "none") return std::nullopt;
  if (s.size() < 2 || s.front() != '(' || s.back() != ')') w.fail(line, "a vector must be written (x,y,z), not '" + std::string(s.substr(0, 40)) + "'");
  const auto parts = words(s.substr(1, s.size() - 2), ",");
  if (parts.size() != 3) w.fail(line, "a vector must have 3 components (a 3-D space)");
  Eigen::Vector3d v;
  for (int a = 0; a < 3; ++a) {
    v[a] = number(parts[a], w, line, "a vector component");
    if (!std::isfinite(v[a])) w.fail(line, "a vector component must be finite");
  }
  return v;
}

VoxelImage parse_nrrd(std::string_view text, const std::string& source, const DetachedReader& detached, bool header_only_ext) {
  const Where w{source};
  VoxelImage im;
  im.format = "nrrd";
  if (text.substr(0, 7) != "NRRD000" || text.size() < 8 || text[7] < '1' || text[7] > '5')
    w.fail(1, "not a NRRD file: the first line must be NRRD0001 to NRRD0005");
  std::size_t pos = text.find('\n');
  if (pos == std::string_view::npos) w.fail(1, "the header has no fields");
  ++pos;
  std::size_t line = 1, dimension = 0, byte_skip = 0, line_skip = 0;
  bool skip_to_end = false, have_endian = false, big = false, have_sizes = false;
  std::optional<Scalar> type;
  std::string encoding, data_file;
  std::vector<std::string_view> sizes_w, spacing_w;
  std::vector<std::optional<Eigen::Vector3d>> directions;
  std::size_t sizes_line = 0, spacing_line = 0, directions_line = 0;
  bool data_attached = false;
  while (pos < text.size()) {
    const std::string_view l = next_line(text, pos);
    ++line;
    if (l.empty()) {
      data_attached = true;
      break;
    }
    if (l.front() == '#') continue;
    if (l.find(":=") != std::string_view::npos) continue;  // key/value pairs: free text
    const std::size_t colon = l.find(": ");
    if (colon == std::string_view::npos) w.fail(line, "a field must be written 'name: value'");
    const std::string field = lower(std::string(trim(l.substr(0, colon))));
    const std::string_view value = trim(l.substr(colon + 2));
    if (field == "dimension") dimension = count(value, w, line, "dimension");
    else if (field == "type") {
      type = nrrd_type(std::string(value));
      if (!type) w.fail(line, "type '" + std::string(value.substr(0, 40)) + "' is not a supported scalar type (block is not)");
    } else if (field == "sizes") sizes_w = words(value), sizes_line = line, have_sizes = true;
    else if (field == "encoding") {
      encoding = lower(std::string(value));
      if (encoding == "gz") encoding = "gzip";
      if (encoding == "text" || encoding == "txt") encoding = "ascii";
      if (encoding != "raw" && encoding != "gzip" && encoding != "ascii")
        w.fail(line, "encoding '" + encoding + "' is not supported (raw, gzip and ascii are)");
    } else if (field == "endian") {
      const std::string e = lower(std::string(value));
      if (e != "little" && e != "big") w.fail(line, "endian must be little or big");
      have_endian = true, big = e == "big";
    } else if (field == "spacings") spacing_w = words(value), spacing_line = line;
    else if (field == "space directions") {
      directions_line = line;
      directions.clear();
      std::size_t i = 0;
      while (i < value.size()) {
        while (i < value.size() && std::isspace(static_cast<unsigned char>(value[i]))) ++i;
        if (i >= value.size()) break;
        std::size_t j = value[i] == '(' ? value.find(')', i) : value.find_first_of(" \t", i);
        j = j == std::string_view::npos ? value.size() : (value[i] == '(' ? j + 1 : j);
        directions.push_back(nrrd_vector(value.substr(i, j - i), w, line));
        i = j;
      }
    } else if (field == "space origin") {
      const auto o = nrrd_vector(value, w, line);
      if (!o) w.fail(line, "space origin must be a vector");
      im.origin = *o;
    } else if (field == "space units") {
      im.unit = axis_units(value, w, line, "space units");
    } else if (field == "data file" || field == "datafile") {
      data_file = std::string(value);
      if (data_file.rfind("LIST", 0) == 0 || data_file.find('%') != std::string::npos || words(value).size() > 1)
        w.fail(line, "a data file split over several files is not supported");
    } else if (field == "byte skip") {
      if (value == "-1") skip_to_end = true;
      else byte_skip = count(value, w, line, "byte skip");
      if (byte_skip > (std::size_t(1) << 40)) w.fail(line, "byte skip must be at most 2^40");
    } else if (field == "line skip") line_skip = count(value, w, line, "line skip");
    else if (field == "axis mins" || field == "axismins" || field == "axis maxs" || field == "axismaxs") {
      // They would place the grid (with `centers`); taken as descriptive, the frame would shift.
      w.fail(line, "'" + field + "' places the grid, which is not supported: give space origin and spacings (or space directions)");
    } else if (field == "space") {
      // Which anatomical or world frame the axes name: the coordinates are taken as given.
    } else if (field == "space dimension") {
      if (count(value, w, line, "space dimension") != 3) w.fail(line, "space dimension must be 3");
    } else if (field == "units") {
      // Per-axis units (with spacings): the record's unit when space units gives none.
      const std::string u = axis_units(value, w, line, "units");
      if (im.unit.empty()) im.unit = u;
    } else if (field == "kinds" || field == "content" || field == "centers" || field == "centerings" || field == "labels" ||
               field == "min" || field == "max" || field == "old min" || field == "oldmin" ||
               field == "old max" || field == "oldmax" || field == "thicknesses" || field == "sample units" || field == "sampleunits" ||
               field == "measurement frame" || field == "number") {
      // Descriptive fields that do not place or size the voxels.
    } else
      w.fail(line, "unknown field '" + field + "'");
  }
  if (!type) w.fail(0, "the header has no type field");
  if (!have_sizes) w.fail(0, "the header has no sizes field");
  if (encoding.empty()) w.fail(0, "the header has no encoding field");
  if (dimension != sizes_w.size()) w.fail(sizes_line, "sizes must list 'dimension' numbers");
  std::vector<std::size_t> sizes;
  for (auto s : sizes_w) sizes.push_back(count(s, w, sizes_line, "a size"));
  // A 4-D image with one sample per voxel (a leading axis of size 1) is the 3-D one.
  std::size_t first = 0;
  if (dimension == 4 && sizes[0] == 1) first = 1;
  else if (dimension == 4) w.fail(sizes_line, "more than one value per voxel (a first axis of size " + std::to_string(sizes[0]) + ")");
  else if (dimension != 3) w.fail(sizes_line, "the image must be 3-D (dimension 3), not " + std::to_string(dimension) + "-D");
  for (int a = 0; a < 3; ++a) im.size[a] = sizes[first + a];
  check_sizes(im, w, sizes_line);
  if (!spacing_w.empty() && !directions.empty()) w.fail(spacing_line, "give spacings or space directions, not both");
  if (!spacing_w.empty()) {
    if (spacing_w.size() != dimension) w.fail(spacing_line, "spacings must list 'dimension' numbers");
    for (int a = 0; a < 3; ++a) {
      const std::string_view s = spacing_w[first + a];
      if (lower(std::string(s)) == "nan") w.fail(spacing_line, "a spatial axis has no spacing (nan)");
      im.spacing[a] = number(s, w, spacing_line, "a spacing");
    }
    check_spacing(im.spacing, w, spacing_line);
    im.spacing_read = true;
  } else if (!directions.empty()) {
    if (directions.size() != dimension) w.fail(directions_line, "space directions must list 'dimension' entries");
    if (first && directions[0]) w.fail(directions_line, "the per-voxel axis must have direction none");
    for (int a = 0; a < 3; ++a) {
      const auto& d = directions[first + a];
      if (!d) w.fail(directions_line, "a spatial axis has direction none");
      for (int b = 0; b < 3; ++b)
        if (b != a && (*d)[b] != 0)
          w.fail(directions_line, "the voxel grid is rotated or sheared (space directions not diagonal): resample it to the axes");
      if (!((*d)[a] > 0)) w.fail(directions_line, "an axis points backwards (a negative space direction): flip the image");
      im.spacing[a] = (*d)[a];
    }
    check_spacing(im.spacing, w, directions_line);
    im.spacing_read = true;
  }
  const std::size_t bytes = bytes_of(*type);
  if (bytes > 1 && encoding != "ascii" && !have_endian) w.fail(0, "a type of more than one byte needs the endian field");
  // The data: after the blank line, or in the file the header names (beside it).
  std::string detached_bytes;
  std::string_view data;
  if (!data_file.empty()) {
    if (!detached) w.fail(0, "the data is in another file (" + data_file + "), which cannot be read here");
    detached_bytes = detached(data_file);
    data = detached_bytes;
  } else {
    if (header_only_ext) w.fail(0, "a .nhdr header must name its data file");
    if (!data_attached) w.fail(0, "the header does not end with a blank line before the data");
    data = text.substr(pos);
  }
  for (std::size_t k = 0; k < line_skip; ++k) {
    const std::size_t nl = data.find('\n');
    if (nl == std::string_view::npos) w.fail(0, "line skip passes the end of the data");
    data.remove_prefix(nl + 1);
  }
  Decoder d(im, *type, big, false, source);
  if (encoding == "raw") {
    if (skip_to_end) {
      if (data.size() < d.expected_bytes()) w.fail(0, "the data is shorter than the sizes and type need");
      data.remove_prefix(data.size() - d.expected_bytes());
    } else {
      if (byte_skip > data.size()) w.fail(0, "byte skip passes the end of the data");
      data.remove_prefix(byte_skip);
    }
    decode_raw(d, data, w);
  } else if (encoding == "gzip") {
    if (skip_to_end) w.fail(0, "byte skip -1 is for raw data only");
    decode_compressed(d, data, byte_skip, w);
  } else {
    if (byte_skip || skip_to_end) w.fail(0, "byte skip is not for ascii data");
    // Whitespace-separated numbers; as many as there are voxels (each at least a digit and a
    // separator, checked before the flags are allocated).
    std::size_t i = 0, n = 0;
    const std::size_t total = im.size[0] * im.size[1] * im.size[2];
    if (data.size() + 1 < 2 * total) w.fail(0, "the ascii data is too short for " + std::to_string(total) + " values");
    while (true) {
      while (i < data.size() && (std::isspace(static_cast<unsigned char>(data[i])) || data[i] == ',')) ++i;
      if (i >= data.size()) break;
      std::size_t j = i;
      while (j < data.size() && !std::isspace(static_cast<unsigned char>(data[j])) && data[j] != ',') ++j;
      if (n == total) w.fail(0, "the ascii data has more values than the sizes need (" + std::to_string(total) + ")");
      d.put_value(number(data.substr(i, j - i), w, 0, "an ascii value"));
      ++n, i = j;
    }
  }
  expect_complete(d, im, w);
  return im;
}

// --- MetaImage (ITK's MetaIO, https://itk.org/Wiki/ITK/MetaIO/Documentation) ---

VoxelImage parse_metaimage(std::string_view text, const std::string& source, const DetachedReader& detached) {
  const Where w{source};
  VoxelImage im;
  im.format = "metaimage";
  std::size_t pos = 0, line = 0, ndims = 0, dims_line = 0, header_size = 0, channels = 1;
  bool header_to_end = false, have_dims = false, binary = true, compressed = false, big = false, have_data = false;
  std::optional<Scalar> type;
  std::string data_file;
  std::vector<std::string_view> dims;
  while (pos < text.size() && !have_data) {
    const std::string_view l = next_line(text, pos);
    ++line;
    if (trim(l).empty()) continue;
    const std::size_t eq = l.find('=');
    if (eq == std::string_view::npos) w.fail(line, "a header line must be written 'Key = Value'");
    const std::string key = lower(std::string(trim(l.substr(0, eq))));
    const std::string_view value = trim(l.substr(eq + 1));
    const std::string lv = lower(std::string(value));
    const auto flag = [&] {
      if (lv != "true" && lv != "false" && lv != "1" && lv != "0") w.fail(line, key + " must be True or False");
      return lv == "true" || lv == "1";
    };
    const auto vector3 = [&](const char* what) {
      const auto p = words(value);
      if (p.size() != 3) w.fail(line, std::string(what) + " must have 3 numbers (a 3-D image)");
      Eigen::Vector3d v;
      for (int a = 0; a < 3; ++a) v[a] = number(p[a], w, line, what);
      if (!v.allFinite()) w.fail(line, std::string(what) + " must be finite");
      return v;
    };
    if (key == "objecttype") {
      if (lv != "image") w.fail(line, "ObjectType must be Image");
    } else if (key == "ndims") ndims = count(value, w, line, "NDims");
    else if (key == "dimsize") dims = words(value), dims_line = line, have_dims = true;
    else if (key == "elementtype") {
      static const std::pair<const char*, Scalar> kTypes[] = {
          {"met_char", Scalar::i8},   {"met_uchar", Scalar::u8},   {"met_short", Scalar::i16},   {"met_ushort", Scalar::u16},
          {"met_int", Scalar::i32},   {"met_uint", Scalar::u32},   {"met_long", Scalar::i32},    {"met_ulong", Scalar::u32},
          {"met_long_long", Scalar::i64}, {"met_ulong_long", Scalar::u64}, {"met_float", Scalar::f32}, {"met_double", Scalar::f64}};
      for (const auto& [name, t] : kTypes)
        if (lv == name) type = t;
      if (!type) w.fail(line, "ElementType '" + std::string(value.substr(0, 40)) + "' is not a supported scalar type");
    } else if (key == "elementspacing") im.spacing = vector3("ElementSpacing"), check_spacing(im.spacing, w, line), im.spacing_read = true;
    else if (key == "elementsize") {
      // The voxels' physical extent; ElementSpacing (their pitch) places them and wins.
      const Eigen::Vector3d s = vector3("ElementSize");
      if (!im.spacing_read) im.spacing = s, check_spacing(im.spacing, w, line), im.spacing_read = true;
    } else if (key == "offset" || key == "origin" || key == "position") im.origin = vector3("Offset");
    else if (key == "transformmatrix" || key == "rotation" || key == "orientation") {
      const auto p = words(value);
      if (p.size() != 9) w.fail(line, key + " must have 9 numbers");
      for (int i = 0; i < 9; ++i)
        if (number(p[i], w, line, "a matrix entry") != (i % 4 == 0 ? 1.0 : 0.0))
          w.fail(line, "the voxel grid is rotated (TransformMatrix not the identity): resample it to the axes");
    } else if (key == "binarydata") binary = flag();
    else if (key == "binarydatabyteordermsb" || key == "elementbyteordermsb") big = flag();
    else if (key == "compresseddata") compressed = flag();
    else if (key == "elementnumberofchannels") channels = count(value, w, line, "ElementNumberOfChannels");
    else if (key == "headersize") {
      if (value == "-1") header_to_end = true;
      else header_size = count(value, w, line, "HeaderSize");
    } else if (key == "elementdatafile") {
      data_file = std::string(value);
      have_data = true;  // the last field: the data follows (LOCAL)
    } else if (key == "distanceunits") {
      im.unit = lower(std::string(value)) == "unknown" ? "" : std::string(value);
    } else if (key == "comment" || key == "objectsubtype" || key == "name" || key == "id" || key == "parentid" || key == "color" ||
               key == "elementmin" || key == "elementmax" || key == "centerofrotation" || key == "anatomicalorientation" ||
               key == "compresseddatasize" || key == "modality" || key == "acquisitiondate" || key == "formtypename" ||
               key == "elementnbits" || key == "elementtoparenttransform") {
      // Descriptive fields that do not place or size the voxels.
    } else
      w.fail(line, "unknown field '" + std::string(trim(l.substr(0, eq))) + "'");
  }
  if (!have_data) w.fail(0, "the header has no ElementDataFile (its last field)");
  if (!type) w.fail(0, "the header has no ElementType");
  if (!have_dims) w.fail(0, "the header has no DimSize");
  if (ndims != 3) w.fail(dims_line, "the image must be 3-D (NDims = 3), not " + std::to_string(ndims) + "-D");
  if (dims.size() != 3) w.fail(dims_line, "DimSize must list 3 numbers");
  for (int a = 0; a < 3; ++a) im.size[a] = count(dims[a], w, dims_line, "a size");
  check_sizes(im, w, dims_line);
  if (channels != 1) w.fail(0, "more than one value per voxel (ElementNumberOfChannels " + std::to_string(channels) + ")");
  if (!binary) w.fail(0, "only binary data (BinaryData = True) is supported");
  std::string detached_bytes;
  std::string_view data;
  if (lower(data_file) == "local") {
    data = text.substr(pos);
  } else {
    if (lower(data_file).rfind("list", 0) == 0 || data_file.find('%') != std::string::npos || words(data_file).size() > 1)
      w.fail(line, "a data file split over several files is not supported");
    if (!detached) w.fail(line, "the data is in another file (" + data_file + "), which cannot be read here");
    detached_bytes = detached(data_file);
    data = detached_bytes;
    if (header_to_end) header_size = 0;
    if (header_size > data.size()) w.fail(0, "HeaderSize passes the end of the data file");
    data.remove_prefix(header_size);
  }
  Decoder d(im, *type, big, false, source);
  if (compressed) decode_compressed(d, data, 0, w);
  else {
    if (header_to_end && data.size() > d.expected_bytes()) data.remove_prefix(data.size() - d.expected_bytes());
    decode_raw(d, data, w);
  }
  expect_complete(d, im, w);
  return im;
}

// --- numpy .npy (https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html) ---

VoxelImage parse_npy(std::string_view bytes, const std::string& source) {
  const Where w{source};
  VoxelImage im;
  im.format = "npy";
  if (bytes.size() < 10 || bytes.substr(0, 6) != std::string_view("\x93NUMPY", 6)) w.fail(0, "not a .npy file (no \\x93NUMPY magic)");
  const unsigned major = static_cast<unsigned char>(bytes[6]);
  if (major < 1 || major > 3) w.fail(0, "npy format version " + std::to_string(major) + " is not supported (1 to 3 are)");
  std::size_t header_len = 0, at = 0;
  const auto u8 = [&](std::size_t i) { return std::size_t(static_cast<unsigned char>(bytes[i])); };
  if (major == 1) header_len = u8(8) | u8(9) << 8, at = 10;
  else {
    if (bytes.size() < 12) w.fail(0, "the header is truncated");
    header_len = u8(8) | u8(9) << 8 | u8(10) << 16 | u8(11) << 24, at = 12;
  }
  if (header_len > bytes.size() - at) w.fail(0, "the header is longer than the file");
  const std::string_view h = bytes.substr(at, header_len);
  const std::string_view data = bytes.substr(at + header_len);
  // The header: a Python dict literal of 'descr', 'fortran_order' and 'shape', in any order.
  std::size_t i = 0;
  const auto ws = [&] {
    while (i < h.size() && (h[i] == ' ' || h[i] == '\n' || h[i] == '\t' || h[i] == '\r')) ++i;
  };
  const auto expect = [&](char c, const char* what) {
    ws();
    if (i >= h.size() || h[i] != c) w.fail(0, std::string("the header's dict is malformed (expected ") + what + ")");
    ++i;
  };
  const auto string = [&] {
    ws();
    if (i >= h.size() || (h[i] != '\'' && h[i] != '"')) w.fail(0, "the header's dict is malformed (expected a string)");
    const char q = h[i++];
    const std::size_t j = h.find(q, i);
    if (j == std::string_view::npos) w.fail(0, "the header's dict is malformed (an unclosed string)");
    const std::string s(h.substr(i, j - i));
    i = j + 1;
    return s;
  };
  std::string descr;
  std::optional<bool> fortran;
  std::vector<std::size_t> shape;
  bool have_shape = false;
  expect('{', "{");
  while (true) {
    ws();
    if (i < h.size() && h[i] == '}') break;
    const std::string key = string();
    expect(':', ":");
    ws();
    if (key == "descr") descr = string();
    else if (key == "fortran_order") {
      if (h.substr(i, 4) == "True") fortran = true, i += 4;
      else if (h.substr(i, 5) == "False") fortran = false, i += 5;
      else w.fail(0, "fortran_order must be True or False");
    } else if (key == "shape") {
      expect('(', "( of the shape");
      have_shape = true;
      while (true) {
        ws();
        if (i < h.size() && h[i] == ')') break;
        std::size_t j = i;
        while (j < h.size() && std::isdigit(static_cast<unsigned char>(h[j]))) ++j;
        if (j == i) w.fail(0, "the shape must be a tuple of whole numbers");
        shape.push_back(count(h.substr(i, j - i), w, 0, "a shape entry"));
        i = j;
        ws();
        if (i < h.size() && h[i] == ',') ++i;
      }
      ++i;
    } else
      w.fail(0, "the header's dict has an unknown key '" + key.substr(0, 40) + "'");
    ws();
    if (i < h.size() && h[i] == ',') ++i;
  }
  if (descr.empty() || !fortran || !have_shape) w.fail(0, "the header must give descr, fortran_order and shape");
  if (shape.size() != 3) w.fail(0, "the array must be 3-D, not of shape with " + std::to_string(shape.size()) + " axes");
  // descr: a byte order ('<', '>', '|', '=') and a kind with its size.
  if (descr.size() < 3) w.fail(0, "dtype '" + descr + "' is not a supported scalar type");
  const char order = descr[0];
  const std::string kind = descr.substr(1);
  if (order != '<' && order != '>' && order != '|' && order != '=') w.fail(0, "dtype '" + descr + "' has no byte order");
  static const std::pair<const char*, Scalar> kKinds[] = {{"b1", Scalar::b1},  {"i1", Scalar::i8},  {"u1", Scalar::u8},
                                                          {"i2", Scalar::i16}, {"u2", Scalar::u16}, {"i4", Scalar::i32},
                                                          {"u4", Scalar::u32}, {"i8", Scalar::i64}, {"u8", Scalar::u64},
                                                          {"f4", Scalar::f32}, {"f8", Scalar::f64}};
  std::optional<Scalar> type;
  for (const auto& [name, t] : kKinds)
    if (kind == name) type = t;
  if (!type) w.fail(0, "dtype '" + descr + "' is not a supported scalar type (bool, integers, float32, float64)");
  for (int a = 0; a < 3; ++a) im.size[a] = shape[a];
  check_sizes(im, w, 0);
  Decoder d(im, *type, order == '>', !*fortran, source);
  decode_raw(d, data, w);
  return im;
}


}  // namespace voxel_io



bool is_voxel_extension(const std::string& e) {
  return e == ".nrrd" || e == ".nhdr" || e == ".mha" || e == ".mhd" || e == ".npy";
}

VoxelImage parse_voxel_image(std::string_view bytes, const std::string& extension, const std::string& source,
                             const DetachedReader& detached) {
  const std::string e = voxel_io::lower(extension);
  if (e == ".nrrd" || e == ".nhdr") return voxel_io::parse_nrrd(bytes, source, detached, e == ".nhdr");
  if (e == ".mha" || e == ".mhd") return voxel_io::parse_metaimage(bytes, source, detached);
  if (e == ".npy") return voxel_io::parse_npy(bytes, source);
  throw InputError(source, "", "not a voxel image: the extension must be .nrrd, .nhdr, .mha, .mhd or .npy");
}

VoxelImage read_voxel_image(const std::string& path) {
  const std::string e = file_extension(path);
  if (!is_voxel_extension(e)) throw InputError(path, "", "not a voxel image: the extension must be .nrrd, .nhdr, .mha, .mhd or .npy");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const DetachedReader beside = [&](const std::string& name) {
    const std::filesystem::path p = std::filesystem::path(name).is_absolute() ? std::filesystem::path(name) : dir / name;
    return read_text(p.string());
  };
  return parse_voxel_image(read_text(path), e, path, beside);
}

SolidMesh voxel_solid_mesh(const VoxelImage& im, const std::string& source) {
  const std::array<std::size_t, 3> n = im.size;
  if (n[0] == 0 || n[1] == 0 || n[2] == 0 || n[0] > voxel_io::kMaxVoxels || n[1] > voxel_io::kMaxVoxels / n[0] || n[2] > voxel_io::kMaxVoxels / (n[0] * n[1]))
    throw InputError(source, "", "the image must have 1 to 2^30 voxels");
  if (im.solid.size() != n[0] * n[1] * n[2]) throw InputError(source, "", "the image's flags do not match its sizes");
  const auto flat = [&](std::size_t i, std::size_t j, std::size_t k) { return i + n[0] * (j + n[1] * k); };
  // solid at integer voxel coordinates c (outside the image: empty)
  const auto at = [&](const std::array<long, 3>& c) {
    for (int a = 0; a < 3; ++a)
      if (c[a] < 0 || c[a] >= long(n[a])) return false;
    return im.solid[flat(std::size_t(c[0]), std::size_t(c[1]), std::size_t(c[2]))] != 0;
  };
  if (!im.origin.allFinite()) throw InputError(source, "origin", "must be finite");
  {
    const Eigen::Vector3d half = 0.5 * im.spacing, lo = im.origin - half;
    const Eigen::Vector3d hi = im.origin + im.spacing.cwiseProduct(Eigen::Vector3d(double(n[0]), double(n[1]), double(n[2]))) - half;
    check_solid_extent(lo.cwiseMin(hi), lo.cwiseMax(hi), source, "origin and spacing", "image");
  }
  const std::size_t solid_count = im.solid.size() - std::size_t(std::count(im.solid.begin(), im.solid.end(), std::uint8_t(0)));
  if (solid_count == 0) throw InputError(source, "", "no voxel is solid (a voxel is solid where its value is not 0)");
  // The faces first counted, so a noisy image is refused before its mesh is built.
  std::size_t faces = 0;
  for (int a = 0; a < 3; ++a)
    for (std::size_t k = 0; k < n[2]; ++k)
      for (std::size_t j = 0; j < n[1]; ++j)
        for (std::size_t i = 0; i < n[0]; ++i) {
          std::array<long, 3> c{long(i), long(j), long(k)};
          const bool s = im.solid[flat(i, j, k)] != 0;
          c[a] -= 1;
          if (s != at(c)) ++faces;
          if (c[a] + 2 == long(n[a]) && s) ++faces;  // the image's far side
        }
  if (faces > voxel_io::kMaxFaces)
    throw InputError(source, "", "the solid's boundary has " + std::to_string(faces) +
                                     " voxel faces, more than 10^7: smooth, crop or downsample the image");
  SolidMesh m;
  std::unordered_map<std::uint64_t, std::uint32_t> ids;
  const auto vertex = [&](const std::array<std::size_t, 3>& g) {  // a grid corner (0 … n per axis)
    const std::uint64_t key = (std::uint64_t(g[0]) * (n[1] + 1) + g[1]) * (n[2] + 1) + g[2];
    const auto [it, added] = ids.try_emplace(key, std::uint32_t(m.vertices.size()));
    if (added) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) p[a] = im.origin[a] + (double(g[a]) - 0.5) * im.spacing[a];
      m.vertices.push_back(p);
    }
    return it->second;
  };
  // Per axis a and plane s (between voxels s − 1 and s along a), the faces looking +a and −a,
  // merged greedily: a run along u, then grown along v while the whole run continues.
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;  // e_u × e_v = e_a
    const std::size_t nu = n[u], nv = n[v];
    std::vector<std::int8_t> mask(nu * nv);
    for (std::size_t s = 0; s <= n[a]; ++s) {
      for (std::size_t jv = 0; jv < nv; ++jv)
        for (std::size_t iu = 0; iu < nu; ++iu) {
          std::array<long, 3> lo{}, hi{};
          lo[a] = long(s) - 1, hi[a] = long(s);
          lo[u] = hi[u] = long(iu), lo[v] = hi[v] = long(jv);
          const bool below = at(lo), above = at(hi);
          mask[iu + nu * jv] = std::int8_t(below == above ? 0 : below ? 1 : -1);  // +1: faces +a
        }
      for (std::size_t jv = 0; jv < nv; ++jv)
        for (std::size_t iu = 0; iu < nu; ++iu) {
          const std::int8_t sign = mask[iu + nu * jv];
          if (!sign) continue;
          std::size_t w = 1, h = 1;
          while (iu + w < nu && mask[iu + w + nu * jv] == sign) ++w;
          for (bool grow = true; grow && jv + h < nv;) {
            for (std::size_t x = iu; x < iu + w; ++x)
              if (mask[x + nu * (jv + h)] != sign) grow = false;
            if (grow) ++h;
          }
          for (std::size_t y = jv; y < jv + h; ++y)
            for (std::size_t x = iu; x < iu + w; ++x) mask[x + nu * y] = 0;
          const auto corner = [&](std::size_t cu, std::size_t cv) {
            std::array<std::size_t, 3> g{};
            g[a] = s, g[u] = cu, g[v] = cv;
            return vertex(g);
          };
          const std::uint32_t c00 = corner(iu, jv), c10 = corner(iu + w, jv), c11 = corner(iu + w, jv + h), c01 = corner(iu, jv + h);
          if (sign > 0) m.triangles.push_back({c00, c10, c11}), m.triangles.push_back({c00, c11, c01});
          else m.triangles.push_back({c00, c11, c10}), m.triangles.push_back({c00, c01, c11});
        }
    }
  }
  // Pieces (solid, 26-connected: a shared face, edge or corner joins the closed voxels) and
  // cavities (empty, 6-connected, not reaching the border: the complement's pairing).
  // Breadth first: the queue holds a front (a compact solid's is O(n²) voxels), where a
  // depth-first stack could hold most of the image.
  std::vector<std::uint8_t> seen(im.solid.size(), 0);
  std::deque<std::uint32_t> stack;  // 2³⁰ voxels at most: 32-bit indices
  const auto fill = [&](std::size_t start, bool solid, bool corners) {
    bool border = false;
    stack.assign(1, std::uint32_t(start));
    seen[start] = 1;
    while (!stack.empty()) {
      const std::size_t f = stack.front();
      stack.pop_front();
      const long i = long(f % n[0]), j = long((f / n[0]) % n[1]), k = long(f / (n[0] * n[1]));
      for (long dk = -1; dk <= 1; ++dk)
        for (long dj = -1; dj <= 1; ++dj)
          for (long di = -1; di <= 1; ++di) {
            const int steps = (di != 0) + (dj != 0) + (dk != 0);
            if (steps == 0 || (!corners && steps > 1)) continue;
            const long x = i + di, y = j + dj, z = k + dk;
            if (x < 0 || y < 0 || z < 0 || x >= long(n[0]) || y >= long(n[1]) || z >= long(n[2])) {
              border = true;
              continue;
            }
            const std::size_t g = flat(std::size_t(x), std::size_t(y), std::size_t(z));
            if (seen[g] || (im.solid[g] != 0) != solid) continue;
            seen[g] = 1;
            stack.push_back(std::uint32_t(g));
          }
    }
    return border;
  };
  for (std::size_t f = 0; f < im.solid.size(); ++f)
    if (!seen[f] && im.solid[f]) fill(f, true, true), ++m.components;
  for (std::size_t f = 0; f < im.solid.size(); ++f)
    if (!seen[f] && !im.solid[f] && !fill(f, false, false)) ++m.cavities;
  return m;
}

void set_voxel_size(VoxelImage& im, const std::optional<Eigen::Vector3d>& voxel_size, const std::string& source) {
  if (voxel_size) {
    for (int a = 0; a < 3; ++a)
      if (!(std::isfinite((*voxel_size)[a]) && (*voxel_size)[a] > 0))
        throw InputError("--voxel-size", "", "every side must be finite and positive");
    if (im.spacing_read && ((*voxel_size - im.spacing).array().abs() > 1e-9 * im.spacing.array()).any()) {
      char b[200];
      std::snprintf(b, sizeof b, "the file states voxel sides %.9g %.9g %.9g; --voxel-size %.9g %.9g %.9g contradicts them "
                    "(leave it out to use the file's)", im.spacing.x(), im.spacing.y(), im.spacing.z(), voxel_size->x(),
                    voxel_size->y(), voxel_size->z());
      throw InputError(source, "spacing", b);
    }
    im.spacing = *voxel_size;
    voxel_io::check_spacing(im.spacing, voxel_io::Where{"--voxel-size"}, 0);
  } else if (!im.spacing_read) {
    throw InputError(source, "spacing", "the file states no voxel size: give --voxel-size (the voxel's side in the length "
                                        "unit wanted; 1 for voxel units)");
  }
}

}  // namespace qsphere
