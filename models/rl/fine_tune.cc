#include "models/rl/fine_tune.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "models/eval/evaluator.h"
#include "models/eval/machine.h"
#include "models/nn/binary_io.h"
#include "models/nn/model_file.h"
#include "models/sim/scenarios.h"

namespace radsearch::rl {

TrainConfig FineTuneRecipe() {
  TrainConfig c;
  c.seed = 11;
  c.episodes = 6000;
  c.n_step = 3;
  c.mask_invalid_moves = true;
  c.l2_scale = 1e-4f;
  c.target_update_steps = 500;
  c.replay_capacity = 200000;
  c.learning_starts = 2000;
  c.epsilon_start = 0.2;
  c.epsilon_end = 0.05;
  c.epsilon_decay_steps = 50000;
  c.scenario.min_intensity_cps = 200;
  c.scenario.max_intensity_cps = 20000;
  c.scenario.log_uniform_intensity = true;
  c.scenario.wall_probability = 0.8;
  c.layout_share = 0.5;
  c.validate_every_episodes = 1000;
  c.checkpoint_every_episodes = 1000;
  return c;
}

ImitationConfig WindowFineTuneRecipe() {
  ImitationConfig c;
  c.seed = 11;
  c.episodes_per_round = 16;
  c.teacher_share_first = 0.5;
  c.teacher_share_last = 0.2;
  c.updates_per_round = 200;
  c.learning_rate = 3e-4f;
  c.validation_searches = 16;
  c.scenarios.sizes = {10, 16, 24, 32};  // Keeps the general share cheap beside the layouts.
  c.scenarios.layout_share = 0.7;
  return c;
}

absl::StatusOr<TrainConfig> FineTuneRecipeFromFile(const std::string& path) {
  absl::StatusOr<std::string> text = nn::ReadFile(path);
  if (!text.ok()) return text.status();
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return absl::InvalidArgumentError(absl::StrCat(path, ": not a JSON object"));
  if (j.contains("layouts")) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": a fine-tuning recipe has no \"layouts\" (each job brings its own)"));
  }
  // Validated with a stand-in layout, which is then dropped.
  j["layouts"] = nlohmann::json::array({Area::Empty(10, 10).ToLayoutText()});
  absl::StatusOr<TrainConfig> c = TrainConfig::FromJson(j);
  if (!c.ok()) return absl::InvalidArgumentError(absl::StrCat(path, ": ", c.status().message()));
  c->layouts.clear();
  return c;
}

namespace {

struct Base {
  ModelVersion version;
  nn::QNetwork network;
};

absl::StatusOr<Base> LoadBase(const FineTuneOptions& o) {
  const ModelStore store(o.store_dir);
  absl::StatusOr<ModelVersion> v = store.Find(o.base_model, o.base_version);
  if (!v.ok()) return v.status();
  absl::StatusOr<nn::QNetwork> net = store.Load(*v);
  if (!net.ok()) return net.status();
  return Base{*std::move(v), *std::move(net)};
}

absl::Status CheckOptions(const FineTuneOptions& o, const nn::QNetwork& net) {
  if (o.layouts.empty()) return absl::InvalidArgumentError("no layouts to fine-tune on");
  if (o.episodes < 1 || o.episodes > kMaxFineTuneEpisodes) {
    return absl::InvalidArgumentError(
        absl::StrCat("episodes must be in 1..", kMaxFineTuneEpisodes, ", got ", o.episodes));
  }
  const std::string out = o.output_model.empty() ? o.base_model : o.output_model;
  if (!ModelStore::ValidName(out)) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", out, "' is not a model name (", kModelNameRule, ")"));
  }
  const int max_w = net.spec().max_area_width();
  const int max_h = net.spec().max_area_height();
  for (size_t i = 0; i < o.layouts.size(); ++i) {
    if (o.layouts[i].width() > max_w || o.layouts[i].height() > max_h) {
      return absl::InvalidArgumentError(
          absl::StrCat("layout ", i + 1, " is ", o.layouts[i].width(), " x ", o.layouts[i].height(),
                       " nodes but the base network takes at most ", max_w, " x ", max_h));
    }
  }
  return absl::OkStatus();
}

nlohmann::json Figures(const EvaluationSummary& s) {
  return {{"mean_steps", s.mean_steps}, {"failure_rate", s.failure_rate}};
}

