#include "client/trainer_client.h"

#include "absl/strings/ascii.h"
#include "client/call.h"

namespace radsearch::client {

TrainerClient::TrainerClient(std::shared_ptr<grpc::Channel> channel, double deadline_seconds)
    : deadline_seconds_(deadline_seconds), stub_(v1::Trainer::NewStub(channel)) {}

absl::StatusOr<v1::Job> TrainerClient::Submit(const v1::FineTuneRequest& request) {
  return UnaryCall<v1::Job>(deadline_seconds_, [&](grpc::ClientContext* c, v1::Job* r) {
    return stub_->SubmitLayout(c, request, r);
  });
}

absl::StatusOr<v1::Job> TrainerClient::Get(const std::string& job_id) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  return UnaryCall<v1::Job>(deadline_seconds_, [&](grpc::ClientContext* c, v1::Job* r) {
    return stub_->GetJob(c, request, r);
  });
}

absl::StatusOr<v1::Job> TrainerClient::Cancel(const std::string& job_id) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  return UnaryCall<v1::Job>(deadline_seconds_, [&](grpc::ClientContext* c, v1::Job* r) {
    return stub_->CancelJob(c, request, r);
  });
}

absl::StatusOr<v1::ListJobsResponse> TrainerClient::List() {
  return UnaryCall<v1::ListJobsResponse>(deadline_seconds_,
                                         [&](grpc::ClientContext* c, v1::ListJobsResponse* r) {
                                           return stub_->ListJobs(c, v1::ListJobsRequest(), r);
                                         });
}

absl::StatusOr<v1::Job> TrainerClient::Watch(const std::string& job_id,
                                             const std::function<void(const v1::Job&)>& on_update) {
  grpc::ClientContext ctx;
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  std::unique_ptr<grpc::ClientReader<v1::Job>> reader = stub_->WatchJob(&ctx, request);
  v1::Job job;
  v1::Job last;
  bool any = false;
  while (reader->Read(&job)) {
    if (on_update) on_update(job);
    last = job;
    any = true;
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return server::FromGrpcStatus(status);
  if (!any) return absl::UnavailableError("the watch ended without news of the job");
  return last;
}

std::string JobStateName(v1::JobState state) {
  std::string name = v1::JobState_Name(state);
  const std::string prefix = "JOB_STATE_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  return absl::AsciiStrToLower(name);
}

}  // namespace radsearch::client
