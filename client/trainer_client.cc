#include "client/trainer_client.h"

#include <optional>

#include "client/call.h"
#include "client/retry_pacer.h"
#include "server/common/proto_convert.h"

namespace radsearch::client {

TrainerClient::TrainerClient(const std::shared_ptr<grpc::Channel>& channel, double deadline_seconds)
    : channel_(channel),
      deadline_seconds_(deadline_seconds),
      stub_(v1::Trainer::NewStub(channel)) {}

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
  v1::ListJobsResponse all;
  v1::ListJobsRequest request;
  do {
    absl::StatusOr<v1::ListJobsResponse> page = UnaryCall<v1::ListJobsResponse>(
        deadline_seconds_, [&](grpc::ClientContext* c, v1::ListJobsResponse* r) {
          return stub_->ListJobs(c, request, r);
        });
    if (!page.ok()) return page.status();
    for (v1::Job& j : *page->mutable_jobs()) *all.add_jobs() = std::move(j);
    request.set_page_token(page->next_page_token());
  } while (!request.page_token().empty());
  return all;
}

absl::StatusOr<v1::Job> TrainerClient::Watch(const std::string& job_id,
                                             const std::function<void(const v1::Job&)>& on_update,
                                             double reconnect_seconds) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  std::optional<v1::Job> last;
  RetryPacer::Options pacing;
  pacing.seconds = reconnect_seconds;
  RetryPacer pacer(channel_, pacing);
  while (true) {
    grpc::ClientContext ctx;
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader = stub_->WatchJob(&ctx, request);
    v1::Job job;
    while (reader->Read(&job)) {
      if (on_update) on_update(job);
      last = job;
      pacer.Reset();
    }
    const absl::Status status = server::FromGrpcStatus(reader->Finish());
    if (last && server::JobEnded(last->state())) return *last;
    // A watch that ends before its job did was cut off too; any other error (an unknown
    // job, say) is the answer.
    if (!status.ok() && !ServerCutOff(status)) return status;
    if (!pacer.WaitForNextTry()) {
      return status.ok() ? absl::UnavailableError("the watch ended before the job did") : status;
    }
  }
}

}  // namespace radsearch::client
