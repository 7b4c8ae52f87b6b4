#include "models/rl/config_json.h"

#include <stdexcept>

namespace radsearch::rl {

nlohmann::json SpecToJson(const nn::NetworkSpec& s) {
  using nlohmann::json;
  json convs = json::array();
  for (const nn::ConvSpec& c : s.convs) {
    convs.push_back(
        {{"filters", c.filters}, {"activation", static_cast<int>(c.activation)}, {"pool", c.pool}});
  }
  json dense = json::array();
  for (const nn::DenseSpec& d : s.dense) {
    dense.push_back({{"units", d.units}, {"activation", static_cast<int>(d.activation)}});
  }
  return {{"input_channels", s.input_channels},
          {"input_height", s.input_height},
          {"input_width", s.input_width},
          {"convs", convs},
          {"dense", dense},
          {"num_actions", s.num_actions},
          {"view", s.view == nn::InputView::kDetectorWindow ? "detector_window" : "whole_area"},
          {"window_cell", s.window_cell},
          {"move_features", s.move_features}};
}

nn::NetworkSpec SpecFromJson(const nlohmann::json& j) {
  using nlohmann::json;
  nn::NetworkSpec s;
  s.input_channels = j.value("input_channels", s.input_channels);
  s.input_height = j.value("input_height", s.input_height);
  s.input_width = j.value("input_width", s.input_width);
  s.num_actions = j.value("num_actions", s.num_actions);
  const std::string view = j.value("view", std::string("whole_area"));
  if (view == "detector_window") {
    s.view = nn::InputView::kDetectorWindow;
  } else if (view != "whole_area") {
    throw std::invalid_argument("network.view must be whole_area or detector_window");
  }
  s.window_cell = j.value("window_cell", s.window_cell);
  s.move_features = j.value("move_features", s.move_features);
  if (j.contains("convs")) {
    s.convs.clear();
    for (const json& c : j.at("convs")) {
      s.convs.push_back({c.value("filters", 8),
                         static_cast<nn::Activation>(c.value("activation", 1)),
                         c.value("pool", false)});
    }
  }
  if (j.contains("dense")) {
    s.dense.clear();
    for (const json& d : j.at("dense")) {
      s.dense.push_back(
          {d.value("units", 16), static_cast<nn::Activation>(d.value("activation", 2))});
    }
  }
  return s;
}

}  // namespace radsearch::rl
