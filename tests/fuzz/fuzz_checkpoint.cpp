// libFuzzer target: optimize's checkpoint files. A checkpoint that parses survives a write-and-
// read round trip, belongs to its own run and is refused for another seed; any other input is
// refused with an InputError.
#include <cstdint>
#include <string_view>

#include "geometry/base/error.hpp"
#include "optimize/shape_checkpoint.hpp"

using namespace qsphere::optimize;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CheckpointFile f;
  try {
    f = parse_checkpoint(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const qsphere::InputError&) {
    return 0;
  }
  const CheckpointFile g = parse_checkpoint(checkpoint_json(f), "round-trip.json");
  const HroState &a = f.checkpoint.state, &b = g.checkpoint.state;
  if (a.x != b.x || a.sigma != b.sigma || a.goal != b.goal || a.evals != b.evals || a.accepted != b.accepted ||
      a.last_improvement != b.last_improvement || a.rng_state != b.rng_state ||
      a.seconds != b.seconds || a.refresh_progress != b.refresh_progress || g.identity.parameters != f.identity.parameters ||
      g.checkpoint.run_seed != f.checkpoint.run_seed)
    __builtin_trap();
  require_same_run(g, f.identity, "round-trip.json");  // must not throw: the same run
  CheckpointIdentity other = f.identity;
  other.seed ^= 1;
  try {
    require_same_run(f, other, "fuzz.json");
    __builtin_trap();  // another seed must be refused
  } catch (const qsphere::InputError&) {
  }
  return 0;
}
