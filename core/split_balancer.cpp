#include "core/split_balancer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/check.h"

namespace rlsf {

namespace {

constexpr double kMinCost = 1e-12;  // seconds per item: a zero duration (a coarse clock)

double Median(std::span<const double> values, std::vector<double>* scratch) {
  scratch->assign(values.begin(), values.end());
  const auto middle = scratch->begin() + static_cast<std::ptrdiff_t>(scratch->size() / 2);
  std::nth_element(scratch->begin(), middle, scratch->end());
  return *middle;
}

}  // namespace

SplitBalancer::SplitBalancer(int items, int parts) : items_(items) {
  RLSF_CHECK(parts >= 1 && items >= parts) << items << " items in " << parts << " parts";
  const auto n = static_cast<std::size_t>(parts);
  bounds_.resize(n + 1);
  target_bounds_.resize(n + 1);
  last_target_bounds_.resize(n + 1);
  cost_.resize(n);
  offset_.resize(n);
  cost_history_.resize(n * kHistory);
  offset_history_.resize(n * kHistory);
  sizes_.resize(n);
  pinned_.resize(n);
  scratch_.reserve(kHistory);  // Update allocates nothing
  Reset();
}

void SplitBalancer::Reset() {
  const int p_count = parts();
  for (int p = 0; p <= p_count; ++p) {
    bounds_[static_cast<std::size_t>(p)] =
        static_cast<int>(static_cast<long long>(items_) * p / p_count);
  }
  num_samples_ = 0;
  std::fill(last_target_bounds_.begin(), last_target_bounds_.end(), -1);
}

double SplitBalancer::Makespan(std::span<const int> bounds) const {
  double makespan = 0.0;
  for (std::size_t p = 0; p < cost_.size(); ++p) {
    makespan = std::max(makespan, offset_[p] + (bounds[p + 1] - bounds[p]) * cost_[p]);
  }
  return makespan;
}

bool SplitBalancer::Update(std::span<const double> starts, std::span<const double> ends) {
  const std::size_t n = cost_.size();
  RLSF_CHECK(starts.size() == n && ends.size() == n)
      << starts.size() << " starts and " << ends.size() << " ends for " << n << " parts";
  if (n == 1) return false;

  // This call's measurements, into the history; the model is the median of the history.
  const std::size_t slot = num_samples_ % kHistory;
  ++num_samples_;
  const std::size_t history = std::min<std::size_t>(num_samples_, kHistory);
  for (std::size_t p = 0; p < n; ++p) {
    const double duration = std::max(0.0, ends[p] - starts[p]);
    cost_history_[p * kHistory + slot] = std::max(kMinCost, duration / size(static_cast<int>(p)));
    offset_history_[p * kHistory + slot] = std::max(0.0, starts[p]);
    const auto part_history = [&](const std::vector<double>& all) {
      return std::span<const double>(all).subspan(p * kHistory, history);
    };
    cost_[p] = Median(part_history(cost_history_), &scratch_);
    offset_[p] = Median(part_history(offset_history_), &scratch_);
  }

  // The sizes n_p = (T - offset_p) / cost_p with sum n, where any part that would get less than
  // one item gets one and T is solved again over the others (at most one pass per part).
  std::fill(pinned_.begin(), pinned_.end(), 0);
  std::size_t num_pinned = 0;
  for (bool pinned_more = true; pinned_more;) {
    pinned_more = false;
    double free_items = static_cast<double>(items_) - static_cast<double>(num_pinned);
    double rate = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
      if (pinned_[p]) continue;
      free_items += offset_[p] / cost_[p];
      rate += 1.0 / cost_[p];
    }
    if (rate == 0.0) break;  // every part pinned (cannot happen while items >= parts)
    const double finish = free_items / rate;
    for (std::size_t p = 0; p < n; ++p) {
      sizes_[p] = pinned_[p] ? 1.0 : (finish - offset_[p]) / cost_[p];
      if (sizes_[p] < 1.0) {
        sizes_[p] = 1.0;
        pinned_[p] = 1;
        ++num_pinned;
        pinned_more = true;
      }
    }
  }
  // The boundaries, rounded, each part at least one item.
  double begin = 0.0;
  target_bounds_[0] = 0;
  for (std::size_t p = 1; p < n; ++p) {
    begin += sizes_[p - 1];
    target_bounds_[p] = std::clamp(static_cast<int>(std::lround(begin)), target_bounds_[p - 1] + 1,
                                   items_ - static_cast<int>(n - p));
  }
  target_bounds_[n] = items_;

  // Moving items moves their data from one core's cache to another's: only to a split that two
  // calls in a row asked for, and for a gain of kMinGain; every kFreeMoveEvery calls any gain, so
  // that a split left behind by a disturbance that has passed (the way back gaining less than
  // kMinGain) returns to the model's choice.
  const bool confirmed = target_bounds_ == last_target_bounds_;
  std::copy(target_bounds_.begin(), target_bounds_.end(), last_target_bounds_.begin());
  const double min_gain = num_samples_ % kFreeMoveEvery == 0 ? 0.0 : kMinGain;
  if (!confirmed || Makespan(target_bounds_) >= (1.0 - min_gain) * Makespan(bounds_)) return false;
  std::copy(target_bounds_.begin(), target_bounds_.end(), bounds_.begin());
  return true;
}

}  // namespace rlsf
