// Exact mass properties: the smooth integrands (smooth_integrand.hpp) of the patch integrator over
// the radial outer surface, or over the union's faces and shells for any clump. On the patch of subsphere k the pole is X̂_k,
// so |p| and z depend on θ alone: depth bands are latitude bands, integrated exactly by splitting
// the meridian integral at their edges. Normalised units inside (R = 1). Thread-safety: pure
// functions.
#include "geometry/statistics/mass_properties.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "geometry/rays/deepest_point.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/statistics/smooth_integrand.hpp"
#include "geometry/union/union_faces.hpp"

namespace qsphere {

using namespace smooth_terms;

namespace {

// Mass properties, in the particle's unit (R the enveloping radius), from the smooth sums of an
// R-normalised arrangement: V, the first moment and the second moment about O.
MassProperties from_sums(const std::vector<double>& v, double volume_err, double R) {
  MassProperties m;
  const double V = v[kVolume];
  const Eigen::Vector3d M1(v[kMx], v[kMy], v[kMz]);
  Eigen::Matrix3d S;
  S << v[kSxx], v[kSxy], v[kSxz], v[kSxy], v[kSyy], v[kSyz], v[kSxz], v[kSyz], v[kSzz];
  const Eigen::Vector3d c = M1 / V;
  const Eigen::Matrix3d I_O = S.trace() * Eigen::Matrix3d::Identity() - S;
  const Eigen::Matrix3d I_c = I_O - V * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  const double R2 = R * R, R3 = R2 * R, R5 = R3 * R2;
  m.volume = V * R3;
  m.volume_error = volume_err * R3;
  m.area = v[kArea] * R2;
  m.centroid = c * R;
  m.inertia = I_c * R5;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.inertia);
  m.principal_moments = eig.eigenvalues();
  m.axes = eig.eigenvectors();
  if (m.axes.determinant() < 0) m.axes.col(2) *= -1.0;
  return m;
}

}  // namespace

MassProperties mass_properties(const ParticleGeometry& g, double tol) {
  check_tol(tol);
  const patch::PatchSums s1 = patch::integrate_patches(g.surface(), SmoothIntegrand{}, tol);
  MassProperties m = from_sums(s1.sum, s1.err[kVolume], g.enveloping_radius());
  m.graph = g.radial_graph();
  return m;
}

MassProperties union_mass_properties(const Particle& p, double tol) { return union_properties(p, tol).union_body; }

namespace {

// Whether point x lies inside each cavity shell: the parity of the crossings, with that shell,
// of a ray from x (a fixed direction off every axis; a ray through a crease or vertex has
// measure zero). inside[c] for each shell c.
std::vector<char> inside_shells(const OuterSurface& s, const UnionFaces& u,
                                const std::vector<std::vector<std::uint32_t>>& faces_of, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = Eigen::Vector3d(0.5377, 0.1833, 0.8228).normalized();
  std::vector<char> parity(u.shells, 0);
  const auto& sp = s.particle.spheres;
  for (std::uint32_t k = 0; k < sp.size(); ++k) {
    if (faces_of[k].empty()) continue;
    const Eigen::Vector3d w = x - sp[k].centre;
    const double b = -w.dot(d), disc = b * b - (w.squaredNorm() - sp[k].radius * sp[k].radius);
    if (!(disc > 0)) continue;
    const double h = std::sqrt(disc);
    for (double t : {b - h, b + h}) {
      if (!(t > 0)) continue;
      const Eigen::Vector3d y = x + t * d;
      for (std::uint32_t f : faces_of[k])
        if (on_face(s, u, f, y)) {
          parity[u.shell[f]] ^= 1;
          break;
        }
    }
  }
  return parity;
}

}  // namespace

