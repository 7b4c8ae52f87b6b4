#include "models/policy/dqn_policy.h"

#include <gtest/gtest.h>

#include <vector>

namespace radsearch {
namespace {

std::shared_ptr<const nn::QNetwork> Network(std::uint64_t seed, int planes = 3) {
  nn::NetworkSpec spec;
  spec.input_channels = planes;
  nn::QNetwork net = *nn::QNetwork::Create(spec);
  net.Init(seed);
  return std::make_shared<const nn::QNetwork>(std::move(net));
}

TEST(DqnPolicyTest, SmallerAreasArePaddedWithWalls) {
  DqnPolicy p(Network(1));
  const Area small = Area::Empty(6, 4);
  ASSERT_TRUE(p.Reset(small, {}).ok());
  SearchState s(small);
  ASSERT_TRUE(s.Observe({{5, 3}, 20, 1}).ok());
  // The network sees the same input as for a 10 x 10 area walled off beyond 6 x 4.
  std::vector<Cell> walls;
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 10; ++x) {
      if (x >= 6 || y >= 4) walls.push_back({x, y});
    }
  }
  const Area big = *Area::FromWalls(10, 10, walls);
  SearchState t(big);
  ASSERT_TRUE(t.Observe({{5, 3}, 20, 1}).ok());
  EXPECT_EQ(p.QValues(s), p.QValues(t));
  for (int i = 0; i < 10; ++i) {
    const std::optional<Move> m = p.NextMove(s);
    ASSERT_TRUE(m.has_value());
    EXPECT_TRUE(small.IsFree(Neighbor(s.position(), *m)));  // Never into the border.
  }
}

TEST(DqnPolicyTest, AFourPlaneModelSeesTheLogRatePlane) {
  DqnPolicy p(Network(1, SearchState::kLogRatePlanes));
  const Area area = Area::Empty(10, 10);
  ASSERT_TRUE(p.Reset(area, {}).ok());
  // The relative planes of these two states are equal (one node, at its own maximum);
  // only the absolute level differs, and with it the Q-values.
  SearchState weak(area);
  SearchState strong(area);
  ASSERT_TRUE(weak.Observe({{2, 2}, 25, 1}).ok());
  ASSERT_TRUE(strong.Observe({{2, 2}, 5000, 1}).ok());
  EXPECT_NE(p.QValues(weak), p.QValues(strong));
  DqnPolicy paper(Network(1));
  ASSERT_TRUE(paper.Reset(area, {}).ok());
  EXPECT_EQ(paper.QValues(weak), paper.QValues(strong));
}

TEST(DqnPolicyTest, AFivePlaneModelSeesThePosteriorOfItsOwnSearch) {
  const std::shared_ptr<const nn::QNetwork> net = Network(2, SourcePlane::kPlanes);
  DqnPolicy p(net);
  const Area area = Area::Empty(10, 10);
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{0, 0}, 30, 1}).ok());
  ASSERT_TRUE(s.Observe({{1, 0}, 60, 1}).ok());
  ASSERT_TRUE(s.Observe({{2, 0}, 140, 1}).ok());
  // What the policy feeds the network: the state's four planes and the source plane of
  // a posterior that has taken in the same measurements.
  auto direct = [&](const SearchState& state, const std::uint8_t* source) {
    SourcePlane plane;
    plane.Reset(area, 25.0);
    plane.CatchUp(state);
    std::vector<float> in(net->input_size());
    WriteNetworkInput(state, source ? source : plane.Values().data(),
                      {12, 12, SourcePlane::kPlanes}, in.data());
    nn::QNetwork::Workspace ws;
    const float* q = net->Forward(in.data(), 1, &ws);
    return std::array<float, kNumMoves>{q[0], q[1], q[2], q[3]};
  };
  ASSERT_TRUE(p.Reset(area, {}).ok());
  EXPECT_EQ(p.QValues(s), direct(s, nullptr));
  const std::vector<std::uint8_t> zeros(area.num_nodes(), 0);
  EXPECT_NE(p.QValues(s), direct(s, zeros.data()));
  // A new search starts a new posterior.
  SearchState t(area);
  ASSERT_TRUE(t.Observe({{5, 5}, 25, 1}).ok());
  ASSERT_TRUE(p.Reset(area, {}).ok());
  EXPECT_EQ(p.QValues(t), direct(t, nullptr));
  // Its posterior reads the counts against the search's background, which must be one.
  SearchSetup no_background;
  no_background.background_cps = 0.0;
  EXPECT_EQ(p.Reset(area, no_background).code(), absl::StatusCode::kInvalidArgument);
}

