// Numbers in messages, written so that the reader sees the value that was refused.
#ifndef RADSEARCH_COMMON_NUMBER_TEXT_H_
#define RADSEARCH_COMMON_NUMBER_TEXT_H_

#include <charconv>
#include <string>

namespace radsearch {

// The shortest text that reads back as exactly `x` ("3600.0000001", "1e-310", "inf", "nan"):
// a value just past a limit never reads as the limit itself.
inline std::string ExactText(double x) {
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

}  // namespace radsearch

#endif  // RADSEARCH_COMMON_NUMBER_TEXT_H_
