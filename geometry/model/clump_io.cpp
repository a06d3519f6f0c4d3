// Line-based readers of other tools' clump files, strict: every token of a data line must be used
// and every number finite. Lengths in the file's unit. Thread-safety: pure functions.
#include "geometry/model/clump_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "geometry/base/error.hpp"

namespace qsphere {

namespace {

std::string where(std::size_t line) { return "line " + std::to_string(line); }

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  // The whitespace std::istream skips, so that a line trimmed empty has no fields either.
  static const char* ws = " \t\r\n\v\f";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(ws) + 1 - b);
}

// The text before a '#' comment, trimmed.
std::string strip_comment(const std::string& s) { return trim(s.substr(0, s.find('#'))); }

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> t;
  for (std::string w; in >> w;) t.push_back(w);
  return t;
}

std::vector<std::string> split_csv(const std::string& s) {
  std::vector<std::string> t;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, ',')) t.push_back(trim(cell));
  if (!s.empty() && s.back() == ',') t.emplace_back();
  return t;
}

bool parse_number(const std::string& w, double& v) {
  const char* b = w.data();
  const char* e = b + w.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

double number(const std::string& w, const std::string& source, std::size_t line, const std::string& what) {
  double v = 0;
  if (!parse_number(w, v)) throw InputError(source, where(line), what + " '" + w + "' is not a number");
  if (!std::isfinite(v)) throw InputError(source, where(line), what + " '" + w + "' is not finite");
  return v;
}

long long integer(const std::string& w, const std::string& source, std::size_t line, const std::string& what) {
  long long v = 0;
  const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
  if (r.ec != std::errc() || r.ptr != w.data() + w.size())
    throw InputError(source, where(line), what + " '" + w + "' is not an integer");
  return v;
}

Sphere ball(const std::string& source, std::size_t line, const std::string& x, const std::string& y,
            const std::string& z, double r) {
  Sphere s{{number(x, source, line, "x"), number(y, source, line, "y"), number(z, source, line, "z")}, r};
  if (!(s.radius > 0)) throw InputError(source, where(line), "radius must be > 0");
  return s;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// x y z r per line; '#' starts a comment (LIGGGHTS' sphere files and plain xyzr alike).
std::vector<Sphere> read_xyzr(const std::string& text, const std::string& source) {
  std::vector<Sphere> s;
  const auto lines = lines_of(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto t = split_ws(strip_comment(lines[i]));
    if (t.empty()) continue;
    if (t.size() != 4)
      throw InputError(source, where(i + 1), "expected 4 numbers x y z r, found " + std::to_string(t.size()) + " fields");
    s.push_back(ball(source, i + 1, t[0], t[1], t[2], number(t[3], source, i + 1, "r")));
  }
  return s;
}

// CSV: a header naming x, y, z and one of r, radius, diameter (any order, any case; an optional
// clump or clump_id column splits the file), or no header and exactly x,y,z,r per row.
std::vector<std::pair<std::string, std::vector<Sphere>>> read_csv(const std::string& text, const std::string& source) {
  const auto lines = lines_of(text);
  int cx = 0, cy = 1, cz = 2, cr = 3, cid = -1, width = 4;
  bool diameter = false;
  std::size_t first = 0;
  while (first < lines.size() && trim(lines[first]).empty()) ++first;
  if (first < lines.size()) {
    const auto head = split_csv(trim(lines[first]));
    double dummy = 0;
    if (!head.empty() && !parse_number(head[0], dummy)) {
      cx = cy = cz = cr = -1;
      width = int(head.size());
      for (int c = 0; c < width; ++c) {
        const std::string h = lower(head[std::size_t(c)]);
        int* slot = h == "x" ? &cx : h == "y" ? &cy : h == "z" ? &cz : (h == "r" || h == "radius" || h == "diameter") ? &cr
                                 : (h == "clump" || h == "clump_id") ? &cid : nullptr;
        if (!slot)
          throw InputError(source, where(first + 1),
                           "unknown column '" + head[std::size_t(c)] + "' (x, y, z, r | radius | diameter, clump | clump_id)");
        if (*slot != -1) throw InputError(source, where(first + 1), "column '" + head[std::size_t(c)] + "' given twice");
        *slot = c;
        if (h == "diameter") diameter = true;
      }
      if (cx < 0 || cy < 0 || cz < 0 || cr < 0)
        throw InputError(source, where(first + 1), "the header must name x, y, z and r (or radius, diameter)");
      ++first;
    }
  }
  std::vector<std::pair<std::string, std::vector<Sphere>>> clumps;
  std::map<std::string, std::size_t> index;
  for (std::size_t i = first; i < lines.size(); ++i) {
    const std::string l = trim(lines[i]);
    if (l.empty()) continue;
    const auto t = split_csv(l);
    if (int(t.size()) != width)
      throw InputError(source, where(i + 1), "expected " + std::to_string(width) + " comma-separated fields, found " +
                                                 std::to_string(t.size()));
    double r = number(t[std::size_t(cr)], source, i + 1, diameter ? "diameter" : "r");
    if (diameter) r *= 0.5;
    const Sphere s = ball(source, i + 1, t[std::size_t(cx)], t[std::size_t(cy)], t[std::size_t(cz)], r);
    const std::string id = cid >= 0 ? t[std::size_t(cid)] : "";
    if (cid >= 0 && id.empty()) throw InputError(source, where(i + 1), "empty clump id");
    auto [it, fresh] = index.emplace(id, clumps.size());
    if (fresh) clumps.push_back({id, {}});
    clumps[it->second].second.push_back(s);
  }
  return clumps;
}

// Yade's export.textClumps / ymport.textClumps: "x y z r clumpId" per line, '#' lines skipped
// ("#format x_y_z_r_clumpId"). ymport groups consecutive lines with one id into a clump, so an
// id that comes back after another clump is refused rather than read as two clumps.
std::vector<std::pair<std::string, std::vector<Sphere>>> read_yade(const std::string& text, const std::string& source) {
  const auto lines = lines_of(text);
  std::vector<std::pair<std::string, std::vector<Sphere>>> clumps;
  std::map<long long, std::size_t> seen;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string l = trim(lines[i]);
    if (l.empty() || l[0] == '#') continue;
    const auto t = split_ws(l);
    if (t.size() != 5)
      throw InputError(source, where(i + 1),
                       "expected 5 fields x y z r clumpId (Yade textClumps), found " + std::to_string(t.size()));
    const long long id = integer(t[4], source, i + 1, "clumpId");
    const Sphere s = ball(source, i + 1, t[0], t[1], t[2], number(t[3], source, i + 1, "r"));
    if (clumps.empty() || clumps.back().first != std::to_string(id)) {
      if (seen.count(id))
        throw InputError(source, where(i + 1),
                         "clump " + std::to_string(id) + " reappears after another clump (Yade reads consecutive lines as one clump)");
      seen[id] = clumps.size();
      clumps.push_back({std::to_string(id), {}});
    }
    clumps.back().second.push_back(s);
  }
  return clumps;
}

// LAMMPS molecule file: a title line, header lines "N atoms" (and the other counts, mass, com,
// inertia, body), then sections. Coords ("id x y z") and Diameters ("id d") give the balls;
// the other sections LAMMPS defines are skipped by their counts; '#' starts a comment.
std::vector<Sphere> read_lammps(const std::string& text, const std::string& source) {
  const auto lines = lines_of(text);
  static const std::map<std::string, std::string> counts = {
      {"atoms", "atoms"}, {"bonds", "bonds"}, {"angles", "angles"}, {"dihedrals", "dihedrals"},
      {"impropers", "impropers"}, {"fragments", "fragments"}};
  static const std::map<std::string, std::string> section_count = {
      {"Coords", "atoms"},         {"Types", "atoms"},         {"Molecules", "atoms"},
      {"Fragments", "fragments"},  {"Charges", "atoms"},       {"Diameters", "atoms"},
      {"Masses", "atoms"},         {"Bonds", "bonds"},         {"Angles", "angles"},
      {"Dihedrals", "dihedrals"},  {"Impropers", "impropers"}, {"Special Bond Counts", "atoms"},
      {"Special Bonds", "atoms"},  {"Shake Flags", "atoms"},   {"Shake Atoms", "atoms"},
      {"Shake Bond Types", "atoms"}};
  std::map<std::string, long long> n;
  std::size_t i = 1;  // line 1 is the title
  if (lines.empty()) throw InputError(source, "", "empty file");
  // Header: until the first section keyword.
  for (; i < lines.size(); ++i) {
    const std::string l = strip_comment(lines[i]);
    if (l.empty()) continue;
    if (section_count.count(l)) break;
    const auto t = split_ws(l);
    if (t.empty()) continue;
    // Mass properties given to LAMMPS ("M mass", "x y z com", "6 × inertia", "N Nin Nout body"):
    // qsphere computes its own; their values must still be numbers.
    static const std::map<std::string, std::size_t> given = {{"mass", 2}, {"com", 4}, {"inertia", 7}, {"body", 3}};
    if (auto g = given.find(t.back()); g != given.end()) {
      if (t.size() != g->second)
        throw InputError(source, where(i + 1), "'" + g->first + "' takes " + std::to_string(g->second - 1) + " values");
      for (std::size_t w = 0; w + 1 < t.size(); ++w) number(t[w], source, i + 1, g->first);
      continue;
    }
    if (t.size() == 2 && counts.count(t[1])) {
      const long long v = integer(t[0], source, i + 1, t[1]);
      if (v < 0) throw InputError(source, where(i + 1), t[1] + " must be >= 0");
      n[t[1]] = v;
      continue;
    }
    throw InputError(source, where(i + 1), "unknown header line '" + l + "' (LAMMPS molecule file)");
  }
  const long long atoms = n.count("atoms") ? n["atoms"] : -1;
  if (atoms <= 0) throw InputError(source, "header", "needs 'N atoms' with N >= 1");
  // Each atom needs a Coords row: a count beyond the file's lines is refused before the balls
  // are allocated (a header of 10¹¹ atoms would otherwise exhaust memory).
  if (static_cast<unsigned long long>(atoms) > lines.size())
    throw InputError(source, "header", std::to_string(atoms) + " atoms, but the file has only " +
                                           std::to_string(lines.size()) + " lines");
  std::vector<Sphere> s(static_cast<std::size_t>(atoms));
  std::vector<char> have_xyz(std::size_t(atoms), 0), have_d(std::size_t(atoms), 0);
  bool coords = false, diameters = false;
  while (i < lines.size()) {
    const std::string name = strip_comment(lines[i]);
    if (name.empty()) {
      ++i;
      continue;
    }
    auto sc = section_count.find(name);
    if (sc == section_count.end()) throw InputError(source, where(i + 1), "unknown section '" + name + "'");
    const long long rows = n.count(sc->second) ? n[sc->second] : 0;
    const std::size_t header_line = i + 1;
    ++i;
    long long read = 0;
    for (; i < lines.size() && read < rows; ++i) {
      const std::string l = strip_comment(lines[i]);
      if (l.empty()) continue;
      const auto t = split_ws(l);
      ++read;
      if (name != "Coords" && name != "Diameters") continue;
      const std::size_t want = name == "Coords" ? 4 : 2;
      if (t.size() != want)
        throw InputError(source, where(i + 1), name + " rows are 'id " + (want == 4 ? "x y z" : "diameter") + "', found " +
                                                   std::to_string(t.size()) + " fields");
      const long long id = integer(t[0], source, i + 1, "atom id");
      if (id < 1 || id > atoms) throw InputError(source, where(i + 1), "atom id " + t[0] + " outside 1.." + std::to_string(atoms));
      auto& have = name == "Coords" ? have_xyz : have_d;
      if (have[std::size_t(id - 1)]) throw InputError(source, where(i + 1), "atom id " + t[0] + " given twice in " + name);
      have[std::size_t(id - 1)] = 1;
      Sphere& b = s[std::size_t(id - 1)];
      if (name == "Coords") {
        b.centre = Eigen::Vector3d(number(t[1], source, i + 1, "x"), number(t[2], source, i + 1, "y"),
                                   number(t[3], source, i + 1, "z"));
      } else {
        const double d = number(t[1], source, i + 1, "diameter");
        if (!(d > 0)) throw InputError(source, where(i + 1), "diameter must be > 0");
        b.radius = 0.5 * d;
      }
    }
    if (read < rows)
      throw InputError(source, where(header_line), name + " has " + std::to_string(read) + " rows, the header says " +
                                                       std::to_string(rows));
    coords = coords || name == "Coords";
    diameters = diameters || name == "Diameters";
  }
  if (!coords) throw InputError(source, "Coords", "missing section");
  if (!diameters) throw InputError(source, "Diameters", "missing section (the balls' sizes)");
  return s;
}

// A clump from balls in the file's frame: O at the bounding box's centre, R the outer reach.
ClumpRecord make_record(const std::string& source, InputFormat f, const std::string& id, std::vector<Sphere> balls) {
  if (balls.empty()) throw InputError(source, id.empty() ? "" : "clump " + id, "no spheres");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Sphere& s : balls) {
    lo = lo.cwiseMin(s.centre - Eigen::Vector3d::Constant(s.radius));
    hi = hi.cwiseMax(s.centre + Eigen::Vector3d::Constant(s.radius));
  }
  ClumpRecord r;
  r.id = id;
  r.file_origin = 0.5 * (lo + hi);
  double R = 0;
  for (Sphere& s : balls) {
    s.centre -= r.file_origin;
    R = std::max(R, s.centre.norm() + s.radius);
  }
  r.file.particle.spheres = std::move(balls);
  r.file.particle.enveloping_radius = R;
  r.file.meta = {{"source", source},
                 {"input_format", to_string(f)},
                 {"file_origin", {r.file_origin.x(), r.file_origin.y(), r.file_origin.z()}}};
  if (!id.empty()) r.file.meta["clump"] = id;
  validate_particle(r.file.particle, id.empty() ? source : source + " (clump " + id + ")");
  return r;
}

