// Faces and shells of the union's boundary: loops chained at vertices, grouped by the sign of
// an area integral (patches in parallel, numbered in order), faces joined across crease arcs.
// Particle frame and unit. Thread-safety: pure.
#include "geometry/union/union_faces.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "geometry/arrangement/patch_integral.hpp"

namespace qsphere {

namespace {

using Loop = std::vector<std::uint32_t>;

// The vertex an arc starts (ends) at when walked with patch k on its left.
int walk_start(const PatchArc& a, std::uint32_t k) { return a.left == k ? a.v0 : a.v1; }
int walk_end(const PatchArc& a, std::uint32_t k) { return a.left == k ? a.v1 : a.v0; }

// Patch k's arcs chained into closed walks. A whole circle is a loop of its own; at a vertex
// where several of k's arcs start (loops touching: not general position) the first unused one is
// taken, and a walk that cannot continue is closed where it stops (both counted in `degenerate`).
std::vector<Loop> loops_of(const PatchArrangement& s, std::uint32_t k, std::size_t& degenerate) {
  const Patch& P = s.patches[k];
  std::vector<Loop> loops;
  std::vector<std::pair<int, std::uint32_t>> by_start;  // (start vertex, position in P.arcs)
  std::vector<char> used(P.arcs.size(), 0);
  for (std::uint32_t i = 0; i < P.arcs.size(); ++i) {
    const PatchArc& a = s.arcs[P.arcs[i]];
    if (a.v0 < 0) {
      loops.push_back({P.arcs[i]});
      used[i] = 1;
    } else {
      by_start.emplace_back(walk_start(a, k), i);
    }
  }
  std::sort(by_start.begin(), by_start.end());
  for (std::size_t b = 0; b < by_start.size(); ++b) {
    std::uint32_t cur = by_start[b].second;
    if (used[cur]) continue;
    const int first = by_start[b].first;
    Loop loop;
    for (;;) {
      used[cur] = 1;
      loop.push_back(P.arcs[cur]);
      const int e = walk_end(s.arcs[P.arcs[cur]], k);
      if (e == first) break;
      auto it = std::lower_bound(by_start.begin(), by_start.end(), std::make_pair(e, std::uint32_t(0)));
      std::size_t starting = 0;
      std::uint32_t next = std::uint32_t(-1);
      for (; it != by_start.end() && it->first == e; ++it, ++starting)
        if (!used[it->second] && next == std::uint32_t(-1)) next = it->second;
      if (starting > 1) ++degenerate;
      if (next == std::uint32_t(-1)) {
        ++degenerate;
        break;
      }
      cur = next;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

// ∮ (1 − cos θ) dφ along `loop` of patch k, θ measured from `pole` on the carrier's unit sphere:
// by Green's theorem the area left of the loop, less 4π when −pole lies there. Its sign decides
// membership with the margin min(area, 4π − area); integrated to 1e-9 absolute (a loop around
// less than 1e-9 sr of its sphere, or all but that, would be misjudged).
double loop_area_term(const PatchArrangement& s, std::uint32_t k, const Loop& loop, const Eigen::Vector3d& pole) {
  Patch frame_patch = s.patches[k];
  frame_patch.pole = pole;
  const patch::Frame F(frame_patch);
  double sum = 0, err = 0, work[4];
  for (std::uint32_t ai : loop) {
    const PatchArc& arc = s.arcs[ai];
    const double sign = arc.left == k ? 1.0 : -1.0;
    auto f = [&](double t, double* v) {
      const patch::ArcPoint a = patch::arc_point(F, arc, t);
      v[0] = a.at_pole ? 0.0 : sign * (1.0 - std::cos(a.theta)) * a.dphi;
    };
    patch::adaptive_gk(f, arc.t0, arc.t1, 1e-9 / double(loop.size()), 0, 1, &sum, &err, work);
  }
  return sum;
}

// The unit normal of carrier k at the middle of the loop's first arc.
Eigen::Vector3d loop_point(const PatchArrangement& s, std::uint32_t k, const Loop& loop) {
  const PatchArc& a = s.arcs[loop.front()];
  return (a.circle.at(0.5 * (a.t0 + a.t1)) - s.patches[k].centre).normalized();
}

// Whether the carrier normal q lies left of the loop: −pole = q in loop_area_term.
bool left_of(const PatchArrangement& s, std::uint32_t k, const Loop& loop, const Eigen::Vector3d& q) {
  return loop_area_term(s, k, loop, -q) < 0.0;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// Patch k's boundary loops grouped into faces, and the face that takes the whole-carrier term.
struct PatchSplit {
  std::vector<std::vector<Loop>> groups;
  std::size_t antipole_group = 0, degenerate = 0;
};
PatchSplit split_patch(const PatchArrangement& s, std::uint32_t k) {
  PatchSplit out;
  const Patch& P = s.patches[k];
  std::vector<Loop> loops = loops_of(s, k, out.degenerate);
  const std::size_t n = loops.size();
  if (n == 1) {
    out.groups.push_back(std::move(loops));
    return out;
  }
  // side[i][j]: loop j lies left of loop i.
  std::vector<Eigen::Vector3d> point(n);
  for (std::size_t i = 0; i < n; ++i) point[i] = loop_point(s, k, loops[i]);
  std::vector<std::vector<char>> side(n, std::vector<char>(n, 1));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) side[i][j] = left_of(s, k, loops[i], point[j]);
  // The regions just left of loops i and j are one face iff their sides agree for every loop.
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      bool same = side[i][j] && side[j][i];
      for (std::size_t m = 0; m < n && same; ++m)
        if (m != i && m != j) same = side[m][i] == side[m][j];
      if (same) parent[find_root(parent, std::uint32_t(j))] = find_root(parent, std::uint32_t(i));
    }
  std::vector<std::uint32_t> group_of(n, kNoPatch);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t r = find_root(parent, std::uint32_t(i));
    if (group_of[r] == kNoPatch) {
      group_of[r] = std::uint32_t(out.groups.size());
      out.groups.emplace_back();
    }
    out.groups[group_of[r]].push_back(std::move(loops[i]));
  }
  // The whole-carrier term goes to the one face holding −pole: left of each of its loops.
  if (P.antipole) {
    double best = -1;
    std::size_t holding = 0;
    for (std::size_t g = 0; g < out.groups.size(); ++g) {
      std::size_t inside = 0;
      for (const Loop& l : out.groups[g]) inside += loop_area_term(s, k, l, P.pole) < 0.0;
      holding += inside == out.groups[g].size();
      const double share = double(inside) / double(out.groups[g].size());
      if (share > best) best = share, out.antipole_group = g;
    }
    if (holding != 1) ++out.degenerate;  // rounding at a near-degenerate loop: the likeliest face
  }
  return out;
}

}  // namespace

UnionFaces union_faces(const OuterSurface& s) {
  UnionFaces u;
  u.faces.arcs = s.arcs;
  u.faces.vertices = s.vertices;
  std::vector<std::uint32_t> left_face(s.arcs.size(), kNoPatch), right_face(s.arcs.size(), kNoPatch);
  auto add_face = [&](std::uint32_t k, const Patch& P, const std::vector<Loop>& loops) {
    const auto f = std::uint32_t(u.faces.patches.size());
    Patch F = P;
    F.arcs.clear();
    std::vector<std::uint32_t> sizes;
    for (const Loop& l : loops) {
      F.arcs.insert(F.arcs.end(), l.begin(), l.end());
      sizes.push_back(std::uint32_t(l.size()));
      for (std::uint32_t ai : l) (s.arcs[ai].left == k ? left_face : right_face)[ai] = f;
    }
    u.faces.patches.push_back(std::move(F));
    u.face_sphere.push_back(k);
    u.loop_sizes.push_back(std::move(sizes));
  };
  // Each patch's faces, decided independently (in parallel: the side tests are line integrals),
  // then numbered in patch order, so the result does not depend on the thread count.
  std::vector<PatchSplit> split(s.patches.size());
  tbb::parallel_for(std::size_t(0), s.patches.size(), [&](std::size_t kk) {
    const auto k = std::uint32_t(kk);
    if (!s.integrable(k) || s.patches[k].state == PatchState::Whole) return;
    split[k] = split_patch(s, k);
  });
  for (std::uint32_t k = 0; k < s.patches.size(); ++k) {
    if (!s.integrable(k)) continue;
    const Patch& P = s.patches[k];
    if (P.state == PatchState::Whole) {
      add_face(k, P, {});
      continue;
    }
    u.degenerate_loops += split[k].degenerate;
    for (std::size_t g = 0; g < split[k].groups.size(); ++g) {
      Patch F = P;
      F.antipole = P.antipole && g == split[k].antipole_group;
      if (!F.antipole) F.wedge_from = F.wedge_to = 0;
      add_face(k, F, split[k].groups[g]);
    }
  }
  for (std::uint32_t a = 0; a < u.faces.arcs.size(); ++a) {
    u.faces.arcs[a].left = left_face[a];
    u.faces.arcs[a].right = right_face[a];
  }
  // Shells: faces joined across the crease arcs they share.
  const std::size_t nf = u.faces.patches.size();
  std::vector<std::uint32_t> parent(nf);
  std::iota(parent.begin(), parent.end(), 0u);
  for (const PatchArc& a : u.faces.arcs)
    if (a.left != kNoPatch && a.right != kNoPatch) parent[find_root(parent, a.right)] = find_root(parent, a.left);
  u.shell.assign(nf, kNoPatch);
  std::vector<std::uint32_t> id(nf, kNoPatch);
  for (std::uint32_t f = 0; f < nf; ++f) {
    const std::uint32_t r = find_root(parent, f);
    if (id[r] == kNoPatch) id[r] = std::uint32_t(u.shells++);
    u.shell[f] = id[r];
  }
  return u;
}

bool on_face(const OuterSurface& s, const UnionFaces& u, std::uint32_t f, const Eigen::Vector3d& p) {
  const std::uint32_t k = u.face_sphere[f];
  if (!on_patch(s, k, p)) return false;
  const Patch& F = u.faces.patches[f];
  const auto& sizes = u.loop_sizes[f];
  if (s.patches[k].arcs.size() == F.arcs.size()) return true;  // the sphere's only face
  const Eigen::Vector3d q = (p - F.centre).normalized();
  std::size_t at = 0;
  for (std::uint32_t len : sizes) {
    // The face's loops are patch arcs of sphere k (left/right in `s` name spheres).
    const Loop loop(F.arcs.begin() + std::ptrdiff_t(at), F.arcs.begin() + std::ptrdiff_t(at + len));
    if (!left_of(s, k, loop, q)) return false;
    at += len;
  }
  return true;
}

}  // namespace qsphere
