// The gRPC faces of the planner: SearchPlanner and ModelRegistry, thin layers over
// SessionManager and ModelRegistry.
#ifndef RADSEARCH_SERVER_PLANNER_PLANNER_SERVICE_H_
#define RADSEARCH_SERVER_PLANNER_PLANNER_SERVICE_H_

#include <mutex>
#include <set>

#include "radsearch/v1/radsearch.grpc.pb.h"
#include "server/common/auth.h"
#include "server/common/work_pool.h"
#include "server/planner/model_registry.h"
#include "server/planner/session_manager.h"

namespace radsearch::planner {

class SurveyReactor;

// The planner's methods take raw bytes and parse them themselves (server/common/raw_message.h).
using PlannerServiceBase = v1::SearchPlanner::WithRawCallbackMethod_StartSearch<
    v1::SearchPlanner::WithRawCallbackMethod_Observe<
        v1::SearchPlanner::WithRawCallbackMethod_EndSearch<
            v1::SearchPlanner::WithRawCallbackMethod_Survey<
                v1::SearchPlanner::WithRawCallbackMethod_ListPolicies<
                    v1::SearchPlanner::Service>>>>>;
using RegistryServiceBase = v1::ModelRegistry::WithRawCallbackMethod_ListModels<
    v1::ModelRegistry::WithRawCallbackMethod_GetModel<v1::ModelRegistry::Service>>;

// Forwards each RPC to the SessionManager; every failure is a precise status. Survey runs
// a whole search on one stream: its session ends with the stream. Every call is
// authenticated (any role may search); a session answers only the identity that started it.
// Bytes that are not the request get INVALID_ARGUMENT; on a Survey, that ends the stream.
class PlannerService final : public PlannerServiceBase {
 public:
  // All must outlive the service. Observe calls of sessions with heavy decisions
  // (SessionManager::HeavyDecisions) run on `heavy` when it is given, inline otherwise.
  PlannerService(SessionManager* sessions, const server::Authenticator* auth,
                 server::WorkPool* heavy = nullptr)
      : sessions_(sessions), auth_(auth), heavy_(heavy) {}

  grpc::ServerUnaryReactor* StartSearch(grpc::CallbackServerContext* ctx,
                                        const grpc::ByteBuffer* request,
                                        grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* Observe(grpc::CallbackServerContext* ctx,
                                    const grpc::ByteBuffer* request,
                                    grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* EndSearch(grpc::CallbackServerContext* ctx,
                                      const grpc::ByteBuffer* request,
                                      grpc::ByteBuffer* response) override;
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* Survey(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerUnaryReactor* ListPolicies(grpc::CallbackServerContext* ctx,
                                         const grpc::ByteBuffer* request,
                                         grpc::ByteBuffer* response) override;

  // Ends every open Survey with UNAVAILABLE ("the planner is shutting down"), once the
  // answer it is writing has gone out, and refuses new ones the same way; call before the
  // server's shutdown, which would otherwise wait out its grace for streams the clients
  // keep open. A client starts its search again, against this planner once it is back
  // or another one.
  void Stop();

 private:
  friend class SurveyReactor;
  void Forget(SurveyReactor* survey);
  // The calls, on their parsed requests.
  grpc::Status Handle(grpc::CallbackServerContext* ctx, const v1::StartSearchRequest* request,
                      v1::StartSearchResponse* response);
  grpc::Status Handle(grpc::CallbackServerContext* ctx, const v1::ObserveRequest* request,
                      v1::Guidance* response);
  grpc::Status Handle(grpc::CallbackServerContext* ctx, const v1::EndSearchRequest* request,
                      v1::EndSearchResponse* response);
  grpc::Status Handle(grpc::CallbackServerContext* ctx, const v1::ListPoliciesRequest* request,
                      v1::ListPoliciesResponse* response);

  SessionManager* sessions_;
  const server::Authenticator* auth_;
  server::WorkPool* heavy_;
  std::mutex mu_;
  bool stopping_ = false;             // Guarded by mu_.
  std::set<SurveyReactor*> surveys_;  // The open ones; guarded by mu_.
};

// Any authenticated caller may list the models.
class RegistryService final : public RegistryServiceBase {
 public:
  RegistryService(const ModelRegistry* registry, const server::Authenticator* auth)
      : registry_(registry), auth_(auth) {}

  grpc::ServerUnaryReactor* ListModels(grpc::CallbackServerContext* ctx,
                                       const grpc::ByteBuffer* request,
                                       grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* GetModel(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;

 private:
  grpc::Status Handle(grpc::CallbackServerContext* ctx, const v1::ListModelsRequest* request,
                      v1::ListModelsResponse* response);
  grpc::Status Handle(grpc::CallbackServerContext* ctx, const v1::GetModelRequest* request,
                      v1::ModelInfo* response);
  const ModelRegistry* registry_;
  const server::Authenticator* auth_;
};

// The proto forms, shared by the services and their tests.
absl::StatusOr<StartParams> StartParamsFromProto(const v1::StartSearchRequest& request);
// The request of `params` (all but the owner), which StartParamsFromProto reads back.
v1::StartSearchRequest StartParamsToProto(const StartParams& params);
void StartResultToProto(const StartResult& result, v1::StartSearchResponse* response);
void GuidanceToProto(const GuidanceResult& guidance, v1::Guidance* response);
void ModelInfoToProto(const LoadedModel& model, bool is_default, v1::ModelInfo* info);

}  // namespace radsearch::planner

#endif  // RADSEARCH_SERVER_PLANNER_PLANNER_SERVICE_H_
