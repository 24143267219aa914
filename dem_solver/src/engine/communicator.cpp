#include <fdcosim/dem/engine/communicator.hpp>

#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

#ifdef FDCOSIM_HAVE_MPI
// the C API only: the deprecated C++ bindings would need their own library
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace fdcosim::dem {

bool mpi_built() {
#ifdef FDCOSIM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool launched_by_mpi() {
  // Open MPI's mpirun, PMIx (Open MPI 5, Slurm), PMI-1/2 (Slurm, MPICH's Hydra)
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

namespace {
[[maybe_unused]] bool g_mpi_active = false;

#ifdef FDCOSIM_HAVE_MPI
void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, length));
}
int peer(int rank) { return rank == Communicator::kNoRank ? MPI_PROC_NULL : rank; }
// Messages of one exchange never interleave with another's: each call's
// sends and receives complete before it returns.
constexpr int kTagSize = 1, kTagData = 2;
#endif
}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
#ifdef FDCOSIM_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: the library gives no MPI_THREAD_FUNNELED support, which the OpenMP step needs");
  }
  // errors come back as codes, which check() turns into exceptions naming the call
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  active_ = true;
  g_mpi_active = true;
#else
  (void)argc;
  (void)argv;
#endif
}

MpiSession::~MpiSession() {
#ifdef FDCOSIM_HAVE_MPI
  if (active_) MPI_Finalize();
  g_mpi_active = false;
#endif
}

