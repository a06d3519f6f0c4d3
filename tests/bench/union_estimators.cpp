// What the exact union costs and what the estimators DEM codes use give in the same time: Yade's
// sum of the members, a voxel grid, Monte Carlo and quasi-Monte Carlo (Halton) against
// union_properties, for the reference, a–d and three non-spherical clumps (`table`); and the
// exact union against 10⁸-point Monte Carlo for random clumps of 10 to 10⁴ balls (`mc`).
// Particle units. Wall time, all cores. Prints Markdown tables for the README.
#include <tbb/parallel_reduce.h>
#include <tbb/blocked_range.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "geometry/model/ball_grid.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/model/regular_particle.hpp"

namespace {

using qsphere::Particle;
using qsphere::Sphere;
constexpr double kPi = std::numbers::pi;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Point-in-union queries over a BallGrid, and the clump's bounding box.
class UnionQuery {
 public:
  explicit UnionQuery(const std::vector<Sphere>& s) : s_(s), grid_(s) {
    lo_ = Eigen::Vector3d::Constant(INFINITY);
    hi_ = -lo_;
    for (const Sphere& b : s) {
      lo_ = lo_.cwiseMin(b.centre - Eigen::Vector3d::Constant(b.radius));
      hi_ = hi_.cwiseMax(b.centre + Eigen::Vector3d::Constant(b.radius));
    }
  }
  bool inside(const Eigen::Vector3d& p) const {
    bool in = false;
    grid_.for_each_near(p, [&](std::uint32_t k) { in = in || (p - s_[k].centre).squaredNorm() < s_[k].radius * s_[k].radius; });
    return in;
  }
  const Eigen::Vector3d& lo() const { return lo_; }
  const Eigen::Vector3d& hi() const { return hi_; }

 private:
  const std::vector<Sphere>& s_;
  qsphere::BallGrid grid_;
  Eigen::Vector3d lo_, hi_;
};

// Sums over sample points of 1_in · (1, x, y, z, xx, yy, zz, xy, xz, yz) and of their squares.
struct Sums {
  double v[10] = {}, sq[10] = {};
  std::uint64_t n = 0;
  void add(const Eigen::Vector3d& p) {
    const double f[10] = {1, p.x(), p.y(), p.z(), p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), p.x() * p.y(), p.x() * p.z(), p.y() * p.z()};
    for (int i = 0; i < 10; ++i) v[i] += f[i], sq[i] += f[i] * f[i];
  }
  Sums& operator+=(const Sums& o) {
    for (int i = 0; i < 10; ++i) v[i] += o.v[i], sq[i] += o.sq[i];
    n += o.n;
    return *this;
  }
};

// Sample points u ∈ [0,1)³ → box; `point(i)` gives the i-th.
template <class Point>
Sums sample(const UnionQuery& q, std::uint64_t n, Point point) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::uint64_t>(0, n, 1 << 14), Sums{},
      [&](const tbb::blocked_range<std::uint64_t>& r, Sums acc) {
        for (std::uint64_t i = r.begin(); i < r.end(); ++i) {
          const Eigen::Vector3d p = q.lo() + (q.hi() - q.lo()).cwiseProduct(point(i));
          if (q.inside(p)) acc.add(p);
        }
        acc.n += r.size();
        return acc;
      },
      [](Sums a, const Sums& b) { return a += b; });
}

double radical_inverse(std::uint64_t i, unsigned base) {
  double f = 1.0 / base, r = 0;
  while (i) {
    r += f * double(i % base);
    i /= base;
    f /= base;
  }
  return r;
}

// Volume and inertia about the centroid from the sums, the box volume B.
struct Estimate {
  double volume = 0;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  double volume_sd = 0;  // Monte Carlo's standard error of the volume
};
Estimate estimate(const Sums& s, double B) {
  Estimate e;
  const double n = double(s.n);
  e.volume = B * s.v[0] / n;
  e.volume_sd = B * std::sqrt(std::max(0.0, s.sq[0] / n - (s.v[0] / n) * (s.v[0] / n)) / n);
  const Eigen::Vector3d M1 = B / n * Eigen::Vector3d(s.v[1], s.v[2], s.v[3]);
  Eigen::Matrix3d S;
  S << s.v[4], s.v[7], s.v[8], s.v[7], s.v[5], s.v[9], s.v[8], s.v[9], s.v[6];
  S *= B / n;
  const Eigen::Vector3d c = M1 / e.volume;
  const Eigen::Matrix3d Sc = S - e.volume * c * c.transpose();
  e.inertia = Sc.trace() * Eigen::Matrix3d::Identity() - Sc;
  return e;
}

