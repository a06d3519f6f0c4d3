// qsphere's Python module (pybind11): particles, exact ρ, depth statistics, mass properties,
// meshes, exports, support statistics, the optimiser and impact ensembles, with numpy arrays in
// and out. It calls the library code the CLI calls (never the CLI). Units as the library's:
// geometry in the particle's length unit (depths /R), DEM in SI; quaternions map body to world.
// Thread-safety: every heavy call releases the GIL and computes on a TBB arena of `threads`
// (0: all cores); particles and scenes are immutable, so calls from several Python threads may
// run at once. Ctrl-C stops rho, the sampled profile, optimize and impacts early; the exact
// calls finish first (bounded), then raise KeyboardInterrupt.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "dem/ensemble.hpp"
#include "dem/impact_summary.hpp"
#include "dem/impact_table.hpp"
#include "dem/scene.hpp"
#include "geometry/export/clump_export.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/model/direction_lines.hpp"
#include "geometry/model/direction_sampler.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/statistics/statistics_json.hpp"
#include "geometry/mesh/surface_mesh.hpp"
#include "geometry/mesh/mesh_file.hpp"
#include "geometry/base/version.hpp"
#include "tools/study/particle_optimize.hpp"
#include "tools/study/shape_fit.hpp"
#include "geometry/shape/solid_mesh.hpp"
#include "geometry/shape/voxel_image.hpp"
#include "tools/study/scene_impact.hpp"
#include "tools/study/support_report.hpp"
#include "geometry/base/files.hpp"
#include "tools/python/interruptible.hpp"
#include "tools/python/json_to_python.hpp"
#include "geometry/base/json_text.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace qsphere::python {

namespace {

// ---------------------------------------------------------------------------------------------
// Particles.

/// A particle with its record (meta), where it came from, and its geometry built on first use.
class PyParticle {
 public:
  PyParticle(ParticleFile f, std::string source) : file_(std::move(f)), source_(std::move(source)) {}
  const ParticleFile& file() const { return file_; }
  const Particle& particle() const { return file_.particle; }
  const std::string& source() const { return source_; }
  /// The reusable geometry (Embree scene, outer surface), built once.
  const ParticleGeometry& geometry() const {
    std::call_once(once_, [&] { geometry_ = std::make_unique<ParticleGeometry>(file_.particle, source_); });
    return *geometry_;
  }

 private:
  ParticleFile file_;
  std::string source_;
  mutable std::once_flag once_;
  mutable std::unique_ptr<ParticleGeometry> geometry_;
};

using ParticlePtr = std::shared_ptr<PyParticle>;

static_assert(sizeof(Sphere) == 4 * sizeof(double) && offsetof(Sphere, radius) == 3 * sizeof(double),
              "Sphere is x, y, z, r: the N×4 view relies on it");

ParticlePtr particle_from_array(py::array_t<double, py::array::c_style | py::array::forcecast> spheres,
                                double enveloping_radius, const py::object& meta) {
  if (spheres.ndim() != 2 || spheres.shape(1) != 4)
    throw InputError("spheres", "", "must be an N×4 array of x, y, z, r (got shape " +
                                        std::string(py::str(py::tuple(py::cast(std::vector<ssize_t>(spheres.shape(), spheres.shape() + spheres.ndim()))))) + ")");
  ParticleFile f;
  f.particle.enveloping_radius = enveloping_radius;
  const auto s = spheres.unchecked<2>();
  f.particle.spheres.resize(std::size_t(s.shape(0)));
  for (ssize_t i = 0; i < s.shape(0); ++i)
    f.particle.spheres[std::size_t(i)] = {Eigen::Vector3d(s(i, 0), s(i, 1), s(i, 2)), s(i, 3)};
  validate_particle(f.particle, "spheres");
  if (!meta.is_none()) {
    // Through JSON text, as the file stores it: numpy arrays (a particle's own meta holds some)
    // as lists; NaN and infinities have no JSON literal and are refused.
    const py::cpp_function as_list([](const py::object& o) -> py::object {
      if (py::hasattr(o, "tolist")) return o.attr("tolist")();
      throw py::type_error("not JSON-serialisable: " + std::string(py::str(py::type::of(o).attr("__name__"))));
    });
    std::string text;
    try {
      text = py::module_::import("json").attr("dumps")(meta, "default"_a = as_list, "allow_nan"_a = false).cast<std::string>();
    } catch (py::error_already_set& e) {
      throw InputError("meta", "", std::string("must be a JSON-serialisable dict: ") + e.what());
    }
    f.meta = parse_json(text);
    if (!f.meta.is_object()) throw InputError("meta", "", "must be a dict");
  }
  return std::make_shared<PyParticle>(std::move(f), "<array>");
}

/// A Particle argument: a Particle or a path.
ParticlePtr as_particle(const py::object& o) {
  if (py::isinstance<PyParticle>(o)) return o.cast<ParticlePtr>();
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(o));
    // Any one-clump file props reads: by the extension, qsphere JSON otherwise.
    return std::make_shared<PyParticle>(read_any_clump(path).file, path);
  }
  throw py::type_error("expected a qsphere.Particle or a path");
}

std::string as_path(const py::object& o) { return py::str(py::module_::import("os").attr("fspath")(o)); }

