#include "models/rl/train_config.h"

#include <fstream>
#include <set>

#include "absl/strings/str_cat.h"
#include "models/estimate/source_plane.h"
#include "models/rl/config_json.h"
#include "models/sim/search_state.h"

namespace radsearch::rl {

using nlohmann::json;

absl::StatusOr<TrainConfig> TrainConfig::FromJson(const json& j) {
  if (!j.is_object()) return absl::InvalidArgumentError("training config must be a JSON object");
  TrainConfig c;
  try {
    Reader r(j);
    r.Get("seed", &c.seed);
    r.Get("episodes", &c.episodes);
    r.Get("gamma", &c.gamma);
    r.Get("batch_size", &c.batch_size);
    r.Get("learning_rate", &c.learning_rate);
    r.Get("adam_beta1", &c.adam_beta1);
    r.Get("adam_beta2", &c.adam_beta2);
    r.Get("adam_epsilon", &c.adam_epsilon);
    r.Get("huber_delta", &c.huber_delta);
    r.Get("l2_scale", &c.l2_scale);
    r.Get("target_update_steps", &c.target_update_steps);
    r.Get("train_every_steps", &c.train_every_steps);
    r.Get("n_step", &c.n_step);
    r.Get("mask_invalid_moves", &c.mask_invalid_moves);
    r.Get("replay_capacity", &c.replay_capacity);
    r.Get("learning_starts", &c.learning_starts);
    r.Get("epsilon_start", &c.epsilon_start);
    r.Get("epsilon_end", &c.epsilon_end);
    r.Get("epsilon_decay_steps", &c.epsilon_decay_steps);
    r.Get("max_steps", &c.max_steps);
    r.Get("background_cps", &c.background_cps);
    r.Get("dwell_seconds", &c.dwell_seconds);
    r.Get("layout_share", &c.layout_share);
    r.Get("eval_every_episodes", &c.eval_every_episodes);
    r.Get("eval_episodes", &c.eval_episodes);
    r.Get("eval_epsilon", &c.eval_epsilon);
    r.Get("validate_every_episodes", &c.validate_every_episodes);
    r.Get("validation_searches", &c.validation_searches);
    r.Get("validation_intensity_cps", &c.validation_intensity_cps);
    r.Get("checkpoint_every_episodes", &c.checkpoint_every_episodes);
    r.Get("threads", &c.threads);
    r.Known("comment");
    r.Known("scenario");
    r.Known("network");
    r.Known("layouts");
    if (j.contains("scenario")) {
      const json& s = j.at("scenario");
      Reader rs(s);
      TrainingScenarioOptions& o = c.scenario;
      rs.Get("width", &o.width);
      rs.Get("height", &o.height);
      rs.Get("min_intensity_cps", &o.min_intensity_cps);
      rs.Get("max_intensity_cps", &o.max_intensity_cps);
      rs.Get("log_uniform_intensity", &o.log_uniform_intensity);
      rs.Get("min_wall_offset", &o.min_wall_offset);
      rs.Get("max_wall_offset", &o.max_wall_offset);
      rs.Get("min_wall_length", &o.min_wall_length);
      rs.Get("max_wall_length", &o.max_wall_length);
      rs.Get("wall_probability", &o.wall_probability);
      if (absl::Status st = rs.Unknown("scenario."); !st.ok()) return st;
    }
    if (j.contains("network")) c.network = SpecFromJson(j.at("network"));
    if (j.contains("layouts")) {
      for (const json& l : j.at("layouts")) {
        absl::StatusOr<Area> a = Area::FromLayoutText(l.get<std::string>());
        if (!a.ok())
          return absl::InvalidArgumentError(absl::StrCat("layouts: ", a.status().message()));
        c.layouts.push_back(*a);
      }
    }
    if (absl::Status st = r.Unknown(""); !st.ok()) return st;
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("training config: ", e.what()));
  } catch (const std::invalid_argument& e) {
    return absl::InvalidArgumentError(absl::StrCat("training config: ", e.what()));
  }
  if (absl::Status st = c.Validate(); !st.ok()) return st;
  return c;
}

absl::StatusOr<TrainConfig> TrainConfig::FromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read training config ", path));
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
  if (j.is_discarded()) return absl::InvalidArgumentError(absl::StrCat(path, ": not valid JSON"));
  absl::StatusOr<TrainConfig> c = FromJson(j);
  if (!c.ok()) return absl::InvalidArgumentError(absl::StrCat(path, ": ", c.status().message()));
  return c;
}

