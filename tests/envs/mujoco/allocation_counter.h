#pragma once
// How many times the global operator new has run in this test binary (allocation_counter.cpp
// replaces it), to show that a code path allocates nothing.

namespace rlsf::envs::mujoco::testing {

long AllocationCount();

}  // namespace rlsf::envs::mujoco::testing
