// Text from outside the server (a client's request, a file's contents, a peer's error) as
// a log line may carry it: one line, printable, bounded.
#ifndef RADSEARCH_SERVER_COMMON_LOG_TEXT_H_
#define RADSEARCH_SERVER_COMMON_LOG_TEXT_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace radsearch::server {

// Longest text LogSafe keeps, bytes.
inline constexpr size_t kMaxLoggedTextBytes = 1024;

// `text` with every byte outside printable ASCII written as \n, \r, \t, \\ or \xNN, so that
// it can neither end a log line nor forge another; cut to `max_bytes` of input with
// "...(N bytes)" saying how long it was.
std::string LogSafe(std::string_view text, size_t max_bytes = kMaxLoggedTextBytes);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_LOG_TEXT_H_
