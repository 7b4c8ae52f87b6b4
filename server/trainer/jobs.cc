#include "server/trainer/jobs.h"

#include "server/trainer/fine_tune_job.h"

namespace radsearch::trainer {

std::vector<v1::Job> Jobs::List(const server::Identity& who) const {
  std::vector<v1::Job> all;
  std::string token;
  do {
    absl::StatusOr<std::vector<v1::Job>> page = List(who, kMaxPageSize, token, &token);
    if (!page.ok()) break;
    for (v1::Job& j : *page) all.push_back(std::move(j));
  } while (!token.empty());
  return all;
}

}  // namespace radsearch::trainer
