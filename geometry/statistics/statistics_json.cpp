// The JSON records of the depth statistics and mass properties. Depths /R. Thread-safety: pure
// functions.
#include "geometry/statistics/statistics_json.hpp"

#include <cmath>

#include "geometry/base/counter_rng.hpp"
#include "geometry/base/version.hpp"

namespace qsphere {

namespace {

nlohmann::json json_num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json iso_record(const Iso25178& i) {
  return {{"Sa", json_num(i.Sa)}, {"Sq", json_num(i.Sq)}, {"Ssk", json_num(i.Ssk)}, {"Sku", json_num(i.Sku)},
          {"Sp", json_num(i.Sp)}, {"Sv", json_num(i.Sv)}, {"Sz", json_num(i.Sz)}};
}

nlohmann::json measure_record(const MeasureStatistics& m) {
  return {{"total", m.total},      {"z_mean", m.z_mean}, {"z_mean_error", m.z_mean_error},
          {"z_median", m.z_median}, {"z_std", m.z_std},   {"p", m.p},
          {"iso25178", iso_record(m.iso)}};
}

nlohmann::json json_vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json json_mat(const Eigen::Matrix3d& m) {
  return {{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}};
}

}  // namespace

nlohmann::json mass_properties_json(const MassProperties& m, double L, double rho) {
  const double L2 = L * L, L3 = L2 * L, L5 = L3 * L2;
  nlohmann::json j = {{"volume", m.volume * L3},
                      {"area", m.area * L2},
                      {"mass", m.volume * L3 * rho},
                      {"centroid", json_vec(m.centroid * L)},
                      {"inertia", json_mat(m.inertia * L5 * rho)},
                      {"principal_moments", json_vec(m.principal_moments * L5 * rho)},
                      {"axes", json_mat(m.axes)}};
  return j;
}

nlohmann::json props_json(const ClumpProperties& c, const MassProperties& envelope, double scale, double density) {
  const MassProperties& m = c.solid;
  const double L3 = scale * scale * scale;
  nlohmann::json j = mass_properties_json(m, scale, density);
  j["format"] = "qsphere-props/1";
  j["version"] = kVersion;
  j["scale"] = scale;
  j["density"] = density;
  j["volume_error"] = m.volume_error * L3;
  j["radial_graph"] = m.graph.radial_graph;
  j["solid_from"] = c.solid_is_radial ? "outer surface" : "union with cavities filled";
  j["enveloping_sphere"] = mass_properties_json(envelope, scale, density);
  const UnionProperties& u = c.union_body;
  j["union"] = mass_properties_json(u.union_body, scale, density);
  j["union"]["volume_error"] = u.union_body.volume_error * L3;
  j["cavity_volume"] = (m.volume - u.union_body.volume) * L3;
  j["pieces"] = u.pieces;
  nlohmann::json cav = nlohmann::json::array();
  for (const UnionShell& s : u.shells)
    if (s.cavity)
      cav.push_back({{"volume", s.volume * L3}, {"area", s.area * scale * scale}, {"centroid", json_vec(s.centroid * scale)}});
  j["cavities"] = cav;
  return j;
}

void props_in_file_frame(nlohmann::json& j, const Eigen::Vector3d& origin) {
  j["file_origin"] = {origin.x(), origin.y(), origin.z()};
  auto shift = [&](nlohmann::json& v) {
    for (int i = 0; i < 3; ++i) v[i] = v[i].get<double>() + origin[i];
  };
  shift(j["centroid"]);
  shift(j["union"]["centroid"]);
  shift(j["enveloping_sphere"]["centroid"]);
  for (auto& cv : j["cavities"]) shift(cv["centroid"]);
  if (j.contains("shape")) shift(j["shape"]["centroid"]);
}

void add_shape_mass(nlohmann::json& j, const nlohmann::json& meta, const std::string& source, double scale, double density) {
  const std::optional<MassProperties> m = carried_shape_mass(meta, source);
  if (!m) return;
  j["shape"] = mass_properties_json(*m, scale, density);
  const auto src = meta["shape_mass"].find("source");
  j["shape"]["source"] = src != meta["shape_mass"].end() && src->is_string() ? src->get<std::string>() : "";
}

nlohmann::json exact_profile_json(const ExactProfile& e, double tol) {
  nlohmann::json j;
  j["format"] = "qsphere-exact-profile/1";
  j["version"] = kVersion;
  j["tol"] = tol;
  j["radial_graph"] = e.graph.radial_graph;
  j["radial_graph_report"] = e.graph.summary();
  j["hole_fraction"] = e.hole_fraction;
  j["z_min"] = e.z_min;
  j["z_max"] = e.z_max;
  j["deepest_direction"] = {e.deepest_direction.x(), e.deepest_direction.y(), e.deepest_direction.z()};
  j["histogram_edges"] = e.edges;
  j["solid_angle"] = measure_record(e.solid_angle);
  j["surface"] = measure_record(e.surface);
  j["patches"] = e.patches;
  j["arcs"] = e.arcs;
  j["vertices"] = e.vertices;
  j["units"] = "depths normalised by the enveloping radius R; surface total /R^2";
  return j;
}

nlohmann::json profile_json(const DepthProfile& r, const ProfileOptions& o) {
  nlohmann::json j;
  j["format"] = "qsphere-profile/1";
  j["version"] = kVersion;
  j["measure"] = to_string(o.measure);
  j["directions"] = o.random ? "random" : (o.measure == Measure::SolidAngle ? "fibonacci" : "angle-lattice");
  if (o.random) {
    j["seed"] = o.seed;
    j["rng"] = kCounterRngName;
  }
  j["rays"] = r.rays;
  j["holes"] = r.holes;
  j["hole_fraction"] = r.hole_fraction;
  j["z_mean"] = json_num(r.z_mean);
  j["z_median"] = json_num(r.z_median);
  j["z_std"] = json_num(r.z_std);
  j["z_min"] = json_num(r.z_min);
  j["z_max"] = json_num(r.z_max);
  j["z_max_sampled"] = json_num(r.z_max_sampled);
  j["deepest_direction"] = {r.deepest_direction.x(), r.deepest_direction.y(), r.deepest_direction.z()};
  j["histogram"] = {{"edges", r.edges}, {"p", r.p}, {"outside_range", r.outside_range}};
  j["iso25178"] = iso_record(r.iso);
  j["units"] = "depths normalised by the enveloping radius R";
  return j;
}

}  // namespace qsphere
