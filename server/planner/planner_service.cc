#include "server/planner/planner_service.h"

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "models/policy/policy_registry.h"
#include "server/common/proto_convert.h"
#include "server/common/raw_message.h"
#include "server/common/status_util.h"
#include "server/common/work_pool.h"

namespace radsearch::planner {

using server::AnswerStatus;

absl::StatusOr<StartParams> StartParamsFromProto(const v1::StartSearchRequest& request) {
  if (!request.has_area()) return absl::InvalidArgumentError("StartSearchRequest has no area");
  absl::StatusOr<Area> area = server::AreaFromProto(request.area());
  if (!area.ok()) return area.status();
  StartParams p;
  p.area = *std::move(area);
  p.start = server::CellFromProto(request.start());
  p.policy = request.policy();
  p.model = request.model();
  p.model_version = request.model_version();
  p.background_cps = request.background_cps();
  p.max_steps = request.max_steps();
  p.min_intensity_cps = request.min_intensity_cps();
  p.max_intensity_cps = request.max_intensity_cps();
  p.background_uncertainty = request.background_uncertainty();
  p.seed = request.seed();
  return p;
}

v1::StartSearchRequest StartParamsToProto(const StartParams& p) {
  v1::StartSearchRequest request;
  *request.mutable_area() = server::AreaToProto(p.area);
  *request.mutable_start() = server::CellToProto(p.start);
  request.set_policy(p.policy);
  request.set_model(p.model);
  request.set_model_version(p.model_version);
  request.set_background_cps(p.background_cps);
  request.set_max_steps(p.max_steps);
  request.set_min_intensity_cps(p.min_intensity_cps);
  request.set_max_intensity_cps(p.max_intensity_cps);
  request.set_background_uncertainty(p.background_uncertainty);
  request.set_seed(p.seed);
  return request;
}

void StartResultToProto(const StartResult& result, v1::StartSearchResponse* response) {
  response->set_session_id(result.session_id);
  response->set_policy(result.policy);
  response->set_model(result.model);
  response->set_model_version(result.model_version);
}

void GuidanceToProto(const GuidanceResult& g, v1::Guidance* response) {
  response->set_next_move(g.next_move ? server::MoveToProto(*g.next_move) : v1::MOVE_UNSPECIFIED);
  *response->mutable_estimate() = server::EstimateToProto(g.estimate);
  response->set_source_reached(g.source_reached);
  response->set_steps(g.steps);
  response->set_search_ended(g.ended());
  response->set_source_probability(g.source_probability);
  response->set_background_cps(g.background_cps);
}

namespace {

using server::Role;

absl::Status Start(SessionManager* sessions, const std::string& owner,
                   const v1::StartSearchRequest& request, v1::StartSearchResponse* response) {
  absl::StatusOr<StartParams> params = StartParamsFromProto(request);
  if (!params.ok()) return params.status();
  params->owner = owner;
  absl::StatusOr<StartResult> result = sessions->StartSearch(*params);
  if (!result.ok()) return result.status();
  StartResultToProto(*result, response);
  return absl::OkStatus();
}

absl::Status Observe(SessionManager* sessions, const std::string& id, const std::string& owner,
                     const v1::Measurement& measurement, v1::Guidance* response,
                     std::uint32_t sequence = 0) {
  absl::StatusOr<GuidanceResult> g =
      sessions->Observe(id, owner, server::MeasurementFromProto(measurement), sequence);
  if (!g.ok()) return g.status();
  GuidanceToProto(*g, response);
  return absl::OkStatus();
}

absl::Status HeavyQueueFull(const server::WorkPool& pool) {
  return absl::ResourceExhaustedError(absl::StrCat("the planner has ", pool.max_queued(),
                                                   " heavy decisions (bayes sessions) waiting "
                                                   "already; try again shortly"));
}

// AnswerStatus; a refused call on a session (a non-empty `session_id`) names the session in
// its log line, since the refusal itself may not. The name is built only for a refusal.
grpc::Status Answer(std::string_view call, const grpc::ServerContextBase& ctx,
                    const absl::Status& status, const std::string& session_id = "") {
  if (status.ok() || session_id.empty()) return AnswerStatus(call, ctx, status);
  return AnswerStatus(absl::StrCat(std::string(call), " of session '", session_id, "'"), ctx,
                      status);
}

}  // namespace

// One search on one stream: the first message starts it, each measurement is answered
// with guidance; the session ends with the stream (or at the first error, which ends
// the stream with that status). Stop() may come from another thread at any time: the
// mutex makes sure the stream is finished once, and never while an answer is being
// written.
class SurveyReactor final : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  SurveyReactor(PlannerService* service, const grpc::CallbackServerContext* ctx, bool stopping)
      : service_(service), ctx_(ctx) {
    absl::StatusOr<server::Identity> who =
        server::Authorize(*service->auth_, *ctx, Role::kDetector, "Survey");
    if (stopping) {
      Close(ShuttingDown());
    } else if (!who.ok()) {
      Close(Answer("Survey", *ctx, who.status()));
    } else {
      owner_ = who->name;
      StartRead(&raw_request_);
    }
  }

