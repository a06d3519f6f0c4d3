// Polygons from a file made a solid's boundary (welding, fans, the closed-manifold rules, one
// orientation, no crossing faces), and the solid's mass properties. The file's unit and frame.
// Thread-safety: pure functions.
#include "geometry/shape/solid_mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "geometry/base/error.hpp"
#include "geometry/mesh/mesh_check.hpp"
#include "geometry/mesh/triangle_measures.hpp"
#include "geometry/shape/mesh_reader.hpp"

namespace qsphere {

namespace {

std::string vec_text(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.9g, %.9g, %.9g)", v.x(), v.y(), v.z());
  return b;
}

// Bit pattern of a position, with −0 as +0 (the same point).
struct PositionKey {
  std::uint64_t b[3];
  bool operator==(const PositionKey& o) const { return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2]; }
};
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (auto x : k.b) h = (h ^ x) * 0xbf58476d1ce4e5b9ull, h ^= h >> 31;
    return std::size_t(h);
  }
};
PositionKey key_of(const Eigen::Vector3d& p) {
  PositionKey k;
  for (int i = 0; i < 3; ++i) {
    const double x = p[i] == 0 ? 0.0 : p[i];
    std::memcpy(&k.b[i], &x, sizeof x);
  }
  return k;
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

}  // namespace

