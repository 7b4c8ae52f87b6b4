// Policies registered by name, as the API and the tools name them.
#ifndef RADSEARCH_MODELS_POLICY_POLICY_REGISTRY_H_
#define RADSEARCH_MODELS_POLICY_POLICY_REGISTRY_H_

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/q_network.h"
#include "models/policy/policy.h"
#include "models/policy/policy_setting.h"

namespace radsearch {

// Construction parameters of a policy.
struct PolicyOptions {
  // The policy's own settings by name (PolicyInfo::settings; a name it does not take is
  // INVALID_ARGUMENT). Each policy reads them in its own files.
  PolicySettings settings;
  // What is known of the source's strength, cps, for a policy that models it
  // (PolicyInfo::takes_intensity_range; another refuses it): bayes plans with it. Unset = the
  // policy's default. Needs 0 < min < max.
  std::optional<double> min_intensity_cps;
  std::optional<double> max_intensity_cps;
  // The dqn policy's network: `network` when set, else `model_path` (a model file or a
  // store version folder), else the newest shipped kDefaultModelName.
  std::shared_ptr<const nn::QNetwork> network;
  std::string model_path;
};

// The shipped model store (models/pretrained) and its default model: the detector-window
// navigator of any area up to 64 x 64 (docs/navigator.md). The paper's whole-area network,
// which searches areas of at most 10 x 10, ships beside it as kPaperModelName.
inline constexpr char kDefaultModelName[] = "dqn-sites";
inline constexpr char kPaperModelName[] = "dqn-10x10";
std::string PretrainedStoreDir();
absl::StatusOr<nn::QNetwork> LoadDefaultModel();
// A model file (.rsqn) or a store version folder (<store>/<name>/<version>).
absl::StatusOr<nn::QNetwork> LoadModelPath(const std::string& path);

using PolicyFactory = std::function<absl::StatusOr<std::unique_ptr<Policy>>(const PolicyOptions&)>;

struct PolicyInfo {
  std::string name;
  std::string description;
  bool evaluation_only = false;  // Needs the true source (never served to live sessions).
  bool uses_model = false;       // Runs a trained network (PolicyOptions::network).
  // Models the source's intensity and takes PolicyOptions::min/max_intensity_cps.
  bool takes_intensity_range = false;
  // Learns the background from the counts where it is uncertain
  // (SearchSetup::background_uncertainty); other policies take it as known. (dqn: only with
  // a model that reads the source plane; its Reset refuses an uncertainty for another.)
  bool learns_background = false;
  // (Whether a search keeps a posterior is Policy::KeepsPosterior: for dqn it depends on
  // the model.)
  std::vector<PolicySetting> settings;  // The settings it takes (PolicyOptions::settings).
  // Its decisions plan over a posterior and cost milliseconds a move on large areas (bayes:
  // about 3 on an empty 64 x 64): a planner runs them apart from the cheap ones.
  bool heavy_decisions = false;
};

// Thread-safe after start-up: registration happens in Global()'s first call.
class PolicyRegistry {
 public:
  // The registry with every built-in policy.
  static const PolicyRegistry& Global();

  // Creates a fresh instance; NOT_FOUND names the known policies. A setting the policy does
  // not take or out of its range, and an intensity range for a policy that takes none, are
  // INVALID_ARGUMENT.
  absl::StatusOr<std::unique_ptr<Policy>> Create(const std::string& name,
                                                 const PolicyOptions& options = {}) const;

  // OK unless `uncertainty` (SearchSetup::background_uncertainty) is above 0 for a known
  // policy that takes the background as known: INVALID_ARGUMENT naming those that learn it.
  absl::Status CheckBackgroundUncertainty(const std::string& name, double uncertainty) const;

  std::vector<PolicyInfo> List() const;
  // The policies a live session may use (not evaluation_only), as "a, b, c": all of them, or
  // only those that do (true) or do not (false) run a trained model.
  std::string ServedNames(std::optional<bool> uses_model = std::nullopt) const;
  bool Contains(const std::string& name) const { return entries_.count(name) > 0; }
  // The description of `name`, or null for an unknown policy.
  const PolicyInfo* Find(const std::string& name) const {
    auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : &it->second.info;
  }

  void Register(PolicyInfo info, PolicyFactory factory);

 private:
  // The registered names whose info has `flag` set, comma-separated.
  std::string NamesWith(bool PolicyInfo::*flag) const;
  struct Entry {
    PolicyInfo info;
    PolicyFactory factory;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_POLICY_REGISTRY_H_