std::string read_whole(const std::string& path) {
  if (std::filesystem::is_directory(path)) throw InputError(path, "", "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The clump `id` of `all` (the only one when `id` is empty), read from `path`.
ClumpRecord pick_clump(std::vector<ClumpRecord> all, const std::string& path, const std::string& id) {
  if (id.empty()) {
    if (all.size() > 1)
      throw InputError(path, "", "holds " + std::to_string(all.size()) + " clumps: choose one with --clump ID");
    return std::move(all.front());
  }
  for (auto& r : all)
    if (r.id == id) return std::move(r);
  throw InputError(path, "clump " + id, "no clump with this id");
}

}  // namespace

const char* to_string(InputFormat f) {
  switch (f) {
    case InputFormat::Particle: return "particle";
    case InputFormat::Xyzr: return "xyzr";
    case InputFormat::Csv: return "csv";
    case InputFormat::YadeClumps: return "yade";
    case InputFormat::Liggghts: return "liggghts";
    case InputFormat::LammpsMolecule: return "lammps";
  }
  return "?";
}

InputFormat parse_input_format(const std::string& name, const std::string& source) {
  for (InputFormat f : {InputFormat::Particle, InputFormat::Xyzr, InputFormat::Csv, InputFormat::YadeClumps,
                        InputFormat::Liggghts, InputFormat::LammpsMolecule})
    if (name == to_string(f)) return f;
  throw InputError(source, name, "unknown input format (particle, xyzr, csv, yade, liggghts, lammps)");
}

InputFormat input_format_of(const std::string& path, std::optional<InputFormat> given) {
  if (given) return *given;
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".json") return InputFormat::Particle;
  if (ext == ".xyzr" || ext == ".txt") return InputFormat::Xyzr;
  if (ext == ".csv") return InputFormat::Csv;
  if (ext == ".mol" || ext == ".molecule") return InputFormat::LammpsMolecule;
  throw InputError(path, "", "cannot tell the format from the extension '" + ext +
                                 "' (.json, .xyzr, .txt, .csv, .mol): give --input-format");
}


