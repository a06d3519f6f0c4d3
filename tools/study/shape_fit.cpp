// `qsphere fit`'s driver: mesh → fit → particle and qsphere-fit/1 record. The mesh's unit and
// frame. Thread-safety: pure functions.
#include "tools/study/shape_fit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "geometry/base/version.hpp"
#include "geometry/model/particle.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/files.hpp"
#include "geometry/shape/mesh_reader.hpp"
#include "geometry/shape/shape_distances.hpp"
#include "geometry/shape/solid_mesh.hpp"
#include "geometry/statistics/mass_properties.hpp"

namespace qsphere::optimize {

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Ascending principal moments and their axes (columns) of a symmetric inertia tensor.
std::pair<Eigen::Vector3d, Eigen::Matrix3d> principal(const Eigen::Matrix3d& I) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  return {es.eigenvalues(), es.eigenvectors()};
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Text for an XML document: & < > " escaped, bytes outside printable ASCII as '?' (a file name
// need not be UTF-8).
std::string xml_escaped(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) o += '?';
    else o += c;
  }
  return o;
}

// The error-against-N curve as an SVG: |U △ M| / |M| (%, log scale) against N, the target dashed.
std::string curve_svg(const std::vector<SolidFitStep>& curve, double target, const std::string& shape) {
  const double W = 640, H = 420, L = 70, R = 20, T = 40, B = 60;
  double lo = target > 0 ? target : INFINITY, hi = target > 0 ? target : 0;
  std::size_t nmax = 1;
  for (const SolidFitStep& st : curve)
    if (st.symmetric_difference > 0) lo = std::min(lo, st.symmetric_difference), hi = std::max(hi, st.symmetric_difference), nmax = std::max(nmax, st.n);
  if (!(lo < INFINITY) || !(hi > 0)) lo = 1e-3, hi = 1;
  const double l0 = std::floor(std::log10(100 * lo)), l1 = std::max(l0 + 1, std::ceil(std::log10(100 * hi)));
  const auto X = [&](double n) { return L + (W - L - R) * (nmax > 1 ? (n - 1) / double(nmax - 1) : 0.5); };
  const auto Y = [&](double e) { return H - B - (H - T - B) * (std::log10(100 * e) - l0) / (l1 - l0); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">qsphere fit: exact |U \u25B3 M| / |M| against N ("
    << xml_escaped(std::filesystem::path(shape).filename().string()) << ")</text>\n"
    << "<line x1=\"" << L << "\" y1=\"" << H - B << "\" x2=\"" << W - R << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n"
    << "<line x1=\"" << L << "\" y1=\"" << T << "\" x2=\"" << L << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n";
  for (double d = l0; d <= l1 + 1e-9; d += 1)
    s << "<text x=\"" << L - 8 << "\" y=\"" << Y(std::pow(10.0, d) / 100) + 4 << "\" text-anchor=\"end\">" << fmt("%g", std::pow(10.0, d))
      << "</text>\n";
  const std::size_t step = std::max<std::size_t>(1, (nmax + 9) / 10);
  for (std::size_t n = 1; n <= nmax; n += step)
    s << "<text x=\"" << X(double(n)) << "\" y=\"" << H - B + 18 << "\" text-anchor=\"middle\">" << n << "</text>\n";
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 18 << "\" text-anchor=\"middle\">N (spheres)</text>\n"
    << "<text transform=\"translate(18," << (T + H - B) / 2 << ") rotate(-90)\" text-anchor=\"middle\">symmetric difference (%)</text>\n";
  if (target > 0)
    s << "<line x1=\"" << L << "\" y1=\"" << Y(target) << "\" x2=\"" << W - R << "\" y2=\"" << Y(target)
      << "\" stroke=\"grey\" stroke-dasharray=\"4 4\"/><text x=\"" << W - R - 4 << "\" y=\"" << Y(target) - 6
      << "\" text-anchor=\"end\">target " << fmt("%g", 100 * target) << " %</text>\n";
  s << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\" points=\"";
  for (const SolidFitStep& st : curve)
    if (st.symmetric_difference > 0) s << X(double(st.n)) << "," << Y(st.symmetric_difference) << " ";
  s << "\"/>\n";
  for (const SolidFitStep& st : curve)
    if (st.symmetric_difference > 0) s << "<circle cx=\"" << X(double(st.n)) << "\" cy=\"" << Y(st.symmetric_difference) << "\" r=\"3\" fill=\"#1f77b4\"/>\n";
  s << "</svg>\n";
  return s.str();
}

}  // namespace

