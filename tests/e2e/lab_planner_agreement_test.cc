// A lab search and a search through the real planner service over loopback, on the same
// area, source, seeds and policy, make the same moves and stop at the same move: both drive
// one SearchSession, so the lab's figures are the planner's searches.
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "client/planner_client.h"
#include "models/eval/search_runner.h"
#include "models/policy/policy_registry.h"
#include "models/sim/random.h"
#include "models/sim/scenarios.h"
#include "tests/support/loopback.h"

namespace radsearch {
namespace {

struct Case {
  std::string policy;
  std::string layout;  // "empty", "one-wall" or "trap2".
  double intensity_cps;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.policy << " on " << c.layout << " at " << c.intensity_cps << " cps";
}

Area LayoutArea(const std::string& name) {
  if (name == "empty") return Area::Empty(10, 10);
  return *Area::FromLayoutFile(std::string(RADSEARCH_LAYOUT_DIR) + "/" + name + ".txt");
}

class LabPlannerAgreementTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    server_ = testing::StartPlanner();
    ASSERT_NE(server_, nullptr);
    client_ = std::make_unique<client::PlannerClient>(
        client::MakeChannel(testing::Loopback(server_->port())));
  }
  std::unique_ptr<planner::PlannerServer> server_;
  std::unique_ptr<client::PlannerClient> client_;
};

std::vector<Cell> Cells(const std::vector<Measurement>& path) {
  std::vector<Cell> out;
  for (const Measurement& m : path) out.push_back(m.position);
  return out;
}

TEST_P(LabPlannerAgreementTest, SameMovesAndTheSameStop) {
  const Case& c = GetParam();
  const Area area = LayoutArea(c.layout);
  const TestScenarios scenarios(area, {0, 0}, c.intensity_cps);
  absl::StatusOr<std::unique_ptr<Policy>> policy = PolicyRegistry::Global().Create(c.policy);
  ASSERT_TRUE(policy.ok()) << policy.status();
  int stopped = 0;
  for (int i = 0; i < 6; ++i) {
    const std::uint64_t seed = DeriveSeed(77, static_cast<std::uint64_t>(i));
    const EpisodeSpec spec = scenarios.Generate(seed).spec;
    const std::uint64_t policy_seed = DeriveSeed(seed, 1);

    SearchOptions lab_options;
    lab_options.estimate = true;
    absl::StatusOr<SearchRecord> lab = RunSearch(area, spec, **policy, policy_seed, lab_options);
    ASSERT_TRUE(lab.ok()) << lab.status();

    client::RemoteSearchOptions remote_options;
    remote_options.policy = c.policy;
    remote_options.policy_seed = policy_seed;
    remote_options.env = lab_options.env;
    absl::StatusOr<client::RemoteSearch> remote =
        client::RunRemoteSearch(*client_, area, spec, remote_options);
    ASSERT_TRUE(remote.ok()) << remote.status();

    SCOPED_TRACE(c.policy + " on " + c.layout + ", search " + std::to_string(i));
    EXPECT_EQ(Cells(lab->path), Cells(remote->record.path));
    EXPECT_EQ(lab->steps, remote->record.steps);
    EXPECT_EQ(lab->stopped(), remote->source_reached);
    EXPECT_EQ(lab->found, remote->record.found);
    EXPECT_DOUBLE_EQ(lab->final_distance, remote->final_distance);
    ASSERT_TRUE(lab->estimate.has_value());
    ASSERT_TRUE(remote->record.estimate.has_value());
    EXPECT_DOUBLE_EQ(lab->estimate->position.x, remote->record.estimate->position.x);
    EXPECT_DOUBLE_EQ(lab->estimate->position.y, remote->record.estimate->position.y);
    stopped += lab->stopped() ? 1 : 0;
  }
  EXPECT_GE(stopped, 1);  // Some end by the stopping rule, not only the step limit.
}

INSTANTIATE_TEST_SUITE_P(Policies, LabPlannerAgreementTest,
                         ::testing::Values(Case{"bayes", "one-wall", 500.0},
                                           Case{"dqn", "empty", 1000.0},
                                           Case{"gradient", "trap2", 1000.0},
                                           Case{"uniform2", "empty", 500.0}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           std::string name = info.param.policy + "_" + info.param.layout;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace radsearch
