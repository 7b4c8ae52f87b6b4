// The models a planner serves: every valid version in a model store, reloaded as new
// versions appear. Knows nothing of gRPC.
#ifndef RADSEARCH_SERVER_PLANNER_MODEL_REGISTRY_H_
#define RADSEARCH_SERVER_PLANNER_MODEL_REGISTRY_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/q_network.h"
#include "models/policy/policy_registry.h"
#include "models/sim/area.h"
#include "models/store/model_store.h"
#include "server/common/periodic_task.h"

namespace radsearch::planner {

// One loaded, verified model version. Immutable; shared by the sessions that pinned it.
struct LoadedModel {
  ModelVersion version;
  std::shared_ptr<const nn::QNetwork> network;
  std::set<std::string> layout_hashes;  // metadata "layout_hashes": areas it was tuned on.
};

class ModelRegistry {
 public:
  struct Options {
    std::string store_dir;  // The model store (<store>/<model>/<version>/).
    // The model for sessions that name none and match no tagged layout.
    std::string default_model = kDefaultModelName;
    // Rescan the store this often for new versions; 0 = only on Refresh().
    double poll_seconds = 2.0;
    // Called after a rescan that loaded or dropped something (from the polling thread).
    std::function<void()> on_change;
  };

  // Loads every valid version. Succeeds with no model at all (the planner then reports
  // NOT_SERVING until one appears); fails only when store_dir is not a readable folder.
  static absl::StatusOr<std::unique_ptr<ModelRegistry>> Create(Options options);
  ~ModelRegistry();

  // Rescans the store: reads only versions not seen before or whose files changed (by
  // inode, size and modification time), loads those that hold, logs (once) and skips those
  // that fail their checksum, their size bounds or do not load, and forgets versions removed
  // from disk. A bad file is never fatal. Returns the number of versions newly loaded.
  // Thread-safe.
  int Refresh();

  // How many versions the rescans have read, in all (a version is read once unless its
  // files change).
  std::int64_t versions_read() const { return versions_read_.load(); }

  // The model a new session gets; `name` empty means the default model. With `version` 0:
  // the most recently created version tagged with `area`'s layout hash (of any model when
  // no name is given, else of the named one), else the model's newest untagged (general)
  // version, else its newest. So a fine-tune published under the default's name serves
  // its own layouts and leaves every other area to the general model. Otherwise
  // Get(name, version). NOT_FOUND names what is missing. Thread-safe.
  absl::StatusOr<std::shared_ptr<const LoadedModel>> Resolve(const std::string& name, int version,
                                                             const Area& area) const;

  // The version a session gets on an area no model is tagged with.
  absl::StatusOr<std::shared_ptr<const LoadedModel>> Default() const;

  // `name` at `version` (0: the newest). NOT_FOUND lists the loaded versions. Thread-safe.
  absl::StatusOr<std::shared_ptr<const LoadedModel>> Get(const std::string& name,
                                                         int version) const;

  // Every loaded version, by name then version. Thread-safe.
  std::vector<std::shared_ptr<const LoadedModel>> List() const;
  bool empty() const;
  const std::string& default_model() const { return options_.default_model; }
  const ModelStore& store() const { return store_; }

 private:
  explicit ModelRegistry(Options options);
  // Resolve's choice for version 0; requires mu_. `hash` empty: no tagged choice.
  absl::StatusOr<std::shared_ptr<const LoadedModel>> PickLocked(const std::string& chosen,
                                                                bool any_model_tagged,
                                                                const std::string& hash) const;

  // One version's metadata and weights, verified.
  absl::StatusOr<std::shared_ptr<LoadedModel>> Read(const ModelStore::VersionDir& dir);
  // Logs `problem` unless it has been logged before.
  void Skip(const std::string& problem);

  Options options_;
  ModelStore store_;
  mutable std::mutex mu_;
  std::map<std::pair<std::string, int>, std::shared_ptr<const LoadedModel>> models_;
  // The files' stamp of every version read, valid or not.
  std::map<std::pair<std::string, int>, std::string> stamps_;
  std::atomic<std::int64_t> versions_read_{0};
  std::set<std::string> reported_;                // Problems already logged.
  std::unique_ptr<server::PeriodicTask> poller_;  // Last: stops first.
};

}  // namespace radsearch::planner

#endif  // RADSEARCH_SERVER_PLANNER_MODEL_REGISTRY_H_
