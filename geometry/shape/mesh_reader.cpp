// STL, OBJ, OFF and PLY readers into polygons: strict numbers, bounded counts, a named line or
// element for every refusal. The file's unit and frame. Thread-safety: pure functions.
#include "geometry/shape/mesh_reader.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "geometry/base/error.hpp"
#include "geometry/base/files.hpp"

namespace qsphere {

namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Whitespace-separated tokens of a text, with the line each is on.
class Tokens {
 public:
  Tokens(std::string_view text, std::string source) : t_(text), source_(std::move(source)) {}
  /// The next token on any line ("" at the end), skipping `comment`-to-end-of-line.
  std::string_view next(char comment = 0) {
    skip(comment, true);
    return word();
  }
  /// The next token on the current line ("" at its end).
  std::string_view on_line(char comment = 0) {
    skip(comment, false);
    return word();
  }
  void skip_line() {
    while (i_ < t_.size() && t_[i_] != '\n') ++i_;
  }
  bool at_end(char comment = 0) {
    skip(comment, true);
    return i_ >= t_.size();
  }
  std::size_t line() const { return line_; }
  std::size_t remaining() const { return t_.size() - i_; }
  [[noreturn]] void fail(const std::string& rule) const { throw InputError(source_, "line " + std::to_string(line_), rule); }
  double number(std::string_view w, const char* what) const {
    double v = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail(std::string(what) + " must be a number, not '" + std::string(w.substr(0, 40)) + "'");
    if (!std::isfinite(v)) fail(std::string(what) + " must be finite");
    return v;
  }
  long long integer(std::string_view w, const char* what) const {
    long long v = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail(std::string(what) + " must be an integer, not '" + std::string(w.substr(0, 40)) + "'");
    return v;
  }

 private:
  void skip(char comment, bool newlines) {
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (c == '\n') {
        if (!newlines) return;
        ++line_;
        ++i_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++i_;
      } else if (comment && c == comment) {
        skip_line();
      } else {
        return;
      }
    }
  }
  std::string_view word() {
    const std::size_t s = i_;
    while (i_ < t_.size() && !std::isspace(static_cast<unsigned char>(t_[i_]))) ++i_;
    return t_.substr(s, i_ - s);
  }
  std::string_view t_;
  std::string source_;
  std::size_t i_ = 0, line_ = 1;
};

// A count from a header, refused when the rest of the file cannot hold that many items of at
// least `bytes_each` bytes (so no allocation follows from a forged count).
std::size_t bounded_count(long long n, std::size_t bytes_each, std::size_t remaining, const std::string& what,
                          const std::function<void(const std::string&)>& fail) {
  if (n < 0) fail(what + " count must be >= 0");
  if (std::uint64_t(n) > remaining / std::max<std::size_t>(1, bytes_each))
    fail(what + " count " + std::to_string(n) + " is more than the " + std::to_string(remaining) + " bytes left can hold");
  return std::size_t(n);
}

