#include "server/planner/model_registry.h"

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace radsearch::planner {

absl::StatusOr<std::unique_ptr<ModelRegistry>> ModelRegistry::Create(Options options) {
  struct stat st {};
  if (stat(options.store_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return absl::NotFoundError(
        absl::StrCat("model store '", options.store_dir, "' is not a readable folder"));
  }
  std::unique_ptr<ModelRegistry> registry(new ModelRegistry(std::move(options)));
  registry->Refresh();
  registry->poller_ = std::make_unique<server::PeriodicTask>(
      registry->options_.poll_seconds, [r = registry.get()] { r->Refresh(); });
  return registry;
}

ModelRegistry::ModelRegistry(Options options)
    : options_(std::move(options)), store_(options_.store_dir) {}

ModelRegistry::~ModelRegistry() { poller_.reset(); }

namespace {

// What a version's files look like from outside: a version whose stamp has not changed is
// not read again.
std::string StampOf(const std::string& dir) {
  std::string stamp;
  for (const char* file : {ModelStore::kWeightsFile, ModelStore::kMetadataFile}) {
    struct stat st {};
    if (stat((dir + "/" + file).c_str(), &st) == 0) {
      absl::StrAppend(&stamp, st.st_ino, ":", st.st_size, ":", st.st_mtim.tv_sec, ".",
                      st.st_mtim.tv_nsec, ";");
    } else {
      absl::StrAppend(&stamp, "missing;");
    }
  }
  return stamp;
}

}  // namespace

void ModelRegistry::Skip(const std::string& problem) {
  std::lock_guard<std::mutex> lock(mu_);
  if (reported_.insert(problem).second) spdlog::error("model store: skipped {}", problem);
}

absl::StatusOr<std::shared_ptr<LoadedModel>> ModelRegistry::Read(const ModelStore::VersionDir& d) {
  ++versions_read_;
  absl::StatusOr<ModelVersion> v = store_.ReadVersion(d.name, d.version);
  if (!v.ok()) return v.status();
  // A file from outside must never take the planner down: whatever it makes the loader
  // throw (std::bad_alloc, say) skips the version like any other fault.
  absl::StatusOr<nn::QNetwork> net = absl::InternalError("not loaded");
  try {
    net = store_.Load(*v);
  } catch (const std::exception& e) {
    net = absl::DataLossError(absl::StrCat(d.dir, ": cannot be loaded: ", e.what()));
  }
  if (!net.ok()) return net.status();
  auto model = std::make_shared<LoadedModel>();
  model->version = *std::move(v);
  model->network = std::make_shared<const nn::QNetwork>(*std::move(net));
  const nlohmann::json& m = model->version.metadata;
  if (m.contains("layout_hashes") && m["layout_hashes"].is_array()) {
    for (const auto& h : m["layout_hashes"]) {
      if (h.is_string()) model->layout_hashes.insert(h.get<std::string>());
    }
  }
  return model;
}

int ModelRegistry::Refresh() {
  int loaded = 0;
  bool changed = false;
  std::set<std::pair<std::string, int>> seen;
  for (const ModelStore::VersionDir& d : store_.VersionDirs()) {
    const auto key = std::make_pair(d.name, d.version);
    seen.insert(key);
    const std::string stamp = StampOf(d.dir);
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto it = stamps_.find(key);
      if (it != stamps_.end() && it->second == stamp) continue;  // Read before, unchanged.
      stamps_[key] = stamp;
      // A version's files never change once published: one that did is read again, and
      // dropped if it no longer holds (sessions that pinned it keep their copy).
      if (models_.erase(key) > 0) changed = true;
    }
    absl::StatusOr<std::shared_ptr<LoadedModel>> model = Read(d);
    if (!model.ok()) {
      Skip(std::string(model.status().message()));
      continue;
    }
    spdlog::info("model {}/{} loaded ({} parameters{}{})", d.name, d.version,
                 (*model)->network->param_count(),
                 (*model)->layout_hashes.empty() ? "" : ", layouts ",
                 absl::StrJoin((*model)->layout_hashes, ","));
    std::lock_guard<std::mutex> lock(mu_);
    models_[key] = *std::move(model);
    ++loaded;
    changed = true;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = models_.begin(); it != models_.end();) {
      if (seen.count(it->first) == 0) {
        spdlog::warn("model {}/{} is gone from the store; running sessions keep it",
                     it->first.first, it->first.second);
        it = models_.erase(it);
        changed = true;
      } else {
        ++it;
      }
    }
    for (auto it = stamps_.begin(); it != stamps_.end();) {
      it = seen.count(it->first) == 0 ? stamps_.erase(it) : std::next(it);
    }
  }
  if (changed && options_.on_change) options_.on_change();
  return loaded;
}

