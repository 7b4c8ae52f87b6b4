// Servers on 127.0.0.1 for tests: a planner on a free port, and addresses for clients.
#ifndef RADSEARCH_TESTS_SUPPORT_LOOPBACK_H_
#define RADSEARCH_TESTS_SUPPORT_LOOPBACK_H_

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "server/planner/planner_server.h"

namespace radsearch::testing {

inline std::string Loopback(int port) { return "127.0.0.1:" + std::to_string(port); }

// A planner with `options` (listen is forced to 127.0.0.1:0; store empty = the shipped
// one), logs at warn level. Fails the test when it cannot start.
inline std::unique_ptr<planner::PlannerServer> StartPlanner(planner::PlannerOptions options = {}) {
  spdlog::set_level(spdlog::level::warn);
  options.listen = "127.0.0.1:0";
  absl::StatusOr<std::unique_ptr<planner::PlannerServer>> server =
      planner::PlannerServer::Create(options);
  EXPECT_TRUE(server.ok()) << server.status();
  return server.ok() ? *std::move(server) : nullptr;
}

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_LOOPBACK_H_