SolidMesh make_solid_mesh(const PolygonSoup& soup, const std::string& source) {
  const std::size_t nv = soup.vertices.size();
  auto entry = [&](std::size_t f) { return f < soup.face_entry.size() ? soup.face_entry[f] : "face " + std::to_string(f); };
  for (std::size_t i = 0; i < nv; ++i)
    if (!soup.vertices[i].allFinite()) throw InputError(source, "vertex " + std::to_string(i), "coordinates must be finite");
  if (soup.faces.empty()) throw InputError(source, "faces", "no faces: a solid needs a closed surface");
  if (!soup.vertices.empty()) {
    Eigen::Vector3d lo = soup.vertices[0], hi = lo;
    for (const auto& v : soup.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    check_solid_extent(lo, hi, source, "vertices", "mesh");
  }
  // Weld bit-identical positions among the vertices the faces use, in order of first use.
  SolidMesh m;
  std::vector<std::uint32_t> to_new(nv, std::numeric_limits<std::uint32_t>::max());
  std::unordered_map<PositionKey, std::uint32_t, PositionHash> at;
  std::size_t used = 0;
  for (std::size_t f = 0; f < soup.faces.size(); ++f) {
    const auto& face = soup.faces[f];
    if (face.size() < 3) throw InputError(source, entry(f), "a face needs at least 3 vertices, this has " + std::to_string(face.size()));
    for (std::uint32_t i : face) {
      if (i >= nv)
        throw InputError(source, entry(f), "vertex index " + std::to_string(i) + " out of range (the file has " + std::to_string(nv) + " vertices)");
      if (to_new[i] != std::numeric_limits<std::uint32_t>::max()) continue;
      ++used;
      const auto [it, fresh] = at.try_emplace(key_of(soup.vertices[i]), std::uint32_t(m.vertices.size()));
      if (fresh) m.vertices.push_back(soup.vertices[i]);
      to_new[i] = it->second;
    }
  }
  if (used > m.vertices.size())
    m.repairs.push_back("merged " + std::to_string(used - m.vertices.size()) + " vertices at identical positions");
  if (used < nv) m.repairs.push_back("dropped " + std::to_string(nv - used) + " vertices no face uses");
  // Fans; each triangle remembers its face for messages.
  std::vector<std::uint32_t> face_of;
  std::size_t split = 0;
  for (std::size_t f = 0; f < soup.faces.size(); ++f) {
    const auto& face = soup.faces[f];
    split += face.size() > 3;
    for (std::size_t j = 1; j + 1 < face.size(); ++j) {
      m.triangles.push_back({to_new[face[0]], to_new[face[j]], to_new[face[j + 1]]});
      face_of.push_back(std::uint32_t(f));
    }
  }
  if (split) m.repairs.push_back("split " + std::to_string(split) + " polygons into triangle fans from their first vertex");
  const std::size_t nt = m.triangles.size();
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& [a, b, c] = m.triangles[t];
    if (a == b || b == c || c == a)
      throw InputError(source, entry(face_of[t]), "degenerate: a vertex repeats (at " + vec_text(m.vertices[a == b || a == c ? a : b]) + ")");
    // Relative to the triangle's own size, so a tiny mesh's products do not underflow to zero.
    const Eigen::Vector3d e1 = m.vertices[b] - m.vertices[a], e2 = m.vertices[c] - m.vertices[a];
    const double scale = std::max(e1.cwiseAbs().maxCoeff(), e2.cwiseAbs().maxCoeff());
    const Eigen::Vector3d n = (e1 / scale).cross(e2 / scale);
    if (n.isZero(0.0)) throw InputError(source, entry(face_of[t]), "degenerate: zero area (its vertices are collinear)");
  }
  // Edges: each undirected edge in exactly two triangles, traversed once each way.
  struct Directed {
    std::uint32_t lo, hi, t;
    bool forward;  // traversed lo → hi
  };
  std::vector<Directed> edges;
  edges.reserve(3 * nt);
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t u = m.triangles[t][e], v = m.triangles[t][(e + 1) % 3];
      edges.push_back({std::min(u, v), std::max(u, v), t, u < v});
    }
  std::sort(edges.begin(), edges.end(), [](const Directed& x, const Directed& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.t < y.t;
  });
  UnionFind pieces(nt);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const std::string where = "the edge " + vec_text(m.vertices[edges[i].lo]) + " – " + vec_text(m.vertices[edges[i].hi]);
    if (j - i == 1) throw InputError(source, entry(face_of[edges[i].t]), "open surface: " + where + " belongs to this face only");
    if (j - i > 2)
      throw InputError(source, entry(face_of[edges[i].t]), "non-manifold: " + where + " is shared by " + std::to_string(j - i) + " faces");
    if (edges[i].forward == edges[i + 1].forward)
      throw InputError(source, entry(face_of[edges[i + 1].t]),
                       "inconsistent orientation: this face and " + entry(face_of[edges[i].t]) + " traverse " + where + " the same way");
    pieces.join(edges[i].t, edges[i + 1].t);
    i = j;
  }
  // Vertices: the triangles around each form one fan (the link is one cycle).
  {
    std::vector<std::uint32_t> first(m.vertices.size() + 1, 0);
    for (const auto& tri : m.triangles)
      for (auto v : tri) ++first[v + 1];
    std::partial_sum(first.begin(), first.end(), first.begin());
    std::vector<std::array<std::uint32_t, 2>> link(3 * nt);  // per vertex: (from, to) of the opposite edges
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (const auto& tri : m.triangles)
      for (int e = 0; e < 3; ++e) link[fill[tri[e]]++] = {tri[(e + 1) % 3], tri[(e + 2) % 3]};
    std::unordered_map<std::uint32_t, std::uint32_t> next;
    for (std::uint32_t v = 0; v < m.vertices.size(); ++v) {
      next.clear();
      for (std::uint32_t i = first[v]; i < first[v + 1]; ++i) next[link[i][0]] = link[i][1];
      std::size_t seen = 0, cycles = 0;
      std::unordered_map<std::uint32_t, bool> visited;
      for (std::uint32_t i = first[v]; i < first[v + 1] && seen < next.size(); ++i) {
        std::uint32_t s = link[i][0];
        if (visited[s]) continue;
        ++cycles;
        for (std::uint32_t x = s; !visited[x]; x = next[x]) visited[x] = true, ++seen;
      }
      if (cycles > 1)
        throw InputError(source, "vertex at " + vec_text(m.vertices[v]),
                         "non-manifold vertex: its faces form " + std::to_string(cycles) + " separate fans");
    }
  }
  // Crossing faces (CGAL's exact predicates), before the volume tests: crossing pieces would
  // otherwise read as nested ones.
  if (triangles_self_intersect(m.vertices, m.triangles))
    throw InputError(source, "faces", "self-intersecting: two faces cross (or touch other than along a shared edge or vertex)");
  // Pieces: each encloses positive volume (outward), or all negative (reversed).
  Eigen::Vector3d lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& p : m.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d o = 0.5 * (lo + hi);
  std::vector<std::uint32_t> piece_of(nt);
  std::unordered_map<std::uint32_t, std::uint32_t> piece_index;
  for (std::uint32_t t = 0; t < nt; ++t) {
    const auto [it, fresh] = piece_index.try_emplace(pieces.find(t), std::uint32_t(piece_index.size()));
    piece_of[t] = it->second;
  }
  m.components = piece_index.size();
  std::vector<double> volume(m.components, 0.0);
  std::vector<std::uint32_t> first_triangle(m.components, std::uint32_t(nt));
  for (std::uint32_t t = 0; t < nt; ++t) {
    const auto& [a, b, c] = m.triangles[t];
    volume[piece_of[t]] += (m.vertices[a] - o).dot((m.vertices[b] - o).cross(m.vertices[c] - o)) / 6;
    first_triangle[piece_of[t]] = std::min(first_triangle[piece_of[t]], t);
  }
  const bool all_negative = std::all_of(volume.begin(), volume.end(), [](double v) { return v < 0; });
  if (all_negative) {
    for (auto& tri : m.triangles) std::swap(tri[1], tri[2]);
    for (auto& v : volume) v = -v;
    m.repairs.push_back("reversed every face: the file's faces were oriented inwards");
  }
  for (std::size_t k = 0; k < m.components; ++k)
    if (!(volume[k] > 0))
      throw InputError(source, entry(face_of[first_triangle[k]]),
                       "the closed piece of this face (" + std::to_string(k + 1) + " of " + std::to_string(m.components) +
                           ") encloses volume " + std::to_string(volume[k]) +
                           " while others enclose positive volume: an inward-facing piece or a cavity (not supported)");
  // Nested pieces (one inside another) would count the inner volume twice: the winding number of
  // each piece's first vertex about the other pieces must be 0 (pieces do not touch, so it is an
  // integer away from rounding).
  if (m.components > 1) {
    for (std::size_t k = 0; k < m.components; ++k) {
      const Eigen::Vector3d p = m.vertices[m.triangles[first_triangle[k]][0]];
      double w = 0;
      for (std::uint32_t t = 0; t < nt; ++t) {
        if (piece_of[t] == k) continue;
        const auto& [a, b, c] = m.triangles[t];
        w += triangle_solid_angle(m.vertices[a] - p, m.vertices[b] - p, m.vertices[c] - p);
      }
      if (std::abs(w) > 2 * 3.14159265358979)  // winding number |w/4π| > 1/2
        throw InputError(source, entry(face_of[first_triangle[k]]),
                         "the closed piece of this face lies inside another piece (a nested shell: not supported)");
    }
  }
  return m;
}

