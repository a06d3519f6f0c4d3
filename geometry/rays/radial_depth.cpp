// Embree-backed exact ray caster, and the shared Embree device with its error channel. The scene
// is a user geometry of padded sphere bounds; rays are cast inward from outside the particle so
// Embree's closest hit is the outermost point, and the intersection callback decides in double
// precision (state per ray in a context struct whose first member is the RTCIntersectContext).
// Units: particle length. Thread-safety: see the headers.
#include "geometry/rays/radial_depth.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/rays/sphere_exit.hpp"

namespace qsphere {

std::optional<RayHit> radial_distance_brute_force(const Particle& p, const Eigen::Vector3d& u) {
  double best = -1.0;
  std::uint32_t owner = kNoSphere;
  for (std::size_t k = 0; k < p.spheres.size(); ++k) {
    const Sphere& s = p.spheres[k];
    const PackedSphere ps{s.centre.x(), s.centre.y(), s.centre.z(), s.radius};
    const double rho = sphere_exit(u.x(), u.y(), u.z(), ps);
    if (rho > best) {  // strict: the lowest index wins a tie
      best = rho;
      owner = static_cast<std::uint32_t>(k);
    }
  }
  if (owner == kNoSphere) return std::nullopt;
  return RayHit{best, owner};
}

namespace {

struct CastContext {
  RTCIntersectContext base;  // first member: Embree passes &base back to the callback
  double ux, uy, uz;
  double origin;  // the ray starts at origin·u and runs towards O
  double best;
  std::uint32_t owner;
};

// Bounds are padded by `pad` so that the float ray (origin and direction rounded to float, an
// error ~1e-7 of the particle size) and Embree's float box tests can never cull a sphere the exact
// double ray meets: the pad is 1e-5 of the particle size, ~100× the worst float error.
struct SceneData {
  std::vector<PackedSphere> spheres;
  double pad = 0.0;
};

// The smallest float strictly above t (t > 0 finite): float(t) rounded up, plus one ulp so that a
// tie at exactly t is still inside the search interval.
inline float float_above(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) < t) f = std::bit_cast<float>(std::bit_cast<std::uint32_t>(f) + 1u);
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(f) + 1u);
}

// 32-bit Morton code of the octahedral map of unit u: nearby directions get nearby keys.
inline std::uint64_t direction_key(const Eigen::Vector3d& u) {
  const double l1 = std::abs(u.x()) + std::abs(u.y()) + std::abs(u.z());
  double px = u.x() / l1, py = u.y() / l1;
  if (u.z() < 0.0) {
    const double ox = (1.0 - std::abs(py)) * (px >= 0.0 ? 1.0 : -1.0);
    py = (1.0 - std::abs(px)) * (py >= 0.0 ? 1.0 : -1.0);
    px = ox;
  }
  auto spread = [](std::uint64_t v) {
    v &= 0xFFFF;
    v = (v | (v << 8)) & 0x00FF00FF;
    v = (v | (v << 4)) & 0x0F0F0F0F;
    v = (v | (v << 2)) & 0x33333333;
    v = (v | (v << 1)) & 0x55555555;
    return v;
  };
  const auto qx = static_cast<std::uint64_t>(std::clamp((px + 1.0) * 32767.5, 0.0, 65535.0));
  const auto qy = static_cast<std::uint64_t>(std::clamp((py + 1.0) * 32767.5, 0.0, 65535.0));
  return spread(qx) | (spread(qy) << 1);
}

void bounds_callback(const RTCBoundsFunctionArguments* args) {
  const auto* d = static_cast<const SceneData*>(args->geometryUserPtr);
  const PackedSphere& s = d->spheres[args->primID];
  const double e = s.r + d->pad;
  RTCBounds* b = args->bounds_o;
  b->lower_x = static_cast<float>(s.x - e);
  b->lower_y = static_cast<float>(s.y - e);
  b->lower_z = static_cast<float>(s.z - e);
  b->upper_x = static_cast<float>(s.x + e);
  b->upper_y = static_cast<float>(s.y + e);
  b->upper_z = static_cast<float>(s.z + e);
}

