// TOML scene parsing with strict checking (toml++), and a scene's translation into engine options,
// engine and orientations. SI units. Thread-safety: pure functions.
#include "dem/scene.hpp"

#include <toml++/toml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <fstream>
#include <locale>
#include <map>
#include <set>
#include <sstream>

#include "dem/time_step.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/nearest_name.hpp"

namespace qsphere::dem {

namespace {

// One spelling table per choice: parsing, error messages and name() all read it.
template <class E>
struct Names;
template <>
struct Names<Damping> {
  static constexpr std::pair<const char*, Damping> table[] = {{"none", Damping::none}, {"viscoelastic", Damping::viscoelastic}};
};
template <>
struct Names<Tangential> {
  static constexpr std::pair<const char*, Tangential> table[] = {{"none", Tangential::none}, {"coulomb", Tangential::coulomb}};
};
template <>
struct Names<Rotation> {
  static constexpr std::pair<const char*, Rotation> table[] = {
      {"none", Rotation::none}, {"isotropic", Rotation::isotropic}, {"full", Rotation::full}};
};
template <>
struct Names<MassModel> {
  static constexpr std::pair<const char*, MassModel> table[] = {
      {"enveloping-sphere", MassModel::enveloping_sphere}, {"solid", MassModel::solid}, {"given", MassModel::given},
      {"shape", MassModel::shape}};
};
template <>
struct Names<OrientationSampling> {
  static constexpr std::pair<const char*, OrientationSampling> table[] = {
      {"uniform", OrientationSampling::uniform}, {"paper-angles", OrientationSampling::paper_angles}};
};

template <class E>
std::map<std::string, E> options() {
  std::map<std::string, E> m;
  for (const auto& [n, e] : Names<E>::table) m[n] = e;
  return m;
}

template <class E>
const char* name_in_table(E e) {
  for (const auto& [n, v] : Names<E>::table)
    if (v == e) return n;
  return "?";
}

// A path in a scene is relative to the scene's own directory.
std::string resolve(const std::string& source, const std::filesystem::path& f) {
  return f.is_absolute() ? f.string() : (std::filesystem::path(source).parent_path() / f).lexically_normal().string();
}

std::string where(const std::string& key, const toml::node* n) {
  if (n && n->source().begin.line > 0) return key + " (line " + std::to_string(n->source().begin.line) + ")";
  return key;
}

// Every key a section can hold, so an unknown key is named with the nearest known one before a
// missing required key is reported (a misspelt "frction" is unknown, not "friction" missing).
const std::map<std::string, std::vector<std::string>>& known_keys() {
  static const std::map<std::string, std::vector<std::string>> k = {
      {"", {"particle", "wall", "impacts", "effects", "integrator", "output"}},
      {"particle", {"file", "scale", "mass", "mass_kg", "inertia", "centre_of_mass", "material"}},
      {"particle.material", {"E", "nu", "density", "rigid"}},
      {"wall", {"E", "nu", "density", "rigid"}},
      {"impacts", {"v0", "count", "seed", "orientation", "orientation_file"}},
      {"effects", {"normal", "damping", "restitution", "tangential", "friction", "gravity", "rotation"}},
      {"integrator", {"scheme", "dt", "auto_fraction", "max_time", "endpoint_correction"}},
      {"output", {"histogram_bins"}},
  };
  return k;
}

// " (did you mean \"effects.friction\"?)" for the known key nearest to `key`, when one is close.
std::string nearest_key(const std::string& section, const std::string& key) {
  const auto it = known_keys().find(section);
  const std::string best = it == known_keys().end() ? "" : nearest_name(key, it->second);
  return best.empty() ? "" : " (did you mean \"" + (section.empty() ? best : section + "." + best) + "\"?)";
}

// One TOML table being read: every key must be taken by a getter, so what is left is unknown.
class Section {
 public:
  Section(const toml::table* t, std::string name, const std::string& source, const toml::node* self,
          std::map<std::string, std::size_t>& lines)
      : t_(t), name_(std::move(name)), source_(source), self_(self), lines_(lines) {
    if (!name_.empty() && self_ && self_->source().begin.line > 0) lines_[name_] = self_->source().begin.line;
    // Unknown keys first, before any getter can report a required key as missing.
    if (t_)
      for (const auto& [k, v] : *t_) {
        const auto it = known_keys().find(name_);
        const std::string key(k.str());
        if (it != known_keys().end() && std::find(it->second.begin(), it->second.end(), key) == it->second.end())
          throw InputError(source_, where(full(key), &v), "unknown key" + nearest_key(name_, key));
      }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& rule) const {
    throw InputError(source_, where(full(key), node(key)), rule);
  }
  bool has(const std::string& key) const { return t_ && t_->contains(key); }
  const toml::node* node(const std::string& key) const { return t_ ? t_->get(key) : nullptr; }
  std::string full(const std::string& key) const { return name_.empty() ? key : name_ + "." + key; }