// Base vs tuned with the same seeded searches.
nlohmann::json Compare(const FineTuneOptions& o, const std::shared_ptr<const nn::QNetwork>& base,
                       const std::shared_ptr<const nn::QNetwork>& tuned) {
  nlohmann::json rows = nlohmann::json::array();
  auto row = [&](const std::string& name, const Area& area, const ScenarioGenerator& scenarios) {
    nlohmann::json r = {{"layout", name},
                        {"hash", area.Hash()},
                        {"searches", o.eval_searches},
                        {"intensity", o.eval_intensity_cps},
                        {"seed", 1}};
    for (const auto& [key, net] :
         {std::make_pair("base", base), std::make_pair("tuned", tuned),
          std::make_pair("bayes", std::shared_ptr<const nn::QNetwork>())}) {
      EvaluationOptions eo;
      eo.policy = net ? "dqn" : "bayes";
      eo.policy_options.network = net;
      eo.episodes = o.eval_searches;
      eo.threads = o.threads;
      absl::StatusOr<EvaluationSummary> s = Evaluate(scenarios, eo);
      if (s.ok()) {
        r[key] = Figures(*s);
        r["mean_oracle_steps"] = s->mean_oracle_steps;
      }
    }
    rows.push_back(r);
  };
  TrainingScenarioOptions so;
  so.min_intensity_cps = so.max_intensity_cps = o.eval_intensity_cps;
  for (size_t i = 0; i < o.layouts.size(); ++i) {
    const MixedScenarios scenarios(so, {o.layouts[i]}, 1.0);
    row(absl::StrCat("submitted-", i + 1), o.layouts[i], scenarios);
  }
  const Area empty = Area::Empty(10, 10);
  if (base->spec().max_area_width() >= 10 && base->spec().max_area_height() >= 10) {
    row("empty", empty, TestScenarios(empty, {0, 0}, o.eval_intensity_cps));
  }
  return rows;
}

// What a training run left for the publish.
struct Trained {
  nlohmann::json config;
  std::int64_t episodes = 0;
  double wall_seconds = 0.0;
};

absl::StatusOr<Trained> TrainDoubleDqn(const FineTuneOptions& o, const nn::QNetwork& base) {
  DoubleDqnTrainer::Options to;
  to.config = o.recipe;
  to.config.episodes = o.episodes;
  if (o.seed != 0) to.config.seed = o.seed;
  to.config.layouts = o.layouts;
  to.config.threads = o.threads;
  to.config.network = base.spec();
  to.out_dir = o.work_dir;
  to.resume = o.resume;
  to.base = base;
  to.progress = o.progress;
  to.should_stop = o.should_stop;
  absl::StatusOr<std::unique_ptr<DoubleDqnTrainer>> trainer = DoubleDqnTrainer::Create(to);
  if (!trainer.ok()) return trainer.status();
  if (absl::Status s = (*trainer)->Run(); !s.ok()) return s;
  const TrainProgress& p = (*trainer)->progress();
  return Trained{to.config.ToJson(), p.episode, p.wall_seconds};
}

absl::StatusOr<Trained> TrainByImitation(const FineTuneOptions& o, const nn::QNetwork& base) {
  ImitationTrainer::Options to;
  to.config = o.window_recipe;
  const int per_round = to.config.episodes_per_round;
  to.config.rounds =
      static_cast<int>(std::min<std::int64_t>(100000, (o.episodes + per_round - 1) / per_round));
  if (o.seed != 0) to.config.seed = o.seed;
  to.config.scenarios.layouts = o.layouts;
  to.config.threads = o.threads;
  to.config.network = base.spec();
  to.out_dir = o.work_dir;
  to.resume = o.resume;
  to.base = base;
  to.should_stop = o.should_stop;
  if (o.progress) {
    // Reported as a trainer's progress: episodes are the searches played.
    to.progress = [&o, per_round](const ImitationProgress& p) {
      TrainProgress t;
      t.episode = p.episodes;
      t.total_episodes = static_cast<std::int64_t>(p.rounds) * per_round;
      t.updates = p.updates;
      t.replay_size = p.samples;
      t.loss = p.loss;
      t.wall_seconds = p.wall_seconds;
      t.eta_seconds = p.eta_seconds;
      t.validation = ValidationStats{0, p.validation_steps, p.validation_failures, 0.0};
      t.best_validation_steps = p.best_validation_steps;
      t.done = p.done;
      o.progress(t);
    };
  }
  absl::StatusOr<std::unique_ptr<ImitationTrainer>> trainer = ImitationTrainer::Create(to);
  if (!trainer.ok()) return trainer.status();
  if (absl::Status s = (*trainer)->Run(); !s.ok()) return s;
  const ImitationProgress& p = (*trainer)->progress();
  return Trained{to.config.ToJson(), p.episodes, p.wall_seconds};
}

}  // namespace