void intersect_callback(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  auto* ctx = reinterpret_cast<CastContext*>(args->context);
  const auto* d = static_cast<const SceneData*>(args->geometryUserPtr);
  const unsigned k = args->primID;
  const double rho = sphere_exit(ctx->ux, ctx->uy, ctx->uz, d->spheres[k]);
  if (rho < 0.0) return;
  if (rho > ctx->best || (rho == ctx->best && k < ctx->owner)) {
    ctx->best = rho;
    ctx->owner = k;
    // Shrink the float search interval to the entry parameter of this hit, rounded up, so every
    // sphere reaching as far out (a tie) or farther is still visited.
    auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);  // N == 1 under rtcIntersect1
    rh->ray.tfar = float_above(ctx->origin - rho);
    rh->hit.geomID = args->geomID;
    rh->hit.primID = k;
  }
}

void occluded_callback(const RTCOccludedFunctionNArguments*) {}

void error_callback(void* user, RTCError code, const char* str);

}  // namespace

// Embree may report from any thread; the first error is kept and rethrown by check().
struct EmbreeDevice::Impl {
  std::mutex mutex;
  std::string message;
  RTCDevice device = nullptr;
  ~Impl() {
    if (device) rtcReleaseDevice(device);
  }
};

namespace {
void error_callback(void* user, RTCError code, const char* str) {
  auto* sink = static_cast<EmbreeDevice::Impl*>(user);
  std::lock_guard<std::mutex> lock(sink->mutex);
  if (sink->message.empty())
    sink->message = "Embree error " + std::to_string(int(code)) + ": " + (str ? str : "");
}
}  // namespace

EmbreeDevice::EmbreeDevice() : impl_(std::make_shared<Impl>()) {
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device) throw Error("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(impl_->device, error_callback, impl_.get());
}

void* EmbreeDevice::handle() const { return impl_->device; }

void EmbreeDevice::check() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->message.empty()) {
    const std::string m = impl_->message;
    impl_->message.clear();
    throw Error(m);
  }
}

struct RayCaster::Impl {
  Particle particle;
  SceneData data;
  double origin = 0.0;
  EmbreeDevice device;  // shared: kept alive as long as the scene
  RTCScene scene = nullptr;

  explicit Impl(EmbreeDevice d) : device(std::move(d)) {}
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }

  void check() const { device.check(); }

  // One ray. `guess` is a subsphere likely to own u (the previous ray's owner): its exact ρ seeds
  // the search so Embree prunes from the first node on; a wrong guess only costs pruning.
  RayHit cast_one(double ux, double uy, double uz, std::uint32_t guess, CastContext& ctx) const {
    ctx.ux = ux;
    ctx.uy = uy;
    ctx.uz = uz;
    ctx.best = -1.0;
    ctx.owner = kNoSphere;
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(origin * ux);
    rh.ray.org_y = static_cast<float>(origin * uy);
    rh.ray.org_z = static_cast<float>(origin * uz);
    rh.ray.dir_x = static_cast<float>(-ux);
    rh.ray.dir_y = static_cast<float>(-uy);
    rh.ray.dir_z = static_cast<float>(-uz);
    rh.ray.tnear = 0.0f;
    // Entry parameters of hits with ρ ≥ 0 are ≤ origin; the margin covers float rounding.
    rh.ray.tfar = static_cast<float>(origin + 2.0 * data.pad);
    if (guess != kNoSphere) {
      const double rho = sphere_exit(ux, uy, uz, data.spheres[guess]);
      if (rho >= 0.0) {
        ctx.best = rho;
        ctx.owner = guess;
        rh.ray.tfar = float_above(origin - rho);
      }
    }
    rh.ray.time = 0.0f;
    rh.ray.mask = ~0u;  // Debian's Embree is built with ray masks: mask 0 would hit nothing
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx.base, &rh);
    return RayHit{ctx.owner == kNoSphere ? std::nan("") : ctx.best, ctx.owner};
  }

  // Rays are cast in blocks of kBlock, each block in the order of a Morton key of the direction,
  // so consecutive rays are neighbours and the previous owner is a good guess. Outputs are
  // written by index, so the order changes nothing but speed.
  template <class DirAt>
  void cast_batch(std::size_t n, DirAt dir_at, double* rho, std::uint32_t* owner) const {
    constexpr std::size_t kBlock = 1024;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kBlock),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        CastContext ctx;
                        rtcInitIntersectContext(&ctx.base);
                        ctx.origin = origin;
                        Eigen::Vector3d u[kBlock];
                        std::uint64_t key[kBlock];
                        for (std::size_t b = r.begin(); b < r.end(); b += kBlock) {
                          const std::size_t m = std::min(kBlock, r.end() - b);
                          for (std::size_t i = 0; i < m; ++i) {
                            u[i] = dir_at(b + i);
                            key[i] = (direction_key(u[i]) << 16) | i;
                          }
                          std::sort(key, key + m);
                          std::uint32_t guess = kNoSphere;
                          for (std::size_t s = 0; s < m; ++s) {
                            const std::size_t i = key[s] & 0xFFFF;
                            const RayHit h = cast_one(u[i].x(), u[i].y(), u[i].z(), guess, ctx);
                            rho[b + i] = h.rho;
                            if (owner) owner[b + i] = h.sphere;
                            if (h.sphere != kNoSphere) guess = h.sphere;
                          }
                        }
                      });
  }
};