  double number(const std::string& key, std::optional<double> fallback = std::nullopt) {
    use(key);
    const toml::node* n = node(key);
    if (!n) {
      if (fallback) return *fallback;
      missing(key);
    }
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      if (!std::isfinite(*v)) fail(key, "must be a finite number");
      return *v;
    }
    fail(key, "must be a number");
  }
  std::uint64_t integer(const std::string& key, std::uint64_t fallback, std::uint64_t lo, std::uint64_t hi) {
    use(key);
    const toml::node* n = node(key);
    if (!n) return fallback;
    if (!n->is_integer()) fail(key, "must be an integer");
    const auto v = n->value<std::int64_t>().value();
    if (v < 0 || std::uint64_t(v) < lo || std::uint64_t(v) > hi)
      fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return std::uint64_t(v);
  }
  std::string text(const std::string& key, std::optional<std::string> fallback = std::nullopt) {
    use(key);
    const toml::node* n = node(key);
    if (!n) {
      if (fallback) return *fallback;
      missing(key);
    }
    if (!n->is_string()) fail(key, "must be a string");
    return n->value<std::string>().value();
  }
  bool flag(const std::string& key, bool fallback) {
    use(key);
    const toml::node* n = node(key);
    if (!n) return fallback;
    if (!n->is_boolean()) fail(key, "must be true or false");
    return n->value<bool>().value();
  }
  std::vector<double> numbers(const std::string& key) {
    use(key);
    const toml::node* n = node(key);
    if (!n) missing(key);
    const toml::array* a = n->as_array();
    if (!a) fail(key, "must be an array of numbers");
    std::vector<double> out;
    for (const auto& e : *a) {
      auto v = e.value<double>();
      if (!v || !(e.is_integer() || e.is_floating_point()) || !std::isfinite(*v)) fail(key, "must be an array of finite numbers");
      out.push_back(*v);
    }
    return out;
  }
  template <class E>
  E choice(const std::string& key, const std::map<std::string, E>& options, E fallback) {
    if (!has(key)) {
      use(key);
      return fallback;
    }
    const std::string v = text(key);
    const auto it = options.find(v);
    if (it == options.end()) {
      std::string list;
      for (const auto& [k, _] : options) list += (list.empty() ? "" : " | ") + k;
      fail(key, "unknown value \"" + v + "\" (one of: " + list + ")");
    }
    return it->second;
  }
  Section sub(const std::string& key, bool required) {
    used_.insert(key);
    const toml::node* n = node(key);
    if (!n) {
      if (required) missing(key);
      return Section(nullptr, full(key), source_, nullptr, lines_);
    }
    if (!n->is_table()) fail(key, "must be a table");
    return Section(n->as_table(), full(key), source_, n, lines_);
  }
  /// Unknown keys are errors: a misspelt effect must not silently fall back to a default.
  void done() const {
    if (!t_) return;
    for (const auto& [k, v] : *t_)
      if (!used_.count(std::string(k.str())))
        throw InputError(source_, where(full(std::string(k.str())), &v), "unknown key" + nearest_key(name_, std::string(k.str())));
  }