std::vector<ClumpRecord> parse_clumps(const std::string& text, const std::string& source, InputFormat f) {
  std::vector<ClumpRecord> out;
  switch (f) {
    case InputFormat::Particle: {
      ClumpRecord r;
      r.file = parse_particle(text, source);
      out.push_back(std::move(r));
      return out;
    }
    case InputFormat::Xyzr:
    case InputFormat::Liggghts: out.push_back(make_record(source, f, "", read_xyzr(text, source))); break;
    case InputFormat::LammpsMolecule: out.push_back(make_record(source, f, "", read_lammps(text, source))); break;
    case InputFormat::Csv:
    case InputFormat::YadeClumps:
      for (auto& [id, balls] : f == InputFormat::Csv ? read_csv(text, source) : read_yade(text, source))
        out.push_back(make_record(source, f, id, std::move(balls)));
      break;
  }
  if (out.empty()) throw InputError(source, "", "no spheres in the file");
  return out;
}

std::vector<ClumpRecord> read_clumps(const std::string& path, InputFormat f) { return parse_clumps(read_whole(path), path, f); }

Eigen::Vector3d file_origin(const ParticleFile& f) {
  const auto it = f.meta.find("file_origin");
  if (it == f.meta.end() || !it->is_array() || it->size() != 3) return Eigen::Vector3d::Zero();
  Eigen::Vector3d o;
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) return Eigen::Vector3d::Zero();
    o[i] = (*it)[i].get<double>();
  }
  return o.allFinite() ? o : Eigen::Vector3d::Zero();
}

