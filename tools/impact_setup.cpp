// Scene-to-engine wiring and impact table output. SI units. Thread-safety: pure functions.
#include "tools/impact_setup.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "geometry/error.hpp"
#include "geometry/exact_statistics.hpp"
#include "geometry/particle_io.hpp"

namespace qsphere::cli {

dem::ImpactOptions impact_options(const dem::Scene& s, const std::string& particle_path) {
  const std::string path = particle_path.empty() ? s.particle_file : particle_path;
  if (path.empty()) throw InputError(s.source, "particle.file", "no particle: give particle.file or --particle");
  const Particle p = normalised(read_particle(path).particle);
  const double R = s.scale;
  dem::ImpactOptions o;
  o.particle = s.particle;
  o.wall = s.wall;
  o.v0 = s.v0;
  o.effects = s.effects;
  o.integrator = s.integrator;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // centre of mass, m, body frame (origin O)
  switch (s.mass_model) {
    case dem::MassModel::enveloping_sphere:
      o.mass.mass = s.particle.density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
      o.mass.inertia = Eigen::Matrix3d::Identity() * 0.4 * o.mass.mass * R * R;
      break;
    case dem::MassModel::solid: {
      const MassProperties m = mass_properties(p);
      if (!m.graph.radial_graph)
        throw InputError(path, "outer surface", m.graph.summary() + ": mass = \"solid\" needs a closed radial graph");
      o.mass.mass = s.particle.density * m.volume * R * R * R;
      o.mass.inertia = s.particle.density * std::pow(R, 5) * m.inertia;
      centre = m.centroid * R;
      break;
    }
    case dem::MassModel::given:
      o.mass.mass = s.given_mass;
      o.mass.inertia = s.given_inertia;
      centre = s.given_centre;
      break;
  }
  for (const auto& sp : p.spheres) o.spheres.push_back({sp.centre * R - centre, sp.radius * R});
  return o;
}

std::vector<Eigen::Quaterniond> impact_orientations(const dem::Scene& s, std::uint64_t count, std::uint64_t seed) {
  if (!s.orientation_file.empty()) {
    std::vector<Eigen::Quaterniond> q = dem::read_orientations(s.orientation_file);
    if (count > q.size())
      throw InputError("--count", "", "the orientation file " + s.orientation_file + " has only " + std::to_string(q.size()) + " orientations");
    if (count) q.resize(count);
    return q;
  }
  std::vector<Eigen::Quaterniond> q(count);
  for (std::uint64_t i = 0; i < count; ++i) q[i] = dem::ensemble_orientation(s.orientation, seed, i);
  return q;
}

namespace {
void put(std::string& out, double v) {
  v += 0.0;  // −0 prints as 0
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void put(std::string& out, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
}  // namespace

std::string impacts_csv(std::span<const Eigen::Quaterniond> q, std::span<const dem::ImpactResult> r) {
  std::string out =
      "index,qw,qx,qy,qz,contacts_max,contacts_distinct,f_max,t_contact,t_in_contact,contact_phases,"
      "vx,vy,vz,wx,wy,wz,restitution,rotational_energy_fraction,energy_error,steps,complete\n";
  out.reserve(out.size() + r.size() * 300);
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto& x = r[i];
    put(out, std::uint64_t(i));
    for (double v : {q[i].w(), q[i].x(), q[i].y(), q[i].z()}) out += ',', put(out, v);
    out += ',', put(out, std::uint64_t(x.contacts_max));
    out += ',', put(out, std::uint64_t(x.contacts_distinct));
    for (double v : {x.f_max, x.t_contact, x.t_in_contact}) out += ',', put(out, v);
    out += ',', put(out, std::uint64_t(x.contact_phases));
    for (double v : {x.v.x(), x.v.y(), x.v.z(), x.w.x(), x.w.y(), x.w.z(), x.restitution,
                     x.rotational_energy_fraction, x.energy_error})
      out += ',', put(out, v);
    out += ',', put(out, x.steps);
    out += x.complete ? ",1\n" : ",0\n";
  }
  return out;
}

dem::ImpactEngine make_engine(const std::string& scene_path, const dem::ImpactOptions& options) {
  try {
    return dem::ImpactEngine(options);
  } catch (const std::invalid_argument& e) {
    throw InputError(scene_path, "", e.what());
  }
}

}  // namespace qsphere::cli