  void OnReadDone(bool ok) override {
    std::unique_lock lock(mu_);
    if (finished_) return;
    if (!ok) return Close(grpc::Status::OK);
    response_.Clear();
    request_.Clear();
    absl::Status status = server::ParseRaw(raw_request_, &request_);
    if (!status.ok()) {
      // Bytes that are not a SurveyRequest: the stream ends here, saying so.
    } else if (request_.has_start()) {
      status =
          session_id_.empty()
              ? Start(service_->sessions_, owner_, request_.start(), response_.mutable_started())
              : absl::FailedPreconditionError("this Survey has already started its search");
      if (status.ok()) session_id_ = response_.started().session_id();
    } else if (request_.has_measurement() && !session_id_.empty() && service_->heavy_ != nullptr &&
               service_->sessions_->HeavyDecisions(session_id_)) {
      // A heavy decision waits for the pool; the answer is written from there.
      busy_ = true;
      if (service_->heavy_->TrySubmit([this] { ObserveOffThread(); })) return;
      busy_ = false;
      status = HeavyQueueFull(*service_->heavy_);
    } else if (request_.has_measurement()) {
      status = session_id_.empty() ? absl::FailedPreconditionError(
                                         "a Survey's first message must be a StartSearchRequest")
                                   : Observe(service_->sessions_, session_id_, owner_,
                                             request_.measurement(), response_.mutable_guidance());
    } else {
      status = absl::InvalidArgumentError("SurveyRequest carries neither start nor measurement");
    }
    Respond(status);
  }

  // The measurement of request_, observed on the heavy-decision pool.
  void ObserveOffThread() {
    std::unique_lock lock(mu_);
    busy_ = false;
    if (stop_wanted_) return Close(ShuttingDown());
    Respond(Observe(service_->sessions_, session_id_, owner_, request_.measurement(),
                    response_.mutable_guidance()));
  }

  // With mu_ held: writes response_ when `status` is OK, else ends the stream with it.
  void Respond(absl::Status status) {
    if (status.ok()) status = server::SerializeRaw(response_, &raw_response_);
    if (!status.ok()) return Close(Answer("Survey", *ctx_, status, session_id_));
    writing_ = true;
    StartWrite(&raw_response_);
  }

  void OnWriteDone(bool ok) override {
    std::unique_lock lock(mu_);
    writing_ = false;
    if (finished_) return;
    if (!ok) return Close(grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
    if (stop_wanted_) return Close(ShuttingDown());
    StartRead(&raw_request_);
  }

  // Ends the stream now, or after the answer being written.
  void Stop() {
    std::unique_lock lock(mu_);
    if (finished_) return;
    stop_wanted_ = true;
    if (!writing_ && !busy_) Close(ShuttingDown());
  }

  void OnDone() override {
    service_->Forget(this);
    delete this;
  }

 private:
  static grpc::Status ShuttingDown() {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                        "the planner is shutting down; start the search again, pinned to the "
                        "same model version, and replay the measurements");
  }

  // With mu_ held (or from the constructor). A read still pending ends with ok = false.
  void Close(const grpc::Status& status) {
    finished_ = true;
    if (!session_id_.empty()) service_->sessions_->EndSearch(session_id_, owner_).IgnoreError();
    Finish(status);
  }

  PlannerService* service_;
  const grpc::CallbackServerContext* ctx_;  // The stream's; it outlives the reactor's calls.
  std::mutex mu_;
  bool finished_ = false;     // Finish has been called.
  bool writing_ = false;      // An answer is being written.
  bool stop_wanted_ = false;  // Stop() came while writing or observing.
  bool busy_ = false;         // A measurement is being observed on the heavy-decision pool.
  std::string owner_;         // The caller's identity.
  std::string session_id_;
  grpc::ByteBuffer raw_request_;   // As read; parsed into request_.
  grpc::ByteBuffer raw_response_;  // response_ serialized, as written.
  v1::SurveyRequest request_;
  v1::SurveyResponse response_;
};

grpc::ServerUnaryReactor* PlannerService::StartSearch(grpc::CallbackServerContext* ctx,
                                                      const grpc::ByteBuffer* request,
                                                      grpc::ByteBuffer* response) {
  return server::ServeRaw<v1::StartSearchRequest, v1::StartSearchResponse>(
      ctx, "StartSearch", request, response,
      [this, ctx](const v1::StartSearchRequest& r, v1::StartSearchResponse* out) {
        return Handle(ctx, &r, out);
      });
}

