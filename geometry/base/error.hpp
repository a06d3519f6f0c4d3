// The one error model of qsphere: every failure the library raises on purpose is a qsphere::Error.
// Input errors carry the source (file, option set, flag), the entry in it and the rule broken;
// tools/main.cpp alone maps them to exit codes. Units: none.
// Thread-safety: value types. Header-only, shared by geometry/, optimize/ and dem/.
#pragma once

#include <stdexcept>
#include <string>

namespace qsphere {

/// Base of every error qsphere raises on purpose. Anything else that escapes (std::bad_alloc, a
/// std::logic_error from a broken invariant) is an internal failure.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input that breaks a documented rule (exit code 2). `source` names the file, "<stdin>", a
/// command-line flag ("--rays") or an option set ("ExactOptions"); `entry` the place inside it
/// ("spheres[12]", "line 7", "integrator.dt (line 31)", "bins"; may be empty); `rule` what was
/// wrong. The message is "source: entry: rule".
class InputError : public Error {
 public:
  InputError(std::string source, std::string entry, std::string rule)
      : Error(compose(source, entry, rule)), source_(std::move(source)), entry_(std::move(entry)),
        rule_(std::move(rule)) {}
  const std::string& source() const { return source_; }
  const std::string& entry() const { return entry_; }
  const std::string& rule() const { return rule_; }

 private:
  static std::string compose(const std::string& s, const std::string& e, const std::string& r) {
    std::string m = s;
    if (!e.empty()) m += ": " + e;
    return m + ": " + r;
  }
  std::string source_, entry_, rule_;
};

/// The message of `e` in a caller's words: a rule broken in one of the library's option structs
/// (source "RegularParticleOptions", entry "radius") names the option as the caller spells it,
/// `prefix` + the field with '_' spelt `dash` ("--radius", "--max-evals" on the command line;
/// "radius", "max_evals" in Python; "tol" is "tolerance" in both); other errors as they are.
inline std::string option_message(const InputError& e, const std::string& prefix, char dash) {
  const std::string& s = e.source();
  const bool option_struct = s.size() > 7 && s.compare(s.size() - 7, 7, "Options") == 0 && !e.entry().empty() &&
                             e.entry().find_first_of(" .[(") == std::string::npos;
  if (!option_struct) return e.what();
  std::string name = e.entry() == "tol" ? "tolerance" : e.entry();
  for (char& c : name)
    if (c == '_') c = dash;
  return prefix + name + ": " + e.rule();
}

/// A valid particle whose shape an operation cannot handle, e.g. an outer boundary that is not a
/// closed radial graph from O for exact statistics, mass properties or a mesh (exit code 2).
/// The entry is "outer surface"; the rule says what was found and what needed it.
class GeometryError : public InputError {
 public:
  GeometryError(std::string source, std::string rule) : InputError(std::move(source), "outer surface", std::move(rule)) {}
};

/// Work stopped on request (a signal or a stop flag) before it finished (exit code 130).
class Interrupted : public Error {
 public:
  using Error::Error;
};

/// A step run as a child process failed: `exit_code` is the child's (2 for its bad input), so
/// the parent exits as the child did; the child's own message has been printed already.
class StepError : public Error {
 public:
  StepError(const std::string& what, int exit_code) : Error(what), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

/// Throws InputError(source, entry, rule) unless `ok`: the one-line form of an option check.
inline void require(bool ok, const char* source, const std::string& entry, const std::string& rule) {
  if (!ok) throw InputError(source, entry, rule);
}

}  // namespace qsphere
