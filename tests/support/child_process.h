// Real processes for tests (Redis, haproxy, the server binaries): started from an argv on
// 127.0.0.1 ports, killed when the object goes.
#ifndef RADSEARCH_TESTS_SUPPORT_CHILD_PROCESS_H_
#define RADSEARCH_TESTS_SUPPORT_CHILD_PROCESS_H_

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

namespace radsearch::testing {

// A port on 127.0.0.1 that was free a moment ago (the kernel's pick for port 0). A program
// that cannot take a port itself (Redis, haproxy) is given one of these; the caller retries
// in the rare case another process takes it first.
inline int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

// Whether something accepts TCP connections on 127.0.0.1:port.
inline bool Listening(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  close(fd);
  return ok;
}

// Polls `ready` every 20 ms for up to `seconds`.
inline bool WaitFor(const std::function<bool()>& ready, double seconds = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ready();
}

class ChildProcess {
 public:
  ChildProcess() = default;
  // Starts argv[0] (searched in PATH) with its output to `log_path` ("" = /dev/null).
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path = "") {
    Start(argv, log_path);
  }
  ~ChildProcess() { Kill(SIGKILL); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& o) noexcept : pid_(o.pid_) { o.pid_ = -1; }

  void Start(const std::vector<std::string>& argv, const std::string& log_path = "") {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      // Goes with the test, should the test itself be killed or crash.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      const int out = open(log_path.empty() ? "/dev/null" : log_path.c_str(),
                           O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(out, 1);
      dup2(out, 2);
      execvp(args[0], args.data());
      _exit(127);
    }
  }

  pid_t pid() const { return pid_; }
  // Whether the process is still running (reaps it if it has exited).
  bool Running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_status_ = status;
      pid_ = -1;
      return false;
    }
    return true;
  }
  // Sends `signal` and waits for the process to end; returns its wait status.
  int Kill(int signal = SIGTERM) {
    if (pid_ <= 0) return exit_status_;
    kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    exit_status_ = status;
    return status;
  }

 private:
  pid_t pid_ = -1;
  int exit_status_ = -1;
};

// Starts `argv(port)` on a free port of 127.0.0.1 and waits until it listens there, trying
// another port when the process exits first (another took the port between the pick and the
// start); returns the port, or 0 when five tries failed. `log_path` as for ChildProcess.
inline int StartOnFreePort(ChildProcess* process,
                           const std::function<std::vector<std::string>(int port)>& argv,
                           const std::string& log_path = "", double seconds = 10.0) {
  for (int attempt = 0; attempt < 5; ++attempt) {
    const int port = FreeLoopbackPort();
    process->Start(argv(port), log_path);
    // Listening alone could be another process on the port: this one must still run.
    if (WaitFor([&] { return !process->Running() || Listening(port); }, seconds) &&
        process->Running()) {
      return port;
    }
    process->Kill(SIGKILL);
  }
  return 0;
}

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_CHILD_PROCESS_H_
