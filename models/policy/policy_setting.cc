#include "models/policy/policy_setting.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace radsearch {

absl::Status CheckSettings(const std::string& policy, const std::vector<PolicySetting>& known,
                           const PolicySettings& given) {
  for (const auto& [name, value] : given) {
    const PolicySetting* setting = nullptr;
    for (const PolicySetting& s : known) {
      if (s.name == name) setting = &s;
    }
    if (setting == nullptr) {
      std::vector<std::string> names;
      for (const PolicySetting& s : known) names.push_back(s.name);
      return absl::InvalidArgumentError(
          absl::StrCat("policy '", policy, "' takes no setting '", name, "'; ",
                       names.empty() ? "it takes none"
                                     : absl::StrCat("its settings: ", absl::StrJoin(names, ", "))));
    }
    switch (setting->kind) {
      case PolicySetting::Kind::kFlag:
        if (value != 1.0) {
          return absl::InvalidArgumentError(
              absl::StrCat(policy, ": ", name, " is a flag and takes no value, got ", value));
        }
        break;
      case PolicySetting::Kind::kInteger:
      case PolicySetting::Kind::kNumber:
        if (!(std::isfinite(value) && value >= setting->min && value <= setting->max) ||
            (setting->kind == PolicySetting::Kind::kInteger && value != std::floor(value))) {
          return absl::InvalidArgumentError(absl::StrCat(
              policy, ": ", name, " must be ",
              setting->kind == PolicySetting::Kind::kInteger ? "a whole number" : "a number",
              " in ", setting->min, "..", setting->max, ", got ", value));
        }
        break;
    }
  }
  return absl::OkStatus();
}

std::optional<double> SettingOf(const PolicySettings& given, const std::string& name) {
  auto it = given.find(name);
  if (it == given.end()) return std::nullopt;
  return it->second;
}

}  // namespace radsearch
