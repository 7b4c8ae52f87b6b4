// The gRPC faces of the planner: SearchPlanner and ModelRegistry, thin layers over
// SessionManager and ModelRegistry.
#ifndef RADSEARCH_SERVER_PLANNER_PLANNER_SERVICE_H_
#define RADSEARCH_SERVER_PLANNER_PLANNER_SERVICE_H_

#include <mutex>
#include <set>

#include "radsearch/v1/radsearch.grpc.pb.h"
#include "server/common/auth.h"
#include "server/planner/model_registry.h"
#include "server/planner/session_manager.h"

namespace radsearch::planner {

class SurveyReactor;

// Forwards each RPC to the SessionManager; every failure is a precise status. Survey runs
// a whole search on one stream: its session ends with the stream. Every call is
// authenticated (any role may search); a session answers only the identity that started it.
class PlannerService final : public v1::SearchPlanner::CallbackService {
 public:
  // Both must outlive the service.
  PlannerService(SessionManager* sessions, const server::Authenticator* auth)
      : sessions_(sessions), auth_(auth) {}

  grpc::ServerUnaryReactor* StartSearch(grpc::CallbackServerContext* ctx,
                                        const v1::StartSearchRequest* request,
                                        v1::StartSearchResponse* response) override;
  grpc::ServerUnaryReactor* Observe(grpc::CallbackServerContext* ctx,
                                    const v1::ObserveRequest* request,
                                    v1::Guidance* response) override;
  grpc::ServerUnaryReactor* EndSearch(grpc::CallbackServerContext* ctx,
                                      const v1::EndSearchRequest* request,
                                      v1::EndSearchResponse* response) override;
  grpc::ServerBidiReactor<v1::SurveyRequest, v1::SurveyResponse>* Survey(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerUnaryReactor* ListPolicies(grpc::CallbackServerContext* ctx,
                                         const v1::ListPoliciesRequest* request,
                                         v1::ListPoliciesResponse* response) override;

  // Ends every open Survey with UNAVAILABLE ("the planner is shutting down"), once the
  // answer it is writing has gone out, and refuses new ones the same way; call before the
  // server's shutdown, which would otherwise wait out its grace for streams the clients
  // keep open. A client starts its search again, against this planner once it is back
  // or another one.
  void Stop();

 private:
  friend class SurveyReactor;
  void Forget(SurveyReactor* survey);

  SessionManager* sessions_;
  const server::Authenticator* auth_;
  std::mutex mu_;
  bool stopping_ = false;             // Guarded by mu_.
  std::set<SurveyReactor*> surveys_;  // The open ones; guarded by mu_.
};

// Any authenticated caller may list the models.
class RegistryService final : public v1::ModelRegistry::CallbackService {
 public:
  RegistryService(const ModelRegistry* registry, const server::Authenticator* auth)
      : registry_(registry), auth_(auth) {}

  grpc::ServerUnaryReactor* ListModels(grpc::CallbackServerContext* ctx,
                                       const v1::ListModelsRequest* request,
                                       v1::ListModelsResponse* response) override;
  grpc::ServerUnaryReactor* GetModel(grpc::CallbackServerContext* ctx,
                                     const v1::GetModelRequest* request,
                                     v1::ModelInfo* response) override;

 private:
  const ModelRegistry* registry_;
  const server::Authenticator* auth_;
};

// The proto forms, shared by the services and their tests.
absl::StatusOr<StartParams> StartParamsFromProto(const v1::StartSearchRequest& request);
void StartResultToProto(const StartResult& result, v1::StartSearchResponse* response);
void GuidanceToProto(const GuidanceResult& guidance, v1::Guidance* response);
void ModelInfoToProto(const LoadedModel& model, bool is_default, v1::ModelInfo* info);

}  // namespace radsearch::planner

#endif  // RADSEARCH_SERVER_PLANNER_PLANNER_SERVICE_H_
