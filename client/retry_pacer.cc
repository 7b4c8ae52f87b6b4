#include "client/retry_pacer.h"

#include <algorithm>

namespace radsearch::client {

RetryPacer::RetryPacer(std::shared_ptr<grpc::Channel> channel, Options options)
    : channel_(std::move(channel)), options_(std::move(options)) {
  Reset();
}

void RetryPacer::Reset() {
  deadline_ = options_.now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(options_.seconds));
  wait_ = options_.first_wait_seconds;
}

bool RetryPacer::WaitForNextTry() {
  const std::chrono::duration<double> wait(wait_);
  if (options_.seconds <= 0 ||
      options_.now() + std::chrono::duration_cast<Clock::duration>(wait) > deadline_) {
    return false;
  }
  if (channel_ && channel_->GetState(/*try_to_connect=*/false) != GRPC_CHANNEL_READY) {
    // Try to connect now, and retry as soon as the channel is connected.
    grpc::experimental::ChannelResetConnectionBackoff(channel_.get());
    channel_->WaitForConnected(
        std::chrono::system_clock::now() +
        std::chrono::duration_cast<std::chrono::system_clock::duration>(wait));
  } else {
    options_.sleep(wait);
  }
  wait_ = std::min(2 * wait_, options_.max_wait_seconds);
  return true;
}

}  // namespace radsearch::client