TEST(DqnPolicyTest, AFivePlaneModelLearnsABackgroundToldOnlyRoughly) {
  // Told 18 cps to within about 20 % over counts of 25 cps, the policy feeds the network the
  // source plane of a posterior that learns the background, and hands that background on.
  const std::shared_ptr<const nn::QNetwork> net = Network(2, SourcePlane::kPlanes);
  const Area area = Area::Empty(10, 10);
  SearchState s(area);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(s.Observe({i < 6 ? Cell{i, 0} : Cell{5, i - 5}, 25, 1}).ok());
  }
  SearchSetup rough;
  rough.background_cps = 18.0;
  rough.background_uncertainty = 0.2;
  DqnPolicy p(net);
  ASSERT_TRUE(p.Reset(area, rough).ok());
  SourcePlane plane;
  plane.Reset(area, 18.0, 0.2);
  plane.CatchUp(s);
  std::vector<float> in(net->input_size());
  WriteNetworkInput(s, plane.Values().data(), {12, 12, SourcePlane::kPlanes}, in.data());
  nn::QNetwork::Workspace ws;
  const float* q = net->Forward(in.data(), 1, &ws);
  EXPECT_EQ(p.QValues(s), (std::array<float, kNumMoves>{q[0], q[1], q[2], q[3]}));
  ASSERT_TRUE(p.LearnedBackground(s).has_value());
  EXPECT_NEAR(*p.LearnedBackground(s), 25.0, 2.5);
  EXPECT_EQ(*p.LearnedBackground(s), plane.BackgroundMean());
  // Told it as known, the policy learns nothing.
  rough.background_uncertainty = 0.0;
  ASSERT_TRUE(p.Reset(area, rough).ok());
  EXPECT_FALSE(p.LearnedBackground(s).has_value());
  // A model without the source plane has no posterior to learn it with.
  for (int planes : {SearchState::kNumPlanes, SearchState::kLogRatePlanes}) {
    DqnPolicy plain(Network(1, planes));
    rough.background_uncertainty = 0.2;
    const absl::Status status = plain.Reset(area, rough);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << planes;
    EXPECT_NE(status.message().find("takes the background as known"), std::string::npos) << status;
  }
}

TEST(DqnPolicyTest, ModelsOfOtherPlaneCountsAreRefused) {
  DqnPolicy p(Network(1, 6));
  const absl::Status s = p.Reset(Area::Empty(10, 10), {});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("6 input planes"), std::string::npos) << s;
}

TEST(DqnPolicyTest, LargerAreasAreRefusedNamingOtherPolicies) {
  DqnPolicy p(Network(1));
  const absl::Status s = p.Reset(Area::Empty(11, 10), {});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("at most 10 x 10"), std::string::npos) << s;
  EXPECT_NE(s.message().find("gradient"), std::string::npos);
  EXPECT_NE(s.message().find("bayes"), std::string::npos);
}

