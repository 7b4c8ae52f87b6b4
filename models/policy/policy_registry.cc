#include "models/policy/policy_registry.h"

#include <cmath>
#include <filesystem>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "models/nn/model_file.h"
#include "models/policy/bayes_policy.h"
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
              /*learns_background=*/true},
             [](const PolicyOptions& o) -> absl::StatusOr<std::unique_ptr<Policy>> {
               BayesPolicy::Options bo;
               if (o.distance_power) {
                 if (!(*o.distance_power >= 1.0)) {
                   return absl::InvalidArgumentError("bayes: distance_power must be at least 1");
                 }
                 bo.distance_power = *o.distance_power;
               }
               if (o.power_signal_ratio) bo.power_signal_ratio = *o.power_signal_ratio;
               if (o.lookahead) bo.lookahead = *o.lookahead;
               if (o.spread_weight) bo.spread_weight = *o.spread_weight;
               if (o.spread_signal_ratio) bo.spread_signal_ratio = *o.spread_signal_ratio;
               if (o.strong_spread_weight) bo.strong_spread_weight = *o.strong_spread_weight;
               if (o.revisit_penalty) bo.revisit_penalty = *o.revisit_penalty;
               if (o.narrow_peaks) bo.posterior.narrow_peaks = *o.narrow_peaks;
               if (o.intensity_levels) {
                 if (*o.intensity_levels < 2) {
                   return absl::InvalidArgumentError("bayes: intensity_levels must be at least 2");
                 }
                 bo.posterior.intensity_levels = *o.intensity_levels;
               }
               if (o.intensity_prior_power) {
                 if (!std::isfinite(*o.intensity_prior_power)) {
                   return absl::InvalidArgumentError(
                       "bayes: intensity_prior_power must be a finite number");
                 }
                 bo.posterior.intensity_prior_power = *o.intensity_prior_power;
               }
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
  r.Register(
      {"dqn", "the learned double-Q-network navigator (the paper's QL)",
       /*evaluation_only=*/false, /*uses_model=*/true, /*takes_intensity_range=*/false,
       /*learns_background=*/true},
      [](const PolicyOptions& o) -> absl::StatusOr<std::unique_ptr<Policy>> {
        std::shared_ptr<const nn::QNetwork> net = o.network;
        if (!net) {
          absl::StatusOr<nn::QNetwork> loaded =
              o.model_path.empty() ? LoadDefaultModel() : LoadModelPath(o.model_path);
          if (!loaded.ok()) return loaded.status();
          net = std::make_shared<const nn::QNetwork>(*std::move(loaded));
        }
        return std::unique_ptr<Policy>(std::make_unique<DqnPolicy>(
            std::move(net),
            static_cast<float>(o.revisit_penalty.value_or(DqnPolicy::kDefaultRevisitPenalty))));
      });
  r.Register({"gradient",
              "the paper's gradient search: softmax of the 4 directional gradients of the "
              "mean counts over temperature q (0.16 without walls, 0.35 with)"},
             [](const PolicyOptions& o) -> absl::StatusOr<std::unique_ptr<Policy>> {
               GradientPolicy::Options go;
               go.q = o.q;
               if (o.q && !(*o.q > 0.0)) {
                 return absl::InvalidArgumentError("q must be > 0");
               }
               return std::unique_ptr<Policy>(std::make_unique<GradientPolicy>(go));
             });
  for (int level = 1; level <= 3; ++level) {
    const UniformScanPolicy::Options so = UniformScanPolicy::PaperScan(level);
    r.Register({absl::StrCat("uniform", level),
                absl::StrCat("zig-zag scan, lanes ", so.lane_spacing,
                             " m apart (28, 37, 54 moves on the empty 10 x 10 area)")},
               [level](const PolicyOptions&) -> absl::StatusOr<std::unique_ptr<Policy>> {
                 return std::unique_ptr<Policy>(std::make_unique<UniformScanPolicy>(
                     absl::StrCat("uniform", level), UniformScanPolicy::PaperScan(level)));
               });
  }
  r.Register({"oracle", "walks a shortest path to the true source's node (evaluation only)",
              /*evaluation_only=*/true},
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