py::array spheres_view(const py::object& self) {
  const auto& p = self.cast<const PyParticle&>().particle();
  py::array_t<double> a({ssize_t(p.spheres.size()), ssize_t(4)}, {ssize_t(sizeof(Sphere)), ssize_t(sizeof(double))},
                        p.spheres.empty() ? nullptr : p.spheres.front().centre.data(), self);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// ---------------------------------------------------------------------------------------------
// ρ: directions in chunks, so that a Ctrl-C is seen within one chunk (~0.05 s).

py::array_t<double> rho(const py::object& particle, py::array_t<double, py::array::c_style | py::array::forcecast> dirs,
                        bool angles, int threads) {
  const ParticlePtr p = as_particle(particle);
  const std::size_t cols = angles ? 2 : 3;
  if (dirs.ndim() != 2 || std::size_t(dirs.shape(1)) != cols)
    throw InputError("directions", "", angles ? "must be an M×2 array of phi, psi (radians)" : "must be an M×3 array of x, y, z");
  const std::size_t m = std::size_t(dirs.shape(0));
  auto out = py::array_t<double>(ssize_t(m));
  const double* in = dirs.data();
  double* rho_out = out.mutable_data();
  Control control;
  run_interruptible(threads, control, py::none(), [&] {
    const RayCaster& caster = p->geometry().caster();  // built once, on first use, off the GIL
    constexpr std::size_t kChunk = 1 << 18;
    std::vector<Eigen::Vector3d> unit(std::min(m, kChunk));
    for (std::size_t first = 0; first < m; first += kChunk) {
      control.fraction = double(first) / double(m);
      control.check();
      const std::size_t n = std::min(kChunk, m - first);
      // Normalised in parallel, a chunk at a time (6 MB of unit vectors, not 24 bytes per
      // direction at once); the first bad row (lowest index) is reported at any thread count.
      std::atomic<std::size_t> bad{m};
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
          const double* v = in + (first + i) * cols;
          const Eigen::Vector3d d = angles ? DirectionSampler::angles_to_direction(v[0], v[1]) : Eigen::Vector3d(v[0], v[1], v[2]);
          const auto u = unit_direction(d);
          if (u) {
            unit[i] = *u;
            continue;
          }
          std::size_t seen = bad.load();
          while (first + i < seen && !bad.compare_exchange_weak(seen, first + i)) {
          }
        }
      });
      if (bad.load() < m)
        throw InputError("directions", "row " + std::to_string(bad.load()), "direction must be a finite non-zero vector");
      caster.cast(std::span<const Eigen::Vector3d>(unit.data(), n), std::span<double>(rho_out + first, n));
    }
    return 0;
  });
  return out;
}

// ---------------------------------------------------------------------------------------------

// A former keyword (docs/vocabulary.md): its value, when given, replaces the new keyword's, with a
// DeprecationWarning naming both, so scripts keep working while the module speaks one vocabulary.
template <class T>
void former_keyword(const py::object& old_value, const char* old_name, const char* now, T& target) {
  if (old_value.is_none()) return;
  const std::string msg = std::string(old_name) + "= is now " + now + "= (docs/vocabulary.md)";
  if (PyErr_WarnEx(PyExc_DeprecationWarning, msg.c_str(), 2) != 0) throw py::error_already_set();
  target = old_value.cast<T>();
}

py::dict profile(const py::object& particle, std::uint64_t rays, int bins, std::string measure, bool random,
                 std::uint64_t seed, const std::optional<std::pair<double, double>>& range, bool exact, double tol,
                 bool force, int threads, const py::object& progress, const py::object& tol_former) {
  former_keyword(tol_former, "tol", "tolerance", tol);
  const ParticlePtr p = as_particle(particle);
  if (measure == "solid-angle") {
    if (PyErr_WarnEx(PyExc_DeprecationWarning, "measure='solid-angle' is now 'uniform' (docs/vocabulary.md)", 1) != 0)
      throw py::error_already_set();
    measure = "uniform";
  }
  if (measure != "uniform" && measure != "paper-angles")
    throw InputError("measure", measure, "must be uniform or paper-angles");
  if (rays < 1 || rays > kMaxProfileRays) throw InputError("rays", std::to_string(rays), "must be an integer from 1 to 1e9");
  if (bins < 1 || bins > 100000) throw InputError("bins", std::to_string(bins), "must be an integer from 1 to 100000");
  const ParticleGeometry& g = p->geometry();
  Control control;
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json j;
  if (exact) {
    if (!(tol > 0)) throw InputError("tolerance", "", "must be a number > 0");
    ExactOptions eo;
    eo.tol = tol;
    eo.bins = bins;
    eo.range = range;
    j = run_interruptible(threads, control, progress, [&] {
      if (!force) g.require_radial_graph("exact values need a closed radial graph (force=True gives them anyway)");
      return exact_profile_json(exact_profile(g, eo), tol);
    });
  } else {
    ProfileOptions o;
    o.rays = rays;
    o.bins = bins;
    o.measure = measure == "paper-angles" ? Measure::PaperAngles : Measure::SolidAngle;
    o.random = random;
    o.seed = seed;
    o.range = range;
    o.progress = [&](std::uint64_t done, std::uint64_t total) {
      control.fraction = double(done) / double(total);
      control.check();
    };
    j = run_interruptible(threads, control, progress, [&] { return profile_json(depth_profile(g, o), o); });
  }
  j["particle"] = p->source();
  j["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return to_python(j);
}

py::dict props(const py::object& particle, double density, double scale, int threads) {
  const ParticlePtr p = as_particle(particle);
  if (!(density > 0)) throw InputError("density", "", "must be a number > 0");
  if (!(scale > 0)) throw InputError("scale", "", "must be a number > 0");
  const ParticleGeometry& g = p->geometry();
  Control control;
  nlohmann::json j = run_interruptible(threads, control, py::none(), [&] {
    return props_json(clump_properties(g), enveloping_sphere_properties(g.enveloping_radius()), scale, density);
  });
  j["particle"] = p->source();
  add_shape_mass(j, p->file().meta, p->source(), scale, density);
  // As `qsphere props`: computed about O, reported in the file's frame.
  if (p->file().meta.contains("file_origin")) props_in_file_frame(j, file_origin(p->file()) * scale);
  return to_python(j);
}

py::list read_clumps_py(const py::object& path, const py::object& input_format) {
  const std::string file = as_path(path);
  const std::optional<InputFormat> f =
      input_format.is_none() ? std::nullopt : std::optional<InputFormat>(parse_input_format(input_format.cast<std::string>(), "input_format"));
  py::list out;
  for (ClumpRecord& r : read_any_clumps(file, f))
    out.append(py::make_tuple(r.id, std::make_shared<PyParticle>(std::move(r.file), r.id.empty() ? file : file + " (clump " + r.id + ")")));
  return out;
}

py::tuple mesh(const py::object& particle, double tolerance, const py::object& path, const std::string& surface, int threads,
               bool ascii) {
  const ParticlePtr p = as_particle(particle);
  if (surface != "auto" && surface != "outer" && surface != "union")
    throw InputError("surface", surface, "must be auto, outer or union");
  if (!(tolerance >= 1e-5 && tolerance <= 0.1)) throw InputError("tolerance", "", "must be a number from 1e-05 to 0.1");
  std::string ext, out_path;
  if (!path.is_none()) {
    out_path = as_path(path);
    ext = mesh_file_extension(out_path);
  }
  const ParticleGeometry& g = p->geometry();
  Control control;
  TriangleMesh m = run_interruptible(threads, control, py::none(), [&] {
    const bool outer = surface == "outer" || (surface == "auto" && g.radial_graph().radial_graph);
    return outer ? mesh_outer_surface(g, {tolerance}) : mesh_union(g.particle(), {tolerance});
  });
  // As `qsphere mesh`: built about O, in the file's frame (another tool's clump, meta file_origin).
  const Eigen::Vector3d o = file_origin(p->file());
  for (auto& x : m.vertices) x += o;
  if (ascii && !out_path.empty() && ext != "vtp") throw InputError("ascii", "", "only for a .vtp path (the other formats are ASCII already)");
  if (!out_path.empty()) write_file_atomic(out_path, mesh_to_string(m, ext, ascii));
  py::array_t<double> V({ssize_t(m.vertices.size()), ssize_t(3)});
  auto v = V.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v(ssize_t(i), k) = m.vertices[i][k];
  py::array_t<std::int64_t> F({ssize_t(m.triangles.size()), ssize_t(3)});
  auto f = F.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) f(ssize_t(i), k) = m.triangles[i][k];
  const auto creases = crease_edges(m);
  py::array_t<std::int64_t> C({ssize_t(creases.size()), ssize_t(2)});
  auto c = C.mutable_unchecked<2>();
  for (std::size_t i = 0; i < creases.size(); ++i)
    for (int k = 0; k < 2; ++k) c(ssize_t(i), k) = creases[i][k];
  return py::make_tuple(V, F, C);
}

