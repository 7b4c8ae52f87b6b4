// A client of the trainer (Trainer service and health).
#ifndef RADSEARCH_CLIENT_TRAINER_CLIENT_H_
#define RADSEARCH_CLIENT_TRAINER_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "client/call.h"
#include "radsearch/v1/radsearch.grpc.pb.h"

namespace radsearch::client {

// Blocking calls; unary ones with a deadline. Thread-safe.
class TrainerClient {
 public:
  explicit TrainerClient(const std::shared_ptr<grpc::Channel>& channel,
                         double deadline_seconds = 30.0);

  absl::StatusOr<v1::Job> Submit(const v1::FineTuneRequest& request);
  absl::StatusOr<v1::Job> Get(const std::string& job_id);
  absl::StatusOr<v1::Job> Cancel(const std::string& job_id);
  // Every job the caller may see, fetched a page at a time.
  absl::StatusOr<v1::ListJobsResponse> List();
  // Streams the job to `on_update` until it ends; returns its final form. A watch cut off
  // before the job ends (a trainer restart, which the job survives, or a network drop) starts
  // again, for up to `reconnect_seconds` after the last news of the job; 0: the cut-off is
  // an error.
  absl::StatusOr<v1::Job> Watch(const std::string& job_id,
                                const std::function<void(const v1::Job&)>& on_update,
                                double reconnect_seconds = 30.0);

 private:
  std::shared_ptr<grpc::Channel> channel_;
  double deadline_seconds_;
  std::unique_ptr<v1::Trainer::Stub> stub_;
};

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_TRAINER_CLIENT_H_