InputFormat detect_input_format(const std::string& path, const std::string& text, std::optional<InputFormat> given) {
  if (given) return *given;
  // The first lines that are not blank: enough to see a JSON object, Yade's header or LAMMPS's.
  std::istringstream in(text);
  std::string line;
  std::size_t seen = 0;
  bool first = true;
  while (seen < 8 && std::getline(in, line)) {
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (first && t.front() == '{') return InputFormat::Particle;
    if (first && lower(t).rfind("#format", 0) == 0) return InputFormat::YadeClumps;
    // LAMMPS molecule files: a title line, then header lines such as "300 atoms".
    const std::vector<std::string> w = split_ws(strip_comment(t));
    if (!first && w.size() == 2 && w[1] == "atoms" && std::all_of(w[0].begin(), w[0].end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
      return InputFormat::LammpsMolecule;
    first = false;
    ++seen;
  }
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  for (const char* e : {".json", ".xyzr", ".txt", ".csv", ".mol", ".molecule"})
    if (ext == e) return input_format_of(path, {});
  return InputFormat::Xyzr;  // no extension or another: plain x y z r lines (LIGGGHTS' sphere files)
}


std::vector<ClumpRecord> read_any_clumps(const std::string& path, std::optional<InputFormat> given) {
  const std::string text = read_whole(path);
  const InputFormat f = detect_input_format(path, text, given);
  try {
    return parse_clumps(text, path, f);
  } catch (const InputError& e) {
    // Which other format reads it, so the error says what to ask for.
    for (InputFormat g : {InputFormat::YadeClumps, InputFormat::Csv, InputFormat::Xyzr, InputFormat::LammpsMolecule, InputFormat::Particle}) {
      if (g == f || (f == InputFormat::Liggghts && g == InputFormat::Xyzr)) continue;
      try {
        (void)parse_clumps(text, path, g);
      } catch (const Error&) {
        continue;
      }
      throw InputError(e.source(), e.entry(), e.rule() + " (read as " + to_string(f) + "; the file reads as " + to_string(g) +
                                                  ": --input-format " + to_string(g) + ")");
    }
    throw;
  }
}

ClumpRecord read_any_clump(const std::string& path, std::optional<InputFormat> given, const std::string& id) {
  return pick_clump(read_any_clumps(path, given), path, id);
}

ClumpRecord read_clump(const std::string& path, InputFormat f, const std::string& id) {
  return pick_clump(read_clumps(path, f), path, id);
}


}  // namespace qsphere
