// Particle file I/O (JSON via nlohmann). Units as stored. Thread-safety: pure functions.
#include "geometry/model/particle_io.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/base/error.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere {

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

double number_at(const nlohmann::json& j, const std::string& source, const std::string& entry) {
  if (!j.is_number()) throw InputError(source, entry, "must be a number");
  return j.get<double>();
}

// JSON meta written with the same 17-digit rule as the geometry; nlohmann's own dump is used
// for strings (escaping) and integers.
void write_json_value(std::ostringstream& o, const nlohmann::json& j, int indent) {
  const std::string pad(indent, ' ');
  if (j.is_object()) {
    if (j.empty()) { o << "{}"; return; }
    o << "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) o << ",\n";
      first = false;
      o << pad << "  " << json_text(nlohmann::json(it.key())) << ": ";
      write_json_value(o, it.value(), indent + 2);
    }
    o << "\n" << pad << "}";
  } else if (j.is_array()) {
    o << "[";
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i) o << ", ";
      write_json_value(o, j[i], indent + 2);
    }
    o << "]";
  } else if (j.is_number_float()) {
    o << format_double(j.get<double>());
  } else {
    o << json_text(j);
  }
}

}  // namespace

ParticleFile parse_particle(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = parse_json(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, "", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(source, "", "top level must be a JSON object");
  static const char* const known[] = {"format", "enveloping_radius", "spheres", "meta"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) throw InputError(source, it.key(), "unknown key");
  }
  if (!j.contains("format"))
    throw InputError(source, "format", std::string("missing format tag (expected \"") +
                                           kParticleFormat + "\")");
  if (!j["format"].is_string() || j["format"].get<std::string>() != kParticleFormat)
    throw InputError(source, "format",
                     std::string("wrong format tag ") + json_text(j["format"]) + " (expected \"" +
                         kParticleFormat + "\")");
  ParticleFile f;
  if (!j.contains("enveloping_radius")) throw InputError(source, "enveloping_radius", "missing");
  f.particle.enveloping_radius = number_at(j["enveloping_radius"], source, "enveloping_radius");
  if (!j.contains("spheres") || !j["spheres"].is_array())
    throw InputError(source, "spheres", "missing or not an array of [x, y, z, r]");
  const auto& arr = j["spheres"];
  f.particle.spheres.reserve(arr.size());
  for (std::size_t k = 0; k < arr.size(); ++k) {
    const std::string entry = "spheres[" + std::to_string(k) + "]";
    const auto& e = arr[k];
    if (!e.is_array() || e.size() != 4)
      throw InputError(source, entry, "must be an array of 4 numbers [x, y, z, r]");
    Sphere s;
    for (int i = 0; i < 3; ++i) s.centre[i] = number_at(e[i], source, entry);
    s.radius = number_at(e[3], source, entry);
    f.particle.spheres.push_back(s);
  }
  if (j.contains("meta")) {
    if (!j["meta"].is_object()) throw InputError(source, "meta", "must be a JSON object");
    f.meta = j["meta"];
  }
  validate_particle(f.particle, source);
  return f;
}

ParticleFile read_particle(const std::string& path) {
  if (std::filesystem::is_directory(path)) throw InputError(path, "", "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_particle(s.str(), path);
}

std::string particle_to_json(const ParticleFile& f) {
  std::ostringstream o;
  o << "{\n  \"format\": \"" << kParticleFormat << "\",\n";
  o << "  \"enveloping_radius\": " << format_double(f.particle.enveloping_radius) << ",\n";
  o << "  \"spheres\": [";
  const auto& sp = f.particle.spheres;
  for (std::size_t k = 0; k < sp.size(); ++k) {
    o << (k ? ",\n    [" : "\n    [") << format_double(sp[k].centre.x()) << ", "
      << format_double(sp[k].centre.y()) << ", " << format_double(sp[k].centre.z()) << ", "
      << format_double(sp[k].radius) << "]";
  }
  o << "\n  ],\n  \"meta\": ";
  write_json_value(o, f.meta, 2);
  o << "\n}\n";
  return o.str();
}

}  // namespace qsphere
