// The JSON of the training configurations: a reader that refuses unknown keys, and the
// network architecture.
#ifndef RADSEARCH_MODELS_RL_CONFIG_JSON_H_
#define RADSEARCH_MODELS_RL_CONFIG_JSON_H_

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "models/nn/network_spec.h"

namespace radsearch::rl {

// Reads j[key] into *out when present; records the key as known.
class Reader {
 public:
  explicit Reader(const nlohmann::json& j) : j_(j) {}
  template <typename T>
  void Get(const char* key, T* out) {
    known_.insert(key);
    if (j_.contains(key)) *out = j_.at(key).get<T>();
  }
  void Known(const char* key) { known_.insert(key); }
  absl::Status Unknown(const std::string& where) const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!known_.count(it.key())) {
        return absl::InvalidArgumentError(absl::StrCat("unknown key '", where, it.key(), "'"));
      }
    }
    return absl::OkStatus();
  }

 private:
  const nlohmann::json& j_;
  std::set<std::string> known_;
};

// NetworkSpec as JSON: input_channels, input_height, input_width, convs [{filters,
// activation, pool}], dense [{units, activation}], num_actions, view ("whole_area" or
// "detector_window") and window_cell. Absent keys keep the defaults; SpecFromJson throws
// std::invalid_argument for an unknown view (and nlohmann's exceptions for wrong types).
nlohmann::json SpecToJson(const nn::NetworkSpec& s);
nn::NetworkSpec SpecFromJson(const nlohmann::json& j);

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_CONFIG_JSON_H_
