// Voxel images made solids: one image written in every format and variant (npy C and Fortran
// order, NRRD raw, gzip and ascii, MetaImage local, compressed and detached) read back to the
// same voxels; each malformed file refused with its rule; the boundary mesh's mass properties
// against the voxel boxes summed; the exact overlap of a ball with a voxelised ball against an
// independent quadrature. Lengths in voxel units unless a spacing is set. Thread-safety: each
// test builds its own values.
#include <gtest/gtest.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <zlib.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <random>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/shape/solid_mesh.hpp"
#include "geometry/shape/union_solid_overlap.hpp"
#include "geometry/shape/voxel_image.hpp"

using namespace qsphere;

namespace {

// A small image with a pattern that tells the axes apart (no symmetry maps it to itself).
VoxelImage pattern(std::size_t nx = 5, std::size_t ny = 4, std::size_t nz = 3) {
  VoxelImage im;
  im.size = {nx, ny, nz};
  im.solid.resize(nx * ny * nz);
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) im.solid[i + nx * (j + ny * k)] = ((i * 7 + j * 3 + k * 5) % 4 == 0) || (i == 1 && j == 2);
  return im;
}

template <class T>
std::string bytes_of(T v, bool big) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(s.begin(), s.end());
  return s;
}

// The image's values as `T` (solid: `one`), x fastest, or the last index fastest (`c_order` of
// an (x, y, z) array).
template <class T>
std::string values(const VoxelImage& im, T one, bool big, bool c_order = false) {
  std::string s;
  const auto [nx, ny, nz] = im.size;
  if (c_order) {
    for (std::size_t i = 0; i < nx; ++i)
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t k = 0; k < nz; ++k) s += bytes_of<T>(im.solid[i + nx * (j + ny * k)] ? one : T(0), big);
  } else {
    for (std::uint8_t f : im.solid) s += bytes_of<T>(f ? one : T(0), big);
  }
  return s;
}

