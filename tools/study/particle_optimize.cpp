// The optimisation driver: options checked once, the search, the result's meta. Normalised units.
// Thread-safety: see the header.
#include "tools/study/particle_optimize.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/base/version.hpp"
#include "optimize/heuristic_random.hpp"

namespace qsphere::optimize {

namespace {

std::string read_scene_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read the scene file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// "--max-evals" as a flag, "max_evals" as a keyword.
std::string flag_name(const ParticleOptimizeOptions& a, std::string name) {
  if (!a.flag_prefix.empty()) return a.flag_prefix + name;
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

}  // namespace

void check_options(const ParticleOptimizeOptions& a) {
  const auto flag = [&](const char* name) { return flag_name(a, name); };
  const auto require_in = [&](bool ok, const char* name, const std::string& rule) {
    if (!ok) throw InputError(flag(name), "", rule);
  };
  require_in(a.n >= 4 && a.n <= 100000, "n", "must be an integer from 4 to 100000");
  require_in(a.bins >= 2 && a.bins <= 1000, "bins", "must be an integer from 2 to 1000");
  require_in(a.rays <= 100000000, "rays", "must be an integer from 0 to 100000000");
  require_in(a.rays_start <= 100000000, "rays-start", "must be an integer from 0 to 100000000");
  require_in(a.threshold >= 0 && a.threshold <= 1, "threshold", "must be a number from 0 to 1");
  require_in(a.starts >= 1 && a.starts <= 64, "starts", "must be an integer from 1 to 64");
  require_in(a.match == "depth" || a.match == "contact" || a.match == "both", "match", "must be depth, contact or both");
  require_in(a.contact_directions >= 1000 && a.contact_directions <= 2000000, "contact-directions",
             "must be an integer from 1000 to 2000000");
  require_in(a.max_evals != 0 || a.max_seconds > 0 || a.stall != 0 || a.target > 0, "max-evals",
             "give at least one stopping rule (evaluations, seconds, stall or target)");
  const bool contact = a.match != "depth";
  require_in(!contact || !a.scene.empty(), "scene", flag("match") + " " + a.match + " needs an impact scene");
  require_in(contact || a.scene.empty(), "scene", "only with " + flag("match") + " contact or both");
  require_in(a.match == "both" || a.contact_weight == 1, "contact-weight", "only with " + flag("match") + " both");
  require_in(a.contact_weight >= 0 && std::isfinite(a.contact_weight), "contact-weight", "must be finite and >= 0");
}

ParticleOptimizeResult optimize_particle(const ParticleFile& rf, const std::string& reference_source,
                                         const ParticleOptimizeOptions& a, const EmbreeDevice& device,
                                         const CheckpointFile* saved, const std::string& resume_source) {
  check_options(a);
  const bool contact = a.match != "depth";
  const auto flag = [&](const char* name) { return flag_name(a, name); };
  const auto require_in = [&](bool ok, const char* name, const std::string& rule) {
    if (!ok) throw InputError(flag(name), "", rule);
  };
  const ParticleGeometry ref(normalised(rf.particle), device, reference_source);
  ShapeOptimizeOptions o;
  o.shape.n = a.n;
  o.shape.rays = a.rays ? a.rays : default_training_rays(a.n);
  require_in(o.shape.rays >= 1000, "rays", "at least 1000 training directions");
  o.shape.rays_start = a.rays_start ? a.rays_start : std::min(o.shape.rays, default_start_rays(a.n));
  require_in(o.shape.rays_start >= 1000, "rays-start", "at least 1000 training directions");
  require_in(o.shape.rays_start <= o.shape.rays, "rays-start", "must not exceed " + flag("rays"));
  o.shape.r_min = a.r_min;
  o.shape.r_max = a.r_max;
  o.shape.sink_max = a.sink_max;
  o.shape.free_directions = a.free_directions;
  o.seed = a.seed;
  o.max_evals = a.max_evals;
  o.max_seconds = a.max_seconds;
  o.target = a.target;
  o.stall = a.stall;
  o.refresh = a.refresh;
  o.starts = a.starts;
  o.threshold = a.threshold;
  const ReferenceHistogram h = reference_histogram(ref, a.bins);
  const ShapeBounds b = shape_bounds(h, o.shape);
  std::string scene_text;
  if (contact) {
    scene_text = read_scene_text(a.scene);
    const dem::Scene scene = dem::parse_scene(scene_text, a.scene);
    o.contact = contact_match(scene, ref.normalised(), h, o.shape, a.match == "both" ? Match::both : Match::contact,
                              a.contact_weight, a.contact_directions);
  }
  // The run's identity: a checkpoint resumes only the run that wrote it.
  nlohmann::json params = {{"n", a.n}, {"bins", a.bins}, {"rays", o.shape.rays},
                           {"rays_start", o.shape.rays_start}, {"refresh", a.refresh},
                           {"threshold", a.threshold},
                           {"r_min", b.r_min}, {"r_max", b.r_max},
                           {"sink_max", b.sink_max}, {"free_directions", a.free_directions},
                           {"reference", particle_to_json(rf)}};
  if (contact) {  // a depth run's identity is today's
    params["match"] = a.match;
    params["scene"] = scene_text;
    params["contact_weight"] = a.contact_weight;
    params["contact_directions"] = a.contact_directions;
  }
  ParticleOptimizeResult out;
  out.checkpoint.identity = CheckpointIdentity{params, a.seed, kVersion};
  if (saved) require_same_run(*saved, out.checkpoint.identity, resume_source);
  o.progress = a.progress;
  o.best = a.best;
  o.stop = a.stop;
  out.run = optimize_shape(h, o, saved ? &saved->checkpoint : nullptr, device);
  const ShapeOptimizeResult& r = out.run;
  if (r.interrupted) {
    out.interrupted = true;
    out.checkpoint.checkpoint = r.checkpoint;
    // The best particle so far, marked: its error is the search's training estimate only.
    out.particle.particle = r.particle;
    out.particle.meta = {{"generator", "hro-shape"},
                         {"interrupted", true},
                         {"note", "interrupted before the search ended: no held-out check; resume with --checkpoint"},
                         {"reference", reference_source},
                         {"seed", a.seed},
                         {"goal", r.checkpoint.state.goal},
                         {"histogram_error_training_percent", 100 * r.checkpoint.state.goal},
                         {"evaluations", r.checkpoint.state.evals},
                         {"version", kVersion}};
    return out;
  }
  out.particle.particle = r.particle;
  const ExactProfile& e = r.heldout;
  double rmin = INFINITY;
  for (const auto& s : r.particle.spheres) rmin = std::min(rmin, s.radius);
  out.particle.meta = {
      {"generator", "hro-shape"},
      {"parameters", {{"n", a.n}, {"bins", a.bins}, {"rays", r.rays}, {"rays_start", r.rays_start},
                      {"refresh", a.refresh}, {"threshold", a.threshold},
                      {"r_min", r.r_min}, {"r_max", r.r_max}, {"sink_max", r.sink_max},
                      {"free_directions", a.free_directions}, {"max_evals", a.max_evals},
                      {"max_seconds", a.max_seconds}, {"target", a.target}, {"stall", a.stall},
                      {"starts", r.starts}, {"chosen_start", r.chosen_start}, {"run_seed", r.run_seed}}},
      {"reference", reference_source},
      {"bin_edges", h.edges},
      {"p_reference", h.p},
      {"seed", a.seed},
      {"rng", kHroGenerator},
      {"goal", r.state.goal},
      {"histogram_error_training_percent", 100 * r.state.goal},
      {"histogram_error_heldout_percent", 100 * r.heldout_error},
      {"heldout_method", "exact band areas (profile --exact)"},
      {"z_max", e.z_max},
      {"z_mean", e.solid_angle.z_mean},
      {"z_median", e.solid_angle.z_median},
      {"radial_graph", e.graph.radial_graph},
      {"dent_within_radii", e.z_max <= rmin},
      {"evaluations", r.state.evals},
      {"accepted", r.state.accepted},
      {"stop_reason", r.stop_reason},
      {"evaluations_all_starts", r.evaluations_all_starts},
      {"time_s", r.time_s},
      {"version", kVersion}};
  if (contact) {
    const ContactReference& cr = o.contact->reference;
    const ContactHeldOut& ch = *r.contact_heldout;
    out.contact_reference = cr;
    nlohmann::json& meta = out.particle.meta;
    meta["histogram_error_training_percent"] = 100 * r.training_depth;
    meta["match"] = a.match;
    meta["scene"] = a.scene;
    meta["parameters"]["match"] = a.match;
    meta["parameters"]["contact_weight"] = a.contact_weight;
    meta["parameters"]["contact_directions"] = a.contact_directions;
    meta["contact"] = {
        {"goal_training", r.training_contact},
        {"goal_heldout", ch.goal},
        {"definition", "W1(F_max)/mean F_max,ref + W1(T_c)/mean T_c,ref + KS(F_max) + |P_multi - P_multi,ref|, single-contact predictions"},
        {"heldout_method", "exact support regions (qsphere support --exact), distributions on the goal's grids"},
        {"measure", to_string(o.contact->options.measure)},
        {"f_max_mean", ch.f_mean}, {"t_contact_mean", ch.t_mean}, {"multi_contact_probability", ch.multi},
        {"f_max_mean_rel_diff", ch.f_mean_rel}, {"t_contact_mean_rel_diff", ch.t_mean_rel},
        {"ks_f_max", ch.ks_f}, {"ks_t_contact", ch.ks_t},
        {"reference", {{"f_max_mean", cr.f_mean}, {"t_contact_mean", cr.t_mean}, {"multi_contact_probability", cr.multi}}},
        {"units", "N, s"}};
  }
  return out;
}

std::string optimize_report(const ParticleOptimizeResult& res, const std::string& output) {
  const ShapeOptimizeResult& r = res.run;
  const ExactProfile& e = r.heldout;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "wrote %s: N = %zu, histogram error %.3f %% held out (exact), %.3f %% on the training rays;\n"
                "z_max %.5f, z_mean %.5f, z_median %.5f; %llu evaluations (%llu accepted) in %.1f s, stopped on %s%s\n",
                output.c_str(), r.particle.spheres.size(), 100 * r.heldout_error, 100 * r.training_depth, e.z_max,
                e.solid_angle.z_mean, e.solid_angle.z_median, (unsigned long long)r.state.evals,
                (unsigned long long)r.state.accepted, r.time_s, r.stop_reason.c_str(),
                e.graph.radial_graph ? "" : ("\nwarning: " + e.graph.summary()).c_str());
  std::string text = buf;
  if (res.contact_reference) {
    const ContactHeldOut& ch = *r.contact_heldout;
    std::snprintf(buf, sizeof buf,
                  "contact goal %.5f held out (exact), %.5f training; predicted F_max %+.3f %%, T_c %+.3f %%, "
                  "multi-contact %.4f (reference %.4f), KS(F_max) %.4f\n",
                  ch.goal, r.training_contact, 100 * ch.f_mean_rel, 100 * ch.t_mean_rel, ch.multi,
                  res.contact_reference->multi, ch.ks_f);
    text += buf;
  }
  return text;
}

}  // namespace qsphere::optimize