RayCaster::RayCaster(const Particle& p) : RayCaster(p, EmbreeDevice()) {}

RayCaster::RayCaster(const Particle& p, const EmbreeDevice& device) : impl_(std::make_unique<Impl>(device)) {
  Impl& m = *impl_;
  m.particle = p;
  if (p.spheres.size() >= kNoSphere) throw InputError("particle", "spheres", "more than 2^32 - 2 subspheres");
  const double size = std::max(p.enveloping_radius, outer_reach(p));
  m.data.pad = 1e-5 * size;
  m.origin = 1.001 * size + 2.0 * m.data.pad;
  m.data.spheres.reserve(p.spheres.size());
  for (const Sphere& s : p.spheres)
    m.data.spheres.push_back({s.centre.x(), s.centre.y(), s.centre.z(), s.radius});

  const auto dev = static_cast<RTCDevice>(m.device.handle());
  m.scene = rtcNewScene(dev);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(m.data.spheres.size()));
  rtcSetGeometryUserData(g, &m.data);
  rtcSetGeometryBoundsFunction(g, bounds_callback, nullptr);
  rtcSetGeometryIntersectFunction(g, intersect_callback);
  rtcSetGeometryOccludedFunction(g, occluded_callback);
  rtcSetGeometryMask(g, ~0u);
  rtcCommitGeometry(g);
  rtcAttachGeometry(m.scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(m.scene);
  m.check();
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

const Particle& RayCaster::particle() const { return impl_->particle; }

std::optional<RayHit> RayCaster::cast(const Eigen::Vector3d& u) const {
  CastContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.origin = impl_->origin;
  const RayHit h = impl_->cast_one(u.x(), u.y(), u.z(), kNoSphere, ctx);
  if (h.sphere == kNoSphere) return std::nullopt;
  return h;
}

void RayCaster::cast(std::span<const Eigen::Vector3d> dirs, std::span<double> rho,
                     std::span<std::uint32_t> owner) const {
  if (rho.size() != dirs.size() || (!owner.empty() && owner.size() != dirs.size()))
    throw std::logic_error("RayCaster::cast: span sizes differ");
  impl_->cast_batch(
      dirs.size(), [&](std::size_t i) { return dirs[i]; }, rho.data(),
      owner.empty() ? nullptr : owner.data());
  impl_->check();
}

void RayCaster::cast(const DirectionSampler& sampler, std::uint64_t first, std::span<double> rho,
                     std::span<std::uint32_t> owner) const {
  if (!owner.empty() && owner.size() != rho.size())
    throw std::logic_error("RayCaster::cast: span sizes differ");
  impl_->cast_batch(
      rho.size(), [&](std::size_t i) { return sampler(first + i); }, rho.data(),
      owner.empty() ? nullptr : owner.data());
  impl_->check();
}

std::vector<double> radial_distance(const Particle& p, std::span<const Eigen::Vector3d> dirs) {
  RayCaster caster(p);
  std::vector<double> rho(dirs.size());
  caster.cast(dirs, rho);
  return rho;
}

std::vector<double> radial_depth(const Particle& p, std::span<const Eigen::Vector3d> dirs) {
  std::vector<double> z = radial_distance(p, dirs);
  for (double& v : z) v = p.enveloping_radius - v;  // NaN stays NaN
  return z;
}

}  // namespace qsphere
