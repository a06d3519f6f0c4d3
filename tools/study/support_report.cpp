// The record of `qsphere support`. Geometry /R, forces N, times s. Thread-safety: pure functions.
#include "tools/study/support_report.hpp"

#include <cmath>
#include <numbers>

#include "dem/single_contact.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/version.hpp"
#include "tools/study/scene_impact.hpp"

namespace qsphere::optimize {

namespace {

nlohmann::json histogram(const std::vector<double>& edges, const std::vector<double>& p) {
  return {{"edges", edges}, {"p", p}};
}

}  // namespace

SupportReport support_report(const Particle& p, const std::string& particle_source, const dem::Scene& scene,
                             const SupportReportOptions& o, const ParticleFile* file) {
  if (!o.measure.empty() && o.measure != "uniform" && o.measure != "paper-angles")
    throw InputError("measure", o.measure, "must be uniform or paper-angles");
  if (o.bins < 1 || o.bins > 100000) throw InputError("bins", std::to_string(o.bins), "must be an integer from 1 to 100000");
  if (o.normals > 100000000) throw InputError("normals", std::to_string(o.normals), "must be at most 1e8");
  if (!(o.tol > 0)) throw InputError("tol", "", "must be a number > 0");
  if (o.multi_contact_directions < 1 || o.multi_contact_directions > 1000000000)
    throw InputError("multi_contact_directions", "", "must be an integer from 1 to 1e9");
  if (o.random && o.normals == 0) throw InputError("random", "", "needs normals (sampled directions)");
  const dem::ImpactOptions engine = file ? scene_impact_options(scene, *file, particle_source) : scene_impact_options(scene, p, particle_source);
  SupportReport r;
  r.paper = o.measure.empty() ? scene.orientation == dem::OrientationSampling::paper_angles : o.measure == "paper-angles";
  const bool paper = r.paper;
  ContactStatisticsOptions co;
  co.measure = paper ? Measure::PaperAngles : Measure::SolidAngle;
  co.bins = o.bins;
  co.tol = o.tol;
  co.multi_contact_directions = o.multi_contact_directions;
  r.sampled = o.normals > 0;
  const bool sampled = r.sampled;
  if (sampled) {
    if (o.random) r.contact = sampled_contact_statistics(p, engine, co, o.normals, o.seed);
    else r.contact = sampled_contact_statistics(p, engine, co, o.normals);
  } else {
    r.regions = support_regions(p);
    r.contact = contact_statistics(r.regions, engine, co);
    // The owners' regions tile the sphere: their probabilities sum to 1 and solid angles to 4π.
    // Where they do not (a region lost in a degenerate arrangement), no statistic of them holds:
    // refuse rather than print values that look exact (the sampled mode does not build regions).
    const double gap = std::max(std::abs(r.contact.support.probability_total - 1),
                                std::abs(r.contact.support.solid_angle_total / (4 * std::numbers::pi) - 1));
    if (!(gap <= std::max(1e-6, 10 * std::max(o.tol, r.contact.support.error))))
      throw Error(particle_source + ": the exact support regions do not tile the sphere (their probabilities sum to " +
                  std::to_string(r.contact.support.probability_total) +
                  "), so the exact statistics would be wrong; use the sampled mode (--rays N) for this particle");
  }
  const SupportStatistics& s = r.contact.support;
  const ContactStatistics& c = r.contact;
  const SupportRegions& regions = r.regions;
  const dem::ContactBody body = dem::contact_body(engine);
  nlohmann::json owners = nlohmann::json::array();
  for (const auto& w : r.contact.support.owners)
    owners.push_back({{"index", w.index}, {"radius", w.radius}, {"solid_angle", sampled && paper ? nlohmann::json() : nlohmann::json(w.solid_angle)},
                      {"probability", w.probability}});
  const auto& I = engine.mass.inertia;
  nlohmann::json j = {
      {"format", "qsphere-support/1"},
      {"version", kVersion},
      {"particle", particle_source},
      {"measure", paper ? "paper-angles" : "uniform"},
      {"method", sampled ? "sampled" : "exact"},
      {"hull_subspheres", r.contact.support.owners.size()},
      {"owners", owners},
      {"support_depth",
       {{"mean", s.depth_mean}, {"median", s.depth_median}, {"min", s.depth_min}, {"max", s.depth_max},
        {"histogram", histogram(s.depth_edges, s.depth_p)}}},
      {"contact_radius", {{"mean", s.radius_mean}, {"histogram", histogram(c.radius_edges, c.radius_p)}}},
      {"predicted",
       {{"model", "elastic frictionless Hertz impact through the owner subsphere, effective mass of the rotation model"},
        {"f_max_mean", c.f_max_mean},
        {"f_max_std", c.f_max_std},
        {"t_contact_mean", c.t_contact_mean},
        {"t_contact_std", c.t_contact_std},
        {"f_max_histogram", {{"edges", c.f_max_edges}, {"p", c.f_max_p}, {"exact", c.f_max_histogram_exact}}},
        {"multi_contact_probability", c.multi_contact_probability},
        {"multi_contact_method", "first-order reach criterion on " + std::to_string(c.multi_contact_directions) +
                                     " directions of the measure's lattice"}}},
      {"scene",
       {{"file", scene.source},
        {"scale_m", scene.scale},
        {"mass_model", dem::name(scene.mass_model)},
        {"rotation", dem::name(scene.effects.rotation)},
        {"mass_kg", engine.mass.mass},
        {"inertia_kg_m2", std::vector<double>{I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}},
        {"effective_modulus_Pa", body.E_eff},
        {"v0", engine.v0}}},
      {"units", "geometry /R; forces N; times s; solid angles sr"}};
  if (sampled) {
    j["normals"] = o.normals;
    j["directions"] = o.random ? "random" : "lattice";
    if (o.random) {
      j["seed"] = o.seed;
      j["rng"] = kCounterRngName;
    }
  }
  else {
    j["tol"] = o.tol;
    j["error"] = s.error;
    j["arcs"] = s.arcs;
    j["vertices"] = s.vertices;
    j["dominated_subspheres"] = regions.dominated;
  }
  r.json = std::move(j);
  return r;
}

}  // namespace qsphere::optimize