TEST(DqnPolicyTest, RevisitPenaltySteersAwayFromVisitedNodes) {
  const Area area = Area::Empty(10, 10);
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{4, 5}, 20, 1}).ok());
  ASSERT_TRUE(s.Observe({{5, 5}, 20, 1}).ok());
  ASSERT_TRUE(s.Observe({{5, 6}, 20, 1}).ok());
  ASSERT_TRUE(s.Observe({{5, 5}, 20, 1}).ok());
  // At (5, 5): left (4, 5) seen once, up (5, 6) once, (5, 5) itself twice; right and down never.
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    DqnPolicy p(Network(seed), 1000.0f);
    const Move m = *p.NextMove(s);
    EXPECT_TRUE(m == Move::kRight || m == Move::kDown) << "seed " << seed;
  }
}

std::shared_ptr<const nn::QNetwork> WindowNetwork(std::uint64_t seed) {
  nn::NetworkSpec spec;
  spec.view = nn::InputView::kDetectorWindow;
  spec.input_channels = nn::NetworkSpec::kDetectorWindowPlanes;
  spec.input_width = spec.input_height = 16;
  spec.convs = {{8, nn::Activation::kRelu, true}, {8, nn::Activation::kRelu, true}};
  spec.dense = {{16, nn::Activation::kRelu}};
  nn::QNetwork net = *nn::QNetwork::Create(spec);
  net.Init(seed);
  return std::make_shared<const nn::QNetwork>(std::move(net));
}

SearchSetup StartAt(Cell start) {
  SearchSetup s;
  s.start = start;
  return s;
}

// The same search on `area` and on `area` walled off inside a 64 x 64 one.
TEST(DqnPolicyTest, AWindowModelGivesTheSameQValuesForTheSameSituationOnTwoSizes) {
  const Area small = *Area::FromLayoutText(
      "..........\n"
      "..####....\n"
      "..#.......\n"
      "..#..#....\n"
      "..........\n"
      "..........\n");
  std::vector<Cell> walls;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const Cell c{x, y};
      if (x >= small.width() || y >= small.height() || !small.IsFree(c)) walls.push_back(c);
    }
  }
  const Area big = *Area::FromWalls(64, 64, walls);
  const auto net = WindowNetwork(3);
  DqnPolicy a(net), b(net);
  ASSERT_TRUE(a.Reset(small, StartAt({0, 0})).ok());
  ASSERT_TRUE(b.Reset(big, StartAt({0, 0})).ok());
  SearchState sa(small), sb(big);
  const Measurement path[] = {{{0, 0}, 27, 1}, {{1, 0}, 31, 1}, {{1, 1}, 45, 1}, {{1, 2}, 60, 1}};
  for (const Measurement& m : path) {
    ASSERT_TRUE(sa.Observe(m).ok());
    ASSERT_TRUE(sb.Observe(m).ok());
    EXPECT_EQ(a.QValues(sa), b.QValues(sb));
  }
  // An open area of another size changes what the window shows, and the Q-values.
  const Area open = Area::Empty(40, 40);
  DqnPolicy c(net);
  ASSERT_TRUE(c.Reset(open, StartAt({0, 0})).ok());
  SearchState sc(open);
  for (const Measurement& m : path) ASSERT_TRUE(sc.Observe(m).ok());
  EXPECT_NE(a.QValues(sa), c.QValues(sc));
}

TEST(DqnPolicyTest, AWindowModelSearchesEveryAreaUpTo64AndKeepsOneSmallPosterior) {
  const auto net = WindowNetwork(4);
  for (int side : {2, 10, 33, 64}) {
    const Area area = Area::Empty(side, side);
    DqnPolicy p(net);
    ASSERT_TRUE(p.Reset(area, StartAt({0, 0})).ok()) << side;
    EXPECT_TRUE(p.KeepsPosterior());
    SearchState s(area);
    ASSERT_TRUE(s.Observe({{0, 0}, 25, 1}).ok());
    for (int i = 0; i < 20; ++i) {
      const Move m = *p.NextMove(s);
      ASSERT_TRUE(area.IsFree(Neighbor(s.position(), m)));
      ASSERT_TRUE(s.Observe({Neighbor(s.position(), m), 25, 1}).ok());
    }
    // One position per node on 16 intensity levels: 64 KiB on 10 x 10, 1 MiB on 64 x 64.
    const std::int64_t bound = side <= 10 ? 64 << 10 : 1 << 20;
    EXPECT_LE(p.MemoryBytes(), bound) << side;
    EXPECT_LE(p.MostMemoryBytes(8 * side), bound) << side;
    EXPECT_GE(p.MostMemoryBytes(8 * side), p.MemoryBytes());
  }
}

