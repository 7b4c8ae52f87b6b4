#include "models/policy/policy_registry.h"

#include <cmath>
#include <filesystem>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status_macros.h"
#include "models/nn/model_file.h"
#include "models/policy/bayes_policy.h"
#include "models/policy/bayes_settings.h"
#include "models/policy/dqn_policy.h"
#include "models/policy/gradient_policy.h"
#include "models/policy/oracle_policy.h"
#include "models/policy/uniform_policy.h"
#include "models/store/model_store.h"
#include "models/store/shipped_data.h"

namespace radsearch {
namespace {

PolicyRegistry MakeBuiltins() {
  PolicyRegistry r;
  r.Register({"bayes",
              "grid posterior over source position and intensity; moves to cut the "
              "posterior-expected shortest path to the source, looking one measurement "
              "ahead and preferring informative "
              "measurements while the signal is weak (no training)",
              /*evaluation_only=*/false, /*uses_model=*/false, /*takes_intensity_range=*/true,
              /*learns_background=*/true, BayesSettings(), /*heavy_decisions=*/true},
             [](const PolicyOptions& o) -> absl::StatusOr<std::unique_ptr<Policy>> {
               BayesPolicy::Options bo = BayesOptionsFrom(o.settings);
               if (o.min_intensity_cps) bo.posterior.min_intensity_cps = *o.min_intensity_cps;
               if (o.max_intensity_cps) bo.posterior.max_intensity_cps = *o.max_intensity_cps;
               const double lo = bo.posterior.min_intensity_cps;
               const double hi = bo.posterior.max_intensity_cps;
               if (!(lo > 0.0 && lo < hi && std::isfinite(hi))) {
                 return absl::InvalidArgumentError(absl::StrCat(
                     "bayes: the intensity range needs 0 < min < max cps, finite; got ", lo, " to ",
                     hi, " cps"));
               }
               return std::unique_ptr<Policy>(std::make_unique<BayesPolicy>(bo));
             });
  r.Register({"dqn",
              "the learned navigator: dqn-sites (any area up to 64 x 64, learned from bayes), or "
              "the paper's QL network dqn-10x10 by model name",
              /*evaluation_only=*/false, /*uses_model=*/true, /*takes_intensity_range=*/false,
              /*learns_background=*/true, DqnPolicy::Settings()},
             [](const PolicyOptions& o) -> absl::StatusOr<std::unique_ptr<Policy>> {
               std::shared_ptr<const nn::QNetwork> net = o.network;
               if (!net) {
                 absl::StatusOr<nn::QNetwork> loaded =
                     o.model_path.empty() ? LoadDefaultModel() : LoadModelPath(o.model_path);
                 if (!loaded.ok()) return loaded.status();
                 net = std::make_shared<const nn::QNetwork>(*std::move(loaded));
               }
               return std::unique_ptr<Policy>(std::make_unique<DqnPolicy>(
                   std::move(net), DqnPolicy::RevisitPenaltyFrom(o.settings)));
             });
  r.Register({"gradient",
              "the paper's gradient search: softmax of the 4 directional gradients of the "
              "mean counts over temperature q (0.16 without walls, 0.35 with)",
              /*evaluation_only=*/false, /*uses_model=*/false, /*takes_intensity_range=*/false,
              /*learns_background=*/false, GradientPolicy::Settings()},
             [](const PolicyOptions& o) -> absl::StatusOr<std::unique_ptr<Policy>> {
               return std::unique_ptr<Policy>(
                   std::make_unique<GradientPolicy>(GradientPolicy::OptionsFrom(o.settings)));
             });
  for (int level = 1; level <= 3; ++level) {
    const UniformScanPolicy::Options so = UniformScanPolicy::PaperScan(level);
    PolicyInfo info;
    info.name = absl::StrCat("uniform", level);
    info.description = absl::StrCat("zig-zag scan, lanes ", so.lane_spacing,
                                    " m apart (28, 37, 54 moves on the empty 10 x 10 area)");
    r.Register(std::move(info),
               [level](const PolicyOptions&) -> absl::StatusOr<std::unique_ptr<Policy>> {
                 return std::unique_ptr<Policy>(std::make_unique<UniformScanPolicy>(
                     absl::StrCat("uniform", level), UniformScanPolicy::PaperScan(level)));
               });
  }
  PolicyInfo oracle;
  oracle.name = "oracle";
  oracle.description = "walks a shortest path to the true source's node (evaluation only)";
  oracle.evaluation_only = true;
  r.Register(std::move(oracle),
             [](const PolicyOptions&) -> absl::StatusOr<std::unique_ptr<Policy>> {
               return std::unique_ptr<Policy>(std::make_unique<OraclePolicy>());
             });
  return r;
}

}  // namespace

std::string PretrainedStoreDir() { return ShippedDataDir("pretrained", RADSEARCH_PRETRAINED_DIR); }

absl::StatusOr<nn::QNetwork> LoadDefaultModel() {
  const ModelStore store(PretrainedStoreDir());
  absl::StatusOr<ModelVersion> v = store.Find(kDefaultModelName);
  if (!v.ok()) return v.status();
  return store.Load(*v);
}

absl::StatusOr<nn::QNetwork> LoadModelPath(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    // A store version folder: <store>/<name>/<version>.
    const std::filesystem::path dir = std::filesystem::path(path).lexically_normal();
    const std::filesystem::path p = dir.filename().empty() ? dir.parent_path() : dir;
    int version = 0;
    if (!absl::SimpleAtoi(p.filename().string(), &version)) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, " is not a model file or a store version folder"));
    }
    const ModelStore store(p.parent_path().parent_path().string());
    absl::StatusOr<ModelVersion> v = store.Find(p.parent_path().filename().string(), version);
    if (!v.ok()) return v.status();
    return store.Load(*v);
  }
  return nn::LoadModel(path);
}