// ---------------------------------------------------------------- STL
PolygonSoup parse_stl(std::string_view text, const std::string& source) {
  PolygonSoup s;
  if (text.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, text.data() + 80, 4);
    if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
    // The size decides, unless the file reads as ASCII STL throughout ('solid' first and
    // 'endsolid' in its last kilobyte): an ASCII file can have a binary-looking size.
    const bool ascii_like = text.substr(0, 5) == "solid" &&
                            text.substr(text.size() > 1024 ? text.size() - 1024 : 0).find("endsolid") != std::string_view::npos;
    if (84 + 50 * std::uint64_t(n) == text.size() && !ascii_like) {
      s.vertices.reserve(3 * std::size_t(n));
      for (std::uint32_t f = 0; f < n; ++f) {
        const char* p = text.data() + 84 + 50 * std::size_t(f) + 12;  // after the normal
        std::vector<std::uint32_t> face;
        for (int v = 0; v < 3; ++v) {
          Eigen::Vector3d x;
          for (int c = 0; c < 3; ++c) {
            std::uint32_t bits;
            std::memcpy(&bits, p + 12 * v + 4 * c, 4);
            if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
            x[c] = double(std::bit_cast<float>(bits));
          }
          if (!x.allFinite()) throw InputError(source, "facet " + std::to_string(f), "coordinates must be finite");
          face.push_back(std::uint32_t(s.vertices.size()));
          s.vertices.push_back(x);
        }
        s.faces.push_back(std::move(face));
        s.face_entry.push_back("facet " + std::to_string(f));
      }
      return s;
    }
  }
  Tokens t(text, source);
  if (lower(std::string(t.next())) != "solid") {
    if (text.size() >= 84) {
      std::uint32_t n = 0;
      std::memcpy(&n, text.data() + 80, 4);
      if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
      throw InputError(source, "", "neither ASCII STL (no 'solid' first) nor binary STL (" + std::to_string(text.size()) +
                                       " bytes, where a count of " + std::to_string(n) + " facets needs " +
                                       std::to_string(84 + 50 * std::uint64_t(n)) + ")");
    }
    throw InputError(source, "", "not an STL file: an ASCII STL starts with 'solid', a binary one has at least 84 bytes");
  }
  t.skip_line();  // the solid's name
  auto expect = [&](const char* word) {
    const std::string w = lower(std::string(t.next()));
    if (w != word) t.fail(std::string("expected '") + word + "', found '" + w.substr(0, 40) + "'");
  };
  bool ended = false;
  while (!t.at_end()) {
    const std::string w = lower(std::string(t.next()));
    if (w == "endsolid") {
      t.skip_line();
      ended = true;
      if (t.at_end()) break;
      expect("solid");  // several solids in one file
      t.skip_line();
      ended = false;
      continue;
    }
    if (w != "facet") t.fail("expected 'facet' or 'endsolid', found '" + w.substr(0, 40) + "'");
    const std::size_t f = s.faces.size(), facet_line = t.line();
    t.skip_line();  // normal nx ny nz: the vertex order decides the orientation
    expect("outer");
    expect("loop");
    std::vector<std::uint32_t> face;
    for (int v = 0; v < 3; ++v) {
      expect("vertex");
      Eigen::Vector3d x;
      for (int c = 0; c < 3; ++c) x[c] = t.number(t.on_line(), "a vertex coordinate");
      face.push_back(std::uint32_t(s.vertices.size()));
      s.vertices.push_back(x);
    }
    const std::string end = lower(std::string(t.next()));
    if (end == "vertex") t.fail("a facet has exactly 3 vertices");
    if (end != "endloop") t.fail("expected 'endloop', found '" + end.substr(0, 40) + "'");
    expect("endfacet");
    s.faces.push_back(std::move(face));
    s.face_entry.push_back("facet " + std::to_string(f) + " (line " + std::to_string(facet_line) + ")");
  }
  if (!ended) throw InputError(source, "line " + std::to_string(t.line()), "the file ends before 'endsolid'");
  return s;
}

// ---------------------------------------------------------------- OBJ
PolygonSoup parse_obj(std::string_view text, const std::string& source) {
  PolygonSoup s;
  Tokens t(text, source);
  while (!t.at_end('#')) {
    const std::string_view w = t.next('#');
    const std::size_t line = t.line();
    if (w == "v") {
      Eigen::Vector3d x;
      for (int c = 0; c < 3; ++c) x[c] = t.number(t.on_line('#'), "a vertex coordinate");
      // Then nothing, a weight w (x y z w), or a colour (x y z r g b, a common extension).
      std::vector<double> more;
      for (std::string_view w2 = t.on_line('#'); !w2.empty(); w2 = t.on_line('#')) {
        if (more.size() == 3) t.fail("a vertex has 3 coordinates and a weight or an r g b colour");
        more.push_back(t.number(w2, "a vertex's weight or colour"));
      }
      if (more.size() == 2) t.fail("a vertex has 3 coordinates and a weight or an r g b colour");
      if (more.size() == 1) {
        if (more[0] == 0) t.fail("the vertex weight w must not be 0");
        x /= more[0];
        if (!x.allFinite()) t.fail("the vertex divided by its weight w is not finite");
      }
      s.vertices.push_back(x);
    } else if (w == "f") {
      std::vector<std::uint32_t> face;
      for (std::string_view r = t.on_line('#'); !r.empty(); r = t.on_line('#')) {
        const std::string_view iv = r.substr(0, r.find('/'));
        const long long i = t.integer(iv, "a face's vertex index");
        const long long n = (long long)s.vertices.size();
        const long long k = i > 0 ? i - 1 : n + i;  // negative: relative to the vertices so far
        if (i == 0 || k < 0 || k >= n)
          t.fail("vertex index " + std::to_string(i) + " out of range (" + std::to_string(n) + " vertices so far)");
        face.push_back(std::uint32_t(k));
      }
      s.face_entry.push_back("face " + std::to_string(s.faces.size()) + " (line " + std::to_string(line) + ")");
      s.faces.push_back(std::move(face));
    } else if (w == "vt" || w == "vn" || w == "vp" || w == "g" || w == "o" || w == "s" || w == "mtllib" || w == "usemtl") {
      t.skip_line();  // texture, normals, groups, smoothing, materials: not the surface's shape
    } else if (w == "l" || w == "p" || w == "curv" || w == "curv2" || w == "surf" || w == "cstype") {
      t.fail("'" + std::string(w) + "' (points, lines, free-form geometry) is not a triangle or polygon face");
    } else {
      t.fail("unknown statement '" + std::string(w.substr(0, 40)) + "'");
    }
  }
  return s;
}