 private:
  // Marks `key` as read and records its line for later messages.
  void use(const std::string& key) {
    used_.insert(key);
    if (const toml::node* n = node(key); n && n->source().begin.line > 0) lines_[full(key)] = n->source().begin.line;
  }
  [[noreturn]] void missing(const std::string& key) const {
    throw InputError(source_, where(name_.empty() ? key : name_, self_), "missing required key \"" + full(key) + "\"");
  }
  const toml::table* t_;
  std::string name_;
  const std::string& source_;
  const toml::node* self_;
  std::set<std::string> used_;
  std::map<std::string, std::size_t>& lines_;
};

// The first of the shared rules (impact.hpp) that `s` breaks, as an InputError naming the file
// and the key's line.
void raise_first(const Scene& s, const std::vector<OptionProblem>& problems) {
  if (!problems.empty()) throw InputError(s.source, s.where(problems.front().field), problems.front().rule);
}

// `no_density`: why this material takes no density (empty: it needs one).
void read_material(Section& m, Material& out, const std::string& no_density) {
  out.rigid = m.flag("rigid", false);
  if (out.rigid) {
    if (m.has("E") || m.has("nu")) m.fail(m.has("E") ? "E" : "nu", "a rigid material takes no elastic constants");
  } else {
    out.E = m.number("E");
    out.nu = m.number("nu");
  }
  if (no_density.empty()) {
    out.density = m.number("density");
    if (!(out.density > 0)) m.fail("density", "density must be > 0 kg/m^3");
  } else if (m.has("density")) {
    m.fail("density", no_density);
  }
  m.done();
}

// Values that are possible but far outside what their unit makes physical: most likely a value
// in another unit (GPa for Pa, mm for m, g/cm^3 for kg/m^3). The ranges hold every solid a
// granular study uses: from hydrogels (E ~ 1e3 Pa) to diamond (1.2e12 Pa), from aerogel
// (density ~ 10 kg/m^3) to osmium (22 590), grains from 0.1 µm to 1 m.
void unit_warnings(Scene& s) {
  auto warn = [&](const std::string& key, const std::string& text) { s.warnings.push_back(s.where(key) + ": " + text); };
  auto modulus = [&](const Material& m, const std::string& key) {
    if (m.rigid) return;
    char buf[320];
    if (m.E < 1e3) {
      std::snprintf(buf, sizeof buf, "E = %g Pa is softer than any solid (gels start near 1e3 Pa); E is in Pa: %g GPa is %g", m.E, m.E,
                    m.E * 1e9);
      warn(key, buf);
    } else if (m.E > 2e12) {
      std::snprintf(buf, sizeof buf, "E = %g Pa is stiffer than diamond (1.2e12 Pa); E is in Pa", m.E);
      warn(key, buf);
    }
  };
  modulus(s.particle, "particle.material.E");
  modulus(s.wall, "wall.E");
  char buf[320];
  if (s.mass_model != MassModel::given && (s.particle.density < 10 || s.particle.density > 25000)) {
    std::snprintf(buf, sizeof buf, "density = %g kg/m^3 is outside 10..25000 (aerogel to osmium); it is in kg/m^3: %g g/cm^3 is %g",
                  s.particle.density, s.particle.density, s.particle.density * 1e3);
    warn("particle.material.density", buf);
  }
  if (s.scale > 1) {
    std::snprintf(buf, sizeof buf, "scale = %g m: a particle of radius %g m; scale is R in m (%g mm is %g)", s.scale, s.scale, s.scale,
                  s.scale * 1e-3);
    warn("particle.scale", buf);
  } else if (s.scale < 1e-7) {
    std::snprintf(buf, sizeof buf, "scale = %g m: a particle of radius below 0.1 um, where Hertz contact of rigid grains does not hold; scale is R in m",
                  s.scale);
    warn("particle.scale", buf);
  }
  if (s.v0 > 1000) {
    std::snprintf(buf, sizeof buf, "v0 = %g m/s is beyond 1 km/s, far past where elastic Hertz contact holds; v0 is in m/s (%g mm/s is %g)",
                  s.v0, s.v0, s.v0 * 1e-3);
    warn("impacts.v0", buf);
  }
  if (s.effects.gravity && s.effects.g.z() > 0) {
    std::snprintf(buf, sizeof buf,
                  "gravity [%g, %g, %g] m/s^2 points away from the wall (z = 0, normal +z: the particle comes from z > 0); "
                  "towards the wall is [0, 0, -9.81]",
                  s.effects.g.x(), s.effects.g.y(), s.effects.g.z());
    warn("effects.gravity", buf);
  } else if (s.effects.gravity && s.effects.g.norm() > 1e3) {
    std::snprintf(buf, sizeof buf, "|gravity| = %g m/s^2 is over 100 g; gravity is in m/s^2 (9.81 on Earth)", s.effects.g.norm());
    warn("effects.gravity", buf);
  }
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source, "line " + std::to_string(e.source().begin.line), std::string(e.description()));
  }
  Scene s;
  s.source = source;
  Section top(&root, "", s.source, nullptr, s.key_lines);

  Section part = top.sub("particle", true);
  if (part.has("file")) s.particle_file = resolve(source, part.text("file"));
  s.scale = part.number("scale");
  if (!(s.scale > 0)) part.fail("scale", "the enveloping radius R must be > 0 m");
  s.mass_model = part.choice("mass", options<MassModel>(), MassModel::enveloping_sphere);
  const bool given = s.mass_model == MassModel::given;
  if (given) {
    s.given_mass = part.number("mass_kg");
    const std::vector<double> I = part.numbers("inertia");
    if (I.size() == 3) s.given_inertia = Eigen::Vector3d(I[0], I[1], I[2]).asDiagonal();
    else if (I.size() == 6) s.given_inertia << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    else part.fail("inertia", "must be [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg m^2)");
    raise_first(s, check_mass({s.given_mass, s.given_inertia}, true));
    if (part.has("centre_of_mass")) {
      const std::vector<double> c = part.numbers("centre_of_mass");
      if (c.size() != 3) part.fail("centre_of_mass", "must be [x, y, z] (m, body frame)");
      s.given_centre = Eigen::Vector3d(c[0], c[1], c[2]);
    }
  } else {
    for (const char* k : {"mass_kg", "inertia", "centre_of_mass"})
      if (part.has(k)) part.fail(k, "only with mass = \"given\"");
  }
  {
    Section mat = part.sub("material", true);
    read_material(mat, s.particle, given ? "not used with mass = \"given\" (mass_kg sets the mass)" : "");
  }
  part.done();
  {
    Section wall = top.sub("wall", true);
    read_material(wall, s.wall, "not used: the wall's mass plays no part (it is fixed)");
  }
  raise_first(s, check_materials(s.particle, s.wall));

  Section imp = top.sub("impacts", true);
  s.v0 = imp.number("v0");
  raise_first(s, check_motion(s.v0, Eigen::Vector2d::Zero()));
  s.count = imp.integer("count", s.count, 1, 100'000'000);
  s.seed = imp.integer("seed", s.seed, 0, std::uint64_t(INT64_MAX));
  if (imp.has("orientation_file")) {
    for (const char* k : {"orientation", "count", "seed"})
      if (imp.has(k)) imp.fail(k, "not used with orientation_file (the file gives the orientations)");
    s.orientation_file = resolve(source, imp.text("orientation_file"));
  }
  s.orientation = imp.choice("orientation", options<OrientationSampling>(), OrientationSampling::uniform);
  imp.done();

  Section fx = top.sub("effects", false);
  fx.choice<int>("normal", {{"hertz", 0}}, 0);
  auto& e = s.effects;
  e.damping = fx.choice("damping", options<Damping>(), Damping::none);
  if (e.damping == Damping::viscoelastic) {
    e.restitution = fx.number("restitution");
  } else if (fx.has("restitution")) {
    fx.fail("restitution", "only with damping = \"viscoelastic\"");
  }
  e.tangential = fx.choice("tangential", options<Tangential>(), Tangential::none);
  if (e.tangential == Tangential::coulomb) {
    e.friction = fx.number("friction");
  } else if (fx.has("friction")) {
    fx.fail("friction", "only with tangential = \"coulomb\"");
  }
  if (fx.has("gravity")) {
    const std::vector<double> g = fx.numbers("gravity");
    if (g.size() != 3) fx.fail("gravity", "must be [gx, gy, gz] (m/s^2)");
    e.gravity = true;
    e.g = Eigen::Vector3d(g[0], g[1], g[2]);
  }
  e.rotation = fx.choice("rotation", options<Rotation>(), Rotation::isotropic);
  raise_first(s, check_effects(e));
  fx.done();

  Section in = top.sub("integrator", false);
  in.choice<int>("scheme", {{"velocity-verlet", 0}}, 0);
  if (in.has("dt")) {
    const toml::node* n = in.node("dt");
    if (n->is_string()) {
      if (in.text("dt") != "auto") in.fail("dt", "must be a step in s or \"auto\"");
      s.integrator.dt = 0;
    } else {
      s.integrator.dt = in.number("dt");
      // 0 would mean "auto" to the engine: here it is a value out of range, as is a second or more.
      if (!(s.integrator.dt > 0 && s.integrator.dt < 1)) in.fail("dt", "time step must be in (0, 1) s");
    }
  }  // absent: IntegratorOptions' default
  s.integrator.auto_fraction = in.number("auto_fraction", s.integrator.auto_fraction);
  if (in.has("auto_fraction") && s.integrator.dt > 0) in.fail("auto_fraction", "only with dt = \"auto\"");
  if (!(s.integrator.auto_fraction > 0 && s.integrator.auto_fraction <= 0.1)) in.fail("auto_fraction", "must be in (0, 0.1]");
  s.integrator.max_time = in.number("max_time", 0.0);
  s.integrator.endpoint_correction = in.flag("endpoint_correction", true);
  raise_first(s, check_integrator(s.integrator));
  in.done();

  Section out = top.sub("output", false);
  s.histogram_bins = out.integer("histogram_bins", s.histogram_bins, 1, 10000);
  out.done();
  top.done();
  unit_warnings(s);
  return s;
}