const PolicyRegistry& PolicyRegistry::Global() {
  static const PolicyRegistry* registry = new PolicyRegistry(MakeBuiltins());
  return *registry;
}

void PolicyRegistry::Register(PolicyInfo info, PolicyFactory factory) {
  std::string name = info.name;
  entries_[name] = Entry{std::move(info), std::move(factory)};
}

absl::StatusOr<std::unique_ptr<Policy>> PolicyRegistry::Create(const std::string& name,
                                                               const PolicyOptions& options) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::vector<std::string> names;
    for (const auto& [n, e] : entries_) names.push_back(n);
    return absl::NotFoundError(
        absl::StrCat("unknown policy '", name, "'; known: ", absl::StrJoin(names, ", ")));
  }
  RADSEARCH_RETURN_IF_ERROR(CheckSettings(name, it->second.info.settings, options.settings));
  if ((options.min_intensity_cps || options.max_intensity_cps) &&
      !it->second.info.takes_intensity_range) {
    return absl::InvalidArgumentError(absl::StrCat("policy '", name,
                                                   "' takes no intensity range; policies that do: ",
                                                   NamesWith(&PolicyInfo::takes_intensity_range)));
  }
  return it->second.factory(options);
}

std::string PolicyRegistry::NamesWith(bool PolicyInfo::*flag) const {
  std::vector<std::string> names;
  for (const auto& [n, e] : entries_) {
    if (e.info.*flag) names.push_back(n);
  }
  return absl::StrJoin(names, ", ");
}

absl::Status PolicyRegistry::CheckBackgroundUncertainty(const std::string& name,
                                                        double uncertainty) const {
  const PolicyInfo* info = Find(name);
  if (uncertainty == 0.0 || info == nullptr || info->learns_background) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("policy '", name, "' takes the background as known; policies that learn it: ",
                   NamesWith(&PolicyInfo::learns_background)));
}

std::vector<PolicyInfo> PolicyRegistry::List() const {
  std::vector<PolicyInfo> out;
  for (const auto& [n, e] : entries_) out.push_back(e.info);
  return out;
}

std::string PolicyRegistry::ServedNames(std::optional<bool> uses_model) const {
  std::vector<std::string> names;
  for (const auto& [n, e] : entries_) {
    if (!e.info.evaluation_only && (!uses_model || e.info.uses_model == *uses_model)) {
      names.push_back(n);
    }
  }
  return absl::StrJoin(names, ", ");
}

}  // namespace radsearch
