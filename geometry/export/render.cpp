// Particle renders with Embree user-geometry spheres (intersections decided in double) and PNG
// output through stb_image_write. Normalised units. Thread-safety: see the header.
#include "geometry/export/render.hpp"

#include "geometry/arrangement/sphere_neighbours.hpp"

#include <embree3/rtcore.h>
#include <Eigen/Geometry>
#include <stb_image_write.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "geometry/base/error.hpp"

namespace qsphere {

namespace {

struct Scene {
  std::vector<Sphere> spheres;
};

void bounds(const RTCBoundsFunctionArguments* a) {
  const auto& s = static_cast<const Scene*>(a->geometryUserPtr)->spheres[a->primID];
  const double e = s.radius * (1 + 1e-6);
  a->bounds_o->lower_x = float(s.centre.x() - e);
  a->bounds_o->lower_y = float(s.centre.y() - e);
  a->bounds_o->lower_z = float(s.centre.z() - e);
  a->bounds_o->upper_x = float(s.centre.x() + e);
  a->bounds_o->upper_y = float(s.centre.y() + e);
  a->bounds_o->upper_z = float(s.centre.z() + e);
}

void intersect(const RTCIntersectFunctionNArguments* a) {
  if (!a->valid[0]) return;
  auto* rh = reinterpret_cast<RTCRayHit*>(a->rayhit);  // N == 1 under rtcIntersect1
  const auto& s = static_cast<const Scene*>(a->geometryUserPtr)->spheres[a->primID];
  const Eigen::Vector3d o(rh->ray.org_x, rh->ray.org_y, rh->ray.org_z), d(rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z);
  const Eigen::Vector3d w = s.centre - o;
  const double b = w.dot(d), disc = s.radius * s.radius - (w - b * d).squaredNorm();
  if (disc < 0) return;
  double t = b - std::sqrt(disc);
  if (t < rh->ray.tnear) t = b + std::sqrt(disc);  // origin inside the sphere: the far root
  if (t < rh->ray.tnear || t > rh->ray.tfar) return;
  rh->ray.tfar = float(t);
  const Eigen::Vector3d n = (o + t * d - s.centre) / s.radius;
  rh->hit.Ng_x = float(n.x());
  rh->hit.Ng_y = float(n.y());
  rh->hit.Ng_z = float(n.z());
  rh->hit.geomID = a->geomID;
  rh->hit.primID = a->primID;
  rh->hit.u = rh->hit.v = 0;
}

// A perceptually ordered colour map (viridis, 5 stops, linear in between), t in [0, 1].
Eigen::Vector3d viridis(double t) {
  static const std::array<Eigen::Vector3d, 5> c = {Eigen::Vector3d(0.267, 0.005, 0.329), Eigen::Vector3d(0.231, 0.322, 0.545),
                                                   Eigen::Vector3d(0.128, 0.567, 0.551), Eigen::Vector3d(0.369, 0.789, 0.383),
                                                   Eigen::Vector3d(0.993, 0.906, 0.144)};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, int(t));
  return c[i] + (t - i) * (c[i + 1] - c[i]);
}

}  // namespace

Image render_particle(const Particle& p, const RenderOptions& o) { return render_particle(ParticleGeometry(p), o); }

