#include "server/trainer/trainer_service.h"

#include "server/common/proto_convert.h"
#include "server/common/status_util.h"

namespace radsearch::trainer {

using server::AnswerStatus;
using server::Identity;

namespace {

grpc::Status Answer(std::string_view call, const grpc::ServerContext& ctx,
                    const absl::StatusOr<v1::Job>& job, v1::Job* response) {
  if (job.ok()) *response = *job;
  return AnswerStatus(call, ctx, job.status());
}

}  // namespace

grpc::Status TrainerService::SubmitLayout(grpc::ServerContext* ctx,
                                          const v1::FineTuneRequest* request, v1::Job* response) {
  absl::StatusOr<Identity> who =
      server::Authorize(*auth_, *ctx, server::Role::kOperator, "SubmitLayout");
  return Answer("SubmitLayout", *ctx,
                who.ok() ? jobs_->Submit(*request, *who) : absl::StatusOr<v1::Job>(who.status()),
                response);
}

grpc::Status TrainerService::GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* request,
                                    v1::Job* response) {
  absl::StatusOr<Identity> who = server::Authorize(*auth_, *ctx, server::Role::kOperator, "GetJob");
  return Answer(
      "GetJob", *ctx,
      who.ok() ? jobs_->Get(request->job_id(), *who) : absl::StatusOr<v1::Job>(who.status()),
      response);
}

grpc::Status TrainerService::CancelJob(grpc::ServerContext* ctx, const v1::GetJobRequest* request,
                                       v1::Job* response) {
  absl::StatusOr<Identity> who =
      server::Authorize(*auth_, *ctx, server::Role::kOperator, "CancelJob");
  return Answer(
      "CancelJob", *ctx,
      who.ok() ? jobs_->Cancel(request->job_id(), *who) : absl::StatusOr<v1::Job>(who.status()),
      response);
}

grpc::Status TrainerService::ListJobs(grpc::ServerContext* ctx, const v1::ListJobsRequest* request,
                                      v1::ListJobsResponse* response) {
  absl::StatusOr<Identity> who =
      server::Authorize(*auth_, *ctx, server::Role::kOperator, "ListJobs");
  if (!who.ok()) return AnswerStatus("ListJobs", *ctx, who.status());
  absl::StatusOr<std::vector<v1::Job>> page = jobs_->List(
      *who, request->page_size(), request->page_token(), response->mutable_next_page_token());
  if (!page.ok()) return AnswerStatus("ListJobs", *ctx, page.status());
  for (v1::Job& j : *page) *response->add_jobs() = std::move(j);
  return grpc::Status::OK;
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