UnionProperties union_properties(const Particle& p, double tol) {
  check_tol(tol);
  // The divergence theorem over every face of the union's boundary: cavity walls, whose normals
  // point into the cavity (out of the solid), subtract what the outer walls enclose; a shell's
  // sign says which it is. The union does not depend on O: integrated about the centre of its
  // bounding box, the moments about the origin lose no digits to |X| ≫ r, and are shifted back.
  Particle q = normalised(p);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Sphere& s : q.spheres) {
    lo = lo.cwiseMin(s.centre - Eigen::Vector3d::Constant(s.radius));
    hi = hi.cwiseMax(s.centre + Eigen::Vector3d::Constant(s.radius));
  }
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  for (Sphere& s : q.spheres) s.centre -= mid;
  SmoothIntegrand mass;
  mass.mass_only = true;
  const OuterSurface surface = union_surface(q);
  const UnionFaces u = union_faces(surface);
  std::vector<patch::PatchSums> per_face;
  const patch::PatchSums total = patch::integrate_patches(u.faces, mass, tol, &per_face);
  const double R = p.enveloping_radius;

  UnionProperties out;
  out.degenerate_loops = u.degenerate_loops;
  std::vector<std::vector<double>> shell_sum(u.shells, std::vector<double>(kSlots, 0.0));
  std::vector<double> shell_err(u.shells, 0.0);
  out.shells.resize(u.shells);
  for (std::uint32_t f = 0; f < per_face.size(); ++f) {
    if (per_face[f].sum.empty()) continue;
    for (int j = 0; j < kSlots; ++j) shell_sum[u.shell[f]][j] += per_face[f].sum[j];
    shell_err[u.shell[f]] += per_face[f].err[kVolume];
    ++out.shells[u.shell[f]].faces;
  }
  for (std::size_t c = 0; c < u.shells; ++c) {
    UnionShell& sh = out.shells[c];
    const auto& v = shell_sum[c];
    sh.cavity = v[kVolume] < 0;
    const double sign = sh.cavity ? -1.0 : 1.0;
    sh.volume = sign * v[kVolume] * R * R * R;
    sh.area = v[kArea] * R * R;
    sh.centroid = (Eigen::Vector3d(v[kMx], v[kMy], v[kMz]) / v[kVolume] + mid) * R;
    (sh.cavity ? out.cavities : out.pieces) += 1;
  }
  // Pieces floating in a cavity: the filled solid counts each top-level outer shell once, and
  // the shells inside it are already in its enclosed region.
  if (out.cavities > 0 && out.pieces > 1) {
    std::vector<std::vector<std::uint32_t>> faces_of(surface.patches.size());
    for (std::uint32_t f = 0; f < u.face_sphere.size(); ++f) faces_of[u.face_sphere[f]].push_back(f);
    // Each shell's box: of the balls its faces lie on. A piece's balls lie inside it, so a piece
    // inside a cavity has its box inside the cavity's: only those pieces are ray-tested.
    std::vector<Eigen::Vector3d> box_lo(u.shells, Eigen::Vector3d::Constant(INFINITY)), box_hi(u.shells, -box_lo[0]);
    for (std::uint32_t f = 0; f < u.face_sphere.size(); ++f) {
      const Sphere& b = q.spheres[u.face_sphere[f]];
      box_lo[u.shell[f]] = box_lo[u.shell[f]].cwiseMin(b.centre - Eigen::Vector3d::Constant(b.radius));
      box_hi[u.shell[f]] = box_hi[u.shell[f]].cwiseMax(b.centre + Eigen::Vector3d::Constant(b.radius));
    }
    auto may_hold = [&](std::size_t cavity, std::size_t piece) {
      return (box_lo[piece].array() >= box_lo[cavity].array()).all() && (box_hi[piece].array() <= box_hi[cavity].array()).all();
    };
    std::vector<char> tested(u.shells, 0);
    for (std::uint32_t f = 0; f < u.face_sphere.size(); ++f) {
      const std::uint32_t c = u.shell[f];
      if (out.shells[c].cavity || tested[c]) continue;
      tested[c] = 1;
      bool candidate = false;
      for (std::size_t cv = 0; cv < u.shells && !candidate; ++cv) candidate = out.shells[cv].cavity && may_hold(cv, c);
      if (!candidate) continue;
      // The centre of one of the piece's balls lies inside the piece, so inside a cavity exactly
      // when the piece is.
      const std::vector<char> in = inside_shells(surface, u, faces_of, q.spheres[u.face_sphere[f]].centre);
      for (std::size_t cv = 0; cv < u.shells; ++cv)
        if (out.shells[cv].cavity && in[cv] && may_hold(cv, c)) {
          // The innermost enclosing cavity: the smallest.
          const auto prev = out.shells[c].inside_cavity;
          if (prev < 0 || out.shells[cv].volume < out.shells[std::size_t(prev)].volume)
            out.shells[c].inside_cavity = std::int64_t(cv);
        }
    }
  }
  std::vector<double> filled(kSlots, 0.0);
  double filled_err = 0;
  for (std::size_t c = 0; c < u.shells; ++c) {
    if (out.shells[c].cavity || out.shells[c].inside_cavity >= 0) continue;
    for (int j = 0; j < kSlots; ++j) filled[j] += shell_sum[c][j];
    filled_err += shell_err[c];
  }
  out.union_body = from_sums(total.sum, total.err[kVolume], R);
  out.union_body.centroid += mid * R;
  if (u.shells > 0) {
    out.filled = from_sums(filled, filled_err, R);
    out.filled.centroid += mid * R;
  }
  out.cavity_volume = out.filled.volume - out.union_body.volume;
  return out;
}

