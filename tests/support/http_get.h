// One plain HTTP/1.0 GET to 127.0.0.1, for tests that scrape a server's metrics.
#ifndef RADSEARCH_TESTS_SUPPORT_HTTP_GET_H_
#define RADSEARCH_TESTS_SUPPORT_HTTP_GET_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace radsearch::testing {

// The body of GET `path` on 127.0.0.1:port when the answer is 200; "" otherwise.
inline std::string HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  std::string response;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    const std::string request =
        "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    if (write(fd, request.data(), request.size()) == static_cast<ssize_t>(request.size())) {
      char buf[4096];
      ssize_t n;
      while ((n = read(fd, buf, sizeof(buf))) > 0) response.append(buf, n);
    }
  }
  close(fd);
  const size_t body = response.find("\r\n\r\n");
  if (response.rfind("HTTP/1.", 0) != 0 || response.find(" 200 ") != 8 ||
      body == std::string::npos) {
    return "";
  }
  return response.substr(body + 4);
}

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_HTTP_GET_H_