py::list export_clump_files(const py::object& particle, const std::string& format, const py::object& path, double scale,
                            double density, int threads) {
  const ParticlePtr p = as_particle(particle);
  const std::string out = as_path(path);
  if (!(scale > 0)) throw InputError("scale", "", "must be a number > 0");
  if (!(density > 0)) throw InputError("density", "", "must be a number > 0");
  ExportOptions o;
  o.format = parse_clump_format(format);
  o.scale = scale;
  o.density = density;
  o.origin = file_origin(p->file());  // as `qsphere export`: the file's frame
  o.file_name = std::filesystem::path(out).filename().string();
  const bool needs_mass = export_needs_mass(o.format);
  const ParticleGeometry& g = p->geometry();
  Control control;
  const MassProperties m = run_interruptible(threads, control, py::none(), [&] {
    return needs_mass ? clump_properties(g).solid : MassProperties{};
  });
  py::list written;
  for (const auto& f : export_clump(g.particle(), m, o)) {
    write_file_atomic(out + f.suffix, f.content);
    written.append(out + f.suffix);
  }
  return written;
}

// ---------------------------------------------------------------------------------------------
// Scenes and impacts.

// A scene as Python holds it: its TOML text (what a key set changes), the checked scene parsed
// from it, and the load-time overrides, applied again after each change.
struct PyScene {
  dem::Scene scene;
  std::string text;
  dem::SceneOverrides overrides;
};

PyScene make_scene(const std::string& text, const std::string& source, const dem::SceneOverrides& o) {
  PyScene s{dem::parse_scene(text, source), text, o};
  dem::apply_overrides(s.scene, o, "");
  return s;
}

PyScene load_scene(const py::object& path, const std::string& orientation, const std::string& mass, const std::string& rotation) {
  const std::string file = as_path(path);
  return make_scene(read_text(file), file, {orientation, mass, rotation});
}

PyScene parse_scene(const std::string& text, const std::string& source, const std::string& orientation,
                    const std::string& mass, const std::string& rotation) {
  return make_scene(text, source, {orientation, mass, rotation});
}

// A Python value as a TOML value: numbers, booleans, strings and (nested) lists of them.
std::string toml_value(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) {
    const double x = v.cast<double>();
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    std::string r = py::repr(v).cast<std::string>();  // the shortest round-trip decimal
    if (r.find_first_of(".eE") == std::string::npos) r += ".0";
    return r;
  }
  if (py::isinstance<py::str>(v)) return py::module_::import("json").attr("dumps")(v).cast<std::string>();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::hasattr(v, "tolist")) {
    const py::object seq = py::hasattr(v, "tolist") ? v.attr("tolist")() : py::reinterpret_borrow<py::object>(v);
    std::string out = "[";
    for (const auto& e : seq) out += (out.size() > 1 ? ", " : "") + toml_value(e, key);
    return out + "]";
  }
  throw InputError(key, "", std::string("cannot be set to a ") + py::str(v.get_type().attr("__name__")).cast<std::string>() +
                                " (numbers, booleans, strings and lists of them)");
}

// scene[key] = value: the text changed, then checked by the scene's own rules; a broken rule is
// reported with the key (not a line of the regenerated text) and leaves the scene as it was.
void update_scene(PyScene& s, const py::dict& values) {
  std::string text = s.text, key;
  for (const auto& [k, v] : values) {
    key = py::str(k).cast<std::string>();
    text = dem::scene_text_with(text, s.scene.source, key, v.is_none() ? "" : toml_value(v, key));
  }
  try {
    PyScene next = make_scene(text, s.scene.source, s.overrides);
    // The text is regenerated: its line numbers are not the file's, so messages name keys alone.
    next.scene.key_lines.clear();
    for (std::string& w : next.scene.warnings)
      if (const auto at = w.find(" (line "); at != std::string::npos) w.erase(at, w.find(')', at) + 1 - at);
    s = std::move(next);
  } catch (const InputError& e) {
    std::string entry = e.entry();
    if (const auto at = entry.find(" (line "); at != std::string::npos) entry.resize(at);
    throw InputError(entry.empty() ? key : entry, "", e.rule());
  }
}