ShapeFitReport fit_shape_file(const std::string& path, const SolidFitOptions& o, const std::optional<Eigen::Vector3d>& voxel_size) {
  const std::string ext = file_extension(path);
  if (is_voxel_extension(ext)) {
    VoxelImage image = read_voxel_image(path);
    set_voxel_size(image, voxel_size, path);
    return fit_voxel_image(image, path, o);
  }
  if (!is_mesh_extension(ext))
    throw InputError(path, "", "not a shape file: the extension must be .stl, .obj, .off or .ply (a mesh) or .nrrd, .nhdr, "
                               ".mha, .mhd or .npy (a voxel image)");
  if (voxel_size) throw InputError("--voxel-size", "", "is for voxel images (.nrrd, .nhdr, .mha, .mhd, .npy); " + path + " is a mesh");
  return fit_shape(read_solid_mesh(path), path, o);
}

ShapeFitReport fit_voxel_image(const VoxelImage& image, const std::string& source, const SolidFitOptions& o) {
  const SolidMesh mesh = voxel_solid_mesh(image, source);
  ShapeFitReport r = fit_shape(mesh, source, o);
  const std::size_t solid = image.solid.size() - std::size_t(std::count(image.solid.begin(), image.solid.end(), std::uint8_t(0)));
  r.record["voxels"] = {{"format", image.format},
                        {"sizes", {image.size[0], image.size[1], image.size[2]}},
                        {"spacing", vec(image.spacing)},
                        {"spacing_from", image.spacing_read ? "file" : "given"},
                        {"origin", vec(image.origin)},
                        {"unit", image.unit},
                        {"solid_voxels", solid},
                        {"rule", "a voxel is solid where its value is not 0; voxel (i, j, k) is the box centred at origin + "
                                 "(i, j, k) * spacing"}};
  return r;
}

