#pragma once
// The processes a sweep runs on: one, or the MPI ranks of `mpirun -n R rlsf sweep ... --mpi` (a
// build with RLSF_WITH_MPI), which share the runs (run i goes to rank i % R).

#include <string>
#include <vector>

namespace rlsf::experiments {

class Ranks {
 public:
  // mpi: initialise MPI (InputError naming --mpi in a build without it).
  explicit Ranks(bool mpi);
  ~Ranks();
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  // Elementwise maximum over the ranks, on every rank.
  void MaxInPlace(std::vector<int>* values) const;
  // Rank 0's value, on every rank.
  int Broadcast(int value) const;
  // "sweep: " or "sweep[rank 1/2]: "
  std::string Prefix() const;

 private:
  bool mpi_ = false;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace rlsf::experiments
