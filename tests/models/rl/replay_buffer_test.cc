#include "models/rl/replay_buffer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "models/estimate/source_plane.h"

namespace radsearch::rl {
namespace {

constexpr int kW = 12;
constexpr int kH = 12;
constexpr int kInput = 3 * kW * kH;

class ReplayBufferTest : public ::testing::Test {
 protected:
  // One episode: start (0,0), then right, right, up; rewards 0.5, -1.5, 0.5.
  void AddEpisode(ReplayBuffer* r, bool terminal_at_end) {
    r->BeginEpisode(area_, m_[0]);
    r->Add(3, 0.5f, m_[1], false);
    r->Add(3, -1.5f, m_[2], false);
    r->Add(0, 0.5f, m_[3], terminal_at_end);
  }
  std::vector<float> StateAfter(int n) {
    SearchState s(area_);
    for (int i = 0; i <= n; ++i) EXPECT_TRUE(s.Observe(m_[i]).ok());
    std::vector<float> in(kInput);
    s.WriteNetworkInput(in.data(), kW, kH);
    return in;
  }
  Area area_ = Area::Empty(10, 10);
  std::vector<Measurement> m_ = {
      {{0, 0}, 30, 1}, {{1, 0}, 40, 1}, {{2, 0}, 35, 1}, {{2, 1}, 70, 1}};
};

TEST_F(ReplayBufferTest, RebuildsStatesExactlyFromMeasurements) {
  ReplayBuffer r(100);
  AddEpisode(&r, true);
  SearchState scratch(area_);
  std::vector<float> s(kInput), s2(kInput);
  int action = -1;
  float ret = 0, disc = 0;
  // Record 2 holds the second move: s = after m0, m1; s' = after m2.
  r.WriteTransition(2, 1, 0.9, {kW, kH}, &scratch, s.data(), s2.data(), &action, &ret, &disc);
  EXPECT_EQ(s, StateAfter(1));
  EXPECT_EQ(s2, StateAfter(2));
  EXPECT_EQ(action, 3);
  EXPECT_FLOAT_EQ(ret, -1.5f);
  EXPECT_FLOAT_EQ(disc, 0.9f);
}

TEST_F(ReplayBufferTest, NStepReturnsStopAtTerminalAndEpisodeEnd) {
  ReplayBuffer r(100);
  AddEpisode(&r, true);
  AddEpisode(&r, false);
  SearchState scratch(area_);
  std::vector<float> s(kInput), s2(kInput);
  int action = -1;
  float ret = 0, disc = 0;
  // From the first move, 3 steps reach the terminal: 0.5 - 1.5 * 0.9 + 0.5 * 0.81, no bootstrap.
  r.WriteTransition(1, 3, 0.9, {kW, kH}, &scratch, s.data(), s2.data(), &action, &ret, &disc);
  EXPECT_NEAR(ret, 0.5 - 1.35 + 0.405, 1e-6);
  EXPECT_FLOAT_EQ(disc, 0.0f);
  EXPECT_EQ(s2, StateAfter(3));
  // The second episode's last transition is not terminal: one step, then the episode ends.
  r.WriteTransition(7, 3, 0.9, {kW, kH}, &scratch, s.data(), s2.data(), &action, &ret, &disc);
  EXPECT_FLOAT_EQ(ret, 0.5f);
  EXPECT_FLOAT_EQ(disc, 0.9f);
}

TEST_F(ReplayBufferTest, SamplesOnlyTransitionsWhoseEpisodeSurvives) {
  ReplayBuffer r(10);
  for (int e = 0; e < 7; ++e) AddEpisode(&r, true);  // 28 records through 10 slots.
  EXPECT_EQ(r.size(), 10);
  Rng rng(3);
  TransitionBatch batch;
  for (int i = 0; i < 50; ++i) {
    r.Sample(rng, 8, 1, 0.9, {kW, kH}, &batch);
    ASSERT_EQ(batch.size, 8);
    for (int k = 0; k < 8; ++k) {
      // Every state must be one of the three prefixes of the (identical) episodes.
      const std::vector<float> s(batch.states.begin() + k * kInput,
                                 batch.states.begin() + (k + 1) * kInput);
      EXPECT_TRUE(s == StateAfter(0) || s == StateAfter(1) || s == StateAfter(2));
    }
  }
}

TEST_F(ReplayBufferTest, RebuildsFourPlaneStatesForLogRateModels) {
  ReplayBuffer r(100);
  AddEpisode(&r, true);
  Rng rng3(5);
  Rng rng4(5);
  TransitionBatch three;
  TransitionBatch four;
  r.Sample(rng3, 4, 1, 0.9, {kW, kH}, &three);
  r.Sample(rng4, 4, 1, 0.9, {kW, kH, SearchState::kLogRatePlanes}, &four);
  ASSERT_EQ(four.size, 4);
  const int plane = kW * kH;
  ASSERT_EQ(four.states.size(), 4u * 4 * plane);
  for (int k = 0; k < 4; ++k) {
    // The same draws: the first three planes agree, the fourth carries the log rates.
    EXPECT_TRUE(std::equal(three.states.begin() + k * 3 * plane,
                           three.states.begin() + (k + 1) * 3 * plane,
                           four.states.begin() + k * 4 * plane));
    const auto log_plane = four.states.begin() + (k * 4 + 3) * plane;
    EXPECT_GT(*std::max_element(log_plane, log_plane + plane), 0.0f);
  }
}

TEST_F(ReplayBufferTest, KeepsTheSourcePlaneOfEachMeasurement) {
  // Each measurement's plane is stored as given and comes back with the state it ends:
  // here plane i has every node at 10 * (i + 1).
  ReplayBuffer r(100, 100);
  auto plane = [&](int i) { return std::vector<std::uint8_t>(100, 10 * (i + 1)); };
  r.BeginEpisode(area_, m_[0], plane(0).data());
  r.Add(3, 0.5f, m_[1], false, plane(1).data());
  r.Add(3, -1.5f, m_[2], false, plane(2).data());
  r.Add(0, 0.5f, m_[3], true, plane(3).data());
  const NetworkInputShape shape{kW, kH, SourcePlane::kPlanes};
  SearchState scratch(area_);
  std::vector<float> s(shape.size()), s2(shape.size());
  auto expect_state = [&](const std::vector<float>& got, int after) {
    SearchState direct(area_);
    for (int i = 0; i <= after; ++i) ASSERT_TRUE(direct.Observe(m_[i]).ok());
    std::vector<float> want(shape.size());
    WriteNetworkInput(direct, plane(after).data(), shape, want.data());
    EXPECT_EQ(got, want) << "state after measurement " << after;
  };
  int action = -1;
  float ret = 0, disc = 0;
  r.WriteTransition(2, 1, 0.9, shape, &scratch, s.data(), s2.data(), &action, &ret, &disc);
  expect_state(s, 1);
  expect_state(s2, 2);
  // An n-step target that ends at the terminal takes the terminal measurement's plane.
  r.WriteTransition(1, 3, 0.9, shape, &scratch, s.data(), s2.data(), &action, &ret, &disc);
  expect_state(s, 0);
  expect_state(s2, 3);
  EXPECT_FLOAT_EQ(disc, 0.0f);
  // One that runs past the episode's last record takes the last one's.
  r.WriteTransition(3, 3, 0.9, shape, &scratch, s.data(), s2.data(), &action, &ret, &disc);
  expect_state(s, 2);
  expect_state(s2, 3);
}

TEST_F(ReplayBufferTest, MissingOrOversizedSourcePlanesReadAsZero) {
  const NetworkInputShape shape{kW, kH, SourcePlane::kPlanes};
  const std::vector<std::uint8_t> full(100, 200);
  ReplayBuffer small(100, 50);  // Planes of 50 nodes: the 10 x 10 area does not fit.
  ReplayBuffer unset(100, 100);
  small.BeginEpisode(area_, m_[0], full.data());
  small.Add(3, 0.5f, m_[1], true, full.data());
  unset.BeginEpisode(area_, m_[0]);
  unset.Add(3, 0.5f, m_[1], true);
  SearchState scratch(area_);
  SearchState direct(area_);
  ASSERT_TRUE(direct.Observe(m_[0]).ok());
  std::vector<float> want(shape.size());
  WriteNetworkInput(direct, nullptr, shape, want.data());
  for (const ReplayBuffer* r : {&small, &unset}) {
    std::vector<float> s(shape.size()), s2(shape.size());
    int action = -1;
    float ret = 0, disc = 0;
    r->WriteTransition(1, 1, 0.9, shape, &scratch, s.data(), s2.data(), &action, &ret, &disc);
    EXPECT_EQ(s, want);
  }
}

TEST_F(ReplayBufferTest, SourcePlanesCountInTheMemory) {
  EXPECT_EQ(ReplayBuffer(1000, 100).MemoryBytes(), ReplayBuffer(1000).MemoryBytes() + 100000);
}

TEST_F(ReplayBufferTest, EmptyBufferSamplesNothing) {
  ReplayBuffer r(10);
  Rng rng(1);
  TransitionBatch batch;
  r.Sample(rng, 4, 1, 0.9, {kW, kH}, &batch);
  EXPECT_EQ(batch.size, 0);
}

TEST_F(ReplayBufferTest, PaperCapacityFitsInOneAndAHalfGiB) {
  const ReplayBuffer r(2500000);
  EXPECT_LE(r.MemoryBytes(), 1536ull * 1024 * 1024);
  EXPECT_LE(r.MemoryBytes(), 64ull * 1024 * 1024);  // 24 bytes a transition.
}

}  // namespace
}  // namespace radsearch::rl
