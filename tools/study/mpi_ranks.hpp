// This process's place among the ranks of an MPI run (mpirun, srun), and the few messages
// qsphere sends between them: byte strings, gathered at rank 0 or sent point to point. Without
// MPI (built without OpenMPI, or not started by a launcher) it is rank 0 of 1 and nothing is sent.
// Units: none. Thread-safety: the main thread only (MPI is initialised MPI_THREAD_FUNNELED).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace qsphere::cli {

/// Starts MPI when a launcher started this process (mpirun's OMPI_COMM_WORLD_SIZE, PMIx's or
/// PMI's rank variables); otherwise nothing, and this process is rank 0 of 1. Call once, first.
/// Throws InputError when mpirun started several copies of a qsphere built without MPI (each
/// would run the whole command and write the same files).
void init_ranks(int* argc, char*** argv);

/// This process's rank (0 ≤ rank < rank_count()) and the number of ranks; 0 and 1 without MPI.
int this_rank();
int rank_count();

/// Ends the ranks with this process's exit code and returns it: 0, or any code with one rank →
/// MPI_Finalize (every rank waits there for the others); a failure with more than one rank →
/// MPI_Abort(code), which stops every rank at once (mpirun then exits with `code`), so that no
/// rank waits for a failed one.
int finish_ranks(int code);

/// The environment variables a launcher sets (OMPI_*, PMIX_*, PMI_*): a process a rank starts
/// must not see them, or an MPI-linked child would try to join the run.
bool is_launcher_variable(const char* name_equals_value);

/// Collective: every rank's `mine` reaches rank 0, where `receive(rank, bytes)` is called for
/// ranks 1, 2, … in order, one part at a time (rank 0 keeps its own); parts of any size (sent in
/// pieces of at most 1 GiB, MPI counts being int).
void gather_at_rank0(const std::string& mine, const std::function<void(int, std::string)>& receive);

/// One message between ranks: its sender, a tag and its bytes.
struct RankMessage {
  int from = -1, tag = 0;
  std::string bytes;
};

/// Sends `bytes` to rank `to` with `tag` (blocking until the buffer may be reused).
void send_to_rank(int to, int tag, const std::string& bytes);
/// The next message from any rank if one has arrived, without waiting (the runner and the
/// servers poll: they also watch their children and a stop flag).
std::optional<RankMessage> poll_rank_message();

}  // namespace qsphere::cli
