// The gRPC face of the trainer: a thin layer over Jobs (one trainer's JobManager or the shared
// SharedJobQueue), on the callback API. Trainer calls are few: each WatchJob has a thread of its
// own that waits for its job to change.
#ifndef RADSEARCH_SERVER_TRAINER_TRAINER_SERVICE_H_
#define RADSEARCH_SERVER_TRAINER_TRAINER_SERVICE_H_

#include <atomic>

#include "radsearch/v1/radsearch.grpc.pb.h"
#include "server/common/auth.h"
#include "server/trainer/jobs.h"

namespace radsearch::trainer {

// Every call takes raw bytes and parses them itself (server/common/raw_message.h): bytes
// that are not the request get INVALID_ARGUMENT.
using TrainerServiceBase =
    v1::Trainer::WithRawCallbackMethod_SubmitLayout<v1::Trainer::WithRawCallbackMethod_GetJob<
        v1::Trainer::WithRawCallbackMethod_CancelJob<v1::Trainer::WithRawCallbackMethod_ListJobs<
            v1::Trainer::WithRawCallbackMethod_WatchJob<v1::Trainer::Service>>>>>;

// Every call needs the role operator (admins see every job, operators their own).
class TrainerService final : public TrainerServiceBase {
 public:
  // Both must outlive the service.
  TrainerService(Jobs* jobs, const server::Authenticator* auth) : jobs_(jobs), auth_(auth) {}

  grpc::ServerUnaryReactor* SubmitLayout(grpc::CallbackServerContext* ctx,
                                         const grpc::ByteBuffer* request,
                                         grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* GetJob(grpc::CallbackServerContext* ctx,
                                   const grpc::ByteBuffer* request,
                                   grpc::ByteBuffer* response) override;
  // Writes the job now and after every change until it ends or the client goes away; ends
  // with UNAVAILABLE within 0.5 s of Stop().
  grpc::ServerWriteReactor<grpc::ByteBuffer>* WatchJob(grpc::CallbackServerContext* ctx,
                                                       const grpc::ByteBuffer* request) override;
  grpc::ServerUnaryReactor* CancelJob(grpc::CallbackServerContext* ctx,
                                      const grpc::ByteBuffer* request,
                                      grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* ListJobs(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;

  // Ends every watch, so that the server's shutdown need not wait for them. Thread-safe.
  void Stop() { stopping_ = true; }

 private:
  class Watch;

  Jobs* jobs_;
  const server::Authenticator* auth_;
  std::atomic<bool> stopping_{false};
};

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_TRAINER_SERVICE_H_
