// Versioned models on disk: <root>/<model>/<version>/{model.rsqn, metadata.json}.
#ifndef RADSEARCH_MODELS_STORE_MODEL_STORE_H_
#define RADSEARCH_MODELS_STORE_MODEL_STORE_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/q_network.h"

namespace radsearch {

// What a model name may be: a folder name that no path, shell or command line misreads.
inline constexpr char kModelNameRule[] =
    "[A-Za-z0-9._-]{1,64}, starting with a letter, digit or '_'";

struct ModelVersion {
  std::string name;
  int version = 0;
  std::string dir;          // <root>/<name>/<version>
  nlohmann::json metadata;  // metadata.json as written by Publish.
};

// A folder of models. Versions are increasing integers; a version is visible only once
// complete: Publish writes a hidden temporary folder, fsyncs it and renames it into place.
// A version whose metadata is unreadable or whose weights fail their checksum is skipped
// (reported through `problems`) and never loaded. Thread-safe: no state beyond the root.
class ModelStore {
 public:
  static constexpr char kWeightsFile[] = "model.rsqn";
  static constexpr char kMetadataFile[] = "metadata.json";

  explicit ModelStore(std::string root) : root_(std::move(root)) {}
  const std::string& root() const { return root_; }

  // Every valid version of every model, by name then version. Each skipped version adds
  // a line to `problems` (when given).
  std::vector<ModelVersion> List(std::vector<std::string>* problems = nullptr) const;

  // The given version, or the newest valid one for version 0 (only that model's folder is
  // read). NOT_FOUND says which versions were skipped and why, naming files relative to the
  // store ("<store>/..."): the message may reach a client.
  absl::StatusOr<ModelVersion> Find(const std::string& name, int version = 0) const;

  // Loads and verifies the weights (checksum in the metadata, then the file's own). Sizes
  // are checked before anything is allocated: a weights file longer than kMaxWeightsBytes
  // or a header claiming more than nn::NetworkSpec::kMaxParams is refused.
  absl::StatusOr<nn::QNetwork> Load(const ModelVersion& version) const;

  // The longest files a version may have.
  static constexpr std::uint64_t kMaxWeightsBytes =
      nn::NetworkSpec::kMaxParams * sizeof(float) + (64 << 10);
  static constexpr std::uint64_t kMaxMetadataBytes = 16 << 20;

  // Where a version lives, with nothing read.
  struct VersionDir {
    std::string name;
    int version = 0;
    std::string dir;
  };
  // Every version folder of every model, by name then version, without reading or checking
  // them: for a caller that reads only those it has not seen (ModelRegistry's poll).
  std::vector<VersionDir> VersionDirs() const;
  // The version's metadata, unchecked weights (ValidVersion does both). DATA_LOSS.
  absl::StatusOr<ModelVersion> ReadVersion(const std::string& name, int version) const;

  // Writes `net` with `metadata` (name, version, created, architecture and checksum are
  // added) as the next version of `name`, and returns it.
  absl::StatusOr<ModelVersion> Publish(const std::string& name, const nn::QNetwork& net,
                                       nlohmann::json metadata) const;

  // Removes the temporary folders of publishes (kPublishingPrefix) and removals
  // (kRemovingPrefix) that never finished (a crash halfway) and were last written at least
  // `min_age` ago, so that one in progress in another process is left alone. Returns how
  // many it removed.
  static constexpr char kPublishingPrefix[] = ".publishing-";
  static constexpr char kRemovingPrefix[] = ".removing-";
  int RemoveUnfinishedPublishes(std::chrono::seconds min_age = std::chrono::seconds(60)) const;

  // The retention rule: of `name`'s versions tagged with layouts (fine-tunes: a non-empty
  // "layout_hashes"), all but the newest `keep` are removed; untagged (general) versions are
  // never removed. A version is renamed out of sight first, then deleted. Returns how many
  // went. Planners drop them at their next poll; sessions that pinned one keep it.
  int PruneTaggedVersions(const std::string& name, int keep) const;

  // Whether `name` keeps to kModelNameRule.
  static bool ValidName(const std::string& name);

 private:
  // ReadVersion, then the weights' checksums.
  absl::StatusOr<ModelVersion> ValidVersion(const std::string& name, int version) const;
  std::vector<int> VersionNumbers(const std::string& name) const;  // Sorted, on disk.
  std::string root_;
};

// The store's timestamps ("created"): now in UTC, ISO 8601 to the second.
std::string NowIso8601();

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_STORE_MODEL_STORE_H_
