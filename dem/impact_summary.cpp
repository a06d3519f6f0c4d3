// summary.json of an impact ensemble: statistics, histograms, prediction, scene. SI units.
// Thread-safety: pure functions.
#include "dem/impact_summary.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/ensemble.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/files.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::dem {

namespace {

nlohmann::json material_json(const Material& m) {
  if (m.rigid) return {{"rigid", true}};
  nlohmann::json j = {{"E", m.E}, {"nu", m.nu}};
  if (m.density > 0) j["density"] = m.density;
  return j;
}

nlohmann::json stat_json(const Statistic& s) {
  return {{"mean", s.mean}, {"sd", s.sd}, {"ci95", s.ci95}, {"min", s.min}, {"max", s.max}, {"n", s.n}};
}

}  // namespace

nlohmann::json impact_summary(const Scene& s, const ImpactOptions& o, const ImpactEngine& engine, const std::string& particle,
                              std::uint64_t seed, std::span<const ImpactResult> all, const std::string& version) {
  // Statistics over the impacts that ended (an incomplete one hit the time limit mid-flight:
  // its durations are not final); their number is reported.
  std::vector<ImpactResult> r;
  for (const auto& x : all)
    if (x.complete) r.push_back(x);
  std::vector<double> col(r.size());
  auto column = [&](auto get) {
    for (std::size_t i = 0; i < r.size(); ++i) col[i] = double(get(r[i]));
    return describe(col);
  };
  nlohmann::json stats;
  stats["contacts_max"] = stat_json(column([](const auto& x) { return x.contacts_max; }));
  stats["contacts_distinct"] = stat_json(column([](const auto& x) { return x.contacts_distinct; }));
  stats["contact_phases"] = stat_json(column([](const auto& x) { return x.contact_phases; }));
  stats["f_max"] = stat_json(column([](const auto& x) { return x.f_max; }));
  stats["t_contact"] = stat_json(column([](const auto& x) { return x.t_contact; }));
  stats["t_in_contact"] = stat_json(column([](const auto& x) { return x.t_in_contact; }));
  stats["restitution"] = stat_json(column([](const auto& x) { return x.restitution; }));
  stats["rotational_energy_fraction"] = stat_json(column([](const auto& x) { return x.rotational_energy_fraction; }));
  stats["abs_energy_error"] = stat_json(column([](const auto& x) { return std::abs(x.energy_error); }));
  stats["steps"] = stat_json(column([](const auto& x) { return x.steps; }));

  nlohmann::json hist;
  {
    int cmax = 0;
    for (const auto& x : r) cmax = std::max(cmax, x.contacts_max);
    std::vector<std::uint64_t> counts(cmax + 1, 0);
    for (const auto& x : r) counts[x.contacts_max]++;
    std::vector<int> values(cmax + 1);
    for (int i = 0; i <= cmax; ++i) values[i] = i;
    hist["contacts_max"] = {{"values", values}, {"counts", counts}};
  }
  auto hist_of = [&](auto get) {
    for (std::size_t i = 0; i < r.size(); ++i) col[i] = get(r[i]);
    const auto d = describe(col);
    const auto h = histogram(col, d.min, d.max, s.histogram_bins);
    return nlohmann::json{{"edges", h.edges}, {"counts", h.counts}};
  };
  hist["f_max"] = hist_of([](const auto& x) { return x.f_max; });
  hist["t_contact"] = hist_of([](const auto& x) { return x.t_contact; });
  const std::uint64_t incomplete = all.size() - r.size();

  // The single-contact prediction against the simulation, over the complete impacts: relative
  // errors where one subsphere touched at a time, and the multi-contact criterion's record.
  nlohmann::json prediction;
  {
    std::size_t single = 0, sequential = 0, predicted = 0, observed = 0, both = 0;
    double ef = 0, et = 0, f_single = 0, t_single = 0;
    for (const auto& x : r) {
      const bool multi = x.contacts_max >= 2;
      observed += multi;
      predicted += x.multi_contact_predicted;
      both += multi && x.multi_contact_predicted;
      f_single += x.f_max_single / double(r.size());
      t_single += x.t_contact_single / double(r.size());
      if (x.contacts_max != 1) continue;
      ++single;
      sequential += x.contacts_distinct > 1;  // one at a time, but more than one in turn
      ef = std::max(ef, std::abs(x.f_max_single / x.f_max - 1));
      et = std::max(et, std::abs(x.t_contact_single / x.t_contact - 1));
    }
    const double n = double(std::max<std::size_t>(1, r.size()));
    prediction = {{"model", "elastic frictionless Hertz impact through the first subsphere, effective mass of the rotation model"},
                  {"single_contact_fraction", double(single) / n},
                  {"single_contact_sequential", sequential},
                  {"f_max_rel_error_max", ef},
                  {"t_contact_rel_error_max", et},
                  {"predicted_multi_contact_fraction", double(predicted) / n},
                  {"observed_multi_contact_fraction", double(observed) / n},
                  {"multi_contact_predicted_and_observed", both},
                  {"multi_contact_predicted_only", predicted - both},
                  {"multi_contact_observed_only", observed - both},
                  {"f_max_single_mean", f_single},
                  {"t_contact_single_mean", t_single}};
  }

  const auto& e = s.effects;
  nlohmann::json effects = {{"normal", "hertz"}, {"damping", name(e.damping)}, {"tangential", name(e.tangential)},
                            {"rotation", name(e.rotation)}, {"gravity", e.gravity ? nlohmann::json(std::vector<double>{e.g.x(), e.g.y(), e.g.z()}) : nlohmann::json(nullptr)}};
  if (e.damping == Damping::viscoelastic) effects["restitution"] = e.restitution;
  if (e.tangential == Tangential::coulomb) effects["friction"] = e.friction;
  const nlohmann::json scene = {
      {"file", s.source},
      {"particle", particle},
      {"scale_m", s.scale},
      {"mass_model", name(s.mass_model)},
      {"mass_kg", o.mass.mass},
      {"inertia_kg_m2", std::vector<double>{o.mass.inertia(0, 0), o.mass.inertia(1, 1), o.mass.inertia(2, 2),
                                            o.mass.inertia(0, 1), o.mass.inertia(0, 2), o.mass.inertia(1, 2)}},
      {"particle_material", material_json(s.particle)},
      {"wall_material", material_json(s.wall)},
      {"v0", s.v0},
      {"orientation", s.orientation_file.empty() ? nlohmann::json(name(s.orientation)) : nlohmann::json(s.orientation_file)},
      {"effects", effects},
      {"integrator", {{"scheme", "velocity-verlet"}, {"dt", engine.dt()}, {"dt_auto", s.integrator.dt == 0}, {"max_time", engine.max_time()}, {"endpoint_correction", s.integrator.endpoint_correction}}},
  };
  return {{"format", "qsphere-impacts/1"},
          {"version", version},
          {"seed", seed},
          {"rng", kCounterRngName},
          {"count", all.size()},
          {"incomplete", incomplete},
          {"scene", scene},
          {"statistics", stats},
          {"histograms", hist},
          {"prediction", prediction}};
}

