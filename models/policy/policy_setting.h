// A navigator's own settings, by name: each policy lists the ones it takes (PolicyInfo::
// settings) and reads them in its own files; the registry and the tools pass them through.
#ifndef RADSEARCH_MODELS_POLICY_POLICY_SETTING_H_
#define RADSEARCH_MODELS_POLICY_POLICY_SETTING_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace radsearch {

struct PolicySetting {
  enum class Kind {
    kNumber,   // Any value in [min, max].
    kInteger,  // A whole number in [min, max].
    kFlag,     // Takes no value: given means on (1).
  };
  std::string name;  // As the tools spell its flag, without the dashes: "distance-power".
  std::string help;  // What it does and its default.
  Kind kind = Kind::kNumber;
  double min = 0.0;  // The range of a number or an integer, both ends included.
  double max = 0.0;
};

// The settings a search is given: value by name (1 for a flag).
using PolicySettings = std::map<std::string, double>;

// OK when every setting in `given` is one of `known` and within its range (finite, a whole
// number for an integer, 1 for a flag); else INVALID_ARGUMENT naming `policy` and, for an
// unknown name, the settings it takes.
absl::Status CheckSettings(const std::string& policy, const std::vector<PolicySetting>& known,
                           const PolicySettings& given);

// The value of setting `name` in `given`, or nullopt when it was not given.
std::optional<double> SettingOf(const PolicySettings& given, const std::string& name);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_POLICY_SETTING_H_