TEST(DqnPolicyTest, TheMoveFeatureIsTheChangeOfTheExpectedPathAndWeighsInTheScores) {
  nn::NetworkSpec spec = WindowNetwork(1)->spec();
  spec.move_features = 1;
  nn::QNetwork net = *nn::QNetwork::Create(spec);
  net.Init(6);
  const auto shared = std::make_shared<const nn::QNetwork>(net);
  nn::NetworkSpec plain_spec = spec;
  plain_spec.move_features = 0;
  nn::QNetwork plain_net = *nn::QNetwork::Create(plain_spec);
  std::copy(net.params().begin(), net.params().end() - 1, plain_net.params().begin());
  // A wall row with a gap on the right: the mass behind it is nearer by the right.
  const Area area = *Area::FromLayoutText(
      "......\n"
      "......\n"
      "#####.\n"
      "......\n");
  DqnPolicy with(shared), without(std::make_shared<const nn::QNetwork>(plain_net));
  ASSERT_TRUE(with.Reset(area, StartAt({2, 0})).ok());
  ASSERT_TRUE(without.Reset(area, StartAt({2, 0})).ok());
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{2, 0}, 25, 1}).ok());
  const std::array<float, kNumMoves> f = with.MoveFeatures(s);
  EXPECT_EQ(f[static_cast<int>(Move::kDown)], 0.0f);  // Off the area.
  EXPECT_LT(f[static_cast<int>(Move::kRight)], 0.0f);
  EXPECT_GT(f[static_cast<int>(Move::kLeft)], 0.0f);
  EXPECT_GT(f[static_cast<int>(Move::kRight)], -1.0f - 1e-6f);
  const std::array<float, kNumMoves> q = with.QValues(s);
  const std::array<float, kNumMoves> base = without.QValues(s);
  for (int a = 0; a < kNumMoves; ++a) {
    EXPECT_NEAR(q[static_cast<size_t>(a)],
                base[static_cast<size_t>(a)] +
                    nn::QNetwork::kInitialMoveFeatureWeight * f[static_cast<size_t>(a)],
                1e-5);
  }
  // A model without the feature has none.
  EXPECT_EQ(without.MoveFeatures(s), (std::array<float, kNumMoves>{0, 0, 0, 0}));
}

TEST(DqnPolicyTest, AWindowModelLearnsABackgroundToldOnlyRoughly) {
  const Area area = Area::Empty(12, 12);
  DqnPolicy p(WindowNetwork(5));
  SearchSetup setup = StartAt({0, 0});
  setup.background_cps = 25.0;
  setup.background_uncertainty = 0.5;
  ASSERT_TRUE(p.Reset(area, setup).ok());
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{0, 0}, 40, 1}).ok());
  for (int x = 1; x < 12; ++x) ASSERT_TRUE(s.Observe({{x, 0}, 40, 1}).ok());
  const std::optional<double> b = p.LearnedBackground(s);
  ASSERT_TRUE(b.has_value());
  EXPECT_GT(*b, 30.0);
}

TEST(DqnPolicyTest, MaskedArgmaxSkipsBlockedMoves) {
  const Area area = *Area::FromLayoutText("...\n.#.\n...\n");
  const float q[4] = {9, 8, 1, 2};  // Up is best but blocked at (1, 0); down leaves the area.
  EXPECT_EQ(MaskedArgmax(q, area, {1, 0}), static_cast<int>(Move::kRight));
  EXPECT_EQ(MaskedArgmax(q, area, {0, 1}), static_cast<int>(Move::kUp));
}

}  // namespace
}  // namespace radsearch