namespace {
toml::table parse_toml(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source, "line " + std::to_string(e.source().begin.line), std::string(e.description()));
  }
}
std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1) parts.push_back(key.substr(start, dot - start));
  parts.push_back(key.substr(start));
  for (const auto& p : parts)
    if (p.empty()) throw InputError(key, "", "a scene key is dotted names, such as effects.friction");
  return parts;
}
void collect_keys(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string full = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) collect_keys(*sub, full, out);
    else out.push_back(full);
  }
}
}  // namespace

std::string scene_text_with(std::string_view text, const std::string& source, const std::string& key, const std::string& value) {
  toml::table root = parse_toml(text, source);
  const std::vector<std::string> parts = split_key(key);
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      if (value.empty()) return std::string(text);  // removing what is not there
      n = &t->insert_or_assign(parts[i], toml::table{}).first->second;
    }
    if (!n->is_table()) throw InputError(key, "", parts[i] + " is not a table");
    t = n->as_table();
  }
  if (value.empty()) {
    t->erase(parts.back());
  } else {
    toml::table v;
    try {
      v = toml::parse("v = " + value);
    } catch (const toml::parse_error& e) {
      throw InputError(key, "", "not a TOML value: " + value);
    }
    t->insert_or_assign(parts.back(), *v.get("v"));
  }
  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

