// Exact depth statistics and mass properties: two integrands of the patch integrator
// (patch_integral.hpp) over the radial outer surface. On the patch of subsphere k the pole is X̂_k,
// so |p| and z depend on θ alone: depth bands are latitude bands, integrated exactly by splitting
// the meridian integral at their edges. Normalised units inside (R = 1). Thread-safety: pure
// functions.
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/base/bracketed_median.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "geometry/rays/deepest_point.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/union/union_faces.hpp"

namespace qsphere {

namespace {

using patch::ArcPoint;
using patch::Frame;
using patch::kPi;

// The smooth integrands of n (unit density, R = 1), one slot each.
enum Slot : int {
  kArea, kSolidAngle, kZSolidAngle, kZArea, kVolume,
  kMx, kMy, kMz,                      // first moment
  kSxx, kSyy, kSzz, kSxy, kSxz, kSyz,  // second moment
  kSlots
};
using Smooth = std::array<double, kSlots>;

inline void smooth_integrand(const Frame& F, const Eigen::Vector3d& n, double scale, Smooth& acc) {
  const Eigen::Vector3d p = F.X + F.r * n;
  const double pl = p.norm(), pn = F.X.dot(n) + F.r, r2 = F.r * F.r;
  const double wo = r2 * pn / (pl * pl * pl), z = 1.0 - pl;
  acc[kArea] += scale * r2;
  acc[kSolidAngle] += scale * wo;
  acc[kZSolidAngle] += scale * z * wo;
  acc[kZArea] += scale * z * r2;
  acc[kVolume] += scale * r2 * pn / 3.0;
  const double c = scale * r2 * pn / 4.0, d = scale * r2 * pn / 5.0;
  acc[kMx] += c * p.x();
  acc[kMy] += c * p.y();
  acc[kMz] += c * p.z();
  acc[kSxx] += d * p.x() * p.x();
  acc[kSyy] += d * p.y() * p.y();
  acc[kSzz] += d * p.z() * p.z();
  acc[kSxy] += d * p.x() * p.y();
  acc[kSxz] += d * p.x() * p.z();
  acc[kSyz] += d * p.y() * p.z();
}

// The mass slots of G(θ, φ) in closed form. On the carrier, n = c P + s A (c = cos θ', s = sin θ',
// P the pole, A the azimuth's unit vector), p = X + r n and p·n = r + X_P c + X_A s, so area,
// volume and moments are polynomials of degree ≤ 3 in (c, s) and each monomial c^a s^b integrates
// to K(a, b + 1) = ∫₀^θ cos^a sin^(b+1): no quadrature, exact up to rounding (absolute, relative
// to r² |p|²: 1 − cos θ is taken as 2 sin²(θ/2)).
Smooth mass_meridian(const Frame& F, double theta, double cphi, double sphi) {
  const Eigen::Vector3d& P = F.pole;
  const Eigen::Vector3d A = cphi * F.b1 + sphi * F.b2, &X = F.X;
  const double r = F.r, r2 = r * r, XP = X.dot(P), XA = X.dot(A);
  const double C = std::cos(theta), S = std::sin(theta), h = std::sin(0.5 * theta), omc = 2 * h * h, C2 = C * C;
  const double K01 = omc, K11 = omc * (1 + C) / 2, K21 = omc * (1 + C + C2) / 3, K31 = omc * (1 + C + C2 + C2 * C) / 4;
  const double K02 = (theta - S * C) / 2, K12 = S * S * S / 3, K22 = theta / 8 - std::sin(4 * theta) / 32;
  const double K03 = K01 - K21, K13 = K11 - K31;
  const double K04 = 3 * theta / 8 - std::sin(2 * theta) / 4 + std::sin(4 * theta) / 32;
  Smooth g{};
  g[kArea] = r2 * K01;
  g[kVolume] = r2 / 3 * (r * K01 + XP * K11 + XA * K02);
  const Eigen::Vector3d M = r2 / 4 *
                            (r * X * K01 + (r2 * P + XP * X) * K11 + (r2 * A + XA * X) * K02 + r * XP * P * K21 +
                             r * (XP * A + XA * P) * K12 + r * XA * A * K03);
  g[kMx] = M.x(), g[kMy] = M.y(), g[kMz] = M.z();
  const Eigen::Matrix3d Q0 = X * X.transpose(), Q1 = r * (X * P.transpose() + P * X.transpose()),
                        Q2 = r * (X * A.transpose() + A * X.transpose()), Q11 = r2 * P * P.transpose(),
                        Q12 = r2 * (P * A.transpose() + A * P.transpose()), Q22 = r2 * A * A.transpose();
  const Eigen::Matrix3d Sm = r2 / 5 *
                             (r * Q0 * K01 + (r * Q1 + XP * Q0) * K11 + (r * Q2 + XA * Q0) * K02 +
                              (r * Q11 + XP * Q1) * K21 + (r * Q12 + XP * Q2 + XA * Q1) * K12 + (r * Q22 + XA * Q2) * K03 +
                              XP * Q11 * K31 + (XP * Q12 + XA * Q11) * K22 + (XP * Q22 + XA * Q12) * K13 + XA * Q22 * K04);
  g[kSxx] = Sm(0, 0), g[kSyy] = Sm(1, 1), g[kSzz] = Sm(2, 2), g[kSxy] = Sm(0, 1), g[kSxz] = Sm(0, 2), g[kSyz] = Sm(1, 2);
  return g;
}

// G(θ, φ) = ∫₀^θ f sinθ' dθ' along the meridian of azimuth (cφ, sφ).
Smooth smooth_meridian(const Frame& F, double theta, double cphi, double sphi, bool halved = false,
                       bool mass_only = false) {
  if (mass_only) return mass_meridian(F, theta, cphi, sphi);
  Smooth g{};
  const auto& L = patch::legendre10();
  thread_local std::vector<double> cuts, fine;
  patch::meridian_pieces(F, 0.0, theta, cuts);
  if (halved) {  // every piece split in two: the refinement behind the inner error estimate
    fine.clear();
    for (std::size_t q = 0; q + 1 < cuts.size(); ++q) {
      fine.push_back(cuts[q]);
      fine.push_back(0.5 * (cuts[q] + cuts[q + 1]));
    }
    fine.push_back(cuts.back());
    cuts.swap(fine);
  }
  const Eigen::Vector3d az = cphi * F.b1 + sphi * F.b2;
  for (std::size_t q = 0; q + 1 < cuts.size(); ++q) {
    const double a0 = cuts[q], h = cuts[q + 1] - cuts[q];
    for (std::size_t i = 0; i < L.x.size(); ++i) {
      const double th = a0 + h * 0.5 * (L.x[i] + 1.0);
      const Eigen::Vector3d n = std::cos(th) * F.pole + std::sin(th) * az;
      smooth_integrand(F, n, 0.5 * h * L.w[i] * std::sin(th), g);
    }
  }
  return g;
}

// Area, solid angle, ∫z under both, volume and the first and second moments (with mass_only:
// area, volume and moments in closed form, the depth slots 0: the solid-angle weight 1/|p|³
// peaks where a surface passes near O, which any clump's may, and would set the adaptive rules'
// depth for integrals mass properties never use).
struct SmoothIntegrand {
  static constexpr bool kSplitsArcs = false;
  bool mass_only = false;
  struct Data {};
  std::size_t width() const { return kSlots; }
  Data prepare(const Frame&, std::uint32_t) const { return {}; }
  void meridian(const Data&, const Frame& F, const ArcPoint& a, double* g) const {
    const Smooth v = smooth_meridian(F, a.theta, a.cphi, a.sphi, false, mass_only);
    std::copy(v.begin(), v.end(), g);
  }
  void cuts(const Data&, const Frame&, const PatchArc&, std::vector<double>&) const {}
  void finish(const Data&, const Frame& F, const Patch& patch, double* sum, double* err) const {
    const bool antipole = patch.antipole;
    // Inner (meridian) rule error: the full meridian θ ∈ [0, π] with every piece halved, times
    // 2π, bounds what the fixed rule can lose on any meridian of this patch.
    const Smooth g = smooth_meridian(F, kPi, 1.0, 0.0, false, mass_only),
                 gf = smooth_meridian(F, kPi, 1.0, 0.0, true, mass_only);
    for (int j = 0; j < kSlots; ++j) err[j] += 2 * kPi * std::abs(gf[j] - g[j]);
    if (antipole) {
      constexpr int m = 48;  // periodic trapezoid: spectrally accurate in φ
      for (int i = 0; i < m; ++i) {
        const double phi = 2 * kPi * i / m;
        const Smooth v = smooth_meridian(F, kPi, std::cos(phi), std::sin(phi), false, mass_only);
        for (int j = 0; j < kSlots; ++j) sum[j] += v[j] * 2 * kPi / m;
      }
    }
  }
};

// θ-only integrands split at latitude breakpoints (depth-band edges and the two z_mean).
// Per measure m (0 solid angle, 1 surface): |η|, η², η³, η⁴ moments then one weight per band.
struct BandSpec {
  std::vector<double> edges;  // band edges in z (ascending); bands between consecutive edges
  double z_mean[2] = {0, 0};  // for η = z_mean − z
  bool moments = true;
  int bands() const { return int(edges.size()) - 1; }
  int width() const { return 2 * (4 + bands()); }
  int band_offset(int m) const { return m * (4 + bands()) + 4; }
};

// Adds ∫_{t0}^{t1} of the band integrands (weights in band `band`, or none for −1) to acc.
void band_piece(const Frame& F, const BandSpec& S, double t0, double t1, int band, double* acc) {
  if (!(t1 > t0)) return;
  const auto& L = patch::legendre10();
  thread_local std::vector<double> cuts;
  patch::meridian_pieces(F, t0, t1, cuts);
  const int nb = S.bands();
  for (std::size_t q = 0; q + 1 < cuts.size(); ++q)
    for (std::size_t i = 0; i < L.x.size(); ++i) {
      const double h = cuts[q + 1] - cuts[q];
      const double th = cuts[q] + h * 0.5 * (L.x[i] + 1.0);
      const double ct = std::cos(th), st = std::sin(th);
      const double pl = F.norm_p(ct), pn = F.a * ct + F.r, r2 = F.r * F.r;
      const double z = 1.0 - pl;
      const double w[2] = {r2 * pn / (pl * pl * pl), r2};
      const double s = 0.5 * h * L.w[i] * st;
      for (int m = 0; m < 2; ++m) {
        const int off = m * (4 + nb);
        if (S.moments) {
          const double eta = S.z_mean[m] - z, e2 = eta * eta;
          acc[off + 0] += s * w[m] * std::abs(eta);
          acc[off + 1] += s * w[m] * e2;
          acc[off + 2] += s * w[m] * e2 * eta;
          acc[off + 3] += s * w[m] * e2 * e2;
        }
        if (band >= 0) acc[off + 4 + band] += s * w[m];
      }
    }
}

// Depth-band weights and η moments under both measures.
struct BandIntegrand {
  static constexpr bool kSplitsArcs = true;
  const BandSpec& S;
  // Per patch: breakpoints 0 = b_0 < … < b_M = π in θ, the cumulative integrals at each, and the
  // band each piece belongs to, so G(θ) = C_i + ∫_{b_i}^θ.
  struct Data {
    std::vector<double> b;
    std::vector<std::vector<double>> cum;
    std::vector<int> band;
  };
  std::size_t width() const { return std::size_t(S.width()); }