absl::StatusOr<std::shared_ptr<const LoadedModel>> ModelRegistry::Resolve(const std::string& name,
                                                                          int version,
                                                                          const Area& area) const {
  const std::string chosen = name.empty() ? options_.default_model : name;
  if (version != 0) return Get(chosen, version);
  std::lock_guard<std::mutex> lock(mu_);
  return PickLocked(chosen, /*any_model_tagged=*/name.empty(), area.Hash());
}

absl::StatusOr<std::shared_ptr<const LoadedModel>> ModelRegistry::Default() const {
  std::lock_guard<std::mutex> lock(mu_);
  return PickLocked(options_.default_model, false, "");
}

namespace {

// Whether a version may be chosen by its layout tags: one put in the store by other means
// (no "published_by"), or one a job of an operator or admin published.
bool TrustedForTags(const LoadedModel& model) {
  const nlohmann::json& m = model.version.metadata;
  if (!m.contains("published_by")) return true;
  const nlohmann::json& by = m["published_by"];
  if (!by.is_object() || !by.contains("role") || !by["role"].is_string()) return false;
  const std::string role = by["role"].get<std::string>();
  return role == "operator" || role == "admin";
}

}  // namespace

absl::StatusOr<std::shared_ptr<const LoadedModel>> ModelRegistry::PickLocked(
    const std::string& chosen, bool any_model_tagged, const std::string& hash) const {
  std::shared_ptr<const LoadedModel> tagged;    // Tagged with this area: any model if
                                                // none is named, else the named one.
  std::shared_ptr<const LoadedModel> untagged;  // The chosen model's newest general version.
  std::shared_ptr<const LoadedModel> newest;    // The chosen model's newest version.
  for (const auto& [key, model] : models_) {
    const bool mine = key.first == chosen;
    if (!hash.empty() && model->layout_hashes.count(hash) > 0 && (any_model_tagged || mine) &&
        TrustedForTags(*model)) {
      const std::string created = model->version.metadata.value("created", "");
      if (!tagged || created >= tagged->version.metadata.value("created", "")) tagged = model;
    }
    if (!mine) continue;
    newest = model;  // models_ is ordered by version.
    if (model->layout_hashes.empty()) untagged = model;
  }
  if (tagged) return tagged;
  if (untagged) return untagged;
  if (newest) return newest;
  return absl::NotFoundError(absl::StrCat("no model '", chosen, "' in the store"));
}

absl::StatusOr<std::shared_ptr<const LoadedModel>> ModelRegistry::Get(const std::string& name,
                                                                      int version) const {
  if (version < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("version must be >= 0 (0 = the newest), got ", version));
  }
  std::lock_guard<std::mutex> lock(mu_);
  std::shared_ptr<const LoadedModel> found;
  std::vector<std::string> versions;
  for (const auto& [key, model] : models_) {
    if (key.first != name) continue;
    versions.push_back(std::to_string(key.second));
    if (version == 0 || key.second == version) found = model;
  }
  if (found) return found;
  if (versions.empty()) {
    return absl::NotFoundError(absl::StrCat("no model '", name, "' in the store"));
  }
  return absl::NotFoundError(absl::StrCat("model '", name, "' has no version ", version,
                                          " (loaded: ", absl::StrJoin(versions, ", "), ")"));
}

std::vector<std::shared_ptr<const LoadedModel>> ModelRegistry::List() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<const LoadedModel>> out;
  for (const auto& [key, model] : models_) out.push_back(model);
  return out;
}

bool ModelRegistry::empty() const {
  std::lock_guard<std::mutex> lock(mu_);
  return models_.empty();
}

}  // namespace radsearch::planner
