#include "models/store/shipped_data.h"

#include <filesystem>
#include <system_error>

namespace radsearch {

std::string ShippedDataDir(const std::string& name, const std::string& source_dir,
                           const std::string& executable) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe =
      executable.empty() ? fs::read_symlink("/proc/self/exe", ec) : fs::path(executable);
  if (ec || exe.empty()) return source_dir;
  const fs::path installed = exe.parent_path().parent_path() / "share" / "radsearch" / name;
  return fs::is_directory(installed, ec) ? installed.string() : source_dir;
}

}  // namespace radsearch
