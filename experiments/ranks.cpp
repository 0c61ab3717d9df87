#include "experiments/ranks.h"

#include <fmt/format.h>

#include "core/error.h"

#ifdef RLSF_HAVE_MPI
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace rlsf::experiments {

Ranks::Ranks(bool mpi) : mpi_(mpi) {
#ifdef RLSF_HAVE_MPI
  if (mpi_) {
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#else
  if (mpi_) {
    throw InputError("--mpi", "given",
                     "a build with MPI: configure with -DRLSF_WITH_MPI=ON (Debian: "
                     "libopenmpi-dev, which scripts/install-deps.sh installs)");
  }
#endif
}

Ranks::~Ranks() {
#ifdef RLSF_HAVE_MPI
  if (mpi_) MPI_Finalize();
#endif
}

void Ranks::MaxInPlace(std::vector<int>* values) const {
#ifdef RLSF_HAVE_MPI
  if (mpi_ && !values->empty()) {
    MPI_Allreduce(MPI_IN_PLACE, values->data(), static_cast<int>(values->size()), MPI_INT, MPI_MAX,
                  MPI_COMM_WORLD);
  }
#else
  (void)values;
#endif
}

int Ranks::Broadcast(int value) const {
#ifdef RLSF_HAVE_MPI
  if (mpi_) MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  return value;
}

std::string Ranks::Prefix() const {
  return mpi_ ? fmt::format("sweep[rank {}/{}]: ", rank_, size_) : std::string("sweep: ");
}

}  // namespace rlsf::experiments
