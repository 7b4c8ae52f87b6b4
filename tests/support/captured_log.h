// The default spdlog logger's lines, captured for one test: "[<level>] <message>" per line.
#ifndef RADSEARCH_TESTS_SUPPORT_CAPTURED_LOG_H_
#define RADSEARCH_TESTS_SUPPORT_CAPTURED_LOG_H_

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <sstream>
#include <string>

namespace radsearch::testing {

// While it lives, the default logger writes into text() at every level; the logger it
// replaced, with its own level and pattern, is the default again when it goes. Not
// thread-safe against other code that swaps the default logger.
class CapturedLog {
 public:
  CapturedLog() : previous_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>(
        "capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(out_));
    logger->set_pattern("[%l] %v");
    logger->set_level(spdlog::level::trace);
    spdlog::set_default_logger(std::move(logger));
  }
  ~CapturedLog() { spdlog::set_default_logger(previous_); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;

  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::logger> previous_;
};

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_CAPTURED_LOG_H_
