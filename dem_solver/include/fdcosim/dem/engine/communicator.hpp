// The ranks of a distributed DEM run, as the engine sees them: MPI (Open
// MPI) when fdcosim-dem runs under an MPI launcher (mpirun, srun), a single
// rank otherwise. The engine asks only for what a domain decomposition
// needs: neighbour exchanges of bytes, reductions of a few numbers, an
// all-to-all for migration, a broadcast and a gather; every call is
// collective over the communicator unless it says otherwise.
//
// Threads: MPI is initialised with MPI_THREAD_FUNNELED; only the thread that
// runs the step calls it (the OpenMP loops of the step make no MPI call).
//
//   MpiSession session(argc, argv);        // in main(): MPI_Init only under a launcher
//   Communicator& world = Communicator::world();
//   if (world.size() > 1) ...               // decompose
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// An error every rank of a distributed run throws at the same point with
/// the same message (the first rank's reason): main() reports it once and
/// the ranks end together. Any other exception on one rank ends the job
/// (MpiSession::abort_all), so that no rank waits for it.
struct CollectiveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// True when this build can run distributed (FDCOSIM_MPI).
bool mpi_built();

/// True when the process was started by an MPI launcher (Open MPI's mpirun,
/// Slurm's srun with PMI or PMIx, MPICH's Hydra), read from the environment
/// the launcher sets: MPI is initialised only then, so that a plain
/// `fdcosim-dem` pays nothing for it.
bool launched_by_mpi();

/// MPI_Init_thread on construction (when launched_by_mpi() and mpi_built()),
/// MPI_Finalize on destruction. One per process, in main().
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  bool active() const { return active_; }
  /// Ends every rank of the job (MPI_Abort) after a fatal error on this one,
  /// so that no rank waits for it in a collective call. Without MPI: nothing.
  static void abort_all(int code);

 private:
  bool active_ = false;
};

/// Traffic counters of one kind of message (halo, migration, reductions).
struct TrafficCounter {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
};

class Communicator {
 public:
  /// All ranks of the job (MPI_COMM_WORLD), or the single rank.
  static Communicator& world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }
  /// Not a rank: an exchange with it sends and receives nothing (MPI_PROC_NULL).
  static constexpr int kNoRank = -1;

  /// Sends `send` to rank `to` and receives from rank `from` into `received`
  /// (resized to what arrives); either may be kNoRank. Counted in `counter`.
  void exchange(int to, const std::vector<char>& send, int from, std::vector<char>& received,
                TrafficCounter& counter);
  /// As exchange(), with the received size known to both sides beforehand
  /// (the per-step halo): one message, no size message.
  void exchange_known(int to, const char* send, std::size_t send_bytes, int from, char* received,
                      std::size_t received_bytes, TrafficCounter& counter);
  /// Every rank sends send[r] to rank r and receives received[r] from it.
  void all_to_all(const std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& received,
                  TrafficCounter& counter);

  void sum(double* values, int n);
  void sum(std::uint64_t* values, int n);
  void max(double* values, int n);
  double sum(double value) { sum(&value, 1); return value; }
  double max(double value) { max(&value, 1); return value; }
  std::uint64_t sum(std::uint64_t value) { sum(&value, 1); return value; }
  /// True on every rank when it is true on any.
  bool any(bool value);
  void broadcast(void* data, std::size_t bytes, int root);
  void broadcast(std::string& text, int root);
  /// Every rank throws CollectiveError with `local_error` of the lowest rank
  /// that has one (empty: none; then nothing happens), so that a check that
  /// fails on one rank stops all of them at the same point.
  void throw_together(const std::string& local_error);
  /// On `root`, the bytes of every rank in rank order; elsewhere empty.
  std::vector<std::vector<char>> gather(const std::vector<char>& mine, int root);
  void barrier();

 private:
  Communicator();
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace fdcosim::dem