ClumpProperties clump_properties(const ParticleGeometry& g, double tol) {
  ClumpProperties c;
  // The radial check first: it refuses what no arrangement can take, naming the particle's file.
  c.solid_is_radial = g.radial_graph().radial_graph;
  c.union_body = union_properties(g.particle(), tol);
  if (c.solid_is_radial) {
    c.solid = mass_properties(g, tol);
  } else {
    c.solid = c.union_body.filled;
    c.solid.graph = g.radial_graph();
  }
  return c;
}

MassProperties mass_properties(const Particle& p, double tol) { return mass_properties(ParticleGeometry(p), tol); }

MassProperties enveloping_sphere_properties(double R) {
  MassProperties m;
  m.volume = 4.0 / 3.0 * kPi * R * R * R;
  m.area = 4 * kPi * R * R;
  const double I = 0.4 * m.volume * R * R;
  m.inertia = I * Eigen::Matrix3d::Identity();
  m.principal_moments = Eigen::Vector3d::Constant(I);
  return m;
}

std::optional<MassProperties> carried_shape_mass(const nlohmann::json& meta, const std::string& source) {
  const auto it = meta.find("shape_mass");
  if (it == meta.end()) return std::nullopt;
  const nlohmann::json& j = *it;
  const auto fail = [&](const std::string& entry, const std::string& rule) -> void {
    throw InputError(source, "meta.shape_mass" + (entry.empty() ? "" : "." + entry), rule);
  };
  if (!j.is_object()) fail("", "must be an object (volume, area, centroid, inertia)");
  for (const auto& [key, value] : j.items())
    if (key != "volume" && key != "area" && key != "centroid" && key != "inertia" && key != "source")
      fail(key, "unknown key (volume, area, centroid, inertia, source)");
  const auto number = [&](const nlohmann::json& x, const std::string& entry) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) fail(entry, "must be a finite number");
    return x.get<double>();
  };
  for (const char* k : {"volume", "area", "centroid", "inertia"})
    if (!j.contains(k)) fail(k, "is missing");
  MassProperties m;
  m.volume = number(j["volume"], "volume");
  m.area = number(j["area"], "area");
  if (!(m.volume > 0)) fail("volume", "must be > 0");
  if (!(m.area > 0)) fail("area", "must be > 0");
  const nlohmann::json &c = j["centroid"], &I = j["inertia"];
  if (!c.is_array() || c.size() != 3) fail("centroid", "must be [x, y, z]");
  for (int a = 0; a < 3; ++a) m.centroid[a] = number(c[a], "centroid");
  if (!I.is_array() || I.size() != 3) fail("inertia", "must be a 3 x 3 matrix (rows)");
  for (int r = 0; r < 3; ++r) {
    if (!I[r].is_array() || I[r].size() != 3) fail("inertia", "must be a 3 x 3 matrix (rows)");
    for (int q = 0; q < 3; ++q) m.inertia(r, q) = number(I[r][q], "inertia");
  }
  const double scale = m.inertia.cwiseAbs().maxCoeff();
  if (!((m.inertia - m.inertia.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale)) fail("inertia", "must be symmetric");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.inertia);
  m.principal_moments = eig.eigenvalues();
  m.axes = eig.eigenvectors();
  if (m.axes.determinant() < 0) m.axes.col(2) *= -1.0;
  const Eigen::Vector3d& p = m.principal_moments;
  if (!(p[0] > 0) || p[2] > (p[0] + p[1]) * (1 + 1e-12))
    fail("inertia", "is not a solid's: its principal moments must be positive and each at most the sum of the other two");
  return m;
}

}  // namespace qsphere