Image render_particle(const ParticleGeometry& pg, const RenderOptions& o) {
  require(o.size >= 16 && o.size <= 8192, "RenderOptions", "size", "must be in [16, 8192]");
  require(o.view.norm() > 0 && o.view.allFinite(), "RenderOptions", "view", "must be a finite non-zero direction");
  require(o.supersample >= 1 && o.supersample <= 8, "RenderOptions", "supersample", "must be in [1, 8]");
  // Only subspheres with a part on the union's boundary can be hit first from outside: dropping
  // the hidden ones changes no pixel and keeps rays from visiting every ball of a heavily
  // overlapping particle (1000 balls within 1e-3 R of O: all of them lie along every ray).
  const std::vector<Sphere>& all = pg.normalised().spheres;
  // Past the pair bound every ball would be kept and every ray would visit all of them (10⁵
  // overlapping balls: hours): refused instead, naming the file.
  require_overlap_bound(all, pg.source());
  Scene scene;
  const std::vector<bool> on = union_boundary_spheres(all);
  for (std::size_t k = 0; k < all.size(); ++k)
    if (on[k]) scene.spheres.push_back(all[k]);
  const auto device = static_cast<RTCDevice>(pg.device().handle());
  std::unique_ptr<RTCSceneTy, void (*)(RTCScene)> rs(rtcNewScene(device), rtcReleaseScene);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, unsigned(scene.spheres.size()));
  rtcSetGeometryUserData(g, &scene);
  rtcSetGeometryBoundsFunction(g, bounds, nullptr);
  rtcSetGeometryIntersectFunction(g, intersect);
  rtcCommitGeometry(g);
  rtcAttachGeometry(rs.get(), g);
  rtcReleaseGeometry(g);
  rtcCommitScene(rs.get());
  pg.device().check();

  const Eigen::Vector3d back = o.view.normalized();
  const Eigen::Vector3d up0 = std::abs(back.z()) < 0.99 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d right = up0.cross(back).normalized(), up = back.cross(right);
  const Eigen::Vector3d light = (0.6 * right + 0.7 * up + 0.4 * back).normalized();
  double rmin = INFINITY, rmax = 0;
  for (const auto& s : all) rmin = std::min(rmin, s.radius), rmax = std::max(rmax, s.radius);
  const double half = 1.08;  // the enveloping sphere with a margin
  Image img{o.size, o.size, std::vector<std::uint8_t>(std::size_t(o.size) * o.size * 3)};
  const int ss = o.supersample;
  tbb::parallel_for(0, o.size, [&](int row) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int col = 0; col < o.size; ++col) {
      Eigen::Vector3d acc = Eigen::Vector3d::Zero();
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const double x = ((col + (sx + 0.5) / ss) / o.size * 2 - 1) * half;
          const double y = (1 - (row + (sy + 0.5) / ss) / o.size * 2) * half;
          const Eigen::Vector3d org = 3.0 * back + x * right + y * up;
          RTCRayHit rh;
          rh.ray.org_x = float(org.x());
          rh.ray.org_y = float(org.y());
          rh.ray.org_z = float(org.z());
          rh.ray.dir_x = float(-back.x());
          rh.ray.dir_y = float(-back.y());
          rh.ray.dir_z = float(-back.z());
          rh.ray.tnear = 0;
          rh.ray.tfar = std::numeric_limits<float>::infinity();
          rh.ray.time = 0;
          rh.ray.mask = ~0u;
          rh.ray.id = 0;
          rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(rs.get(), &ctx, &rh);
          if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
            acc += Eigen::Vector3d(1, 1, 1);
            continue;
          }
          const Sphere& s = scene.spheres[rh.hit.primID];
          const Eigen::Vector3d n = Eigen::Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
          Eigen::Vector3d base(0.62, 0.70, 0.82);
          if (o.colour == RenderColour::radius) base = viridis(rmax > rmin ? (s.radius - rmin) / (rmax - rmin) : 0.5);
          if (o.colour == RenderColour::depth) {
            const Eigen::Vector3d hit = org - double(rh.ray.tfar) * back;
            base = viridis(std::clamp((1 - hit.norm()) / 0.1, 0.0, 1.0));
          }
          const double diffuse = std::max(0.0, n.dot(light));
          acc += base * (0.25 + 0.75 * diffuse);
        }
      acc /= double(ss * ss);
      for (int c = 0; c < 3; ++c)
        img.rgb[(std::size_t(row) * o.size + col) * 3 + c] = std::uint8_t(std::lround(255 * std::clamp(acc[c], 0.0, 1.0)));
    }
  });
  pg.device().check();
  return img;
}

std::string png_bytes(const Image& image) {
  std::string out;
  auto sink = [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), std::size_t(size)); };
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw std::runtime_error("PNG encoding failed");
  return out;
}

}  // namespace qsphere