absl::StatusOr<std::int64_t> FineTuneCheckpointEpisode(const std::string& work_dir) {
  absl::StatusOr<std::int64_t> at = CheckpointEpisode(work_dir);
  if (at.ok() || absl::IsNotFound(at.status())) return at;
  absl::StatusOr<std::int64_t> imitation = ImitationCheckpointEpisodes(work_dir);
  return imitation.ok() ? imitation : at;
}

absl::StatusOr<ImitationConfig> WindowFineTuneRecipeFromFile(const std::string& path) {
  absl::StatusOr<std::string> text = nn::ReadFile(path);
  if (!text.ok()) return text.status();
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return absl::InvalidArgumentError(absl::StrCat(path, ": not a JSON object"));
  if (j.contains("scenarios") && j["scenarios"].is_object() && j["scenarios"].contains("layouts")) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": a fine-tuning recipe has no scenarios.layouts (each job brings its own)"));
  }
  // Validated with a stand-in layout, which is then dropped.
  j["scenarios"]["layouts"] = nlohmann::json::array({Area::Empty(10, 10).ToLayoutText()});
  absl::StatusOr<ImitationConfig> c = ImitationConfig::FromJson(j);
  if (!c.ok()) return absl::InvalidArgumentError(absl::StrCat(path, ": ", c.status().message()));
  c->scenarios.layouts.clear();
  return c;
}

absl::StatusOr<nn::InputView> BaseView(const FineTuneOptions& options) {
  absl::StatusOr<Base> base = LoadBase(options);
  if (!base.ok()) return base.status();
  return base->network.spec().view;
}

absl::Status ValidateFineTune(const FineTuneOptions& options) {
  absl::StatusOr<Base> base = LoadBase(options);
  if (!base.ok()) return base.status();
  return CheckOptions(options, base->network);
}

absl::StatusOr<FineTuneResult> FineTune(const FineTuneOptions& o) {
  absl::StatusOr<Base> base = LoadBase(o);
  if (!base.ok()) return base.status();
  if (absl::Status s = CheckOptions(o, base->network); !s.ok()) return s;

  const bool window = base->network.spec().view == nn::InputView::kDetectorWindow;
  absl::StatusOr<Trained> trained =
      window ? TrainByImitation(o, base->network) : TrainDoubleDqn(o, base->network);
  if (!trained.ok()) return trained.status();

  absl::StatusOr<nn::QNetwork> best = nn::LoadModel(o.work_dir + "/best.rsqn");
  if (!best.ok()) return best.status();
  auto base_net = std::make_shared<const nn::QNetwork>(base->network);
  auto tuned_net = std::make_shared<const nn::QNetwork>(*best);

  FineTuneResult result;
  result.training_seconds = trained->wall_seconds;
  result.evaluation = Compare(o, base_net, tuned_net);
  nlohmann::json hashes = nlohmann::json::array();
  for (const Area& a : o.layouts) hashes.push_back(a.Hash());
  nlohmann::json layouts = nlohmann::json::array();
  for (const Area& a : o.layouts) layouts.push_back(a.ToLayoutText());
  nlohmann::json metadata = {
      {"base", {{"name", base->version.name}, {"version", base->version.version}}},
      {"layout_hashes", hashes},
      {"layouts", layouts},
      {"job_id", o.job_id},
      {"training",
       {{"config", trained->config},
        {"method", window ? "imitation of bayes (DAgger)" : "double DQN"},
        {"episodes", trained->episodes},
        {"wall_seconds", trained->wall_seconds},
        {"machine", MachineDescription()}}},
      {"evaluation", result.evaluation}};
  if (!o.published_by.empty()) {
    metadata["published_by"] = {{"name", o.published_by}, {"role", o.publisher_role}};
  }
  if (o.claim_publish) {
    if (absl::Status s = o.claim_publish(); !s.ok()) return s;
  }
  const ModelStore store(o.store_dir);
  if (std::optional<ModelVersion> done = FindPublishedByJob(store, o.job_id)) {
    result.published = *std::move(done);
    return result;
  }
  absl::StatusOr<ModelVersion> v = store.Publish(
      o.output_model.empty() ? o.base_model : o.output_model, *best, std::move(metadata));
  if (!v.ok()) return v.status();
  result.published = *std::move(v);
  return result;
}

std::optional<ModelVersion> FindPublishedByJob(const ModelStore& store, const std::string& job_id) {
  if (job_id.empty()) return std::nullopt;
  for (ModelVersion& v : store.List()) {
    if (v.metadata.value("job_id", "") == job_id) return std::move(v);
  }
  return std::nullopt;
}

}  // namespace radsearch::rl
