#include "server/common/redis_client.h"

#include <hiredis/hiredis.h>
#include <openssl/sha.h>
#include <sys/time.h>

#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace radsearch::server {

namespace {

RedisReply Convert(const redisReply& r) {
  RedisReply out;
  switch (r.type) {
    case REDIS_REPLY_INTEGER:
      out.type = RedisReply::Type::kInteger;
      out.integer = r.integer;
      break;
    case REDIS_REPLY_STRING:
    case REDIS_REPLY_STATUS:
      out.type = RedisReply::Type::kString;
      out.str.assign(r.str, r.len);
      break;
    case REDIS_REPLY_ARRAY:
      out.type = RedisReply::Type::kArray;
      out.elements.reserve(r.elements);
      for (size_t i = 0; i < r.elements; ++i) out.elements.push_back(Convert(*r.element[i]));
      break;
    default:
      break;  // REDIS_REPLY_NIL.
  }
  return out;
}

timeval ToTimeval(double seconds) {
  timeval tv;
  tv.tv_sec = static_cast<time_t>(seconds);
  tv.tv_usec = static_cast<suseconds_t>((seconds - std::floor(seconds)) * 1e6);
  return tv;
}

absl::Status BadAddress(const std::string& address) {
  return absl::InvalidArgumentError(
      absl::StrCat("Redis address '", address, "' is not host:port or redis://host:port[/db]"));
}

}  // namespace

RedisScript::RedisScript(std::string source) : source_(std::move(source)) {
  unsigned char digest[SHA_DIGEST_LENGTH];
  SHA1(reinterpret_cast<const unsigned char*>(source_.data()), source_.size(), digest);
  for (unsigned char b : digest) sha1_ += absl::StrFormat("%02x", b);
}

void RedisClient::Deleter::operator()(redisContext* c) const { redisFree(c); }

absl::StatusOr<std::unique_ptr<RedisClient>> RedisClient::Connect(const Options& options) {
  std::unique_ptr<RedisClient> client(new RedisClient());
  client->options_ = options;
  std::string rest = options.address;
  if (rest.rfind("redis://", 0) == 0) rest = rest.substr(8);
  if (size_t slash = rest.find('/'); slash != std::string::npos) {
    if (!absl::SimpleAtoi(rest.substr(slash + 1), &client->db_) || client->db_ < 0) {
      return BadAddress(options.address);
    }
    rest = rest.substr(0, slash);
  }
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) return BadAddress(options.address);
  client->host_ = rest.substr(0, colon);
  if (client->host_.front() == '[' && client->host_.back() == ']') {
    client->host_ = client->host_.substr(1, client->host_.size() - 2);
  }
  if (!absl::SimpleAtoi(rest.substr(colon + 1), &client->port_) || client->port_ <= 0 ||
      client->port_ > 65535 || client->host_.empty()) {
    return BadAddress(options.address);
  }
  if (!(options.timeout_seconds > 0)) {
    return absl::InvalidArgumentError("the Redis timeout must be above 0 seconds");
  }
  client->endpoint_ = rest;
  absl::StatusOr<RedisReply> pong = client->Command({"PING"});
  if (!pong.ok() && pong.status().message().find("NOAUTH") != absl::string_view::npos) {
    return absl::PermissionDeniedError(
        absl::StrCat("Redis at ", client->endpoint_, " wants a password (--redis-password-file)"));
  }
  if (!pong.ok()) return pong.status();
  return client;
}

RedisClient::~RedisClient() = default;