Particle enveloped(Particle p) {
  double R = 0;
  for (const auto& s : p.spheres) R = std::max(R, s.centre.norm() + s.radius);
  p.enveloping_radius = R;
  return p;
}

// N balls of radius 0.15–0.4 (× the cube root of 10/N) uniform in [-0.8, 0.8]³ (as bench_union).
Particle random_clump(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-0.8, 0.8), Rr(0.15, 0.4);
  const double shrink = std::cbrt(10.0 / n);
  Particle p;
  for (int i = 0; i < n; ++i) p.spheres.push_back({Eigen::Vector3d(U(rng), U(rng), U(rng)), shrink * Rr(rng)});
  return enveloped(p);
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }
double rel(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return (a - b).norm() / b.norm(); }

void table(const std::string& data) {
  struct Named {
    std::string name;
    Particle p;
  };
  std::vector<Named> parts;
  parts.push_back({"reference", qsphere::read_particle(data + "/particles/reference.json").particle});
  for (const char* n : {"a", "b", "c", "d"})
    parts.push_back({n, qsphere::read_particle(data + "/particles/" + n + ".json").particle});
  Particle chain, tet;
  for (int i = 0; i < 5; ++i) chain.spheres.push_back({Eigen::Vector3d(-0.8 + 0.4 * i, 0, 0), 0.3});
  const double t = 1 / std::sqrt(3.0);
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(t, t, t), Eigen::Vector3d(t, -t, -t), Eigen::Vector3d(-t, t, -t), Eigen::Vector3d(-t, -t, t)})
    tet.spheres.push_back({0.4 * v, 0.5});
  parts.push_back({"chain of 5", enveloped(chain)});
  parts.push_back({"tetrahedral 4", enveloped(tet)});
  parts.push_back({"random 200", random_clump(200, 17)});
  std::printf("| particle | N | union / V_env | filled / V_env | Yade sum / V_env | exact | voxel | Monte Carlo | Halton QMC |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Named& np : parts) {
    const Particle& p = np.p;
    double best = INFINITY;
    qsphere::UnionProperties u;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      u = qsphere::union_properties(p);
      best = std::min(best, seconds_since(t0));
    }
    const double R = p.enveloping_radius, Venv = 4.0 / 3.0 * kPi * R * R * R;
    double sum = 0;
    for (const Sphere& s : p.spheres) sum += 4.0 / 3.0 * kPi * s.radius * s.radius * s.radius;
    const UnionQuery q(p.spheres);
    const double B = (q.hi() - q.lo()).prod();
    // Points that fit in the exact computation's time (calibrated on 10⁶).
    auto t0 = std::chrono::steady_clock::now();
    std::mt19937_64 calib(1);
    sample(q, 1000000, [&](std::uint64_t i) {
      return Eigen::Vector3d(qsphere::counter_uniform(1, i, 0), qsphere::counter_uniform(1, i, 1), qsphere::counter_uniform(1, i, 2));
    });
    const double per_point = seconds_since(t0) / 1e6;
    const auto n = std::uint64_t(std::max(1000.0, best / per_point));
    const Estimate mc = estimate(sample(q, n, [&](std::uint64_t i) {
                                   return Eigen::Vector3d(qsphere::counter_uniform(7, i, 0), qsphere::counter_uniform(7, i, 1),
                                                          qsphere::counter_uniform(7, i, 2));
                                 }),
                                 B);
    const Estimate qmc = estimate(sample(q, n, [&](std::uint64_t i) {
                                    return Eigen::Vector3d(radical_inverse(i + 1, 2), radical_inverse(i + 1, 3), radical_inverse(i + 1, 5));
                                  }),
                                  B);
    const auto m = std::uint64_t(std::max(10.0, std::floor(std::cbrt(double(n)))));
    const Estimate vox = estimate(sample(q, m * m * m, [&](std::uint64_t i) {
                                    return Eigen::Vector3d((double(i % m) + 0.5) / double(m), (double(i / m % m) + 0.5) / double(m),
                                                           (double(i / (m * m)) + 0.5) / double(m));
                                  }),
                                  B);
    const double V = u.union_body.volume;
    const Eigen::Matrix3d& I = u.union_body.inertia;
    std::printf("| %s | %zu | %.5f | %.5f | %.3f | %.1f ms | %.1e V, %.1e I (%llu³) | %.1e V (%.1fσ), %.1e I (%.1e pts) | %.1e V, %.1e I |\n",
                np.name.c_str(), p.spheres.size(), V / Venv, u.filled.volume / Venv, sum / Venv, 1e3 * best, rel(vox.volume, V),
                rel(vox.inertia, I), static_cast<unsigned long long>(m), rel(mc.volume, V), std::abs(mc.volume - V) / mc.volume_sd,
                rel(mc.inertia, I), double(n), rel(qmc.volume, V), rel(qmc.inertia, I));
    std::fflush(stdout);
  }
}