void set_scene_key(PyScene& s, const std::string& key, const py::object& value) {
  py::dict d;
  d[py::str(key)] = value;
  update_scene(s, d);
}

py::object get_scene_key(const PyScene& s, const std::string& key) {
  const std::string v = dem::scene_value(s.text, s.scene.source, key);
  if (v.empty()) throw py::key_error(key + ": not set in the scene (its default applies: docs/commands.md)");
  return py::module_::import("tomllib").attr("loads")("v = " + v)["v"];
}

py::tuple impacts(const PyScene& ps, const py::object& particle, std::optional<std::uint64_t> count,
                  std::optional<std::uint64_t> seed, int threads, const py::object& progress, const py::object& count_former) {
  if (!count_former.is_none()) {
    std::uint64_t c = 0;
    former_keyword(count_former, "count", "impacts", c);
    count = c;
  }
  const dem::Scene& s = ps.scene;
  ParticlePtr p;
  std::string source = s.particle_file;
  if (!particle.is_none()) {
    p = as_particle(particle);
    source = p->source();
  }
  if (count && (*count < 1 || *count > 100'000'000)) throw InputError("impacts", std::to_string(*count), "must be an integer from 1 to 100000000");
  if (seed && !s.orientation_file.empty())
    throw InputError("seed", "", "not used: the scene reads its orientations from " + s.orientation_file);
  const std::uint64_t the_seed = seed ? *seed : s.seed;
  const std::uint64_t n = count ? *count : (s.orientation_file.empty() ? s.count : 0);
  struct Run {
    dem::ImpactOptions options;
    std::optional<dem::ImpactEngine> engine;
    std::vector<Eigen::Quaterniond> q;
    std::vector<dem::ImpactResult> r;
    double wall = 0;
    int threads = 0;
  };
  Control control;
  // The set-up (the particle's solid for mass = "solid", the engine, the orientations) runs off
  // the GIL too; the wall time is the ensemble's, as `qsphere impact` reports it.
  const Run run = run_interruptible(threads, control, progress, [&] {
    Run x;
    x.options = p ? optimize::scene_impact_options(s, p->file(), source)
                  : optimize::scene_impact_options(s, std::string());
    x.engine.emplace(dem::make_engine(s, x.options, source));
    x.q = dem::impact_orientations(s, n, the_seed);
    x.threads = tbb::this_task_arena::max_concurrency();
    const auto t0 = std::chrono::steady_clock::now();
    x.r = dem::run_ensemble(*x.engine, x.q, [&](std::size_t done, std::size_t total) {
      control.fraction = double(done) / double(total);
      control.check();
    });
    x.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return x;
  });
  const auto& q = run.q;
  const auto& r = run.r;
  // The scene's physics warnings (units out of range, a coarse step) as Python warnings, after
  // the run (its set-up ran off the GIL); the same sentences as `qsphere impact` prints.
  std::vector<std::string> warnings = s.warnings;
  if (std::string w = dem::step_warning(s, run.options, *run.engine); !w.empty()) warnings.push_back(std::move(w));
  for (const std::string& w : warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, (s.source + ": " + w).c_str(), 1) != 0) throw py::error_already_set();
  nlohmann::json summary = dem::impact_summary(s, run.options, *run.engine, source, the_seed, r, kVersion);
  summary["run"] = {{"wall_time_s", run.wall}, {"threads", run.threads}, {"impacts_per_s", double(r.size()) / run.wall}};
  py::dict columns;
  for (std::size_t c = 0; c < dem::kImpactColumns.size(); ++c) {
    const std::string name(dem::kImpactColumns[c]);
    if (name == "complete" || name == "multi_contact_predicted") {
      py::array_t<bool> a(ssize_t(r.size()));
      for (std::size_t i = 0; i < r.size(); ++i) a.mutable_data()[i] = dem::impact_value(c, i, q[i], r[i]) != 0;
      columns[py::str(name)] = a;
    } else if (dem::kImpactIntegerColumns[c]) {
      py::array_t<std::int64_t> a(ssize_t(r.size()));
      for (std::size_t i = 0; i < r.size(); ++i) a.mutable_data()[i] = std::int64_t(dem::impact_value(c, i, q[i], r[i]));
      columns[py::str(name)] = a;
    } else {
      py::array_t<double> a(ssize_t(r.size()));
      for (std::size_t i = 0; i < r.size(); ++i) a.mutable_data()[i] = dem::impact_value(c, i, q[i], r[i]);
      columns[py::str(name)] = a;
    }
  }
  return py::make_tuple(columns, to_python(summary));
}