grpc::Status PlannerService::Handle(grpc::CallbackServerContext* ctx,
                                    const v1::StartSearchRequest* request,
                                    v1::StartSearchResponse* response) {
  absl::StatusOr<server::Identity> who =
      server::Authorize(*auth_, *ctx, Role::kDetector, "StartSearch");
  return Answer("StartSearch", *ctx,
                who.ok() ? Start(sessions_, who->name, *request, response) : who.status());
}

grpc::ServerUnaryReactor* PlannerService::Observe(grpc::CallbackServerContext* ctx,
                                                  const grpc::ByteBuffer* request,
                                                  grpc::ByteBuffer* response) {
  auto parsed = std::make_shared<v1::ObserveRequest>();
  if (absl::Status s = server::ParseRaw(*request, parsed.get()); !s.ok()) {
    return server::FinishRaw(ctx, "Observe", server::AnswerStatus("Observe", *ctx, s),
                             v1::Guidance(), response);
  }
  if (heavy_ == nullptr || !sessions_->HeavyDecisions(parsed->session_id())) {
    v1::Guidance guidance;
    const grpc::Status status = Handle(ctx, parsed.get(), &guidance);
    return server::FinishRaw(ctx, "Observe", status, guidance, response);
  }
  // A heavy decision waits for the pool, not for gRPC's threads.
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  const bool queued = heavy_->TrySubmit([this, ctx, parsed, response, reactor] {
    v1::Guidance guidance;
    const grpc::Status status = Handle(ctx, parsed.get(), &guidance);
    server::FinishRaw(ctx, "Observe", status, guidance, response, reactor);
  });
  if (!queued) {
    reactor->Finish(Answer("Observe", *ctx, HeavyQueueFull(*heavy_), parsed->session_id()));
  }
  return reactor;
}

grpc::Status PlannerService::Handle(grpc::CallbackServerContext* ctx,
                                    const v1::ObserveRequest* request, v1::Guidance* response) {
  absl::StatusOr<server::Identity> who =
      server::Authorize(*auth_, *ctx, Role::kDetector, "Observe");
  const absl::Status status =
      !who.ok() ? who.status()
      : request->has_measurement()
          ? planner::Observe(sessions_, request->session_id(), who->name, request->measurement(),
                             response, request->sequence())
          : absl::InvalidArgumentError("ObserveRequest has no measurement");
  return Answer("Observe", *ctx, status, request->session_id());
}

grpc::ServerUnaryReactor* PlannerService::EndSearch(grpc::CallbackServerContext* ctx,
                                                    const grpc::ByteBuffer* request,
                                                    grpc::ByteBuffer* response) {
  return server::ServeRaw<v1::EndSearchRequest, v1::EndSearchResponse>(
      ctx, "EndSearch", request, response,
      [this, ctx](const v1::EndSearchRequest& r, v1::EndSearchResponse* out) {
        return Handle(ctx, &r, out);
      });
}

