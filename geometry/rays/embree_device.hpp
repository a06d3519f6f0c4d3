// A shared Embree device (Embree's thread pool, allocator and error channel), passed to every ray
// caster and render so that repeated work does not create a device per call. Plain header: Embree
// stays inside geometry/*.cpp. Units: none. Thread-safety: copies share one device; Embree
// devices may be used from many threads at once.
#pragma once

#include <memory>

namespace qsphere {

class EmbreeDevice {
 public:
  /// Creates a device ("verbose=0"); throws qsphere::Error when Embree cannot.
  EmbreeDevice();
  /// The device as Embree's RTCDevice handle (an opaque pointer here), for geometry/*.cpp.
  void* handle() const;
  /// Throws qsphere::Error with the first error Embree reported on this device since the last
  /// check, if any (Embree reports from its worker threads; the caller rethrows on its own).
  /// The channel is the device's: an error of one user of a shared device is raised by the next
  /// check of any of them. Embree reports only failures of its own (memory, invalid use), which
  /// end the command either way.
  void check() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace qsphere