json TrainConfig::ToJson() const {
  json layouts_json = json::array();
  for (const Area& a : layouts) layouts_json.push_back(a.ToLayoutText());
  const TrainingScenarioOptions& o = scenario;
  return {{"seed", seed},
          {"episodes", episodes},
          {"gamma", gamma},
          {"batch_size", batch_size},
          {"learning_rate", learning_rate},
          {"adam_beta1", adam_beta1},
          {"adam_beta2", adam_beta2},
          {"adam_epsilon", adam_epsilon},
          {"huber_delta", huber_delta},
          {"l2_scale", l2_scale},
          {"target_update_steps", target_update_steps},
          {"train_every_steps", train_every_steps},
          {"n_step", n_step},
          {"mask_invalid_moves", mask_invalid_moves},
          {"replay_capacity", replay_capacity},
          {"learning_starts", learning_starts},
          {"epsilon_start", epsilon_start},
          {"epsilon_end", epsilon_end},
          {"epsilon_decay_steps", epsilon_decay_steps},
          {"max_steps", max_steps},
          {"background_cps", background_cps},
          {"dwell_seconds", dwell_seconds},
          {"scenario",
           {{"width", o.width},
            {"height", o.height},
            {"min_intensity_cps", o.min_intensity_cps},
            {"max_intensity_cps", o.max_intensity_cps},
            {"log_uniform_intensity", o.log_uniform_intensity},
            {"min_wall_offset", o.min_wall_offset},
            {"max_wall_offset", o.max_wall_offset},
            {"min_wall_length", o.min_wall_length},
            {"max_wall_length", o.max_wall_length},
            {"wall_probability", o.wall_probability}}},
          {"layouts", layouts_json},
          {"layout_share", layout_share},
          {"network", SpecToJson(network)},
          {"eval_every_episodes", eval_every_episodes},
          {"eval_episodes", eval_episodes},
          {"eval_epsilon", eval_epsilon},
          {"validate_every_episodes", validate_every_episodes},
          {"validation_searches", validation_searches},
          {"validation_intensity_cps", validation_intensity_cps},
          {"checkpoint_every_episodes", checkpoint_every_episodes},
          {"threads", threads}};
}

SearchEnvOptions TrainConfig::EnvOptions() const {
  SearchEnvOptions o;
  o.background_cps = background_cps;
  o.dwell_seconds = dwell_seconds;
  o.max_steps = max_steps;
  return o;
}

absl::Status TrainConfig::Validate() const {
  auto bad = [](const std::string& m) {
    return absl::InvalidArgumentError("training config: " + m);
  };
  if (episodes < 1) return bad("episodes must be >= 1");
  if (!(gamma >= 0.0 && gamma <= 1.0)) return bad("gamma must be in [0, 1]");
  if (batch_size < 1 || batch_size > 4096) return bad("batch_size must be 1..4096");
  if (!(learning_rate > 0.0f)) return bad("learning_rate must be > 0");
  if (!(huber_delta > 0.0f)) return bad("huber_delta must be > 0");
  if (l2_scale < 0.0f) return bad("l2_scale must be >= 0");
  if (target_update_steps < 1 || train_every_steps < 1) return bad("step periods must be >= 1");
  if (n_step < 1 || n_step > 100) return bad("n_step must be 1..100");
  if (replay_capacity < 100) return bad("replay_capacity must be >= 100");
  if (learning_starts < batch_size) return bad("learning_starts must be >= batch_size");
  if (max_steps < 1 || max_steps > 65535) return bad("max_steps must be 1..65535");
  if (!(background_cps > 0.0) || !(dwell_seconds > 0.0))
    return bad("background and dwell must be > 0");
  if (scenario.width + 2 > network.input_width || scenario.height + 2 > network.input_height) {
    return bad("the scenario area (+2 border) is larger than the network input");
  }
  for (const Area& a : layouts) {
    if (a.width() > network.max_area_width() || a.height() > network.max_area_height()) {
      return bad("a layout (+2 border) is larger than the network input");
    }
  }
  if (!(layout_share >= 0.0 && layout_share <= 1.0)) return bad("layout_share must be in [0, 1]");
  if (layout_share > 0.0 && layouts.empty()) return bad("layout_share > 0 needs layouts");
  if (eval_every_episodes < 1 || validate_every_episodes < 1 || checkpoint_every_episodes < 1) {
    return bad("evaluation and checkpoint periods must be >= 1");
  }
  if (threads < 1 || threads > 64) return bad("threads must be 1..64");
  if (network.view != nn::InputView::kWholeArea) {
    return bad(
        "double DQN trains whole-area networks; a detector-window network trains by "
        "imitation (ImitationConfig, radsearch-train --imitation)");
  }
  if (!NetworkPlanesSupported(network.input_channels)) {
    return bad(
        "network input_channels must be 3 (the paper's planes), 4 (+ log rate) or 5 (+ source "
        "plane)");
  }
  return network.Validate();
}

}  // namespace radsearch::rl