grpc::Status PlannerService::Handle(grpc::CallbackServerContext* ctx,
                                    const v1::EndSearchRequest* request,
                                    v1::EndSearchResponse* response) {
  absl::StatusOr<server::Identity> who =
      server::Authorize(*auth_, *ctx, Role::kDetector, "EndSearch");
  absl::StatusOr<EndResult> r =
      who.ok() ? sessions_->EndSearch(request->session_id(), who->name, request->refine_estimate())
               : absl::StatusOr<EndResult>(who.status());
  if (r.ok()) {
    response->set_steps(r->steps);
    response->set_refined(r->refined);
    if (r->final_estimate)
      *response->mutable_final_estimate() = server::EstimateToProto(*r->final_estimate);
  }
  return Answer("EndSearch", *ctx, r.status(), request->session_id());
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* PlannerService::Survey(
    grpc::CallbackServerContext* ctx) {
  std::lock_guard lock(mu_);
  auto* survey = new SurveyReactor(this, ctx, stopping_);
  surveys_.insert(survey);
  return survey;
}

void PlannerService::Stop() {
  std::lock_guard lock(mu_);
  if (!stopping_ && !surveys_.empty()) {
    spdlog::info("ending {} open Survey stream(s): the planner is shutting down", surveys_.size());
  }
  stopping_ = true;
  for (SurveyReactor* survey : surveys_) survey->Stop();
}

void PlannerService::Forget(SurveyReactor* survey) {
  std::lock_guard lock(mu_);
  surveys_.erase(survey);
}

grpc::ServerUnaryReactor* PlannerService::ListPolicies(grpc::CallbackServerContext* ctx,
                                                       const grpc::ByteBuffer* request,
                                                       grpc::ByteBuffer* response) {
  return server::ServeRaw<v1::ListPoliciesRequest, v1::ListPoliciesResponse>(
      ctx, "ListPolicies", request, response,
      [this, ctx](const v1::ListPoliciesRequest& r, v1::ListPoliciesResponse* out) {
        return Handle(ctx, &r, out);
      });
}

grpc::Status PlannerService::Handle(grpc::CallbackServerContext* ctx,
                                    const v1::ListPoliciesRequest*,
                                    v1::ListPoliciesResponse* response) {
  if (absl::StatusOr<server::Identity> who =
          server::Authorize(*auth_, *ctx, Role::kDetector, "ListPolicies");
      !who.ok()) {
    return Answer("ListPolicies", *ctx, who.status());
  }
  for (const PolicyInfo& p : PolicyRegistry::Global().List()) {
    if (p.evaluation_only) continue;
    v1::PolicyInfo* info = response->add_policies();
    info->set_name(p.name);
    info->set_description(p.description);
    info->set_uses_model(p.uses_model);
    info->set_takes_intensity_range(p.takes_intensity_range);
    info->set_learns_background(p.learns_background);
  }
  return Answer("ListPolicies", *ctx, absl::OkStatus());
}

void ModelInfoToProto(const LoadedModel& model, bool is_default, v1::ModelInfo* info) {
  const nlohmann::json& m = model.version.metadata;
  info->set_name(model.version.name);
  info->set_version(model.version.version);
  info->set_created(m.value("created", ""));
  if (m.contains("base") && m["base"].is_object()) {
    info->set_base_model(m["base"].value("name", ""));
    info->set_base_version(m["base"].value("version", 0));
  }
  for (const std::string& h : model.layout_hashes) info->add_layout_hashes(h);
  if (m.contains("evaluation")) info->set_evaluation_json(m["evaluation"].dump());
  info->set_is_default(is_default);
  info->set_input_width(model.network->spec().max_area_width());
  info->set_input_height(model.network->spec().max_area_height());
  info->set_metadata_json(m.dump());
}

grpc::ServerUnaryReactor* RegistryService::ListModels(grpc::CallbackServerContext* ctx,
                                                      const grpc::ByteBuffer* request,
                                                      grpc::ByteBuffer* response) {
  return server::ServeRaw<v1::ListModelsRequest, v1::ListModelsResponse>(
      ctx, "ListModels", request, response,
      [this, ctx](const v1::ListModelsRequest& r, v1::ListModelsResponse* out) {
        return Handle(ctx, &r, out);
      });
}

grpc::Status RegistryService::Handle(grpc::CallbackServerContext* ctx, const v1::ListModelsRequest*,
                                     v1::ListModelsResponse* response) {
  if (absl::StatusOr<server::Identity> who =
          server::Authorize(*auth_, *ctx, Role::kDetector, "ListModels");
      !who.ok()) {
    return Answer("ListModels", *ctx, who.status());
  }
  const auto models = registry_->List();
  absl::StatusOr<std::shared_ptr<const LoadedModel>> def = registry_->Default();
  for (const auto& model : models) {
    ModelInfoToProto(*model, def.ok() && *def == model, response->add_models());
  }
  return Answer("ListModels", *ctx, absl::OkStatus());
}

grpc::ServerUnaryReactor* RegistryService::GetModel(grpc::CallbackServerContext* ctx,
                                                    const grpc::ByteBuffer* request,
                                                    grpc::ByteBuffer* response) {
  return server::ServeRaw<v1::GetModelRequest, v1::ModelInfo>(
      ctx, "GetModel", request, response,
      [this, ctx](const v1::GetModelRequest& r, v1::ModelInfo* out) {
        return Handle(ctx, &r, out);
      });
}

grpc::Status RegistryService::Handle(grpc::CallbackServerContext* ctx,
                                     const v1::GetModelRequest* request, v1::ModelInfo* response) {
  if (absl::StatusOr<server::Identity> who =
          server::Authorize(*auth_, *ctx, Role::kDetector, "GetModel");
      !who.ok()) {
    return Answer("GetModel", *ctx, who.status());
  }
  const std::string name = request->name().empty() ? registry_->default_model() : request->name();
  absl::StatusOr<std::shared_ptr<const LoadedModel>> model =
      registry_->Get(name, request->version());
  if (model.ok()) {
    absl::StatusOr<std::shared_ptr<const LoadedModel>> def = registry_->Default();
    ModelInfoToProto(**model, def.ok() && *def == *model, response);
  }
  return Answer("GetModel", *ctx, model.status());
}

}  // namespace radsearch::planner
