#include "models/eval/machine.h"

#include <sys/utsname.h>

#include <fstream>
#include <thread>

#include "absl/strings/str_format.h"

namespace radsearch {

std::string MachineDescription() {
  std::string cpu = "unknown CPU";
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  struct utsname u {};
  uname(&u);
  return absl::StrFormat("%s, %d cores, %s %s", cpu, std::thread::hardware_concurrency(), u.sysname,
                         u.machine);
}

}  // namespace radsearch