std::string scene_value(std::string_view text, const std::string& source, const std::string& key) {
  const toml::table root = parse_toml(text, source);
  const toml::node* n = &root;
  for (const auto& p : split_key(key)) {
    const toml::table* t = n->as_table();
    n = t ? t->get(p) : nullptr;
    if (!n) return "";
  }
  std::ostringstream out;
  if (n->is_table()) out << *n->as_table();
  else if (n->is_array()) out << *n->as_array();
  else n->visit([&](const auto& v) { out << v; });
  return out.str();
}

std::vector<std::string> scene_keys(std::string_view text, const std::string& source) {
  std::vector<std::string> out;
  collect_keys(parse_toml(text, source), "", out);
  return out;
}

const char* name(Damping d) { return name_in_table(d); }
const char* name(Tangential t) { return name_in_table(t); }
const char* name(Rotation r) { return name_in_table(r); }
const char* name(MassModel m) { return name_in_table(m); }
const char* name(OrientationSampling o) { return name_in_table(o); }

template <class E>
std::optional<E> from_name(std::string_view text) {
  for (const auto& [n, e] : Names<E>::table)
    if (text == n) return e;
  return std::nullopt;
}
template std::optional<Damping> from_name(std::string_view);
template std::optional<Tangential> from_name(std::string_view);
template std::optional<Rotation> from_name(std::string_view);
template std::optional<MassModel> from_name(std::string_view);
template std::optional<OrientationSampling> from_name(std::string_view);