  Data prepare(const Frame& F, std::uint32_t) const {
    Data M;
    M.b.push_back(0.0);
    auto theta_of_z = [&](double z, std::vector<double>& out) {
      if (!(F.a > 0)) return;
      const double c = ((1 - z) * (1 - z) - F.a * F.a - F.r * F.r) / (2 * F.a * F.r);
      if (c > -1 && c < 1) out.push_back(std::acos(c));
    };
    for (double e : S.edges) theta_of_z(e, M.b);
    if (S.moments) {
      theta_of_z(S.z_mean[0], M.b);
      theta_of_z(S.z_mean[1], M.b);
    }
    M.b.push_back(kPi);
    std::sort(M.b.begin(), M.b.end());
    M.b.erase(std::unique(M.b.begin(), M.b.end()), M.b.end());
    M.cum.assign(M.b.size(), std::vector<double>(width(), 0.0));
    M.band.assign(M.b.size(), -1);
    for (std::size_t i = 0; i + 1 < M.b.size(); ++i) {
      const double mid = 0.5 * (M.b[i] + M.b[i + 1]);
      const double z = 1.0 - F.norm_p(std::cos(mid));
      int band = -1;
      if (z >= S.edges.front() && z <= S.edges.back()) {
        band = int(std::upper_bound(S.edges.begin(), S.edges.end(), z) - S.edges.begin()) - 1;
        band = std::clamp(band, 0, S.bands() - 1);
      }
      M.band[i] = band;
      M.cum[i + 1] = M.cum[i];
      band_piece(F, S, M.b[i], M.b[i + 1], band, M.cum[i + 1].data());
    }
    return M;
  }

