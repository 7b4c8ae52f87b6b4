// The default spdlog logger's lines, captured for one test: "[<level>] <message>" per line.
#ifndef RADSEARCH_TESTS_SUPPORT_CAPTURED_LOG_H_
#define RADSEARCH_TESTS_SUPPORT_CAPTURED_LOG_H_

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <mutex>
#include <string>

namespace radsearch::testing {

// A sink that keeps what it is given, readable while other threads log.
class StringSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::string text() {
    std::lock_guard<std::mutex> lock(mutex_);
    return text_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t line;
    formatter_->format(msg, line);
    text_.append(line.data(), line.size());
  }
  void flush_() override {}

 private:
  std::string text_;
};

// While it lives, the default logger writes into text() at every level; the logger it
// replaced, with its own level and pattern, is the default again when it goes. text() may
// be read while other threads log; not thread-safe against other code that swaps the default
// logger.
class CapturedLog {
 public:
  CapturedLog() : previous_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_pattern("[%l] %v");
    logger->set_level(spdlog::level::trace);
    spdlog::set_default_logger(std::move(logger));
  }
  ~CapturedLog() { spdlog::set_default_logger(previous_); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;

  std::string text() const { return sink_->text(); }

 private:
  std::shared_ptr<StringSink> sink_ = std::make_shared<StringSink>();
  std::shared_ptr<spdlog::logger> previous_;
};

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_CAPTURED_LOG_H_
