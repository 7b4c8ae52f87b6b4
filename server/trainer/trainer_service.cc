#include "server/trainer/trainer_service.h"

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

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

// One WatchJob call: a thread waits for the job to change and writes each new revision,
// one write in flight at a time, until the job ends, the client goes or the trainer stops.
// The call's status comes from that thread (Finish is its last act); OnDone joins it.
class TrainerService::Watch final : public grpc::ServerWriteReactor<grpc::ByteBuffer> {
 public:
  // A call that ends at once with `status`.
  explicit Watch(grpc::Status status) { Finish(std::move(status)); }
  Watch(TrainerService* service, grpc::CallbackServerContext* ctx, Identity who, std::string job_id)
      : service_(service), ctx_(ctx), who_(std::move(who)), job_id_(std::move(job_id)) {
    thread_ = std::thread([this] { Finish(Run()); });
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard<std::mutex> lock(mu_);
    writing_ = false;
    write_ok_ = ok;
    changed_.notify_all();
  }
  void OnCancel() override {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
    changed_.notify_all();
  }
  void OnDone() override {
    // Finish is the thread's last act; should gRPC call OnDone from within it, the thread
    // cannot join itself, and returns without touching the reactor again.
    if (thread_.joinable()) {
      if (thread_.get_id() == std::this_thread::get_id()) {
        thread_.detach();
      } else {
        thread_.join();
      }
    }
    delete this;
  }

 private:
  grpc::Status Run() {
    std::int64_t seen = -1;
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (cancelled_) return grpc::Status(grpc::StatusCode::CANCELLED, "watch cancelled");
      }
      if (service_->stopping_) {
        return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                            "the trainer is shutting down; the job goes on when it starts again");
      }
      std::int64_t revision = 0;
      absl::StatusOr<v1::Job> job = service_->jobs_->WaitForChange(
          job_id_, who_, seen, std::chrono::milliseconds(500), &revision);
      if (!job.ok()) return AnswerStatus("WatchJob", *ctx_, job.status());
      if (revision != seen) {
        if (absl::Status s = server::SerializeRaw(*job, &out_); !s.ok()) {
          return AnswerStatus("WatchJob", *ctx_, s);
        }
        std::unique_lock<std::mutex> lock(mu_);
        writing_ = true;
        StartWrite(&out_);
        changed_.wait(lock, [this] { return !writing_; });
        if (!write_ok_) return grpc::Status(grpc::StatusCode::CANCELLED, "client gone");
        seen = revision;
      }
      if (server::JobEnded(job->state())) return grpc::Status::OK;
    }
  }

  TrainerService* service_ = nullptr;
  grpc::CallbackServerContext* ctx_ = nullptr;
  Identity who_;
  std::string job_id_;
  grpc::ByteBuffer out_;  // The write in flight.
  std::mutex mu_;
  std::condition_variable changed_;
  bool writing_ = false;
  bool write_ok_ = true;
  bool cancelled_ = false;
  std::thread thread_;
};

grpc::ServerWriteReactor<grpc::ByteBuffer>* TrainerService::WatchJob(
    grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* request) {
  absl::StatusOr<Identity> who =
      server::Authorize(*auth_, *ctx, server::Role::kOperator, "WatchJob");
  if (!who.ok()) return new Watch(AnswerStatus("WatchJob", *ctx, who.status()));
  v1::GetJobRequest r;
  if (absl::Status parsed = server::ParseRaw(*request, &r); !parsed.ok()) {
    return new Watch(AnswerStatus("WatchJob", *ctx, parsed));
  }
  return new Watch(this, ctx, *std::move(who), r.job_id());
}

}  // namespace radsearch::trainer
