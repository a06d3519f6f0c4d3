// Checkpoint files of `qsphere optimize`: writing, strict parsing and the same-run check.
// Units: the optimiser's (R = 1). Thread-safety: pure functions.
#include "optimize/shape_checkpoint.hpp"

#include <cmath>
#include <set>

#include "geometry/base/error.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::optimize {

namespace {

using nlohmann::json;

const json& member(const json& o, const char* key, const std::string& source, const std::string& where) {
  const auto it = o.find(key);
  if (it == o.end()) throw InputError(source, where + key, "missing");
  return *it;
}

void only_keys(const json& o, std::initializer_list<const char*> keys, const std::string& source, const std::string& where) {
  const std::set<std::string> allowed(keys.begin(), keys.end());
  for (auto it = o.begin(); it != o.end(); ++it)
    if (!allowed.count(it.key())) throw InputError(source, where + it.key(), "not a key of a checkpoint");
}

std::uint64_t count(const json& o, const char* key, const std::string& source, const std::string& where) {
  const json& v = member(o, key, source, where);
  if (!v.is_number_unsigned()) throw InputError(source, where + key, "must be an integer >= 0");
  return v.get<std::uint64_t>();
}

double finite(const json& o, const char* key, const std::string& source, const std::string& where) {
  const json& v = member(o, key, source, where);
  if (!v.is_number() || !std::isfinite(v.get<double>())) throw InputError(source, where + key, "must be a finite number");
  return v.get<double>();
}

std::vector<double> finite_array(const json& o, const char* key, const std::string& source, const std::string& where) {
  const json& v = member(o, key, source, where);
  if (!v.is_array() || v.empty()) throw InputError(source, where + key, "must be a non-empty array of numbers");
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      throw InputError(source, where + key + "[" + std::to_string(i) + "]", "must be a finite number");
    out.push_back(v[i].get<double>());
  }
  return out;
}

}  // namespace

std::string checkpoint_json(const CheckpointFile& f) {
  const HroState& s = f.checkpoint.state;
  const json state = {{"x", s.x}, {"sigma", s.sigma}, {"goal", s.goal}, {"evals", s.evals}, {"accepted", s.accepted},
                      {"last_improvement", s.last_improvement}, {"seconds", s.seconds},
                      {"refresh_progress", s.refresh_progress}, {"rng_state", s.rng_state}};
  const json j = {{"format", kCheckpointFormat}, {"version", f.identity.version}, {"parameters", f.identity.parameters},
                  {"seed", f.identity.seed}, {"run_seed", f.checkpoint.run_seed}, {"state", state}};
  return json_text(j) + "\n";
}

CheckpointFile parse_checkpoint(std::string_view text, const std::string& source) {
  json j;
  try {
    j = parse_json(text);
  } catch (const json::exception& e) {
    throw InputError(source, "", std::string("malformed checkpoint: ") + e.what());
  }
  if (!j.is_object()) throw InputError(source, "", "a checkpoint is a JSON object");
  const json& format = member(j, "format", source, "");
  if (!format.is_string()) throw InputError(source, "format", "must be a string");
  if (format == "qsphere-checkpoint/1")
    throw InputError(source, "format", "written by an earlier qsphere (qsphere-checkpoint/1, no version); remove it to start afresh");
  if (format != kCheckpointFormat)
    throw InputError(source, "format", "must be \"" + std::string(kCheckpointFormat) + "\", not " + json_text(format));
  only_keys(j, {"format", "version", "parameters", "seed", "run_seed", "state"}, source, "");
  CheckpointFile f;
  const json& version = member(j, "version", source, "");
  if (!version.is_string()) throw InputError(source, "version", "must be a string");
  f.identity.version = version.get<std::string>();
  f.identity.parameters = member(j, "parameters", source, "");
  if (!f.identity.parameters.is_object()) throw InputError(source, "parameters", "must be an object");
  f.identity.seed = count(j, "seed", source, "");
  f.checkpoint.run_seed = count(j, "run_seed", source, "");
  const json& st = member(j, "state", source, "");
  if (!st.is_object()) throw InputError(source, "state", "must be an object");
  const std::string w = "state.";
  only_keys(st, {"x", "sigma", "goal", "evals", "accepted", "last_improvement", "seconds", "refresh_progress", "rng_state"},
            source, w);
  HroState& s = f.checkpoint.state;
  s.x = finite_array(st, "x", source, w);
  s.sigma = finite_array(st, "sigma", source, w);
  if (s.sigma.size() != s.x.size()) throw InputError(source, "state.sigma", "must have as many entries as state.x");
  s.goal = finite(st, "goal", source, w);
  s.evals = count(st, "evals", source, w);
  s.accepted = count(st, "accepted", source, w);
  s.last_improvement = count(st, "last_improvement", source, w);
  if (s.accepted > s.evals) throw InputError(source, "state.accepted", "exceeds state.evals");
  if (s.last_improvement > s.evals) throw InputError(source, "state.last_improvement", "exceeds state.evals");
  s.seconds = finite(st, "seconds", source, w);
  if (s.seconds < 0) throw InputError(source, "state.seconds", "must be >= 0");
  s.refresh_progress = finite(st, "refresh_progress", source, w);
  if (!(s.refresh_progress >= 0 && s.refresh_progress <= 1)) throw InputError(source, "state.refresh_progress", "must be in [0, 1]");
  const json& rng = member(st, "rng_state", source, w);
  if (!rng.is_string()) throw InputError(source, "state.rng_state", "must be a string");
  s.rng_state = rng.get<std::string>();
  if (s.rng_state.empty() || s.rng_state.size() % 2 != 0 ||
      s.rng_state.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw InputError(source, "state.rng_state", "must be an even number of lowercase hex digits");
  return f;
}

void require_same_run(const CheckpointFile& saved, const CheckpointIdentity& now, const std::string& source) {
  const std::string other = "written by another run: ";
  if (saved.identity.version != now.version)
    throw InputError(source, "version", other + "qsphere " + saved.identity.version + ", this is " + now.version);
  const json& a = saved.identity.parameters;
  const json& b = now.parameters;
  auto differs = [&](const char* key) {
    const bool ia = a.contains(key), ib = b.contains(key);
    return ia != ib || (ia && a[key] != b[key]);
  };
  if (differs("reference")) throw InputError(source, "parameters.reference", other + "another reference particle");
  for (const char* key : {"match", "scene", "contact_weight", "contact_directions"})
    if (differs(key)) throw InputError(source, std::string("parameters.") + key, other + "another goal (" + key + ")");
  std::string keys;
  std::set<std::string> all;
  for (auto it = a.begin(); it != a.end(); ++it) all.insert(it.key());
  for (auto it = b.begin(); it != b.end(); ++it) all.insert(it.key());
  for (const std::string& k : all)
    if (differs(k.c_str())) keys += (keys.empty() ? "" : ", ") + k;
  if (!keys.empty()) throw InputError(source, "parameters", other + "other options (" + keys + ")");
  if (saved.identity.seed != now.seed)
    throw InputError(source, "seed", other + "seed " + std::to_string(saved.identity.seed) + ", this run has " +
                                         std::to_string(now.seed));
}

}  // namespace qsphere::optimize