void MpiSession::abort_all(int code) {
#ifdef FDCOSIM_HAVE_MPI
  if (g_mpi_active) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

Communicator& Communicator::world() {
  static Communicator instance;
  return instance;
}

Communicator::Communicator() {
#ifdef FDCOSIM_HAVE_MPI
  if (g_mpi_active) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#endif
}

void Communicator::exchange(int to, const std::vector<char>& send, int from, std::vector<char>& received,
                            TrafficCounter& counter) {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) {
    unsigned long long send_size = send.size(), received_size = 0;
    check(MPI_Sendrecv(&send_size, 1, MPI_UNSIGNED_LONG_LONG, peer(to), kTagSize, &received_size, 1,
                       MPI_UNSIGNED_LONG_LONG, peer(from), kTagSize, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "MPI_Sendrecv (size)");
    if (from == kNoRank) received_size = 0;
    received.resize(received_size);
    exchange_known(to, send.data(), send.size(), from, received.data(), received.size(), counter);
    if (to != kNoRank) counter.messages += 1;  // the size message
    return;
  }
#endif
  (void)counter;
  if (to != kNoRank || from != kNoRank) throw std::logic_error("Communicator::exchange: a single rank has no peer");
  received.clear();
  (void)send;
}

void Communicator::exchange_known(int to, const char* send, std::size_t send_bytes, int from, char* received,
                                  std::size_t received_bytes, TrafficCounter& counter) {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) {
    if (send_bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
        received_bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("MPI: a halo message above 2 GiB (more ranks are needed)");
    check(MPI_Sendrecv(send, static_cast<int>(to == kNoRank ? 0 : send_bytes), MPI_BYTE, peer(to), kTagData,
                       received, static_cast<int>(from == kNoRank ? 0 : received_bytes), MPI_BYTE, peer(from),
                       kTagData, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "MPI_Sendrecv");
    if (to != kNoRank) {
      counter.messages += 1;
      counter.bytes += send_bytes;
    }
    return;
  }
#endif
  (void)send, (void)send_bytes, (void)received, (void)received_bytes, (void)counter;
  if (to != kNoRank || from != kNoRank)
    throw std::logic_error("Communicator::exchange_known: a single rank has no peer");
}

void Communicator::all_to_all(const std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& received,
                              TrafficCounter& counter) {
  if (send.size() != static_cast<std::size_t>(size_))
    throw std::logic_error("Communicator::all_to_all: one buffer per rank expected");
  received.assign(static_cast<std::size_t>(size_), {});
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) {
    std::vector<long long> send_sizes(size_), received_sizes(size_);
    for (int r = 0; r < size_; ++r) send_sizes[r] = static_cast<long long>(send[r].size());
    check(MPI_Alltoall(send_sizes.data(), 1, MPI_LONG_LONG, received_sizes.data(), 1, MPI_LONG_LONG,
                       MPI_COMM_WORLD),
          "MPI_Alltoall (sizes)");
    std::vector<int> send_counts(size_), send_offsets(size_), received_counts(size_), received_offsets(size_);
    long long send_total = 0, received_total = 0;
    for (int r = 0; r < size_; ++r) {
      send_counts[r] = static_cast<int>(send_sizes[r]);
      send_offsets[r] = static_cast<int>(send_total);
      received_counts[r] = static_cast<int>(received_sizes[r]);
      received_offsets[r] = static_cast<int>(received_total);
      send_total += send_sizes[r];
      received_total += received_sizes[r];
      if (r != rank_ && send_sizes[r] > 0) {
        counter.messages += 1;
        counter.bytes += static_cast<std::uint64_t>(send_sizes[r]);
      }
    }
    if (send_total > std::numeric_limits<int>::max() || received_total > std::numeric_limits<int>::max())
      throw std::runtime_error("MPI: a migration above 2 GiB in one rebuild (more ranks are needed)");
    std::vector<char> send_flat(static_cast<std::size_t>(send_total)), received_flat(static_cast<std::size_t>(received_total));
    for (int r = 0; r < size_; ++r)
      if (!send[r].empty()) std::memcpy(send_flat.data() + send_offsets[r], send[r].data(), send[r].size());
    check(MPI_Alltoallv(send_flat.data(), send_counts.data(), send_offsets.data(), MPI_BYTE, received_flat.data(),
                        received_counts.data(), received_offsets.data(), MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Alltoallv");
    for (int r = 0; r < size_; ++r)
      received[r].assign(received_flat.begin() + received_offsets[r],
                         received_flat.begin() + received_offsets[r] + received_counts[r]);
    return;
  }
#endif
  (void)counter;
  received[0] = send[0];
}

void Communicator::sum(double* values, int n) {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) check(MPI_Allreduce(MPI_IN_PLACE, values, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
#endif
  (void)values, (void)n;
}

void Communicator::sum(std::uint64_t* values, int n) {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1)
    check(MPI_Allreduce(MPI_IN_PLACE, values, n, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
#endif
  (void)values, (void)n;
}

void Communicator::max(double* values, int n) {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) check(MPI_Allreduce(MPI_IN_PLACE, values, n, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
#endif
  (void)values, (void)n;
}

bool Communicator::any(bool value) {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) {
    int flag = value ? 1 : 0;
    check(MPI_Allreduce(MPI_IN_PLACE, &flag, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD), "MPI_Allreduce");
    return flag != 0;
  }
#endif
  return value;
}

void Communicator::broadcast(void* data, std::size_t bytes, int root) {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) check(MPI_Bcast(data, static_cast<int>(bytes), MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
#endif
  (void)data, (void)bytes, (void)root;
}

void Communicator::broadcast(std::string& text, int root) {
  unsigned long long size = text.size();
  broadcast(&size, sizeof size, root);
  text.resize(size);
  if (size > 0) broadcast(text.data(), size, root);
}

std::vector<std::vector<char>> Communicator::gather(const std::vector<char>& mine, int root) {
  std::vector<std::vector<char>> all;
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) {
    long long size = static_cast<long long>(mine.size());
    std::vector<long long> sizes(rank_ == root ? size_ : 0);
    check(MPI_Gather(&size, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, root, MPI_COMM_WORLD), "MPI_Gather");
    std::vector<int> counts, offsets;
    std::vector<char> flat;
    if (rank_ == root) {
      long long total = 0;
      for (int r = 0; r < size_; ++r) {
        counts.push_back(static_cast<int>(sizes[r]));
        offsets.push_back(static_cast<int>(total));
        total += sizes[r];
      }
      if (total > std::numeric_limits<int>::max()) throw std::runtime_error("MPI: a gather above 2 GiB");
      flat.resize(static_cast<std::size_t>(total));
    }
    check(MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, flat.data(), counts.data(),
                      offsets.data(), MPI_BYTE, root, MPI_COMM_WORLD),
          "MPI_Gatherv");
    if (rank_ == root)
      for (int r = 0; r < size_; ++r)
        all.emplace_back(flat.begin() + offsets[r], flat.begin() + offsets[r] + counts[r]);
    return all;
  }
#endif
  (void)root;
  all.push_back(mine);
  return all;
}

void Communicator::throw_together(const std::string& local_error) {
  double mine = local_error.empty() ? -1.0 : static_cast<double>(size_ - rank_);
  max(&mine, 1);
  if (mine < 0.0) return;
  const int first = size_ - static_cast<int>(mine + 0.5);  // the lowest rank with an error
  std::string message = local_error;
  broadcast(message, first);
  throw CollectiveError(message + (size_ > 1 ? " (rank " + std::to_string(first) + ")" : ""));
}

void Communicator::barrier() {
#ifdef FDCOSIM_HAVE_MPI
  if (size_ > 1) check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
#endif
}

}  // namespace fdcosim::dem
