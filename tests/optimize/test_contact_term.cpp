// The contact goal of impact-equivalent particles: its distances against hand-computed values,
// the reference's exact distributions against a lattice, the incremental term against a full
// recount after thousands of moves, and the set-up rules. Geometry /R, impacts SI.
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gtest/gtest.h>

#include <memory>

#include <cmath>
#include <numeric>

#include "dem/ensemble.hpp"
#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/statistics/support.hpp"
#include "optimize/contact_statistics.hpp"
#include "optimize/contact_term.hpp"
#include "optimize/shape_optimizer.hpp"
#include "optimize/shape_problem.hpp"

namespace qsphere::optimize {
namespace {

// The paper's scene (fused silica, R = 2.5 mm, v0 = 1 m/s, enveloping-sphere mass, isotropic
// rotation) with the orientation sampling and mass model given.
dem::Scene scene(const std::string& orientation = "paper-angles", const std::string& mass = "enveloping-sphere") {
  return dem::parse_scene(
      "[particle]\nscale = 2.5e-3\nmass = \"" + mass + "\"\n[particle.material]\nE = 71e9\nnu = 0.17\ndensity = 2200\n"
      "[wall]\nE = 71e9\nnu = 0.17\n[impacts]\nv0 = 1.0\norientation = \"" + orientation + "\"\n",
      "test.toml");
}

Particle regular(std::size_t n, double radius, double depth, std::uint64_t seed) {
  RegularParticleOptions o;
  o.n = n;
  o.radius = radius;
  o.depth = depth;
  o.seed = seed;
  return generate_regular_particle(o).particle;
}

TEST(ContactGoal, DistancesOfPointMassesAreTheirSeparation) {
  // Two point masses i and j bins apart: W₁ = |i − j| Δ exactly; KS = 1 (disjoint).
  ContactReference ref;
  ref.f_edges = {0, 1, 2, 3, 4};
  ref.t_edges = {0, 2, 4};
  ref.f_p = {1, 0, 0, 0};
  ref.t_p = {0, 1};
  ref.f_mean = 2;
  ref.t_mean = 4;
  ref.multi = 0.25;
  const std::vector<double> f = {0, 0, 0, 1}, t = {0, 1};
  EXPECT_DOUBLE_EQ(contact_goal(ref, f, t, 0.5), 3.0 / 2 + 0 + 1 + 0.25);  // W₁(F)/F̄ + W₁(T)/T̄ + KS(F) + ΔP
  EXPECT_DOUBLE_EQ(ks_distance(f, ref.f_p), 1.0);
  EXPECT_DOUBLE_EQ(ks_distance(t, ref.t_p), 0.0);
  const std::vector<double> half = {0.5, 0.5, 0, 0};
  EXPECT_DOUBLE_EQ(ks_distance(half, ref.f_p), 0.5);
}

TEST(ContactGoal, TwoSampleKsOfShiftedSamples) {
  // {1,2,3} against {2,3,4}: the CDFs differ by 1/3 from x = 1 to 4; ties are stepped together.
  const std::vector<double> a = {3, 1, 2}, b = {2, 4, 3};
  EXPECT_NEAR(dem::ks_distance(a, b), 1.0 / 3, 1e-15);
  EXPECT_EQ(dem::ks_distance(a, a), 0.0);
  const std::vector<double> c = {1, 1, 1, 1}, d = {1, 2};
  EXPECT_NEAR(dem::ks_distance(c, d), 0.5, 1e-15);
}

TEST(ContactGoal, ExactDistributionsAgreeWithALattice) {
  const Particle p = regular(60, 0.35, 0.05, 3);
  const SupportRegions regions = support_regions(p);
  std::vector<dem::Subsphere> spheres;
  for (const auto& s : p.spheres) spheres.push_back({s.centre, s.radius});
  for (const char* orient : {"paper-angles", "uniform"}) {
    const dem::ImpactOptions engine = dem::impact_options(scene(orient), spheres);
    ContactStatisticsOptions o;
    o.measure = std::string(orient) == "uniform" ? Measure::SolidAngle : Measure::PaperAngles;
    const ContactStatistics cs = contact_statistics(regions, engine, o);
    for (ContactQuantity q : {ContactQuantity::f_max, ContactQuantity::t_contact}) {
      // A grid over the particle's range: the lattice's, widened by 5 % (the exact extremes lie
      // between lattice directions, within a few lattice spacings).
      double lo = INFINITY, hi = -INFINITY;
      const dem::ContactBody body = dem::contact_body(engine);
      auto value = [&](const Eigen::Vector3d& d) {
        const std::uint32_t k = support_point(p, d).owner;
        const dem::SingleContact c = dem::single_contact(body, engine.spheres[k].radius, engine.spheres[k].centre, d);
        return q == ContactQuantity::f_max ? c.f_max : c.t_contact;
      };
      const DirectionSampler coarse{200000, o.measure, false, 0};
      for (std::uint64_t i = 0; i < coarse.count; ++i) lo = std::min(lo, value(coarse(i))), hi = std::max(hi, value(coarse(i)));
      std::vector<double> edges;
      for (int j = 0; j <= 60; ++j) edges.push_back(lo - 0.05 * (hi - lo) + 1.1 * (hi - lo) * j / 60);
      const std::vector<double> exact = contact_distribution(regions, engine, q, edges, o);
      // The lattice estimate: 4e6 directions; a bin's lattice error is far below the Monte Carlo
      // √(p/M) ≤ 5e-4, and 1.5e-3 leaves room for the bins cut by many region boundaries.
      ContactStatisticsOptions lattice_options = o;
      lattice_options.multi_contact_directions = 4000000;
      const std::vector<double> lattice = [&] {
        std::vector<double> out(edges.size() - 1, 0.0);
        const DirectionSampler s{lattice_options.multi_contact_directions, o.measure, false, 0};
        for (std::uint64_t i = 0; i < lattice_options.multi_contact_directions; ++i) {
          const double v = value(s(i));
          const auto b = std::upper_bound(edges.begin(), edges.end(), v) - edges.begin() - 1;
          if (b >= 0 && b < long(out.size())) out[b] += 1.0 / double(lattice_options.multi_contact_directions);
        }
        return out;
      }();
      double total = 0, worst = 0;
      for (std::size_t j = 0; j < exact.size(); ++j) total += exact[j], worst = std::max(worst, std::abs(exact[j] - lattice[j]));
      EXPECT_NEAR(total, 1.0, 1e-8) << orient;  // the grid holds the whole range
      EXPECT_LT(worst, 1.5e-3) << orient << " quantity " << int(q);
    }
  }
}

// The tests' reference: 100 subspheres of 0.3R (quick to integrate), its depth histogram.
struct SmallReference {
  Particle particle = regular(100, 0.3, 0.05, 1);
  ReferenceHistogram h = reference_histogram(ParticleGeometry(particle, EmbreeDevice(), "ref"), 20);
  ShapeOptions so{.n = 40};
};

TEST(ContactGoal, TheReferenceItselfHasZeroHeldOutGoal) {
  const SmallReference sr;
  const Particle& ref = sr.particle;
  const ReferenceHistogram& h = sr.h;
  const ShapeOptions& so = sr.so;
  const auto m = contact_match(scene(), ref, h, so, Match::contact, 1);
  double total_f = std::accumulate(m->reference.f_p.begin(), m->reference.f_p.end(), 0.0);
  double total_t = std::accumulate(m->reference.t_p.begin(), m->reference.t_p.end(), 0.0);
  // The grids hold every value the bounds allow, the reference's included.
  EXPECT_NEAR(total_f, 1.0, 1e-8);
  EXPECT_NEAR(total_t, 1.0, 1e-8);
  const ContactHeldOut self = contact_heldout(m->reference, m->options, ref);
  EXPECT_EQ(self.goal, 0.0);  // the same exact computation on the same particle
  EXPECT_EQ(self.f_mean_rel, 0.0);
  EXPECT_EQ(self.ks_f, 0.0);
}

TEST(ContactGoal, ShapeDependentMassIsRefusedAtSetUp) {
  const SmallReference sr;
  const Particle& ref = sr.particle;
  const ReferenceHistogram& h = sr.h;
  const ShapeOptions& so = sr.so;
  try {
    contact_match(scene("paper-angles", "solid"), ref, h, so, Match::contact, 1);
    FAIL() << "solid mass accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("particle.mass"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not change with the shape"), std::string::npos) << e.what();
  }
  EXPECT_THROW(contact_match(scene(), ref, h, so, Match::both, -1), InputError);
}