namespace {
// A number of the record, null (a statistic over no impacts) read as NaN.
double number_at(const nlohmann::json& j, const char* key, const std::string& source, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(source, where + "." + key, "missing");
  const auto& v = j[key];
  if (v.is_null()) return NAN;
  if (!v.is_number()) throw InputError(source, where + "." + key, "must be a number");
  return v.get<double>();
}
}  // namespace

SummaryStatistic ImpactSummaryFile::statistic(std::string_view name) const {
  const std::string where = "statistics." + std::string(name);
  if (!json.contains("statistics") || !json["statistics"].contains(std::string(name)))
    throw InputError(source, where, "missing");
  const auto& j = json["statistics"][std::string(name)];
  SummaryStatistic s;
  s.mean = number_at(j, "mean", source, where);
  s.sd = number_at(j, "sd", source, where);
  s.ci95 = number_at(j, "ci95", source, where);
  s.min = number_at(j, "min", source, where);
  s.max = number_at(j, "max", source, where);
  s.n = std::uint64_t(number_at(j, "n", source, where));
  return s;
}

const nlohmann::json& ImpactSummaryFile::prediction() const {
  if (!json.contains("prediction") || !json["prediction"].is_object()) throw InputError(source, "prediction", "missing");
  return json["prediction"];
}

ImpactSummaryFile parse_impact_summary(const std::string& text, const std::string& source) {
  ImpactSummaryFile f;
  f.source = source;
  try {
    f.json = parse_json(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(source, "", std::string("not JSON: ") + e.what());
  }
  f.count = std::uint64_t(number_at(f.json, "count", source, "summary"));
  f.incomplete = std::uint64_t(number_at(f.json, "incomplete", source, "summary"));
  if (!f.json.contains("scene") || !f.json["scene"].is_object()) throw InputError(source, "scene", "missing");
  f.mass_kg = number_at(f.json["scene"], "mass_kg", source, "scene");
  if (!f.json["scene"].contains("orientation") || !f.json["scene"]["orientation"].is_string())
    throw InputError(source, "scene.orientation", "must be a string");
  f.orientation = f.json["scene"]["orientation"].get<std::string>();
  return f;
}

ImpactSummaryFile read_impact_summary(const std::string& path) { return parse_impact_summary(read_text(path), path); }

}  // namespace qsphere::dem