ShapeFitReport fit_shape(const SolidMesh& mesh, const std::string& path, const SolidFitOptions& o) {
  const SolidMassProperties mp = solid_mass_properties(mesh);
  const SolidFitResult r = fit_solid(mesh, o);
  // The refinement never keeps an arrangement that fails its check, but the start can: then no
  // error stated in the record would hold, and none is written (exit 1, not a plausible value).
  if (!std::isfinite(r.overlap.error))
    throw Error(path + ": the union of the fitted balls failed the overlap's consistency check (a boundary that does "
                       "not close), so its errors cannot be certified; try another --seed or --candidates");
  ShapeFitReport out;
  out.interrupted = r.stop_reason == "interrupted";
  // The particle: O at the solid's centroid (the DEM body's centre), R its balls' reach from there.
  const Eigen::Vector3d origin = mp.centroid;
  Particle p;
  p.enveloping_radius = 0;  // the balls' reach, whatever the mesh's unit (Particle's default is 1)
  for (const Sphere& s : r.spheres) {
    p.spheres.push_back({s.centre - origin, s.radius});
    p.enveloping_radius = std::max(p.enveloping_radius, p.spheres.back().centre.norm() + s.radius);
  }
  // The union's exact mass properties (its own frame: the particle's), against the solid's.
  const UnionProperties up = union_properties(p);
  const MassProperties& u = up.union_body;
  const auto [m_moments, m_axes] = principal(mp.inertia);
  const double r_eq = std::cbrt(3 * mp.volume / (4 * std::numbers::pi));
  // The largest angle between corresponding principal axes (sign-free), over the axes whose
  // moment stands apart from the others by more than 1 % (an axis of a near-equal pair is any
  // direction in their plane): none such (a sphere's), no angle.
  nlohmann::json angle_deg = nullptr;
  double angle = -1;
  for (int i = 0; i < 3; ++i) {
    bool apart = true;
    for (int j = 0; j < 3; ++j)
      if (j != i && std::abs(m_moments[i] - m_moments[j]) <= 0.01 * std::abs(m_moments[i])) apart = false;
    if (apart) angle = std::max(angle, std::acos(std::clamp(std::abs(u.axes.col(i).dot(m_axes.col(i))), 0.0, 1.0)));
  }
  if (angle >= 0) angle_deg = angle * 180 / std::numbers::pi;
  nlohmann::json moment_errors = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) moment_errors.push_back((u.principal_moments[i] - m_moments[i]) / m_moments[i]);
  const double V = mp.volume;
  const UnionSolidOverlap& ov = r.overlap;
  out.curve_svg = curve_svg(r.curve, o.target, path);
  nlohmann::json curve = nlohmann::json::array();
  out.curve_csv = "n,symmetric_difference,evaluations\n";
  for (const SolidFitStep& s : r.curve) {
    curve.push_back({{"n", s.n}, {"symmetric_difference", s.symmetric_difference}, {"evaluations", s.evaluations}});
    out.curve_csv += std::to_string(s.n) + "," + format_double(s.symmetric_difference) + "," + std::to_string(s.evaluations) + "\n";
  }
  // How far they stray: the Hausdorff brackets and the surface within the tolerance (mesh units).
  ShapeDistanceOptions dop;
  dop.surface_tolerance = o.surface_tolerance > 0 ? o.surface_tolerance : 1e-2 * r_eq;
  const ShapeDistances dist = shape_distances(r.spheres, mesh, SolidOverlapper(mesh), dop);
  const auto bracket = [&](const HausdorffBracket& b) {
    return nlohmann::json{{"lower", b.lower}, {"upper", b.upper}, {"at", vec(b.at)}};
  };
  nlohmann::json repairs = mesh.repairs;
  out.record = {
      {"format", "qsphere-fit/1"},
      {"version", kVersion},
      {"shape", path},
      {"mesh",
       {{"vertices", mesh.vertices.size()}, {"triangles", mesh.triangles.size()}, {"pieces", mesh.components},
        {"cavities", mesh.cavities}, {"repairs", repairs}}},
      {"method", "inscribed balls on a grid of interior points, taken greedily by the points they cover and grown to the "
                 "medial axis, then each count refined by gradient descent and heuristic random optimisation, one ball "
                 "(x, y, z, r) per step, on the exact |U △ M| / |M|"},
      {"options",
       {{"n", o.n}, {"target", o.target}, {"max_n", o.max_n}, {"evals_per_n", o.evals_per_n}, {"seconds_per_n", o.seconds_per_n},
        {"seed", o.seed}, {"candidates", o.candidates}, {"surface_tolerance", o.surface_tolerance}}},
      {"n", r.spheres.size()},
      {"stop_reason", r.stop_reason},
      {"errors",
       {{"symmetric_difference", ov.symmetric_difference / V},
        {"common", ov.common / V},
        {"union_only", ov.union_only / V},
        {"solid_only", ov.solid_only / V},
        {"bound", 2 * ov.error / V},
        {"volume", (u.volume - V) / V},
        {"centroid_offset", (u.centroid + origin - mp.centroid).norm() / r_eq},
        {"principal_moments", moment_errors},
        {"principal_axes_angle_deg", angle_deg},
        {"hausdorff_union_to_solid", {{"value", dist.union_to_solid.lower / r_eq}, {"upper", dist.union_to_solid.upper / r_eq}}},
        {"hausdorff_solid_to_union", {{"value", dist.solid_to_union.lower / r_eq}, {"upper", dist.solid_to_union.upper / r_eq}}},
        {"surface_within",
         {{"tolerance", dist.surface.tolerance / r_eq}, {"fraction", dist.surface.fraction}, {"undecided", dist.surface.undecided}}}}},
      {"distances",
       {{"unit", "the mesh's"},
        {"union_to_solid", bracket(dist.union_to_solid)},
        {"solid_to_union", bracket(dist.solid_to_union)},
        {"surface_tolerance", dist.surface.tolerance}}},
      {"solid", {{"volume", V}, {"centroid", vec(mp.centroid)}, {"principal_moments", vec(m_moments)}}},
      {"union", {{"volume", u.volume}, {"centroid", vec(u.centroid + origin)}, {"principal_moments", vec(u.principal_moments)}}},
      {"curve", curve}};
  out.particle.particle = p;
  out.particle.meta = {{"generator", "fit"}, {"shape", path}, {"file_origin", vec(origin)}, {"seed", o.seed},
                       {"version", kVersion}, {"fit", {{"n", r.spheres.size()}, {"symmetric_difference", ov.symmetric_difference / V}}}};
  // The shape's own exact mass properties (unit density, the particle's frame: about O, which is
  // the solid's centroid), for props and for `export --mass shape` (LIGGGHTS' mass and
  // inertia_tensor, LAMMPS' rigid-body infile) beside the union's.
  double area = 0;
  for (const auto& t : mesh.triangles)
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
  const Eigen::Matrix3d& I = mp.inertia;
  out.particle.meta["shape_mass"] = {
      {"volume", V},
      {"area", area},
      {"centroid", vec(mp.centroid - origin)},
      {"inertia", {vec(I.row(0).transpose()), vec(I.row(1).transpose()), vec(I.row(2).transpose())}},
      {"source", "the exact solid of " + path}};
  if (out.interrupted) out.particle.meta["interrupted"] = true;
  return out;
}

}  // namespace qsphere::optimize
