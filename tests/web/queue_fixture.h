#pragma once
// A queue folder for the web tests: query files written by the file evaluator's own writer
// (cost_learning::WriteSegmentQueriesCsv), so the queue reads exactly what a run produces.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cost_learning/evaluators.h"
#include "cost_learning/feedback.h"

namespace rlsf::web::testing {

// A trajectory of `length` states of 3 features: (t + 0.5, -t, 100 * index + t).
inline cost_learning::Trajectory MakeTrajectory(int length, int index) {
  cost_learning::Trajectory trajectory;
  trajectory.dimension = 3;
  for (int t = 0; t < length; ++t) {
    trajectory.features.insert(trajectory.features.end(),
                               {t + 0.5f, -static_cast<float>(t), 100.0f * index + t});
    trajectory.true_costs.push_back(t % 3 == 0 ? 1.0 : 0.0);
  }
  return trajectory;
}

class QueueFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (std::filesystem::temp_directory_path() /
            ("rlsf_web_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    // Two iterations' query files: trajectories 0 and 1 cut in segments of 4 steps (ids 10..13:
    // [0,4) [4,8) [8,10) of trajectory 0 and [0,3) of trajectory 1), then trajectory 2 (id 20).
    trajectories_ = {MakeTrajectory(10, 0), MakeTrajectory(3, 1), MakeTrajectory(5, 2)};
    first_ = cost_learning::MakeSegmentQueries(std::span(trajectories_).first(2),
                                               std::vector<int>{0, 1}, 4, 10, 0);
    second_ = cost_learning::MakeSegmentQueries(std::span(trajectories_).subspan(2),
                                                std::vector<int>{0}, 0, 20, 2);
    cost_learning::WriteSegmentQueriesCsv(first_, dir_ + "/iteration_0_queries.csv");
    cost_learning::WriteSegmentQueriesCsv(second_, dir_ + "/iteration_1_queries.csv");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::vector<cost_learning::SegmentQuery> AllQueries() const {
    std::vector<cost_learning::SegmentQuery> all = first_;
    all.insert(all.end(), second_.begin(), second_.end());
    return all;
  }
  std::string Read(const std::string& name) const {
    std::ifstream in(dir_ + "/" + name, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
  std::vector<std::string> LogLines() const {
    std::istringstream in(Read("labels.log"));
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }

  std::string dir_;
  std::vector<cost_learning::Trajectory> trajectories_;
  std::vector<cost_learning::SegmentQuery> first_, second_;
};

}  // namespace rlsf::web::testing
