#include "server/trainer/trainer_service.h"

#include "server/common/proto_convert.h"
#include "server/common/raw_message.h"
#include "server/common/status_util.h"

namespace radsearch::trainer {

using server::AnswerStatus;
using server::Identity;

namespace {

grpc::Status Answer(std::string_view call, const grpc::ServerContextBase& ctx,
                    const absl::StatusOr<v1::Job>& job, v1::Job* response) {
  if (job.ok()) *response = *job;
  return AnswerStatus(call, ctx, job.status());
}

}  // namespace

namespace {

// A unary call answered with a job: parsed, authorized (operator), then `act(request, who)`.
template <typename Request, typename Act>
grpc::ServerUnaryReactor* ServeJobCall(const server::Authenticator& auth,
                                       grpc::CallbackServerContext* ctx, std::string_view call,
                                       const grpc::ByteBuffer* in, grpc::ByteBuffer* out, Act act) {
  return server::ServeRaw<Request, v1::Job>(
      ctx, call, in, out, [&](const Request& request, v1::Job* job) {
        absl::StatusOr<Identity> who = server::Authorize(auth, *ctx, server::Role::kOperator, call);
        return Answer(call, *ctx,
                      who.ok() ? act(request, *who) : absl::StatusOr<v1::Job>(who.status()), job);
      });
}

}  // namespace

grpc::ServerUnaryReactor* TrainerService::SubmitLayout(grpc::CallbackServerContext* ctx,
                                                       const grpc::ByteBuffer* request,
                                                       grpc::ByteBuffer* response) {
  return ServeJobCall<v1::FineTuneRequest>(
      *auth_, ctx, "SubmitLayout", request, response,
      [this](const v1::FineTuneRequest& r, const Identity& who) { return jobs_->Submit(r, who); });
}

grpc::ServerUnaryReactor* TrainerService::GetJob(grpc::CallbackServerContext* ctx,
                                                 const grpc::ByteBuffer* request,
                                                 grpc::ByteBuffer* response) {
  return ServeJobCall<v1::GetJobRequest>(*auth_, ctx, "GetJob", request, response,
                                         [this](const v1::GetJobRequest& r, const Identity& who) {
                                           return jobs_->Get(r.job_id(), who);
                                         });
}

grpc::ServerUnaryReactor* TrainerService::CancelJob(grpc::CallbackServerContext* ctx,
                                                    const grpc::ByteBuffer* request,
                                                    grpc::ByteBuffer* response) {
  return ServeJobCall<v1::GetJobRequest>(*auth_, ctx, "CancelJob", request, response,
                                         [this](const v1::GetJobRequest& r, const Identity& who) {
                                           return jobs_->Cancel(r.job_id(), who);
                                         });
}

grpc::ServerUnaryReactor* TrainerService::ListJobs(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return server::ServeRaw<v1::ListJobsRequest, v1::ListJobsResponse>(
      ctx, "ListJobs", request, response,
      [this, ctx](const v1::ListJobsRequest& r, v1::ListJobsResponse* out) {
        absl::StatusOr<Identity> who =
            server::Authorize(*auth_, *ctx, server::Role::kOperator, "ListJobs");
        if (!who.ok()) return AnswerStatus("ListJobs", *ctx, who.status());
        absl::StatusOr<std::vector<v1::Job>> page =
            jobs_->List(*who, r.page_size(), r.page_token(), out->mutable_next_page_token());
        if (!page.ok()) return AnswerStatus("ListJobs", *ctx, page.status());
        for (v1::Job& j : *page) *out->add_jobs() = std::move(j);
        return grpc::Status::OK;
      });
}

grpc::Status TrainerService::WatchJob(grpc::ServerContext* ctx, const v1::GetJobRequest* request,
                                      grpc::ServerWriter<v1::Job>* writer) {
  absl::StatusOr<Identity> who =
      server::Authorize(*auth_, *ctx, server::Role::kOperator, "WatchJob");
  if (!who.ok()) return AnswerStatus("WatchJob", *ctx, who.status());
  std::int64_t seen = -1;
  while (!ctx->IsCancelled()) {
    if (stopping_) {
      return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          "the trainer is shutting down; the job goes on when it starts again");
    }
    std::int64_t revision = 0;
    absl::StatusOr<v1::Job> job = jobs_->WaitForChange(request->job_id(), *who, seen,
                                                       std::chrono::milliseconds(500), &revision);
    if (!job.ok()) return AnswerStatus("WatchJob", *ctx, job.status());
    if (revision != seen) {
      if (!writer->Write(*job)) return grpc::Status(grpc::StatusCode::CANCELLED, "client gone");
      seen = revision;
    }
    if (server::JobEnded(job->state())) return grpc::Status::OK;
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "watch cancelled");
}

}  // namespace radsearch::trainer