void mc(std::uint64_t points) {
  std::printf("| N | exact union V | 10^8-point MC V | z(V) | max z(first moment) | max z(second moment) | exact | MC |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int n : {10, 100, 1000, 10000}) {
    const Particle p = random_clump(n, 3);
    auto t0 = std::chrono::steady_clock::now();
    const qsphere::MassProperties u = qsphere::union_mass_properties(p);
    const double t_exact = seconds_since(t0);
    const UnionQuery q(p.spheres);
    const double B = (q.hi() - q.lo()).prod();
    t0 = std::chrono::steady_clock::now();
    const Sums s = sample(q, points, [&](std::uint64_t i) {
      return Eigen::Vector3d(qsphere::counter_uniform(11, i, 0), qsphere::counter_uniform(11, i, 1), qsphere::counter_uniform(11, i, 2));
    });
    const double t_mc = seconds_since(t0);
    // z-scores of each sample mean against the exact value: V, ∫x, ∫x xᵀ (about the origin).
    const double N = double(s.n);
    auto z = [&](int i, double exact) {
      const double mean = s.v[i] / N, var = std::max(0.0, s.sq[i] / N - mean * mean);
      return (B * mean - exact) / (B * std::sqrt(var / N));
    };
    const double V = u.volume;
    const Eigen::Vector3d M1 = V * u.centroid;
    const Eigen::Matrix3d Ic = u.inertia;
    // S about the origin from the inertia about the centroid: S_c = ½tr(I)·1 − I, S = S_c + V c cᵀ.
    const Eigen::Matrix3d Sc = 0.5 * Ic.trace() * Eigen::Matrix3d::Identity() - Ic;
    const Eigen::Matrix3d S = Sc + V * u.centroid * u.centroid.transpose();
    double z1 = 0, z2 = 0;
    for (int i = 0; i < 3; ++i) z1 = std::max(z1, std::abs(z(1 + i, M1[i])));
    const double Sv[6] = {S(0, 0), S(1, 1), S(2, 2), S(0, 1), S(0, 2), S(1, 2)};
    for (int i = 0; i < 6; ++i) z2 = std::max(z2, std::abs(z(4 + i, Sv[i])));
    std::printf("| %d | %.10f | %.10f | %+.2f | %.2f | %.2f | %.2f s | %.1f s |\n", n, V, B * s.v[0] / N, z(0, V), z1, z2, t_exact, t_mc);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "table" && argc > 2) {
    table(argv[2]);
  } else if (mode == "write" && argc > 3) {  // the random clump of `mc` as a qsphere particle file
    qsphere::ParticleFile f;
    f.particle = random_clump(std::stoi(argv[2]), 3);
    f.meta = {{"generator", "union_estimators random_clump"}, {"n", std::stoi(argv[2])}, {"seed", 3}};
    std::FILE* o = std::fopen(argv[3], "w");
    if (!o) return 2;
    std::fputs(qsphere::particle_to_json(f).c_str(), o);
    std::fclose(o);
  } else if (mode == "mc") {
    mc(argc > 2 ? std::stoull(argv[2]) : 100000000ull);
  } else {
    std::fprintf(stderr, "usage: union_estimators table DATA_DIR | mc [POINTS] | write N FILE\n");
    return 2;
  }
  return 0;
}
