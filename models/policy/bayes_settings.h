// The `bayes` navigator's settings as the registry and the tools pass them (PolicySettings).
#ifndef RADSEARCH_MODELS_POLICY_BAYES_SETTINGS_H_
#define RADSEARCH_MODELS_POLICY_BAYES_SETTINGS_H_

#include <vector>

#include "models/policy/bayes_policy.h"
#include "models/policy/policy_setting.h"

namespace radsearch {

// Every setting BayesPolicy::Options takes by name, with its range and default.
std::vector<PolicySetting> BayesSettings();

// The default options with `given` applied; `given` must have passed CheckSettings against
// BayesSettings().
BayesPolicy::Options BayesOptionsFrom(const PolicySettings& given);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_BAYES_SETTINGS_H_
