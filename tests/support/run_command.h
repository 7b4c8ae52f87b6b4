// Runs a program as a user would (through the shell) and captures what it prints.
#ifndef RADSEARCH_TESTS_SUPPORT_RUN_COMMAND_H_
#define RADSEARCH_TESTS_SUPPORT_RUN_COMMAND_H_

#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace radsearch::testing {

struct CommandResult {
  int code = -1;    // The exit status (-1 when the program did not exit normally).
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string ReadAll(FILE* f) {
  std::string s;
  char buf[4096];
  size_t n;
  while (f != nullptr && (n = fread(buf, 1, sizeof(buf), f)) > 0) s.append(buf, n);
  return s;
}

// `command` is a shell command line; its stderr goes through a temporary file.
inline CommandResult RunCommand(const std::string& command) {
  char err_path[] = "/tmp/radsearch_stderr_XXXXXX";
  const int fd = mkstemp(err_path);
  if (fd >= 0) close(fd);
  CommandResult r;
  FILE* p = popen((command + " 2>" + err_path).c_str(), "r");
  if (p == nullptr) return r;
  r.out = ReadAll(p);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  FILE* e = fopen(err_path, "r");
  r.err = ReadAll(e);
  if (e != nullptr) fclose(e);
  unlink(err_path);
  return r;
}

// Whether `r` is what a radsearch tool's --version prints: exit code 0 and the one line
// "<tool> X.Y.Z".
inline bool IsVersionLine(const CommandResult& r, const std::string& tool) {
  const std::string prefix = tool + " ";
  if (r.code != 0 || r.out.rfind(prefix, 0) != 0 || r.out.back() != '\n') return false;
  const std::string version = r.out.substr(prefix.size(), r.out.size() - prefix.size() - 1);
  return std::count(version.begin(), version.end(), '.') == 2 &&
         version.find_first_not_of("0123456789.") == std::string::npos;
}

// Whether `r` is a command-line error as the radsearch tools report one: exit code 2 and a
// single line on stderr that starts with "<tool>: ".
inline bool IsUsageError(const CommandResult& r, const std::string& tool) {
  return r.code == 2 && r.err.rfind(tool + ": ", 0) == 0 &&
         std::count(r.err.begin(), r.err.end(), '\n') == 1;
}

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_RUN_COMMAND_H_
