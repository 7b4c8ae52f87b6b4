#include "client/trainer_client.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>

#include "absl/strings/ascii.h"
#include "client/call.h"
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
  return UnaryCall<v1::ListJobsResponse>(deadline_seconds_,
                                         [&](grpc::ClientContext* c, v1::ListJobsResponse* r) {
                                           return stub_->ListJobs(c, v1::ListJobsRequest(), r);
                                         });
}

absl::StatusOr<v1::Job> TrainerClient::Watch(const std::string& job_id,
                                             const std::function<void(const v1::Job&)>& on_update,
                                             double reconnect_seconds) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  std::optional<v1::Job> last;
  auto give_up_at = [reconnect_seconds] {
    return std::chrono::steady_clock::now() + std::chrono::duration<double>(reconnect_seconds);
  };
  auto deadline = give_up_at();
  double wait = 0.1;
  while (true) {
    grpc::ClientContext ctx;
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader = stub_->WatchJob(&ctx, request);
    v1::Job job;
    while (reader->Read(&job)) {
      if (on_update) on_update(job);
      last = job;
      deadline = give_up_at();
      wait = 0.1;
    }
    const absl::Status status = server::FromGrpcStatus(reader->Finish());
    if (last && server::JobEnded(last->state())) return *last;
    // What a trainer that restarts or drops off the network answers; anything else (an
    // unknown job, say) is the answer.
    const bool cut_off = status.ok() || absl::IsUnavailable(status) || absl::IsCancelled(status);
    if (!cut_off) return status;
    if (reconnect_seconds <= 0 ||
        std::chrono::steady_clock::now() + std::chrono::duration<double>(wait) > deadline) {
      return status.ok() ? absl::UnavailableError("the watch ended before the job did") : status;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    wait = std::min(2 * wait, 2.0);
    // This loop's own waits pace the tries, not gRPC's (1 s growing to 2 min).
    grpc::experimental::ChannelResetConnectionBackoff(channel_.get());
  }
}

std::string JobStateName(v1::JobState state) {
  std::string name = v1::JobState_Name(state);
  const std::string prefix = "JOB_STATE_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  return absl::AsciiStrToLower(name);
}

}  // namespace radsearch::client