// ---------------------------------------------------------------- OFF
PolygonSoup parse_off(std::string_view text, const std::string& source) {
  PolygonSoup s;
  Tokens t(text, source);
  const std::string_view head = t.next('#');
  if (head != "OFF" && head != "COFF" && head != "NOFF" && head != "CNOFF")
    throw InputError(source, "line 1", "an OFF file starts with 'OFF' (or COFF, NOFF, CNOFF), not '" + std::string(head.substr(0, 40)) + "'");
  auto fail = [&](const std::string& r) { t.fail(r); };
  const long long nv = t.integer(t.next('#'), "the vertex count"), nf = t.integer(t.next('#'), "the face count");
  t.integer(t.next('#'), "the edge count");
  s.vertices.resize(bounded_count(nv, 6, t.remaining(), "the vertex", fail));
  for (auto& x : s.vertices) {
    for (int c = 0; c < 3; ++c) x[c] = t.number(t.next('#'), "a vertex coordinate");
    t.skip_line();  // normals or colours after the position
  }
  const std::size_t faces = bounded_count(nf, 8, t.remaining(), "the face", fail);
  for (std::size_t f = 0; f < faces; ++f) {
    const long long k = t.integer(t.next('#'), "a face's vertex count");
    const std::size_t line = t.line();
    std::vector<std::uint32_t> face(bounded_count(k, 2, t.remaining(), "a face's vertex", fail));
    for (auto& i : face) {
      const long long v = t.integer(t.on_line('#'), "a face's vertex index");
      if (v < 0 || v >= nv) t.fail("vertex index " + std::to_string(v) + " out of range (" + std::to_string(nv) + " vertices)");
      i = std::uint32_t(v);
    }
    t.skip_line();  // a colour after the indices
    s.faces.push_back(std::move(face));
    s.face_entry.push_back("face " + std::to_string(f) + " (line " + std::to_string(line) + ")");
  }
  if (!t.at_end('#')) t.fail("more data than the header's counts");
  return s;
}

