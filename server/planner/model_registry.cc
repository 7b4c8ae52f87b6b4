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

int ModelRegistry::Refresh() {
  std::vector<std::string> problems;
  const std::vector<ModelVersion> on_disk = store_.List(&problems);
  for (const std::string& p : problems) {
    std::lock_guard<std::mutex> lock(mu_);
    if (reported_.insert(p).second) spdlog::error("model store: skipped {}", p);
  }
  int loaded = 0;
  bool changed = false;
  std::set<std::pair<std::string, int>> seen;
  for (const ModelVersion& v : on_disk) {
    const auto key = std::make_pair(v.name, v.version);
    seen.insert(key);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (models_.count(key) > 0) continue;
    }
    absl::StatusOr<nn::QNetwork> net = store_.Load(v);
    if (!net.ok()) {
      const std::string problem =
          absl::StrCat(v.name, "/", v.version, ": ", net.status().message());
      std::lock_guard<std::mutex> lock(mu_);
      if (reported_.insert(problem).second) spdlog::error("model store: skipped {}", problem);
      continue;
    }
    auto model = std::make_shared<LoadedModel>();
    model->version = v;
    model->network = std::make_shared<const nn::QNetwork>(*std::move(net));
    if (v.metadata.contains("layout_hashes") && v.metadata["layout_hashes"].is_array()) {
      for (const auto& h : v.metadata["layout_hashes"]) {
        if (h.is_string()) model->layout_hashes.insert(h.get<std::string>());
      }
    }
    spdlog::info("model {}/{} loaded ({} parameters{}{})", v.name, v.version,
                 model->network->param_count(), model->layout_hashes.empty() ? "" : ", layouts ",
                 absl::StrJoin(model->layout_hashes, ","));
    std::lock_guard<std::mutex> lock(mu_);
    models_[key] = std::move(model);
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