py::dict support(const py::object& particle, const PyScene& ps, const std::string& measure, std::uint64_t normals,
                 bool random, std::uint64_t seed, int bins, double tol, std::uint64_t multi_contact_directions, int threads,
                 const py::object& normals_former, const py::object& tol_former) {
  former_keyword(normals_former, "normals", "rays", normals);
  former_keyword(tol_former, "tol", "tolerance", tol);
  const ParticlePtr p = as_particle(particle);
  optimize::SupportReportOptions o;
  o.measure = measure;
  o.normals = normals;
  o.random = random;
  o.seed = seed;
  o.bins = bins;
  o.tol = tol;
  o.multi_contact_directions = multi_contact_directions;
  Control control;
  const auto t0 = std::chrono::steady_clock::now();
  const Particle np = normalised(p->particle());
  nlohmann::json j = run_interruptible(threads, control, py::none(), [&] {
    return optimize::support_report(np, p->source(), ps.scene, o, &p->file()).json;
  });
  j["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return to_python(j);
}

// ---------------------------------------------------------------------------------------------

ParticlePtr optimize_particle(const py::object& reference, std::size_t n, std::uint64_t seed, double max_seconds,
                              std::uint64_t max_evals, const py::object& progress, int threads, py::kwargs kw) {
  const ParticlePtr ref = as_particle(reference);
  optimize::ParticleOptimizeOptions o;
  o.flag_prefix = "";
  o.n = n;
  o.seed = seed;
  o.max_seconds = max_seconds;
  o.max_evals = max_evals;
  for (auto [key, value] : kw) {
    const std::string k = py::str(key);
    try {
      if (k == "bins") o.bins = value.cast<int>();
      else if (k == "rays") o.rays = value.cast<std::uint64_t>();
      else if (k == "rays_start") o.rays_start = value.cast<std::uint64_t>();
      else if (k == "threshold") o.threshold = value.cast<double>();
      else if (k == "target") o.target = value.cast<double>();
      else if (k == "stall") o.stall = value.cast<std::uint64_t>();
      else if (k == "refresh") o.refresh = value.cast<std::uint64_t>();
      else if (k == "r_min") o.r_min = value.cast<double>();
      else if (k == "r_max") o.r_max = value.cast<double>();
      else if (k == "sink_max") o.sink_max = value.cast<double>();
      else if (k == "free_directions") o.free_directions = value.cast<bool>();
      else if (k == "starts") o.starts = value.cast<std::uint64_t>();
      else if (k == "match") o.match = value.cast<std::string>();
      else if (k == "scene") o.scene = as_path(py::reinterpret_borrow<py::object>(value));
      else if (k == "contact_weight") o.contact_weight = value.cast<double>();
      else if (k == "contact_directions") o.contact_directions = value.cast<std::uint64_t>();
      else throw py::type_error("optimize() got an unexpected keyword argument '" + k + "'");
    } catch (const py::cast_error&) {
      throw py::type_error("optimize(): keyword " + k + " has the wrong type (" +
                           std::string(py::str(py::type::of(value).attr("__name__"))) + ")");
    }
  }
  Control control;
  o.stop = &control.stop;
  o.progress = [&](double f) { control.fraction = f; };
  const EmbreeDevice& device = ref->geometry().device();
  // Ctrl-C: the KeyboardInterrupt carries the best particle so far (marked interrupted) as
  // .particle, as `qsphere optimize` writes it, when the search had begun.
  const auto keep = [](const optimize::ParticleOptimizeResult& r, py::error_already_set& e) {
    if (r.interrupted && r.checkpoint.checkpoint.state.evals > 0)
      py::setattr(e.value(), "particle", py::cast(std::make_shared<PyParticle>(r.particle, "<optimize, interrupted>")));
  };
  const optimize::ParticleOptimizeResult r = run_interruptible(
      threads, control, progress,
      [&] {
        auto r = optimize::optimize_particle(ref->file(), ref->source(), o, device);
        if (r.interrupted) control.stopped_early = true;
        return r;
      },
      keep);
  if (r.interrupted) throw Interrupted("optimize: interrupted");  // stop was set without a Python error
  return std::make_shared<PyParticle>(r.particle, "<optimize>");
}


// ---------------------------------------------------------------------------------------------
// Fitting balls to a real shape (`qsphere fit`).

py::tuple fit_py(const py::object& shape, const py::object& faces, std::size_t n, double target, std::size_t max_n,
                 std::uint64_t evals_per_n, double seconds_per_n, std::uint64_t seed, std::size_t candidates,
                 const py::object& progress, int threads, const py::object& voxel_size_py, double surface_tolerance) {
  optimize::SolidFitOptions o;
  o.n = n;
  o.target = target;
  o.max_n = max_n;
  o.evals_per_n = evals_per_n;
  o.seconds_per_n = seconds_per_n;
  if (seconds_per_n > 0) o.evals_per_n = 0;  // a time budget instead, as `qsphere fit --seconds-per-n`
  o.seed = seed;
  o.candidates = candidates;
  if (!(surface_tolerance >= 0)) throw InputError("fit", "surface_tolerance", "must be >= 0");
  o.surface_tolerance = surface_tolerance;
  // A file, vertices (V × 3, the mesh's unit) with faces (F × k vertex indices, polygons fanned),
  // or a 3-D array (index (i, j, k) the voxel (x, y, z); solid where not 0) with voxel_size.
  std::optional<Eigen::Vector3d> voxel_size;
  if (!voxel_size_py.is_none()) {
    if (!py::isinstance<py::sequence>(voxel_size_py) && !py::isinstance<py::array>(voxel_size_py)) {
      // a number of any kind (float, int, numpy scalar)
      try {
        voxel_size = Eigen::Vector3d::Constant(py::float_(voxel_size_py).cast<double>());
      } catch (const py::error_already_set&) {
        throw InputError("fit", "voxel_size", "must be a number or three numbers");
      }
    } else {
      std::vector<double> h;
      try {
        h = py::array_t<double, py::array::forcecast>::ensure(voxel_size_py).cast<std::vector<double>>();
      } catch (const std::exception&) {
        throw InputError("fit", "voxel_size", "must be a number or three numbers");
      }
      if (h.size() != 3) throw InputError("fit", "voxel_size", "give one side or three (x, y, z)");
      voxel_size = Eigen::Vector3d(h[0], h[1], h[2]);
    }
  }
  std::optional<SolidMesh> mesh;
  std::optional<VoxelImage> volume;
  std::string source;
  const bool is_array = py::isinstance<py::array>(shape);
  if (faces.is_none() && is_array && shape.cast<py::array>().ndim() == 3) {
    const py::array raw = shape.cast<py::array>();
    if (std::size_t(raw.size()) > (std::size_t(1) << 30)) throw InputError("fit", "volume", "more than 2^30 voxels: crop or downsample it");
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(shape);
    if (!a) throw InputError("fit", "volume", "must be a numeric or boolean 3-D array");
    VoxelImage im;
    im.format = "array";
    std::size_t total = 1;
    for (int d = 0; d < 3; ++d) {
      im.size[d] = std::size_t(a.shape(d));
      if (im.size[d] == 0) throw InputError("fit", "volume", "every axis must have at least one voxel");
      total *= im.size[d];
    }
    if (total > (std::size_t(1) << 30)) throw InputError("fit", "volume", "more than 2^30 voxels: crop or downsample it");
    im.solid.resize(total);
    const auto r = a.unchecked<3>();
    for (std::size_t i = 0; i < im.size[0]; ++i)
      for (std::size_t j = 0; j < im.size[1]; ++j)
        for (std::size_t k = 0; k < im.size[2]; ++k) {
          const double x = r(py::ssize_t(i), py::ssize_t(j), py::ssize_t(k));
          if (std::isnan(x)) throw InputError("fit", "volume", "voxel (" + std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) + ") is NaN");
          im.solid[i + im.size[0] * (j + im.size[1] * k)] = x != 0;
        }
    source = "<volume>";
    if (!voxel_size) throw InputError("fit", "voxel_size", "a volume needs voxel_size (the voxel's side in the length unit wanted)");
    set_voxel_size(im, voxel_size, source);
    volume = std::move(im);
  } else if (faces.is_none()) {
    source = as_path(shape);
  } else {
    if (voxel_size) throw InputError("fit", "voxel_size", "is for a volume or a voxel image, not vertices and faces");
    const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(shape);
    const auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(faces);
    if (!v || v.ndim() != 2 || v.shape(1) != 3) throw InputError("fit", "vertices", "must be an array of shape (V, 3)");
    if (!f || f.ndim() != 2 || f.shape(1) < 3) throw InputError("fit", "faces", "must be an array of shape (F, k), k ≥ 3");
    PolygonSoup soup;
    for (py::ssize_t i = 0; i < v.shape(0); ++i) soup.vertices.push_back({v.at(i, 0), v.at(i, 1), v.at(i, 2)});
    for (py::ssize_t i = 0; i < f.shape(0); ++i) {
      std::vector<std::uint32_t> face;
      for (py::ssize_t j = 0; j < f.shape(1); ++j) {
        const std::int64_t x = f.at(i, j);
        if (x < 0 || x >= v.shape(0))
          throw InputError("fit", "faces", "face " + std::to_string(i) + " names vertex " + std::to_string(x) + " of " +
                                               std::to_string(v.shape(0)));
        face.push_back(std::uint32_t(x));
      }
      soup.faces.push_back(std::move(face));
    }
    source = "<arrays>";
    mesh = make_solid_mesh(soup, source);
  }
  Control control;
  o.stop = &control.stop;
  // Progress: a count's refinement done (of one with `n`, of max_n when growing to a target).
  o.on_count = [&](const optimize::SolidFitStep& st) { control.fraction = o.n ? 1.0 : double(st.n) / double(o.max_n); };
  const optimize::ShapeFitReport r = run_interruptible(threads, control, progress, [&] {
    auto rep = volume ? optimize::fit_voxel_image(*volume, source, o)
               : mesh ? optimize::fit_shape(*mesh, source, o)
                      : optimize::fit_shape_file(source, o, voxel_size);
    if (rep.interrupted) control.stopped_early = true;
    return rep;
  });
  if (r.interrupted) throw Interrupted("fit: interrupted");
  return py::make_tuple(std::make_shared<PyParticle>(r.particle, "<fit>"), to_python(r.record));
}

}  // namespace

}  // namespace qsphere::python