absl::StatusOr<RedisClient::Connection> RedisClient::Open() {
  const timeval tv = ToTimeval(options_.timeout_seconds);
  Connection c(redisConnectWithTimeout(host_.c_str(), port_, tv));
  if (c == nullptr) return absl::UnavailableError("cannot allocate a Redis connection");
  if (c->err != 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot connect to Redis at ", endpoint_, ": ", c->errstr));
  }
  if (redisSetTimeout(c.get(), tv) != REDIS_OK) {
    return absl::UnavailableError(absl::StrCat("cannot set the Redis timeout: ", c->errstr));
  }
  if (!options_.password.empty()) {
    std::vector<const char*> argv = {"AUTH"};
    std::vector<size_t> lens = {4};
    if (!options_.username.empty()) {
      argv.push_back(options_.username.data());
      lens.push_back(options_.username.size());
    }
    argv.push_back(options_.password.data());
    lens.push_back(options_.password.size());
    auto* r = static_cast<redisReply*>(
        redisCommandArgv(c.get(), static_cast<int>(argv.size()), argv.data(), lens.data()));
    const bool ok = r != nullptr && r->type != REDIS_REPLY_ERROR;
    if (r != nullptr) freeReplyObject(r);
    if (!ok) {
      return absl::PermissionDeniedError(
          absl::StrCat("Redis at ", endpoint_, " refused the password (AUTH)"));
    }
  }
  if (db_ != 0) {
    auto* r = static_cast<redisReply*>(redisCommand(c.get(), "SELECT %d", db_));
    const bool ok = r != nullptr && r->type != REDIS_REPLY_ERROR;
    if (r != nullptr) freeReplyObject(r);
    if (!ok) return absl::UnavailableError(absl::StrCat("Redis refused SELECT ", db_));
  }
  return c;
}

absl::StatusOr<RedisReply> RedisClient::Send(const std::vector<std::string>& args) {
  Connection c;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!idle_.empty()) {
      c = std::move(idle_.back());
      idle_.pop_back();
    }
  }
  if (c == nullptr) {
    absl::StatusOr<Connection> opened = Open();
    if (!opened.ok()) return opened.status();
    c = *std::move(opened);
  }
  std::vector<const char*> argv;
  std::vector<size_t> lens;
  argv.reserve(args.size());
  lens.reserve(args.size());
  for (const std::string& a : args) {
    argv.push_back(a.data());
    lens.push_back(a.size());
  }
  auto* raw = static_cast<redisReply*>(
      redisCommandArgv(c.get(), static_cast<int>(args.size()), argv.data(), lens.data()));
  if (raw == nullptr) {  // The connection is broken or timed out: drop it.
    return absl::UnavailableError(absl::StrCat("Redis at ", endpoint_, " failed on ",
                                               args.empty() ? "" : args[0], ": ", c->errstr));
  }
  std::unique_ptr<redisReply, void (*)(void*)> reply(raw, freeReplyObject);
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (static_cast<int>(idle_.size()) < options_.max_idle_connections) {
      idle_.push_back(std::move(c));
    }
  }
  if (reply->type == REDIS_REPLY_ERROR) {
    return absl::InternalError(absl::StrCat("Redis at ", endpoint_, " refused ", args[0], ": ",
                                            std::string(reply->str, reply->len)));
  }
  return Convert(*reply);
}

absl::StatusOr<RedisReply> RedisClient::Command(const std::vector<std::string>& args) {
  ++commands_;
  absl::StatusOr<RedisReply> r = Send(args);
  if (!r.ok()) ++errors_;
  return r;
}

absl::StatusOr<RedisReply> RedisClient::Eval(const RedisScript& script,
                                             const std::vector<std::string>& keys,
                                             const std::vector<std::string>& args) {
  std::vector<std::string> words = {"EVALSHA", script.sha1(), std::to_string(keys.size())};
  words.insert(words.end(), keys.begin(), keys.end());
  words.insert(words.end(), args.begin(), args.end());
  ++commands_;
  absl::StatusOr<RedisReply> r = Send(words);
  if (!r.ok() && absl::IsInternal(r.status()) &&
      r.status().message().find("NOSCRIPT") != absl::string_view::npos) {
    words[0] = "EVAL";
    words[1] = script.source();
    ++commands_;
    r = Send(words);
  }
  if (!r.ok()) ++errors_;
  return r;
}

}  // namespace radsearch::server
