// The checkpoint file of an interrupted shape optimisation (`qsphere optimize --checkpoint`): the
// state of the chain that continues and the identity of the run that wrote it. Units: those of
// the optimiser's state (R = 1). Thread-safety: pure functions on values.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "optimize/heuristic_random.hpp"

namespace qsphere::optimize {

/// Where an interrupted optimisation stands: the seed of the chain that continues and its state.
struct ShapeCheckpoint {
  std::uint64_t run_seed = 0;
  HroState state;
};

/// The run a checkpoint belongs to: the options and the reference as the command wrote them
/// (`parameters`, any JSON object), the user's seed and qsphere's version.
struct CheckpointIdentity {
  nlohmann::json parameters = nlohmann::json::object();
  std::uint64_t seed = 0;
  std::string version;
};

struct CheckpointFile {
  CheckpointIdentity identity;
  ShapeCheckpoint checkpoint;
};

inline constexpr const char* kCheckpointFormat = "qsphere-checkpoint/2";

/// The file's text (one line of JSON).
std::string checkpoint_json(const CheckpointFile& f);

/// Parses a checkpoint, every key checked: format tag, types, x and sigma of one non-zero length
/// and finite, counters consistent (accepted, last improvement ≤ evaluations), seconds ≥ 0,
/// refresh progress in [0, 1], the generator state in hex. Unknown keys are errors. Any breach
/// is an InputError naming `source` and the key; a checkpoint of format 1 (no version) is refused
/// as written by an earlier qsphere.
CheckpointFile parse_checkpoint(std::string_view text, const std::string& source);

/// Refuses (InputError naming `source`) a checkpoint written for another run, with the reason:
/// another qsphere version, another reference particle, another goal (the match and its scene,
/// weight and directions), other options (naming them) or another seed.
void require_same_run(const CheckpointFile& saved, const CheckpointIdentity& now, const std::string& source);

}  // namespace qsphere::optimize
