// The trainer binary killed (SIGKILL) in the middle of a job and started again.
#include "server/trainer/trainer_server.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <thread>

#include "client/trainer_client.h"
#include "models/sim/scenarios.h"
#include "server/common/proto_convert.h"
#include "tests/support/test_store.h"

namespace radsearch::trainer {
namespace {

// A radsearch-trainer child process on a free port of 127.0.0.1.
class TrainerProcess {
 public:
  TrainerProcess(const std::string& store, const std::string& recipe, const std::string& log) {
    port_ = FreePort();
    // Everything the child needs is built before fork: after it, only async-signal-safe
    // calls until exec.
    const std::string listen = address();
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      execl(RADSEARCH_TRAINER_BIN, RADSEARCH_TRAINER_BIN, "--store", store.c_str(), "--listen",
            listen.c_str(), "--recipe", recipe.c_str(), "--window-recipe",
            (recipe + ".window").c_str(), "--threads", "1", "--eval-searches", "5",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    ::close(fd);
  }
  ~TrainerProcess() { Kill(SIGKILL); }
  void Kill(int sig) {
    if (pid_ <= 0) return;
    kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  // "running", or how the process ended.
  std::string Status() const {
    int status = 0;
    if (pid_ <= 0 || waitpid(pid_, &status, WNOHANG) == 0) return "running";
    return WIFEXITED(status) ? "exited with " + std::to_string(WEXITSTATUS(status))
                             : "killed by signal " + std::to_string(WTERMSIG(status));
  }

 private:
  static int FreePort() {
    // Bind port 0, read the port, release it for the child.
    GrpcServerProbe probe;
    return probe.port;
  }
  struct GrpcServerProbe {
    GrpcServerProbe() {
      server::GrpcServerOptions o;
      o.listen = "127.0.0.1:0";
      port = (*server::GrpcServer::Start(o))->port();
    }
    int port = 0;
  };
  pid_t pid_ = -1;
  int port_ = 0;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

absl::StatusOr<v1::Job> GetWhenUp(client::TrainerClient& c, const std::string& id) {
  absl::StatusOr<v1::Job> j;
  for (int i = 0; i < 100; ++i) {
    j = c.Get(id);
    if (j.ok() || !absl::IsUnavailable(j.status())) return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return j;
}

TEST(TrainerServerTest, KilledMidJobAndRestartedLosesNothing) {
  testing::ScratchDir dir;
  const std::string store = testing::ShippedStoreCopy(dir.str() + "/store");
  const std::string recipe = dir.str() + "/recipe.json";
  nlohmann::json tiny = testing::TinyRecipe().ToJson();
  tiny.erase("layouts");
  std::ofstream(recipe) << tiny.dump();
  nlohmann::json window = testing::TinyWindowRecipe().ToJson();
  window["scenarios"].erase("layouts");
  std::ofstream(recipe + ".window") << window.dump();
  const std::string log = dir.str() + "/trainer.log";
  v1::FineTuneRequest request;
  *request.add_layouts() = server::AreaToProto(OneWallArea());
  request.set_episodes(120);

  std::string id;
  {
    TrainerProcess trainer(store, recipe, log);
    client::TrainerClient c(client::MakeChannel(trainer.address()));
    absl::StatusOr<v1::Job> job;
    for (int i = 0; i < 100 && !job.ok(); ++i) {
      job = c.Submit(request);
      if (!job.ok()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ASSERT_TRUE(job.ok()) << job.status() << "\ntrainer: " << trainer.Status() << "\n"
                          << ReadAll(log);
    id = job->job_id();
    // A second job waits in the queue behind it.
    ASSERT_TRUE(c.Submit(request).ok());
    for (int i = 0; i < 600; ++i) {
      if (c.Get(id)->episodes_done() >= 40) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GE(c.Get(id)->episodes_done(), 40);
    trainer.Kill(SIGKILL);
  }
  EXPECT_EQ(ModelStore(store).List().size(), 1u);

  TrainerProcess trainer(store, recipe, log);
  client::TrainerClient c(client::MakeChannel(trainer.address()));
  absl::StatusOr<v1::Job> first = GetWhenUp(c, id);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<v1::Job> done = c.Watch(id, {});
  ASSERT_TRUE(done.ok()) << done.status();
  EXPECT_EQ(done->state(), v1::JOB_STATE_SUCCEEDED) << done->message();
  EXPECT_EQ(done->episodes_done(), 120);
  absl::StatusOr<v1::Job> second = c.Watch("job-000002", {});
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->state(), v1::JOB_STATE_SUCCEEDED) << second->message();
  // Two versions published, one per job; no half-written version is visible.
  std::vector<std::string> problems;
  EXPECT_EQ(ModelStore(store).List(&problems).size(), 3u);
  EXPECT_TRUE(problems.empty());
  for (const auto& e : std::filesystem::directory_iterator(store + "/" + kDefaultModelName)) {
    EXPECT_TRUE(std::regex_match(e.path().filename().string(), std::regex("[0-9]+"))) << e.path();
  }
  const std::string text = ReadAll(log);
  EXPECT_NE(text.find("resuming from the checkpoint"), std::string::npos) << text;
}

}  // namespace
}  // namespace radsearch::trainer
