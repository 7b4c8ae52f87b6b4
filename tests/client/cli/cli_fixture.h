// The fixture of the radsearch CLI's tests: the binary against real planner and trainer
// servers on 127.0.0.1, on a copy of the shipped store.
#ifndef RADSEARCH_TESTS_CLIENT_CLI_CLI_FIXTURE_H_
#define RADSEARCH_TESTS_CLIENT_CLI_CLI_FIXTURE_H_

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/planner/planner_server.h"
#include "server/trainer/trainer_server.h"
#include "tests/support/run_command.h"
#include "tests/support/test_store.h"

namespace radsearch::client {

using Result = testing::CommandResult;

// A file of the test certificates in tests/data/tls.
inline std::string Tls(const std::string& file) {
  return std::string(RADSEARCH_TLS_DIR) + "/" + file;
}

inline Result RunCli(const std::string& args) {
  return testing::RunCommand(std::string(RADSEARCH_CLI_BIN) + " " + args);
}

class RadsearchCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    store_ = testing::ShippedStoreCopy(dir_.str() + "/store");
    planner_ = StartPlanner({});
    trainer_ = StartTrainer({});
    planner_addr_ = " --server 127.0.0.1:" + std::to_string(planner_->port());
    trainer_addr_ = " --server 127.0.0.1:" + std::to_string(trainer_->port());
  }
  // A planner and a trainer on 127.0.0.1 (port 0 unless given) and the fixture's store.
  std::unique_ptr<planner::PlannerServer> StartPlanner(const server::ServerTls& tls, int port = 0) {
    planner::PlannerOptions po;
    po.listen = "127.0.0.1:" + std::to_string(port);
    po.store_dir = store_;
    po.poll_seconds = 0.05;
    po.tls = tls;
    return *planner::PlannerServer::Create(po);
  }
  std::unique_ptr<trainer::TrainerServer> StartTrainer(const server::ServerTls& tls) {
    trainer::TrainerOptions to;
    to.listen = "127.0.0.1:0";
    to.jobs.store_dir = store_;
    to.jobs.recipe = testing::TinyRecipe();
    to.jobs.window_recipe = testing::TinyWindowRecipe();
    to.jobs.threads = 1;
    to.jobs.eval_searches = 3;
    to.tls = tls;
    return *trainer::TrainerServer::Create(to);
  }
  // Restarts the fixture's planner on its port `seconds` from now, losing its sessions.
  std::thread RestartPlannerIn(double seconds) {
    return std::thread([this, seconds, port = planner_->port()] {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      planner_.reset();
      planner_ = StartPlanner({}, port);
    });
  }
  Result Cli(const std::string& args) { return RunCli(args); }
  // " < FILE": a file of the scratch folder holding `text`, as a command's standard input.
  std::string Input(const std::string& name, const std::string& text) {
    const std::string path = dir_.str() + "/" + name;
    std::ofstream(path) << text;
    return " < " + path;
  }
  testing::ScratchDir dir_;
  std::string store_;
  std::unique_ptr<planner::PlannerServer> planner_;
  std::unique_ptr<trainer::TrainerServer> trainer_;
  std::string planner_addr_, trainer_addr_;
};

}  // namespace radsearch::client

#endif  // RADSEARCH_TESTS_CLIENT_CLI_CLI_FIXTURE_H_