bool inside_solid(const SolidMesh& m, const Eigen::Vector3d& p) {
  double w = 0;
  for (const auto& t : m.triangles) w += triangle_solid_angle(m.vertices[t[0]] - p, m.vertices[t[1]] - p, m.vertices[t[2]] - p);
  return w > 2 * 3.14159265358979;  // winding number > 1/2
}

SolidMesh read_solid_mesh(const std::string& path) { return make_solid_mesh(read_polygon_soup(path), path); }

SolidMassProperties solid_mass_properties(const SolidMesh& m) {
  SolidMassProperties r;
  if (m.vertices.empty()) return r;
  Eigen::Vector3d lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& p : m.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d o = 0.5 * (lo + hi);
  // Neumaier-compensated volume (its summation error is then ~2ε Σ|V_t|, below the bound).
  double vol = 0, comp = 0, perm = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& tri : m.triangles) {
    const Eigen::Vector3d a = m.vertices[tri[0]] - o, b = m.vertices[tri[1]] - o, c = m.vertices[tri[2]] - o;
    const double v = a.dot(b.cross(c)) / 6;
    const double s = vol + v;
    comp += std::abs(vol) >= std::abs(v) ? (vol - s) + v : (v - s) + vol;
    vol = s;
    perm += a.norm() * b.norm() * c.norm() / 6;
    const Eigen::Vector3d sum = a + b + c;
    first += v * sum / 4;
    second += v / 20 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
  }
  r.volume = vol + comp;
  // |a·(b×c)| rounds to within ~5ε‖a‖‖b‖‖c‖ (the cross product's and the dot's roundings); 8ε
  // covers it with the division and the compensated sum.
  r.volume_error = 8 * std::numeric_limits<double>::epsilon() * perm;
  if (!(r.volume > 0)) return r;
  const Eigen::Vector3d g = first / r.volume;
  r.centroid = o + g;
  const Eigen::Matrix3d S = second - r.volume * g * g.transpose();
  r.inertia = S.trace() * Eigen::Matrix3d::Identity() - S;
  return r;
}

}  // namespace qsphere
