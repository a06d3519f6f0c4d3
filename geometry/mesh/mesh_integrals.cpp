// Mesh quadrature of depth statistics. Particle frame; depths /R. Thread-safety: pure functions.
#include "geometry/mesh/mesh_integrals.hpp"
#include "geometry/mesh/triangle_measures.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace qsphere {

namespace {

// Radon's 7-point rule on the reference triangle (area 1/2), exact for degree 5.
struct Rule {
  double xi[7], eta[7], w[7];
  Rule() {
    const double s = std::sqrt(15.0);
    const double a = (6 - s) / 21, b = (9 + 2 * s) / 21, c = (6 + s) / 21, d = (9 - 2 * s) / 21;
    const double wa = (155 - s) / 2400, wc = (155 + s) / 2400;
    const double px[7] = {1.0 / 3, a, b, a, c, d, c}, py[7] = {1.0 / 3, a, a, b, c, c, d};
    const double pw[7] = {9.0 / 80, wa, wa, wa, wc, wc, wc};
    for (int i = 0; i < 7; ++i) {
      xi[i] = px[i];
      eta[i] = py[i];
      w[i] = pw[i];
    }
  }
};

void bin(const std::vector<double>& edges, double z, double w, std::vector<double>& p) {
  if (edges.size() < 2 || z < edges.front() || z > edges.back()) return;
  std::size_t j = std::upper_bound(edges.begin(), edges.end(), z) - edges.begin();
  j = std::clamp<std::size_t>(j, 1, edges.size() - 1) - 1;
  p[j] += w;
}

}  // namespace

MeshIntegrals integrate_mesh(const TriangleMesh& m, const Particle& p, MeshQuadrature q,
                             const std::vector<double>& edges) {
  const double R = p.enveloping_radius;
  MeshIntegrals r;
  r.p_solid_angle.assign(edges.size() > 1 ? edges.size() - 1 : 0, 0.0);
  double zo = 0, za = 0;
  if (q == MeshQuadrature::FlatCentroid) {
    for (const auto& t : m.triangles) {
      const Eigen::Vector3d &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
      const double om = triangle_solid_angle(a, b, c), ar = 0.5 * (b - a).cross(c - a).norm();
      const double z = (R - ((a + b + c) / 3.0).norm()) / R;
      r.solid_angle += om;
      r.area += ar;
      zo += z * om;
      za += z * ar;
      bin(edges, z, om, r.p_solid_angle);
    }
  } else {
    std::map<std::pair<int, int>, const CurvedEdge*> curved;
    for (const auto& e : m.curved_edges) curved[std::minmax(e.a, e.b)] = &e;
    static const Rule rule;
    for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
      const std::uint32_t k = m.triangle_sphere[ti];
      if (k == kNoSphere) throw std::logic_error("curved quadrature needs triangles tagged with their subsphere");
      const Sphere& S = p.spheres[k];
      const auto& t = m.triangles[ti];
      const Eigen::Vector3d P[3] = {m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]};
      // Edges (i, j) on a crease: the curve, oriented from vertex i to vertex j.
      struct Curve {
        int i, j;
        const CurvedEdge* e;
        bool forward;
      };
      Curve cv[3];
      int nc = 0;
      for (int e = 0; e < 3; ++e) {
        const int i = e, j = (e + 1) % 3;
        auto it = curved.find(std::minmax(t[i], t[j]));
        if (it != curved.end()) cv[nc++] = {i, j, it->second, it->second->a == t[i]};
      }
      for (int g = 0; g < 7; ++g) {
        const double L[3] = {1 - rule.xi[g] - rule.eta[g], rule.xi[g], rule.eta[g]};
        const double dL[3][2] = {{-1, -1}, {1, 0}, {0, 1}};  // ∂λ/∂(ξ, η)
        Eigen::Vector3d x = L[0] * P[0] + L[1] * P[1] + L[2] * P[2];
        Eigen::Vector3d dx[2] = {P[1] - P[0], P[2] - P[0]};
        // Smooth polynomial blending: λi λj g(λj − λi), g(τ) = (q(λ) − chord(λ)) / (λ(1 − λ)),
        // λ = (1 + τ)/2. On edge (i, j) it is exactly q − chord; it vanishes on the other two
        // edges, and unlike Zlámal's λj/(λi + λj) it is analytic at the opposite vertex, so the
        // degree-5 rule keeps its order on boundary triangles.
        for (int c = 0; c < nc; ++c) {
          const int i = cv[c].i, j = cv[c].j;
          const double tau = L[j] - L[i], lam = 0.5 * (1 + tau), den = lam * (1 - lam);
          const CurvedEdge& e = *cv[c].e;
          const double ti = cv[c].forward ? e.ta : e.tb, tj = cv[c].forward ? e.tb : e.ta;
          const Circle3& circ = m.circles[e.circle];
          const double tt = ti + lam * (tj - ti);
          const Eigen::Vector3d sag = circ.at(tt) - ((1 - lam) * P[i] + lam * P[j]);
          const Eigen::Vector3d dsag = circ.tangent(tt) * (tj - ti) - (P[j] - P[i]);  // d/dλ
          const Eigen::Vector3d g = sag / den;
          const Eigen::Vector3d dg = 0.5 * (dsag / den - sag * (1 - 2 * lam) / (den * den));  // d/dτ
          const double w = L[i] * L[j];
          x += w * g;
          for (int d = 0; d < 2; ++d) {
            const double dw = dL[i][d] * L[j] + L[i] * dL[j][d], dtau = dL[j][d] - dL[i][d];
            dx[d] += dw * g + w * dg * dtau;
          }
        }
        // Radial projection onto the subsphere: y = X + r m, m = (x − X)/|x − X|.
        const Eigen::Vector3d xt = x - S.centre;
        const double len = xt.norm();
        const Eigen::Vector3d n = xt / len;
        Eigen::Vector3d dy[2];
        for (int d = 0; d < 2; ++d) dy[d] = (S.radius / len) * (dx[d] - n * n.dot(dx[d]));
        const double dA = rule.w[g] * dy[0].cross(dy[1]).norm();
        const Eigen::Vector3d y = S.centre + S.radius * n;
        const double yl = y.norm();
        const double dO = dA * y.dot(n) / (yl * yl * yl);
        const double z = (R - yl) / R;
        r.area += dA;
        r.solid_angle += dO;
        zo += z * dO;
        za += z * dA;
        bin(edges, z, dO, r.p_solid_angle);
      }
    }
  }
  r.z_mean_solid_angle = zo / r.solid_angle;
  r.z_mean_surface = za / r.area;
  for (double& v : r.p_solid_angle) v /= r.solid_angle;
  r.area /= R * R;
  return r;
}

}  // namespace qsphere