std::string compressed(const std::string& raw, bool gzip) {
  z_stream z{};
  deflateInit2(&z, 6, Z_DEFLATED, gzip ? 31 : 15, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&z, uLong(raw.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(raw.data()));
  z.avail_in = uInt(raw.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string npy(const VoxelImage& im, const std::string& descr, const std::string& data, bool fortran, int version = 1) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': (" +
                     std::to_string(im.size[0]) + ", " + std::to_string(im.size[1]) + ", " + std::to_string(im.size[2]) + "), }";
  const std::size_t pre = version == 1 ? 10 : 12;
  while ((pre + dict.size() + 1) % 64) dict += ' ';
  dict += '\n';
  std::string s = std::string("\x93NUMPY", 6) + char(version) + '\0';
  if (version == 1) s += bytes_of<std::uint16_t>(std::uint16_t(dict.size()), false);
  else s += bytes_of<std::uint32_t>(std::uint32_t(dict.size()), false);
  return s + dict + data;
}

std::string sizes_text(const VoxelImage& im) {
  return std::to_string(im.size[0]) + " " + std::to_string(im.size[1]) + " " + std::to_string(im.size[2]);
}

void expect_same(const VoxelImage& a, const VoxelImage& b, const std::string& what) {
  EXPECT_EQ(a.size, b.size) << what;
  EXPECT_EQ(a.solid, b.solid) << what;
}

VoxelImage parse(const std::string& bytes, const std::string& ext, const std::map<std::string, std::string>& files = {}) {
  return parse_voxel_image(bytes, ext, "img" + ext, [&](const std::string& name) {
    const auto it = files.find(name);
    if (it == files.end()) throw InputError(name, "", "cannot open file for reading");
    return it->second;
  });
}

std::string refusal(const std::string& bytes, const std::string& ext, const std::map<std::string, std::string>& files = {}) {
  try {
    parse(bytes, ext, files);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST(VoxelImage, OneImageInEveryFormatAndVariantReadsBackToTheSameVoxels) {
  const VoxelImage im = pattern();
  const std::string raw8 = values<std::uint8_t>(im, 1, false);
  // npy: bool, uint8, big-endian int16, float64; C order (the last index fastest) and Fortran.
  expect_same(parse(npy(im, "|b1", values<std::uint8_t>(im, 1, false, true), false), ".npy"), im, "npy |b1 C");
  expect_same(parse(npy(im, "|u1", raw8, true), ".npy"), im, "npy |u1 Fortran");
  expect_same(parse(npy(im, ">i2", values<std::int16_t>(im, -3, true, true), false, 2), ".npy"), im, "npy >i2 v2");
  expect_same(parse(npy(im, "<f8", values<double>(im, 0.25, false, true), false, 3), ".npy"), im, "npy <f8 v3");
  // NRRD: raw (big-endian uint16), gzip (float), ascii; spacings or space directions.
  const std::string head = "NRRD0004\n# a comment\ncontent: test\ndimension: 3\nsizes: " + sizes_text(im) + "\n";
  const VoxelImage a = parse(head + "type: ushort\nendian: big\nencoding: raw\nspacings: 0.5 0.25 2\n\n" +
                                 values<std::uint16_t>(im, 9, true), ".nrrd");
  expect_same(a, im, "nrrd raw");
  EXPECT_EQ(a.spacing, Eigen::Vector3d(0.5, 0.25, 2));
  EXPECT_TRUE(a.spacing_read);
  const VoxelImage b = parse(head + "type: float\nendian: little\nencoding: gzip\nspace: right-anterior-superior\n"
                                    "space directions: (0.1,0,0) (0,0.2,0) (0,0,0.3)\nspace origin: (1,-2,3.5)\n"
                                    "space units: \"mm\" \"mm\" \"mm\"\nkey:=value\n\n" +
                                 compressed(values<float>(im, 1.5f, false), true), ".nrrd");
  expect_same(b, im, "nrrd gzip");
  EXPECT_EQ(b.origin, Eigen::Vector3d(1, -2, 3.5));
  EXPECT_EQ(b.unit, "mm");
  EXPECT_NEAR(b.spacing.z(), 0.3, 0);
  std::string ascii;
  for (std::uint8_t f : im.solid) ascii += f ? "255 " : "0\n";
  expect_same(parse(head + "type: uchar\nencoding: ascii\n\n" + ascii, ".nrrd"), im, "nrrd ascii");
  // A detached header (.nhdr) and data file, with a byte skip; a 4-D image of one sample per voxel.
  expect_same(parse(head + "type: uchar\nencoding: raw\ndata file: img.raw\nbyte skip: 3\n", ".nhdr", {{"img.raw", "abc" + raw8}}), im,
              "nhdr");
  expect_same(parse("NRRD0004\ndimension: 4\nsizes: 1 " + sizes_text(im) + "\ntype: uint8\nencoding: raw\n"
                    "spacings: nan 1 1 1\n\n" + raw8, ".nrrd"),
              im, "nrrd 4-D");
  // MetaImage: local raw (little-endian int32), local zlib, detached (.mhd) big-endian.
  const std::string mhead = "ObjectType = Image\nNDims = 3\nDimSize = " + sizes_text(im) +
                            "\nElementSpacing = 1 2 3\nOffset = 0.5 0 -1\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n";
  const VoxelImage c = parse(mhead + "BinaryData = True\nBinaryDataByteOrderMSB = False\nElementType = MET_INT\nElementDataFile = LOCAL\n" +
                                 values<std::int32_t>(im, 7, false), ".mha");
  expect_same(c, im, "mha raw");
  EXPECT_EQ(c.spacing, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.origin, Eigen::Vector3d(0.5, 0, -1));
  expect_same(parse(mhead + "CompressedData = True\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + compressed(raw8, false), ".mha"),
              im, "mha zlib");
  expect_same(parse(mhead + "ElementByteOrderMSB = True\nElementType = MET_SHORT\nElementDataFile = img.raw\n", ".mhd",
                    {{"img.raw", values<std::int16_t>(im, 1, true)}}),
              im, "mhd detached");
}

TEST(VoxelImage, MalformedFilesAreRefusedWithTheirRule) {
  const VoxelImage im = pattern();
  const std::string raw8 = values<std::uint8_t>(im, 1, false);
  const std::string head = "NRRD0004\ndimension: 3\nsizes: " + sizes_text(im) + "\ntype: uchar\nencoding: raw\n";
  const auto has = [](const std::string& message, const std::string& rule) {
    EXPECT_NE(message.find(rule), std::string::npos) << message;
  };
  has(refusal(head + "\n" + raw8.substr(1), ".nrrd"), "the data has 59 bytes where the sizes and type need 60");
  has(refusal(head + "\n" + raw8 + "x", ".nrrd"), "the data has 61 bytes");
  has(refusal("NRRD0004\ndimension: 2\nsizes: 4 5\ntype: uchar\nencoding: raw\n\n" + raw8, ".nrrd"), "must be 3-D");
  has(refusal(head + "colour: red\n\n" + raw8, ".nrrd"), "line 6: unknown field 'colour'");
  has(refusal(head + "space directions: (1,0,0) (0,0.7,0.7) (0,0,1)\n\n" + raw8, ".nrrd"), "rotated or sheared");
  has(refusal(head + "spacings: 1 0 1\n\n" + raw8, ".nrrd"), "finite and positive");
  has(refusal(head + "space units: \"mm\" \"m\" \"mm\"\n\n" + raw8, ".nrrd"), "the axes' units must agree ('mm', 'm')");
  EXPECT_EQ(parse(head + "spacings: 1 1 1\nunits: \"micro m\" \"micro m\" \"???\"\n\n" + raw8, ".nrrd").unit, "micro m");
  has(refusal("NRRD0004\ndimension: 3\nsizes: 3 1 1\ntype: ushort\nencoding: raw\n\n" + raw8.substr(0, 6), ".nrrd"), "needs the endian");
  has(refusal("NRRD0004\ndimension: 3\nsizes: 2 1 1\ntype: double\nendian: little\nencoding: raw\n\n" + bytes_of(1.0, false) +
                  bytes_of(std::nan(""), false),
              ".nrrd"),
      "voxel (1, 0, 0): is NaN");
  // A forged size: refused from the header and the bytes, before any allocation.
  has(refusal("NRRD0004\ndimension: 3\nsizes: 100000 100000 100000\ntype: uchar\nencoding: raw\n\n" + raw8, ".nrrd"), "more than 2^30");
  has(refusal("NRRD0004\ndimension: 3\nsizes: 1000 1000 1000\ntype: double\nendian: little\nencoding: gzip\n\n" +
                  compressed(raw8, true),
              ".nrrd"),
      "too short for the sizes");
  std::string gz = compressed(raw8, true);
  has(refusal(head.substr(0, head.size() - 4) + "gzip\n\n" + gz.substr(0, gz.size() / 2), ".nrrd"), "truncated");
  gz[12] ^= 0x55;
  const std::string corrupt = refusal(head.substr(0, head.size() - 4) + "gzip\n\n" + gz, ".nrrd");
  EXPECT_TRUE(corrupt.find("corrupt") != std::string::npos || corrupt.find("truncated") != std::string::npos ||
              corrupt.find("voxels where") != std::string::npos)
      << corrupt;
  has(refusal(head + "data file: missing.raw\n", ".nhdr"), "missing.raw: cannot open");
  has(refusal(head + "data file: slice%03d.raw 0 2 1\n", ".nhdr"), "several files");
  has(refusal(head, ".nhdr"), "must name its data file");
  has(refusal("PNG", ".nrrd"), "not a NRRD file");
  // MetaImage
  const std::string mhead = "ObjectType = Image\nNDims = 3\nDimSize = " + sizes_text(im) + "\nElementType = MET_UCHAR\n";
  has(refusal(mhead + "TransformMatrix = 0 1 0 1 0 0 0 0 1\nElementDataFile = LOCAL\n" + raw8, ".mha"), "rotated");
  has(refusal(mhead + "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n" + raw8, ".mha"), "more than one value per voxel");
  has(refusal(mhead + "Flavour = sweet\nElementDataFile = LOCAL\n" + raw8, ".mha"), "line 5: unknown field 'Flavour'");
  has(refusal(mhead, ".mha"), "no ElementDataFile");
  has(refusal(mhead + "ElementDataFile = LOCAL\n" + raw8.substr(3), ".mha"), "the data has 57 bytes");
  // npy
  has(refusal(npy(im, "<c16", raw8, false), ".npy"), "dtype '<c16' is not a supported scalar type");
  has(refusal(npy(im, "|u1", raw8 + raw8, false), ".npy"), "the data has 120 bytes");
  has(refusal(std::string("\x93NUMPY\x01\x00\xff\x00{}", 12), ".npy"), "longer than the file");
  has(refusal(std::string("\x93NUMPY\x01\x00\x11\x00{'shape': (4, 5)}", 27), ".npy"), "must give descr");
  has(refusal("GIF89a....", ".npy"), "not a .npy file");
  has(refusal("x", ".tif"), "not a voxel image");
}

TEST(VoxelImage, TheVoxelSizeIsTheFilesOrGivenNeverBoth) {
  VoxelImage im = pattern();
  EXPECT_THROW(set_voxel_size(im, std::nullopt, "a.npy"), InputError);  // none stated, none given
  set_voxel_size(im, Eigen::Vector3d(0.1, 0.1, 0.2), "a.npy");
  EXPECT_EQ(im.spacing, Eigen::Vector3d(0.1, 0.1, 0.2));
  im.spacing_read = true;
  set_voxel_size(im, Eigen::Vector3d(0.1, 0.1, 0.2), "a.nrrd");  // agreeing: fine
  try {
    set_voxel_size(im, Eigen::Vector3d(0.1, 0.1, 0.1), "a.nrrd");
    FAIL() << "a contradicting --voxel-size was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("contradicts"), std::string::npos) << e.what();
  }
  EXPECT_THROW(set_voxel_size(im, Eigen::Vector3d(0.1, -1, 0.1), "a.nrrd"), InputError);
}

// The boundary mesh encloses exactly the voxel boxes: its exact mass properties against the
// boxes' summed (volume, centroid and inertia of boxes are closed forms; a sum of a few hundred
// terms rounds within 1e-13 of the values), every voxel centre inside or outside as its flag, on
// a random image with touching-edge and touching-corner voxels (non-manifold edges) and
// anisotropic voxels off the origin.
TEST(VoxelImage, TheBoundaryMeshEnclosesExactlyTheVoxelBoxes) {
  std::mt19937_64 rng(7);
  VoxelImage im;
  im.size = {8, 7, 6};
  im.solid.resize(8 * 7 * 6);
  for (auto& f : im.solid) f = rng() % 2;
  im.spacing = {0.5, 1.25, 2};
  im.origin = {-3, 10, 0.25};
  const SolidMesh m = voxel_solid_mesh(im, "random");
  const SolidMassProperties mp = solid_mass_properties(m);
  const Eigen::Vector3d h = im.spacing;
  const double cell = h.prod();
  double V = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ x xᵀ dV about the world origin
  const auto centre = [&](std::size_t i, std::size_t j, std::size_t k) { return Eigen::Vector3d(im.origin + Eigen::Vector3d(i * h.x(), j * h.y(), k * h.z())); };
  for (std::size_t k = 0; k < 6; ++k)
    for (std::size_t j = 0; j < 7; ++j)
      for (std::size_t i = 0; i < 8; ++i)
        if (im.solid[i + 8 * (j + 7 * k)]) {
          const Eigen::Vector3d c = centre(i, j, k);
          V += cell, first += cell * c;
          second += cell * (c * c.transpose());
          second.diagonal() += cell * h.cwiseProduct(h) / 12;
        }
  const Eigen::Vector3d g = first / V;
  const Eigen::Matrix3d S = second - V * g * g.transpose();
  const Eigen::Matrix3d I = S.trace() * Eigen::Matrix3d::Identity() - S;
  EXPECT_NEAR(mp.volume, V, 1e-12 * V);
  EXPECT_LT((mp.centroid - g).norm(), 1e-12 * 20);
  EXPECT_LT((mp.inertia - I).norm(), 1e-11 * I.norm());
  const SolidOverlapper solid(m);
  for (std::size_t k = 0; k < 6; ++k)
    for (std::size_t j = 0; j < 7; ++j)
      for (std::size_t i = 0; i < 8; ++i) {
        // the centre and a point off it (a centre lies in the symmetry planes of its neighbours' faces)
        const Eigen::Vector3d c = centre(i, j, k), q = c + Eigen::Vector3d(0.11, -0.23, 0.31).cwiseProduct(h);
        EXPECT_EQ(solid.contains(c), im.solid[i + 8 * (j + 7 * k)] != 0) << i << " " << j << " " << k;
        EXPECT_EQ(solid.contains(q), im.solid[i + 8 * (j + 7 * k)] != 0) << i << " " << j << " " << k;
      }
}

TEST(VoxelImage, PiecesCountVoxelsTouchingAtACornerAsOneAndCavitiesAreCounted) {
  VoxelImage im;
  im.size = {5, 5, 5};
  im.solid.assign(125, 0);
  const auto set = [&](int i, int j, int k) { im.solid[i + 5 * (j + 5 * k)] = 1; };
  set(0, 0, 0), set(1, 1, 1);  // a corner apart: one piece
  SolidMesh m = voxel_solid_mesh(im, "corner");
  EXPECT_EQ(m.components, 1u);
  EXPECT_EQ(m.cavities, 0u);
  EXPECT_NEAR(solid_mass_properties(m).volume, 2, 1e-14);
  im.size = {6, 6, 6};
  im.solid.assign(216, 0);
  const auto put = [&](int i, int j, int k) { im.solid[i + 6 * (j + 6 * k)] = 1; };
  for (int k = 1; k < 4; ++k)
    for (int j = 1; j < 4; ++j)
      for (int i = 1; i < 4; ++i)
        if (i != 2 || j != 2 || k != 2) put(i, j, k);  // a 3³ shell round one empty voxel
  put(4, 4, 4);  // touching the shell's corner (3, 3, 3): the same piece
  put(5, 0, 5);  // apart: a second piece
  m = voxel_solid_mesh(im, "shell");
  EXPECT_EQ(m.components, 2u);
  EXPECT_EQ(m.cavities, 1u);
  EXPECT_NEAR(solid_mass_properties(m).volume, 28, 1e-12);
  im.solid.assign(216, 0);
  EXPECT_THROW(voxel_solid_mesh(im, "empty"), InputError);
}

namespace {

// Independent of the overlap code: the area of a disc (centre 0, radius r) and the triangle
// (0, a, b), signed by the triangle's orientation, in closed form (segments and sectors).
double disc_triangle_area(Eigen::Vector2d a, Eigen::Vector2d b, double r) {
  const auto cross = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); };
  const auto sector = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return 0.5 * r * r * std::atan2(cross(p, q), p.dot(q)); };
  const bool ain = a.norm() <= r, bin = b.norm() <= r;
  if (ain && bin) return 0.5 * cross(a, b);
  // |a + t (b − a)| = r: t² |d|² + 2 t a·d + |a|² − r² = 0
  const Eigen::Vector2d d = b - a;
  const double A = d.squaredNorm(), B = a.dot(d), C = a.squaredNorm() - r * r, disc = B * B - A * C;
  if (disc <= 0 || A == 0) return sector(a, b);
  const double s = std::sqrt(disc), t1 = (-B - s) / A, t2 = (-B + s) / A;
  if (ain) { const Eigen::Vector2d p = a + t2 * d; return 0.5 * cross(a, p) + sector(p, b); }
  if (bin) { const Eigen::Vector2d p = a + t1 * d; return sector(a, p) + 0.5 * cross(p, b); }
  if (t1 >= 1 || t2 <= 0) return sector(a, b);
  const Eigen::Vector2d p = a + t1 * d, q = a + t2 * d;
  return sector(a, p) + 0.5 * cross(p, q) + sector(q, b);
}

// |B ∩ M| for a ball B and the voxel solid M, by slabs: in each voxel layer the cross-section is
// the disc of radius ρ(z) = √(r² − (z − cz)²) against the layer's pixel set, whose area is the
// sum of disc_triangle_area over the set's boundary edges (Green's theorem); integrated in z
// by GSL's adaptive Gauss–Kronrod (QAGP, split where the integrand has kinks) to 1e-13 absolute
// or 1e-12 relative per layer.
double ball_voxel_common(const VoxelImage& im, const Eigen::Vector3d& c, double r) {
  const auto [nx, ny, nz] = im.size;
  const auto solid = [&](long i, long j, long k) {
    return i >= 0 && j >= 0 && i < long(nx) && j < long(ny) && im.solid[i + nx * (j + ny * k)];
  };
  double total = 0;
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(4000);
  gsl_set_error_handler_off();  // a tolerance not reached is seen in the comparison, not an abort
  for (std::size_t k = 0; k < nz; ++k) {
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> edges;  // relative to the disc's centre
    for (long j = 0; j < long(ny); ++j)
      for (long i = 0; i < long(nx); ++i) {
        if (!solid(i, j, long(k))) continue;
        const double x0 = im.origin.x() + (i - 0.5) * im.spacing.x() - c.x(), x1 = x0 + im.spacing.x();
        const double y0 = im.origin.y() + (j - 0.5) * im.spacing.y() - c.y(), y1 = y0 + im.spacing.y();
        if (!solid(i, j - 1, long(k))) edges.push_back({{x0, y0}, {x1, y0}});
        if (!solid(i + 1, j, long(k))) edges.push_back({{x1, y0}, {x1, y1}});
        if (!solid(i, j + 1, long(k))) edges.push_back({{x1, y1}, {x0, y1}});
        if (!solid(i - 1, j, long(k))) edges.push_back({{x0, y1}, {x0, y0}});
      }
    const double z0 = std::max(im.origin.z() + (double(k) - 0.5) * im.spacing.z(), c.z() - r);
    const double z1 = std::min(im.origin.z() + (double(k) + 0.5) * im.spacing.z(), c.z() + r);
    if (edges.empty() || z0 >= z1) continue;
    struct Ctx {
      const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>* edges;
      double cz, r;
    } ctx{&edges, c.z(), r};
    gsl_function f;
    f.params = &ctx;
    f.function = [](double z, void* p) {
      const Ctx& x = *static_cast<Ctx*>(p);
      const double rho = std::sqrt(std::max(0.0, x.r * x.r - (z - x.cz) * (z - x.cz)));
      double a = 0;
      for (const auto& [u, v] : *x.edges) a += disc_triangle_area(u, v, rho);
      return a;
    };
    // Breakpoints: where the circle passes a vertex or touches an edge's line (the area's
    // derivative in z is not smooth there); between them QAGP converges to rounding.
    std::vector<double> points{z0, z1};
    const auto at_rho = [&](double rho) {
      if (rho >= r) return;
      const double dz = std::sqrt(r * r - rho * rho);
      for (double z : {c.z() - dz, c.z() + dz})
        if (z > z0 && z < z1) points.push_back(z);
    };
    for (const auto& [u, v] : edges) {
      at_rho(u.norm());
      const Eigen::Vector2d d = v - u;
      const double t = -u.dot(d) / d.squaredNorm();
      if (t > 0 && t < 1) at_rho((u + t * d).norm());
    }
    std::sort(points.begin(), points.end());
    points.erase(std::unique(points.begin(), points.end()), points.end());
    double value = 0, err = 0;
    gsl_integration_qagp(&f, points.data(), points.size(), 1e-13, 1e-12, 4000, w, &value, &err);
    total += value;
  }
  gsl_integration_workspace_free(w);
  return total;
}

VoxelImage voxel_ball(std::size_t n, const Eigen::Vector3d& c, double r) {
  VoxelImage im;
  im.size = {n, n, n};
  im.solid.resize(n * n * n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i) im.solid[i + n * (j + n * k)] = (Eigen::Vector3d(i, j, k) - c).norm() <= r;
  return im;
}

}  // namespace

// The exact overlap on a voxel solid (T-junctions, many coplanar faces, arcs through the grid's
// edges) against the slab quadrature above, within the overlap's stated bound (and the
// quadrature's budget, 1e-13 per layer; they agree to 1e-15 relative here). Balls off the grid, one
// through the solid's boundary, one inside, one centred on a voxel corner (arcs through vertices).
TEST(VoxelImage, TheOverlapOfABallWithAVoxelisedBallMatchesASlabQuadrature) {
  const VoxelImage im = voxel_ball(14, {6.3, 6.6, 6.1}, 5.2);
  const SolidMesh m = voxel_solid_mesh(im, "ball");
  const SolidOverlapper solid(m);
  const double V = solid.solid_volume();
  EXPECT_NEAR(V, double(std::count(im.solid.begin(), im.solid.end(), 1)), 1e-12 * V);
  for (const Sphere& b : {Sphere{{6.31, 6.62, 6.07}, 5.0}, Sphere{{9.1, 5.7, 6.9}, 3.3}, Sphere{{6.2, 6.4, 5.9}, 2.0},
                          Sphere{{6.5, 6.5, 6.5}, 4.5}}) {
    const std::vector<Sphere> balls{b};
    const UnionSolidOverlap ov = solid(balls);
    const double reference = ball_voxel_common(im, b.centre, b.radius);
    // within the overlap's own stated bound, plus the quadrature's budget (1e-13 per layer)
    EXPECT_NEAR(ov.common, reference, ov.error + 14e-13) << b.centre.transpose() << " r " << b.radius;
    EXPECT_LT(ov.error, 1e-9 * V);
    EXPECT_NEAR(ov.union_volume, 4.0 / 3 * std::numbers::pi * std::pow(b.radius, 3), 1e-12 * V);
  }
  // Two balls apart: the common part is the sum of each ball's.
  const std::vector<Sphere> two{{{3.2, 6.5, 6.4}, 2.1}, {{9.7, 6.1, 6.6}, 2.4}};
  EXPECT_NEAR(solid(two).common, ball_voxel_common(im, two[0].centre, two[0].radius) + ball_voxel_common(im, two[1].centre, two[1].radius),
              1e-9 * V);
}

TEST(VoxelImage, AnImageTooFarOrTooLargeForDoublesIsRefusedNotBlurred) {
  // Its volume and inertia go as size³ and size⁵; and 1e17 from the origin a unit voxel is below
  // the coordinates' rounding (2e-16 × 1e17 = 22): refused with the reason, not fitted.
  VoxelImage im = pattern();
  const auto refused = [&](const Eigen::Vector3d& origin, double h, const std::string& rule) {
    im.origin = origin;
    im.spacing = Eigen::Vector3d::Constant(h);
    try {
      voxel_solid_mesh(im, "img");
      ADD_FAILURE() << "accepted origin " << origin.transpose() << " spacing " << h;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(rule), std::string::npos) << e.what();
    }
  };
  refused({1e300, 0, 0}, 1, "sizes from 1e-60 to 1e60 are supported");
  refused({0, 0, 0}, 5e59, "sizes from 1e-60 to 1e60 are supported");  // 4.5 voxels: 2.25e60
  refused({0, 1e17, 0}, 1, "rounding would blur it");
  im.origin = {0, 1e6, 0};  // a grain in micrometres a metre away: fine
  im.spacing = Eigen::Vector3d::Constant(1);
  EXPECT_NEAR(solid_mass_properties(voxel_solid_mesh(im, "img")).volume,
              double(std::count(im.solid.begin(), im.solid.end(), 1)), 1e-6);
}