void Scene::override_by(const std::string& key, const std::string& flag) {
  key_lines.erase(key);
  overridden[key] = flag;
}

std::string Scene::where(const std::string& key) const {
  if (const auto o = overridden.find(key); o != overridden.end()) return key + " (set by " + o->second + ")";
  const auto it = key_lines.find(key);
  return it == key_lines.end() ? key : key + " (line " + std::to_string(it->second) + ")";
}

ImpactOptions impact_options(const Scene& s, std::span<const Subsphere> spheres, const UnitSolid* solid) {
  const double R = s.scale;
  ImpactOptions o;
  o.particle = s.particle;
  o.wall = s.wall;
  o.v0 = s.v0;
  o.effects = s.effects;
  o.integrator = s.integrator;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // centre of mass, m, body frame (origin O)
  switch (s.mass_model) {
    case MassModel::enveloping_sphere:
      o.mass.mass = s.particle.density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
      o.mass.inertia = Eigen::Matrix3d::Identity() * 0.4 * o.mass.mass * R * R;
      break;
    case MassModel::solid:
    case MassModel::shape:
      if (!solid)
        throw InputError(s.source, s.where("particle.mass"), std::string("mass = \"") + name(s.mass_model) + "\" needs the " +
                                                                 (s.mass_model == MassModel::solid ? "solid's" : "fitted shape's") + " mass properties");
      o.mass.mass = s.particle.density * solid->volume * R * R * R;
      o.mass.inertia = s.particle.density * std::pow(R, 5) * solid->inertia;
      centre = solid->centroid * R;
      break;
    case MassModel::given:
      o.mass.mass = s.given_mass;
      o.mass.inertia = s.given_inertia;
      centre = s.given_centre;
      break;
  }
  for (const auto& sp : spheres) o.spheres.push_back({sp.centre * R - centre, sp.radius * R});
  return o;
}

ImpactEngine make_engine(const Scene& s, const ImpactOptions& o, const std::string& particle_source, bool guard_step) {
  if (const auto p = check(o); !p.empty()) {
    if (p.front().field.rfind("particle.spheres", 0) == 0) throw InputError(particle_source, p.front().field, p.front().rule);
    raise_first(s, p);
  }
  std::optional<ImpactEngine> e;
  try {
    e.emplace(o);
  } catch (const InputError& x) {  // the rules only the engine can check (an automatic step)
    throw InputError(s.source, s.where(x.entry()), x.rule());
  }
  if (guard_step)
    if (const TimeStepCheck c = check_time_step(o, e->dt()); c.verdict == StepVerdict::refuse)
      throw InputError(s.source, s.where("integrator.dt"), c.message);
  return std::move(*e);
}