// ---------------------------------------------------------------- PLY
enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };
std::optional<PlyType> ply_type(std::string_view w) {
  if (w == "char" || w == "int8") return PlyType::i8;
  if (w == "uchar" || w == "uint8") return PlyType::u8;
  if (w == "short" || w == "int16") return PlyType::i16;
  if (w == "ushort" || w == "uint16") return PlyType::u16;
  if (w == "int" || w == "int32") return PlyType::i32;
  if (w == "uint" || w == "uint32") return PlyType::u32;
  if (w == "float" || w == "float32") return PlyType::f32;
  if (w == "double" || w == "float64") return PlyType::f64;
  return std::nullopt;
}
std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::i8: case PlyType::u8: return 1;
    case PlyType::i16: case PlyType::u16: return 2;
    case PlyType::i32: case PlyType::u32: case PlyType::f32: return 4;
    case PlyType::f64: return 8;
  }
  return 1;
}
struct PlyProperty {
  std::string name;
  PlyType type = PlyType::f32;
  bool list = false;
  PlyType count_type = PlyType::u8;
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

PolygonSoup parse_ply(std::string_view text, const std::string& source) {
  // The header ends at a line that is 'end_header' (not the words inside a comment).
  std::size_t end = std::string_view::npos;
  for (std::size_t at = text.find("end_header"); at != std::string_view::npos; at = text.find("end_header", at + 1))
    if (at > 0 && text[at - 1] == '\n') {
      end = at;
      break;
    }
  if (text.substr(0, 3) != "ply" || end == std::string_view::npos)
    throw InputError(source, "line 1", "a PLY file starts with 'ply' and has a header ending in 'end_header'");
  std::size_t body = text.find('\n', end);
  body = body == std::string_view::npos ? text.size() : body + 1;
  Tokens h(text.substr(0, body), source);
  h.next();  // ply
  enum { ascii, le, be } format = ascii;
  bool have_format = false;
  std::vector<PlyElement> elements;
  auto fail = [&](const std::string& r) { h.fail(r); };
  for (std::string_view w = h.next(); w != "end_header"; w = h.next()) {
    if (w.empty()) h.fail("the header ends before 'end_header'");
    if (w == "comment" || w == "obj_info") {
      h.skip_line();
    } else if (w == "format") {
      const std::string_view f = h.on_line();
      if (f == "ascii") format = ascii;
      else if (f == "binary_little_endian") format = le;
      else if (f == "binary_big_endian") format = be;
      else h.fail("unknown format '" + std::string(f.substr(0, 40)) + "'");
      if (h.on_line() != "1.0") h.fail("PLY version must be 1.0");
      have_format = true;
    } else if (w == "element") {
      PlyElement e;
      e.name = std::string(h.on_line());
      e.count = bounded_count(h.integer(h.on_line(), "an element count"), 1, text.size() - body, "the " + e.name, fail);
      elements.push_back(std::move(e));
    } else if (w == "property") {
      if (elements.empty()) h.fail("a property before any element");
      PlyProperty p;
      const std::string_view ty = h.on_line();
      if (ty == "list") {
        p.list = true;
        const auto ct = ply_type(h.on_line()), it = ply_type(h.on_line());
        if (!ct || !it) h.fail("unknown list property type");
        p.count_type = *ct;
        p.type = *it;
      } else {
        const auto st = ply_type(ty);
        if (!st) h.fail("unknown property type '" + std::string(ty.substr(0, 40)) + "'");
        p.type = *st;
      }
      p.name = std::string(h.on_line());
      elements.back().properties.push_back(p);
    } else {
      h.fail("unknown header keyword '" + std::string(w.substr(0, 40)) + "'");
    }
  }
  if (!have_format) throw InputError(source, "header", "no 'format' line");
  const std::string_view data = text.substr(body);
  std::size_t pos = 0;
  Tokens a(data, source);
  const std::size_t header_lines = h.line();
  auto data_fail = [&](const std::string& where, const std::string& rule) -> void {
    throw InputError(source, format == ascii ? "line " + std::to_string(header_lines + a.line()) : where, rule);
  };
  // One scalar of type t, as a double (integers exactly up to 2^53).
  auto scalar = [&](PlyType t, const std::string& where) -> double {
    if (format == ascii) {
      const std::string_view w = a.next();
      if (w.empty()) data_fail(where, "the file ends inside " + where);
      double v = 0;
      const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
      if (r.ec != std::errc() || r.ptr != w.data() + w.size()) data_fail(where, "'" + std::string(w.substr(0, 40)) + "' is not a number");
      return v;
    }
    const std::size_t n = ply_size(t);
    if (pos + n > data.size()) data_fail(where, "the file ends inside " + where);
    unsigned char b[8];
    std::memcpy(b, data.data() + pos, n);
    pos += n;
    if ((format == be) != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
    switch (t) {
      case PlyType::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      case PlyType::u8: return b[0];
      case PlyType::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::f32: { float v; std::memcpy(&v, b, 4); return v; }
      case PlyType::f64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  };
  PolygonSoup s;
  bool have_vertices = false, have_faces = false;
  // Each row needs at least its scalars (binary: their sizes; ASCII: a digit and a space each):
  // counts beyond what the data can hold are refused before any row is read.
  std::size_t need = 0;
  for (const PlyElement& e : elements) {
    std::size_t row = 0;
    for (const auto& pr : e.properties) row += format == ascii ? 2 : ply_size(pr.list ? pr.count_type : pr.type);
    if (row > 0 && e.count > (data.size() - std::min(need, data.size())) / row)
      throw InputError(source, "element " + e.name, std::to_string(e.count) + " rows are more than the data can hold");
    need += row * e.count;
  }
  for (const PlyElement& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1};
    int indices = -1;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const auto& p = e.properties[i];
      if (is_vertex && !p.list && (p.name == "x" || p.name == "y" || p.name == "z")) xyz[p.name[0] - 'x'] = int(i);
      if (is_face && p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) indices = int(i);
    }
    if (is_vertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) throw InputError(source, "element vertex", "needs properties x, y and z");
      have_vertices = true;
      s.vertices.resize(e.count);
    }
    if (is_face) {
      if (indices < 0) throw InputError(source, "element face", "needs a list property vertex_indices");
      have_faces = true;
    }
    if (e.properties.empty()) continue;  // rows of nothing (the vertex and face checks are above)
    for (std::size_t r = 0; r < e.count; ++r) {
      const std::string where = e.name + " " + std::to_string(r);
      std::vector<std::uint32_t> face;
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const auto& p = e.properties[i];
        if (p.list) {
          const double n = scalar(p.count_type, where);
          if (!(n >= 0) || n != std::floor(n)) data_fail(where, "a list count must be an integer >= 0");
          const std::size_t remaining = format == ascii ? a.remaining() : data.size() - pos;
          if (n > double(remaining / (format == ascii ? 2 : ply_size(p.type)))) data_fail(where, "a list count beyond the file's end");
          for (std::size_t k = 0; k < std::size_t(n); ++k) {
            const double v = scalar(p.type, where);
            if (int(i) == indices) {
              if (!(v >= 0) || v != std::floor(v) || v >= 4294967295.0) data_fail(where, "vertex index " + std::to_string(v) + " is not a valid index");
              face.push_back(std::uint32_t(v));
            }
          }
        } else {
          const double v = scalar(p.type, where);
          if (is_vertex && (int(i) == xyz[0] || int(i) == xyz[1] || int(i) == xyz[2])) {
            if (!std::isfinite(v)) data_fail(where, "coordinates must be finite");
            s.vertices[r][p.name[0] - 'x'] = v;
          }
        }
      }
      if (is_face) {
        for (auto v : face)
          if (v >= s.vertices.size())
            data_fail(where, "vertex index " + std::to_string(v) + " out of range (" + std::to_string(s.vertices.size()) + " vertices)");
        s.faces.push_back(std::move(face));
        s.face_entry.push_back("face " + std::to_string(r));
      }
    }
  }
  if (!have_vertices || !have_faces) throw InputError(source, "header", "needs elements vertex and face");
  return s;
}

}  // namespace

bool is_mesh_extension(const std::string& e) { return e == ".stl" || e == ".obj" || e == ".off" || e == ".ply"; }

PolygonSoup parse_polygon_soup(std::string_view text, const std::string& extension, const std::string& source) {
  const std::string e = lower(extension);
  if (e == ".stl") return parse_stl(text, source);
  if (e == ".obj") return parse_obj(text, source);
  if (e == ".off") return parse_off(text, source);
  if (e == ".ply") return parse_ply(text, source);
  throw InputError(source, "", "not a mesh file: the extension must be .stl, .obj, .off or .ply");
}

PolygonSoup read_polygon_soup(const std::string& path) {
  const std::string ext = file_extension(path);
  if (!is_mesh_extension(ext)) throw InputError(path, "", "not a mesh file: the extension must be .stl, .obj, .off or .ply");
  return parse_polygon_soup(read_text(path), ext, path);
}

}  // namespace qsphere
