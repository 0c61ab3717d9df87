#include <cstdio>

#include "envs/registry.h"
#include "solvers/minimizer.h"

int main() {
  const auto env = rlsf::envs::MakeEnvironment("point_circle");
  std::printf("%s: obs_dim %d; %zu tasks, %zu solvers\n", env->spec().name.c_str(),
              env->spec().obs_dim, rlsf::envs::TaskNames().size(),
              rlsf::solvers::BackendNames().size());
}