TEST(ContactTerm, CapsBeyondTheMemoryBoundAreRefusedBeforeAllocating) {
  // 300 subspheres of 0.9 R near O: every cap is the whole sphere, 300 × 2e6 entries (4.8 GB).
  const SmallReference sr;
  ShapeOptions so;
  so.n = 40;
  const auto m = contact_match(scene(), sr.particle, sr.h, so, Match::contact, 1, 1000);
  ContactGoalOptions o = m->options;
  o.directions = 2000000;
  ContactTerm term(m->reference, o, 0.1, 1);
  std::vector<PackedSphere> big(300, PackedSphere{0.05, 0, 0, 0.9});
  try {
    term.rebuild(big, 0);
    FAIL() << "4.8 GB of caps accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fewer contact directions"), std::string::npos) << e.what();
  }
}

// Thousands of random moves, feasible ones accepted whatever their goal (the search's acceptance
// would keep far fewer): the incrementally kept counts must equal a full recount bit for bit.
void incremental_equals_full(const std::string& orientation, Match match) {
  const SmallReference sr;
  const Particle& ref = sr.particle;
  const ReferenceHistogram& h = sr.h;
  ShapeOptions so = sr.so;
  so.rays = so.rays_start = 20000;
  auto m = contact_match(scene(orientation), ref, h, so, match, 2.0, 20000);
  ShapeProblem problem(h, so, 7, m.get());
  problem.accept_worse_by(1e9);  // every trial that passes the constraints is checked exactly
  const ContactTerm* term = problem.contact_term();
  ASSERT_NE(term, nullptr);
  ASSERT_EQ(term->tally(), term->full_tally());
  std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> rng(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
  gsl_rng_set(rng.get(), 11);
  std::size_t accepted = 0, proposals = 0;
  std::vector<double> x = problem.point();
  for (int i = 0; i < 4000; ++i) {
    const std::size_t k = gsl_rng_uniform_int(rng.get(), so.n);
    std::vector<double> v(2);
    for (std::size_t j = 0; j < 2; ++j) {
      const std::size_t idx = k * 2 + j;
      const double span = problem.upper(idx) - problem.lower(idx);
      v[j] = std::clamp(x[idx] + 0.05 * span * gsl_ran_gaussian(rng.get(), 1.0), problem.lower(idx), problem.upper(idx));
    }
    ++proposals;
    const auto f = problem.propose(k, v);
    if (!f) continue;
    problem.accept();
    x[k * 2] = v[0], x[k * 2 + 1] = v[1];
    ++accepted;
    EXPECT_NEAR(problem.value(), (match == Match::both ? problem.depth_goal() + 2.0 * term->goal() : term->goal()), 1e-15);
    if (accepted % 400 == 0) {
      ASSERT_EQ(term->tally(), term->full_tally()) << "after " << accepted << " moves";
    }
    if (accepted == 1500) problem.refresh(3, 0.5);  // new directions, then more moves
  }
  EXPECT_GT(accepted, 1000u) << proposals;
  const ContactTerm::Tally inc = term->tally(), full = term->full_tally();
  EXPECT_EQ(inc, full);
  EXPECT_EQ(inc.deep, 0);
  EXPECT_GT(inc.multi, 0);  // the criterion was exercised
}

TEST(ContactTerm, IncrementalEqualsFullRecountAfterThousandsOfMovesPaperAngles) {
  incremental_equals_full("paper-angles", Match::contact);
}
TEST(ContactTerm, IncrementalEqualsFullRecountAfterThousandsOfMovesUniformBoth) {
  incremental_equals_full("uniform", Match::both);
}

}  // namespace
}  // namespace qsphere::optimize