  void meridian(const Data& M, const Frame& F, const ArcPoint& a, double* g) const {
    std::size_t i = std::upper_bound(M.b.begin(), M.b.end(), a.theta) - M.b.begin();
    i = std::clamp<std::size_t>(i, 1, M.b.size() - 1) - 1;
    std::copy(M.cum[i].begin(), M.cum[i].end(), g);
    band_piece(F, S, M.b[i], std::min(a.theta, M.b[i + 1]), M.band[i], g);
  }

  void cuts(const Data& M, const Frame& F, const PatchArc& arc, std::vector<double>& c) const {
    for (std::size_t i = 1; i + 1 < M.b.size(); ++i) patch::latitude_crossings(F, arc, M.b[i], c);
  }

  void finish(const Data& M, const Frame&, const Patch& patch, double* sum, double*) const {
    if (!patch.antipole) return;
    const std::vector<double>& g = M.cum.back();
    for (std::size_t j = 0; j < g.size(); ++j) sum[j] += 2 * kPi * g[j];
  }
};

std::vector<double> band_sums(const OuterSurface& s, const BandSpec& S, double tol) {
  return patch::integrate_patches(s, BandIntegrand{S}, tol).sum;
}

// The medians of both measures from the band machinery (bracketed_median). The first round's
// bands are the same for both measures, so it is integrated once.
std::array<double, 2> exact_medians(const OuterSurface& s, const double total[2], double lo0, double hi0, double tol) {
  std::vector<double> first_sums;
  std::array<double, 2> median{};
  for (int m = 0; m < 2; ++m)
    median[m] = bracketed_median(total[m], lo0, hi0, [&](const std::vector<double>& edges, int round) {
      BandSpec S;
      S.moments = false;
      S.edges = edges;
      std::vector<double> v;
      if (round == 0) {
        if (first_sums.empty()) first_sums = band_sums(s, S, tol);
        v = first_sums;
      } else {
        v = band_sums(s, S, tol);
      }
      const int off = S.band_offset(m);
      return std::vector<double>(v.begin() + off, v.begin() + off + 1 + kMedianBands);
    });
  return median;
}

void check_tol(double tol) { require(tol > 0, "ExactOptions", "tol", "must be > 0"); }

}  // namespace

ExactProfile exact_profile(const ParticleGeometry& g, const ExactOptions& o) {
  check_tol(o.tol);
  require(o.bins >= 1, "ExactOptions", "bins", "must be >= 1");
  if (o.range)
    require(std::isfinite(o.range->first) && std::isfinite(o.range->second) && o.range->first < o.range->second,
            "ExactOptions", "range", "must be finite with lo < hi");
  // The deepest point casts each of its candidates: refused at once where rays meet thousands of balls.
  require_overlap_bound(g.particle().spheres, g.source());
  const OuterSurface& s = g.surface();
  const Particle& p = g.normalised();
  ExactProfile r;
  r.graph = g.radial_graph();
  r.arcs = s.arcs.size();
  r.vertices = s.vertices.size();
  r.patches = s.integrable_patches();

  // Budget: an error tol·4π in ∫z dΩ is an error tol in z_mean.
  const double tol = o.tol * 4 * kPi;
  const patch::PatchSums s1 = patch::integrate_patches(s, SmoothIntegrand{}, tol);
  const double omega = s1.sum[kSolidAngle], area = s1.sum[kArea];
  r.hole_fraction = std::max(0.0, 1.0 - omega / (4 * kPi));
  r.z_min = 1.0 - outer_reach(p);
  const DeepestPoint dp = deepest_point(g.normalised_caster());
  r.z_max = dp.z;
  r.deepest_direction = dp.direction;
  r.solid_angle.total = omega;
  r.surface.total = area;
  r.solid_angle.z_mean = s1.sum[kZSolidAngle] / omega;
  r.surface.z_mean = s1.sum[kZArea] / area;
  r.solid_angle.z_mean_error = (s1.err[kZSolidAngle] + std::abs(r.solid_angle.z_mean) * s1.err[kSolidAngle]) / omega;
  r.surface.z_mean_error = (s1.err[kZArea] + std::abs(r.surface.z_mean) * s1.err[kArea]) / area;

  BandSpec S;
  const double lo = o.range ? o.range->first : std::min(0.0, r.z_min);
  const double hi = o.range ? o.range->second : r.z_max;
  for (int j = 0; j <= o.bins; ++j) S.edges.push_back(lo + (hi - lo) * j / o.bins);
  S.z_mean[0] = r.solid_angle.z_mean;
  S.z_mean[1] = r.surface.z_mean;
  r.edges = S.edges;
  const std::vector<double> v = band_sums(s, S, tol);
  MeasureStatistics* ms[2] = {&r.solid_angle, &r.surface};
  const double totals[2] = {r.solid_angle.total, r.surface.total};
  const auto medians = o.medians ? exact_medians(s, totals, std::min(0.0, r.z_min) - 1e-12, r.z_max + 1e-12, tol)
                                 : std::array<double, 2>{std::nan(""), std::nan("")};
  for (int m = 0; m < 2; ++m) {
    MeasureStatistics& st = *ms[m];
    const int off = m * (4 + o.bins);
    const double tot = st.total;
    st.iso.Sa = v[off] / tot;
    st.iso.Sq = std::sqrt(v[off + 1] / tot);
    st.z_std = st.iso.Sq;
    st.iso.Ssk = st.iso.Sq > 0 ? v[off + 2] / tot / std::pow(st.iso.Sq, 3) : std::nan("");
    st.iso.Sku = st.iso.Sq > 0 ? v[off + 3] / tot / std::pow(st.iso.Sq, 4) : std::nan("");
    st.iso.Sp = st.z_mean - r.z_min;
    st.iso.Sv = r.z_max - st.z_mean;
    st.iso.Sz = st.iso.Sp + st.iso.Sv;
    st.p.resize(o.bins);
    for (int j = 0; j < o.bins; ++j) st.p[j] = v[off + 4 + j] / tot;
    st.z_median = medians[m];
  }
  return r;
}

ExactProfile exact_profile(const Particle& p, const ExactOptions& o) {
  return exact_profile(ParticleGeometry(p), o);
}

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

}  // namespace qsphere
