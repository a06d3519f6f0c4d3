// The MPI layer behind tools/study/mpi_ranks.hpp: the only file that includes mpi.h. Without
// QSPHERE_WITH_MPI every function is the one-rank answer. Units: none. Thread-safety: the main
// thread only.
#include "tools/study/mpi_ranks.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "geometry/base/error.hpp"

#ifdef QSPHERE_WITH_MPI
#include <mpi.h>
#endif

namespace qsphere::cli {

namespace {
int g_rank = 0, g_size = 1;
}  // namespace

bool is_launcher_variable(const char* e) {
  for (const char* p : {"OMPI_", "PMIX_", "PMI_"})
    if (std::strncmp(e, p, std::strlen(p)) == 0) return true;
  return false;
}

int this_rank() { return g_rank; }
int rank_count() { return g_size; }

#ifdef QSPHERE_WITH_MPI

namespace {
bool g_active = false;  // MPI_Init was called
}  // namespace

void init_ranks(int* argc, char*** argv) {
  // Only under a launcher: a plain `qsphere` stays a plain process (no singleton MPI start-up,
  // which costs time and needs a writable session directory).
  bool launched = false;
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) launched = launched || std::getenv(v);
  if (!launched) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_active = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  // Only the main thread calls MPI (TBB's workers never do): FUNNELED is all that is needed.
  if (provided < MPI_THREAD_FUNNELED) throw InputError("MPI", "", "the MPI library does not support MPI_THREAD_FUNNELED");
}

int finish_ranks(int code) {
  if (!g_active) return code;
  if (code != 0 && g_size > 1) MPI_Abort(MPI_COMM_WORLD, code);
  MPI_Finalize();
  g_active = false;
  return code;
}

void gather_at_rank0(const std::string& mine, const std::function<void(int, std::string)>& receive) {
  if (g_size == 1) return;
  // Sizes first (64-bit), then each rank's bytes in pieces of at most 1 GiB (MPI counts are int),
  // so 10⁸ impact results (14 GB) gather as well as 300; rank 0 holds one part at a time.
  constexpr std::uint64_t kPiece = std::uint64_t(1) << 30;
  constexpr int kGatherTag = 1;
  const std::uint64_t n = mine.size();
  std::vector<std::uint64_t> sizes(g_rank == 0 ? std::size_t(g_size) : 0);
  MPI_Gather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  if (g_rank != 0) {
    for (std::uint64_t at = 0; at < n || at == 0; at += kPiece) {
      MPI_Send(mine.data() + at, int(std::min(kPiece, n - at)), MPI_BYTE, 0, kGatherTag, MPI_COMM_WORLD);
      if (n == 0) break;
    }
    return;
  }
  for (int r = 1; r < g_size; ++r) {
    std::string part(sizes[std::size_t(r)], '\0');
    for (std::uint64_t at = 0; at < part.size() || at == 0; at += kPiece) {
      MPI_Recv(part.data() + at, int(std::min<std::uint64_t>(kPiece, part.size() - at)), MPI_BYTE, r, kGatherTag, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      if (part.empty()) break;
    }
    receive(r, std::move(part));
  }
}

void send_to_rank(int to, int tag, const std::string& bytes) {
  MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

namespace {
RankMessage receive(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_BYTE, &n);
  RankMessage m{probed.MPI_SOURCE, probed.MPI_TAG, std::string(std::size_t(n), '\0')};
  MPI_Recv(m.bytes.data(), n, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
}
}  // namespace

std::optional<RankMessage> poll_rank_message() {
  if (g_size == 1) return std::nullopt;
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return std::nullopt;
  return receive(st);
}

#else

void init_ranks(int*, char***) {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* n = std::getenv(v); n && std::atoi(n) > 1)
      throw InputError("mpirun", "", std::string("started as one of ") + n +
                                         " processes, but this qsphere was built without MPI: each would run the whole command "
                                         "(rebuild with libopenmpi-dev installed, or run it without mpirun)");
}
int finish_ranks(int code) { return code; }
void gather_at_rank0(const std::string&, const std::function<void(int, std::string)>&) {}
void send_to_rank(int, int, const std::string&) { throw std::logic_error("send_to_rank: built without MPI"); }
std::optional<RankMessage> poll_rank_message() { return std::nullopt; }

#endif

}  // namespace qsphere::cli