PYBIND11_MODULE(qsphere, m) {
  using namespace qsphere;
  using namespace qsphere::python;
  m.doc() =
      "qsphere: randomly shaped quasi-spherical multi-sphere particles: exact geometry, depth statistics, "
      "mass properties, meshes, the optimiser and wall-impact ensembles.\n\n"
      "Units: geometry in the particle's length unit (normalised particles: R = 1; depths /R), DEM in SI "
      "(m, kg, s, N); quaternions (qw, qx, qy, qz) map body to world. Heavy calls release the GIL, run on "
      "`threads` cores (0: all) and stop on Ctrl-C with KeyboardInterrupt. Input that breaks a rule raises "
      "ValueError with the message the qsphere command prints.";
  m.attr("__version__") = kVersion;

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const qsphere::InputError& e) {
      PyErr_SetString(PyExc_ValueError, qsphere::option_message(e, "", '_').c_str());
    } catch (const qsphere::Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const qsphere::Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  py::class_<PyParticle, ParticlePtr>(m, "Particle",
                                      "A multi-sphere particle: the enveloping sphere (centre O, radius R) and N subspheres "
                                      "in the particle frame, with the record of how it was made (meta).")
      .def(py::init([](const py::object& source, double enveloping_radius, const py::object& meta) {
             if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) {
               if (!meta.is_none()) throw py::type_error("meta is only for a particle made from an array");
               return as_particle(source);
             }
             if (!py::isinstance<py::array>(source) && !py::isinstance<py::sequence>(source))
               throw py::type_error("Particle: expected a path or an N×4 array of x, y, z, r");
             return particle_from_array(source.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(),
                                        enveloping_radius, meta);
           }),
           "source"_a, "enveloping_radius"_a = 1.0, "meta"_a = py::none(),
           "Particle(path) reads a particle file (qsphere-particle/1 JSON, or one clump of another tool by the "
           "extension: .xyzr .txt .csv .mol; see read_clumps); Particle(spheres, enveloping_radius=1, "
           "meta=None) takes an N×4 array of x, y, z, r (the particle's unit) and R, checked as files are "
           "(|X_k| + R_k <= R (1 + 1e-12), r > 0, finite). ValueError names the file or `spheres` and the entry.")
      .def_property_readonly("spheres", &spheres_view, "N×4 read-only view (x, y, z, r) of the subspheres, no copy")
      .def_property_readonly("enveloping_radius", [](const PyParticle& p) { return p.particle().enveloping_radius; },
                             "R, in the particle's unit")
      .def_property_readonly("meta", [](const PyParticle& p) { return to_python(p.file().meta); },
                             "the record: generator, parameters, seed, version (a dict)")
      .def_property_readonly("source", &PyParticle::source, "the file it was read from, or <array>, <optimize>, <generate>")
      .def("__len__", [](const PyParticle& p) { return p.particle().spheres.size(); })
      .def("__repr__",
           [](const PyParticle& p) {
             return "qsphere.Particle(N=" + std::to_string(p.particle().spheres.size()) +
                    ", R=" + format_double(p.particle().enveloping_radius) + ", source='" + p.source() + "')";
           })
      .def("to_json", [](const PyParticle& p) { return particle_to_json(p.file()); },
           "The file text (17 significant digits: a round trip is bit-exact).")
      .def("save", [](const PyParticle& p, const py::object& path) { write_file_atomic(as_path(path), particle_to_json(p.file())); },
           "path"_a, "Writes the particle file atomically (a temporary file renamed when complete).");

  m.def(
      "generate_regular",
      [](std::size_t n, double radius, double depth, std::uint64_t seed, const std::string& grid) {
        if (grid != "fibonacci" && grid != "icosphere") throw InputError("grid", grid, "must be fibonacci or icosphere");
        if (n < 1 || n > 10000000) throw InputError("n", std::to_string(n), "must be an integer from 1 to 10000000");
        RegularParticleOptions o;
        o.n = n;
        o.radius = radius;
        o.depth = depth;
        o.seed = seed;
        o.grid = grid == "icosphere" ? GridKind::Icosphere : GridKind::Fibonacci;
        return std::make_shared<PyParticle>(generate_regular_particle(o), "<generate>");
      },
      "n"_a = 300, "radius"_a = 0.2, "depth"_a = 0.05, "seed"_a = 1, "grid"_a = "fibonacci",
      "The paper's regular (reference) particle: N subspheres of radius `radius`·R on the rays through a grid "
      "(fibonacci, any N; icosphere, N = 10·4^L + 2), |X_k| = R − R_k − depth·R·U_k with U_k from `seed`. "
      "Identical to `qsphere generate regular`.");

  m.def("rho", &rho, "particle"_a, "directions"_a, "angles"_a = false, "threads"_a = 0,
        "Exact ρ (particle length unit) along each direction: an M×3 array of x, y, z (any non-zero length; "
        "normalised as `qsphere rho` does) or, with angles=True, M×2 of phi, psi in radians. Returns M "
        "float64, NaN where the ray meets no subsphere. Bit-identical to `qsphere rho`.");

  // Defaults are the library's option structs' (written once there), as the command line's.
  m.def("profile", &profile, "particle"_a, "rays"_a = ProfileOptions{}.rays, "bins"_a = ProfileOptions{}.bins, "measure"_a = "uniform",
        "random"_a = false, "seed"_a = ProfileOptions{}.seed, "range"_a = py::none(), "exact"_a = false, "tolerance"_a = ExactOptions{}.tol,
        "force"_a = false,
        "threads"_a = 0, "progress"_a = py::none(), "tol"_a = py::none(),
        "Depth statistics z = R − ρ (/R): the dict `qsphere profile --json` prints (qsphere-profile/1; with "
        "exact=True, qsphere-exact-profile/1 of `profile --exact --json`), arrays as numpy arrays. "
        "measure: uniform | paper-angles; range: (lo, hi) of the histogram instead of [0, z_max]; "
        "progress: called with the fraction of rays cast (sampled profiles; the exact one reports only its end). "
        "Former keyword: tol (now tolerance).");

  m.def("props", &props, "particle"_a, "density"_a = 1.0, "scale"_a = 1.0, "threads"_a = 0,
        "Exact mass properties of any clump: its solid (cavities filled), the union of its subspheres (cavities "
        "empty), its pieces and cavities, and its enveloping sphere: the dict of `qsphere props --json` "
        "(lengths × scale, masses × density; inertia 3×3 about the centroid, axes as columns).");

  m.def("read_clumps", &read_clumps_py, "path"_a, "input_format"_a = py::none(),
        "The clumps of a file another tool wrote, as [(id, Particle)]: input_format particle, xyzr, csv, yade "
        "(textClumps: one per clump id), liggghts or lammps (molecule file), by default from the extension. Each "
        "clump is moved so that O is its bounding box's centre (meta['file_origin'] in the file's frame).");

  m.def("mesh", &mesh, "particle"_a, "tolerance"_a = MeshOptions{}.tolerance, "path"_a = py::none(), "surface"_a = "auto", "threads"_a = 0,
        "ascii"_a = false,
        "Crease-conforming closed mesh of the outer surface (surface='outer'), or of the union's whole boundary "
        "for any clump ('union': one closed shell per piece and per cavity; 'auto': outer for a closed radial "
        "graph): (V, F, C) with V the vertices (nv×3, particle "
        "unit, on the true surface), F the triangles (nf×3, counter-clockwise from outside) and C the crease "
        "edges (nc×2 vertex indices: edges between triangles on different subspheres). tolerance: chord error "
        "bound /R. With `path` (.off .obj .ply .stl .vtp) also writes the file `qsphere mesh` writes (.vtp: "
        "zlib-compressed binary arrays unless ascii=True).");

  m.def("export", &export_clump_files, "particle"_a, "format"_a, "path"_a, "scale"_a = ExportOptions{}.scale,
        "density"_a = ExportOptions{}.density,
        "threads"_a = 0,
        "Writes the subspheres in a DEM code's clump format (xyzr, liggghts, yade, lammps, deme, vtp) as "
        "`qsphere export` does (with the ready command or script beside it); returns the paths written. "
        "density 1: per unit density, as props.");

  py::class_<PyScene>(m, "Scene", "An impact scene (TOML): particle, scale, mass model, materials, impacts, effects, integrator.")
      .def_static("load", &load_scene, "path"_a, "orientation"_a = "", "mass"_a = "", "rotation"_a = "",
                  "Reads and checks a scene file; orientation (uniform | paper-angles), mass (enveloping-sphere | "
                  "solid) and rotation (none | isotropic | full) override the file's, as `qsphere impact` flags do.")
      .def_static("parse", &parse_scene, "text"_a, "source"_a = "<string>", "orientation"_a = "", "mass"_a = "",
                  "rotation"_a = "", "A scene from TOML text; `source` names it in errors.")
      .def_property_readonly("source", [](const PyScene& s) { return s.scene.source; })
      .def_property_readonly("particle_file", [](const PyScene& s) { return s.scene.particle_file; })
      .def_property_readonly("scale", [](const PyScene& s) { return s.scene.scale; }, "R in m")
      .def_property_readonly("v0", [](const PyScene& s) { return s.scene.v0; }, "approach speed, m/s")
      .def_property_readonly("count", [](const PyScene& s) { return s.scene.count; })
      .def_property_readonly("seed", [](const PyScene& s) { return s.scene.seed; })
      .def_property_readonly("mass_model", [](const PyScene& s) { return std::string(dem::name(s.scene.mass_model)); })
      .def_property_readonly("orientation", [](const PyScene& s) { return std::string(dem::name(s.scene.orientation)); })
      .def_property_readonly("rotation", [](const PyScene& s) { return std::string(dem::name(s.scene.effects.rotation)); })
      .def("__getitem__", &get_scene_key, "key"_a, "The value of a scene key, dotted as in the docs: scene['effects.friction'].")
      .def("__setitem__", &set_scene_key, "key"_a, "value"_a,
           "Sets a scene key (scene['integrator.dt'] = 5e-8; None removes it), checked at once by the scene's rules "
           "(the messages of `qsphere impact`, naming the key); a refused value leaves the scene unchanged.")
      .def("update", &update_scene, "values"_a,
           "Sets several keys at once, checked together (a choice and the value it needs: "
           "{'effects.tangential': 'coulomb', 'effects.friction': 0.3}).")
      .def("__contains__", [](const PyScene& s, const std::string& key) { return !dem::scene_value(s.text, s.scene.source, key).empty(); })
      .def("keys", [](const PyScene& s) { return dem::scene_keys(s.text, s.scene.source); }, "The keys the scene sets, dotted.")
      .def("copy", [](const PyScene& s) { return s; }, "An independent copy, to change without changing this one.")
      .def_property_readonly("text", [](const PyScene& s) { return s.text; }, "The scene as TOML text.")
      .def_property_readonly("warnings", [](const PyScene& s) { return s.scene.warnings; },
                             "Values outside the physical range of their unit, as `qsphere impact` warns about them.")
      .def("__repr__", [](const PyScene& s) { return "qsphere.Scene('" + s.scene.source + "')"; });

  m.def("impacts", &impacts, "scene"_a, "particle"_a = py::none(), "impacts"_a = py::none(), "seed"_a = py::none(),
        "threads"_a = 0, "progress"_a = py::none(), "count"_a = py::none(),
        "An impact ensemble of the scene (of `particle` instead of the scene's particle.file): returns "
        "(columns, summary): a dict of numpy arrays named as the columns of impacts.csv, one entry per impact "
        "(SI units), and summary.json as a dict. The same seed gives the same values at any thread count, "
        "and the same as `qsphere impact`. impacts: their number (the scene's impacts.count by default); "
        "former keyword: count.");

  m.def("support", &support, "particle"_a, "scene"_a, "measure"_a = "", "rays"_a = optimize::SupportReportOptions{}.normals,
        "random"_a = false, "seed"_a = optimize::SupportReportOptions{}.seed, "bins"_a = optimize::SupportReportOptions{}.bins,
        "tolerance"_a = optimize::SupportReportOptions{}.tol,
        "multi_contact_directions"_a = optimize::SupportReportOptions{}.multi_contact_directions, "threads"_a = 0,
        "normals"_a = py::none(), "tol"_a = py::none(),
        "Where a wall meets the particle: the dict of `qsphere support --json` (owner regions, support depth /R, "
        "contact radius, the single-contact impacts the scene predicts, N and s). rays > 0 samples that many "
        "directions instead of the exact integrals. Former keywords: normals (now rays), tol (now tolerance).");

  m.def("fit", &fit_py, "shape"_a, "faces"_a = py::none(), "n"_a = 0, "target"_a = 0.0,
        "max_n"_a = optimize::SolidFitOptions{}.max_n, "evals_per_n"_a = optimize::SolidFitOptions{}.evals_per_n,
        "seconds_per_n"_a = 0.0, "seed"_a = optimize::SolidFitOptions{}.seed,
        "candidates"_a = optimize::SolidFitOptions{}.candidates, "progress"_a = py::none(), "threads"_a = 0,
        "voxel_size"_a = py::none(), "surface_tolerance"_a = 0.0,
        "Balls fitted to a real shape on the exact symmetric difference (`qsphere fit`): `shape` a mesh file "
        "(STL, OBJ, OFF, PLY) or voxel image (NRRD, MetaImage, .npy), or, with `faces` (F x k vertex indices), "
        "vertices (V x 3) in the mesh's unit, or a 3-D array (index (i, j, k) the voxel (x, y, z), solid where not "
        "0) with voxel_size (one side or three). "
        "Give n (a count), target (|U △ M|/|M|) or both, and evals_per_n or seconds_per_n. Returns "
        "(particle, record): the particle with O at the solid's centroid (meta.file_origin places it in the "
        "mesh's frame) and the qsphere-fit/1 record as a dict.");
  m.def("optimize", &optimize_particle, "reference"_a, "n"_a = 160, "seed"_a = 1, "max_seconds"_a = 10.0,
        "max_evals"_a = 0, "progress"_a = py::none(), "threads"_a = 0,
        "A statistically similar N-subsphere particle (the paper's section 3), as `qsphere optimize`: keywords "
        "bins, rays, rays_start, threshold, target, stall, refresh, r_min, r_max, sink_max, free_directions, "
        "starts, match (depth | contact | both), scene, contact_weight, contact_directions as its flags. "
        "Returns the Particle with its record in meta. With max_seconds=0 and max_evals set the result is "
        "the same at any thread count; progress is called with the fraction of the budget done.");
}
