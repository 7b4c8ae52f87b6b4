// Linear exploration schedule of epsilon-greedy acting.
#ifndef RADSEARCH_MODELS_RL_EPSILON_SCHEDULE_H_
#define RADSEARCH_MODELS_RL_EPSILON_SCHEDULE_H_

#include <algorithm>
#include <cstdint>

namespace radsearch::rl {

// epsilon(step) falls linearly from `start` to `end` over `decay_steps` environment steps,
// then stays at `end` (the paper: 1.0 to 0.1 over the first 1,000,000 steps).
class EpsilonSchedule {
 public:
  EpsilonSchedule(double start, double end, std::int64_t decay_steps)
      : start_(start), end_(end), decay_steps_(decay_steps) {}

  double operator()(std::int64_t step) const {
    if (decay_steps_ <= 0 || step >= decay_steps_) return end_;
    const double f = static_cast<double>(std::max<std::int64_t>(step, 0)) / decay_steps_;
    return start_ + f * (end_ - start_);
  }

 private:
  double start_;
  double end_;
  std::int64_t decay_steps_;
};

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_EPSILON_SCHEDULE_H_
