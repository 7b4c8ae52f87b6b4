// The job journal reader: a trainer that starts on a store whose journal holds the input as
// a job's record (job.json) reads it as a job or leaves it alone, never crashes. The store
// holds no model, so a job it queues fails at once.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>

#include "server/trainer/job_manager.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path root = [] {
    spdlog::set_level(spdlog::level::off);
    fs::path p =
        fs::temp_directory_path() / ("radsearch-journal-fuzz-" + std::to_string(::getpid()));
    return p;
  }();
  std::error_code ec;
  fs::remove_all(root, ec);
  fs::create_directories(root / ".jobs" / "job-000001", ec);
  std::ofstream(root / ".jobs" / "job-000001" / "job.json", std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  radsearch::trainer::JobManager::Options o;
  o.store_dir = root.string();
  o.threads = 1;
  absl::StatusOr<std::unique_ptr<radsearch::trainer::JobManager>> jobs =
      radsearch::trainer::JobManager::Create(o);
  if (jobs.ok()) {
    (*jobs)->List({"fuzz", radsearch::server::Role::kAdmin});
    jobs->reset();
  }
  return 0;
}

namespace radsearch::fuzz {

std::vector<std::string> Seeds() {
  return {
      R"({"jobId": "job-000001", "state": "JOB_STATE_RUNNING", "episodesDone": "40",
          "request": {"layouts": [{"width": 10, "height": 10}], "episodes": "100"},
          "owner": "ops", "ownerRole": "operator"})",
      R"({"jobId": "job-000001", "state": "JOB_STATE_SUCCEEDED", "resultModel": "dqn-10x10",
          "resultVersion": 2})",
      R"({"jobId": "job-000001", "state": "JOB_STATE_QUEUED", "request": {}})",
      "{not json",
  };
}

}  // namespace radsearch::fuzz