std::string step_warning(const Scene& s, const ImpactOptions& o, const ImpactEngine& e) {
  const TimeStepCheck c = check_time_step(o, e.dt());
  return c.verdict == StepVerdict::warn ? s.where("integrator.dt") + ": " + c.message : std::string();
}

std::vector<Eigen::Quaterniond> impact_orientations(const Scene& s, std::uint64_t count, std::uint64_t seed) {
  if (!s.orientation_file.empty()) {
    std::vector<Eigen::Quaterniond> q = read_orientations(s.orientation_file);
    if (count > q.size())
      throw InputError("--impacts", "", "the orientation file " + s.orientation_file + " has only " + std::to_string(q.size()) +
                                          " orientations");
    if (count) q.resize(count);
    return q;
  }
  std::vector<Eigen::Quaterniond> q(count);
  for (std::uint64_t i = 0; i < count; ++i) q[i] = ensemble_orientation(s.orientation, seed, i);
  return q;
}

Scene load_scene(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "", "cannot read the scene file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_scene(ss.str(), path);
}

std::vector<Eigen::Quaterniond> parse_orientations(std::string_view text, const std::string& source) {
  std::vector<Eigen::Quaterniond> q;
  std::size_t pos = 0;
  for (std::size_t no = 1; pos < text.size(); ++no) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (q.empty() && line.compare(first, 2, "qw") == 0) continue;  // the header
    const std::string entry = "line " + std::to_string(no);
    double v[4];
    std::istringstream is(line);
    is.imbue(std::locale::classic());
    for (int i = 0; i < 4; ++i) {
      if (!(is >> v[i])) throw InputError(source, entry, "expected qw,qx,qy,qz");
      if (i < 3 && !(is.peek() == ',' && is.get())) throw InputError(source, entry, "expected qw,qx,qy,qz");
    }
    std::string rest;
    if (is >> rest) throw InputError(source, entry, "expected qw,qx,qy,qz and nothing after");
    const Eigen::Quaterniond qq(v[0], v[1], v[2], v[3]);
    // Scaled by the largest component first: 1e300 or 1e-200 components normalise without overflow.
    const double big = qq.coeffs().cwiseAbs().maxCoeff();
    if (!qq.coeffs().allFinite() || !(big > 0.0)) throw InputError(source, entry, "quaternion must be finite and non-zero");
    q.push_back(Eigen::Quaterniond(qq.coeffs() / big).normalized());
  }
  if (q.empty()) throw InputError(source, "", "no orientations");
  return q;
}

std::vector<Eigen::Quaterniond> read_orientations(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "", "cannot read the orientation file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_orientations(ss.str(), path);
}

void apply_overrides(Scene& s, const SceneOverrides& o, const std::string& prefix) {
  auto unknown = [&](const std::string& flag, const std::string& value, const char* allowed) {
    return InputError(flag, "", "unknown value '" + value + "' (" + allowed + ")");
  };
  if (!o.orientation.empty()) {
    const std::string flag = prefix + "orientation";
    const auto v = from_name<OrientationSampling>(o.orientation);
    if (!v) throw unknown(flag, o.orientation, "uniform or paper-angles");
    if (!s.orientation_file.empty()) throw InputError(flag, "", "the scene reads its orientations from a file");
    s.orientation = *v;
    s.override_by("impacts.orientation", flag);
  }
  if (!o.mass.empty()) {
    const std::string flag = prefix + "mass";
    const auto v = from_name<MassModel>(o.mass);
    if (!v || *v == MassModel::given) throw unknown(flag, o.mass, "enveloping-sphere, solid or shape");
    if (s.mass_model == MassModel::given) throw InputError(flag, "", "the scene gives its own mass properties");
    s.mass_model = *v;
    s.override_by("particle.mass", flag);
  }
  if (!o.rotation.empty()) {
    const std::string flag = prefix + "rotation";
    const auto v = from_name<Rotation>(o.rotation);
    if (!v) throw unknown(flag, o.rotation, "none, isotropic or full");
    s.effects.rotation = *v;
    s.override_by("effects.rotation", flag);
  }
}

}  // namespace qsphere::dem
