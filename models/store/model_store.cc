#include "models/store/model_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "models/nn/binary_io.h"
#include "models/nn/model_file.h"

namespace radsearch {
namespace fs = std::filesystem;
namespace {

std::string Hex64(std::uint64_t v) { return absl::StrFormat("%016x", v); }

void FsyncPath(const std::string& path, bool dir) {
  const int fd = ::open(path.c_str(), (dir ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

std::string NowIso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool ModelStore::ValidName(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] == '.' || name[0] == '-') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

absl::StatusOr<ModelVersion> ModelStore::ReadVersion(const std::string& name, int version) const {
  ModelVersion v;
  v.name = name;
  v.version = version;
  v.dir = (fs::path(root_) / name / std::to_string(version)).string();
  absl::StatusOr<std::string> text =
      nn::ReadFile((fs::path(v.dir) / kMetadataFile).string(), kMaxMetadataBytes);
  if (!text.ok()) {
    return absl::DataLossError(
        absl::StrCat(v.dir, ": no readable ", kMetadataFile, " (", text.status().message(), ")"));
  }
  v.metadata = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (v.metadata.is_discarded() || !v.metadata.is_object()) {
    return absl::DataLossError(absl::StrCat(v.dir, ": ", kMetadataFile, " is not a JSON object"));
  }
  return v;
}

std::vector<int> ModelStore::VersionNumbers(const std::string& name) const {
  std::vector<int> versions;
  std::error_code ec;
  for (const auto& ver : fs::directory_iterator(fs::path(root_) / name, ec)) {
    int n = 0;
    if (ver.is_directory() && absl::SimpleAtoi(ver.path().filename().string(), &n) && n > 0) {
      versions.push_back(n);
    }
  }
  std::sort(versions.begin(), versions.end());
  return versions;
}

absl::StatusOr<ModelVersion> ModelStore::ValidVersion(const std::string& name, int version) const {
  absl::StatusOr<ModelVersion> v = ReadVersion(name, version);
  if (!v.ok()) return v.status();
  if (absl::StatusOr<nn::QNetwork> net = Load(*v); !net.ok()) return net.status();
  return v;
}

std::vector<ModelStore::VersionDir> ModelStore::VersionDirs() const {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& model : fs::directory_iterator(root_, ec)) {
    const std::string name = model.path().filename().string();
    if (model.is_directory() && ValidName(name)) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  std::vector<VersionDir> out;
  for (const std::string& name : names) {
    for (int n : VersionNumbers(name)) {
      out.push_back({name, n, (fs::path(root_) / name / std::to_string(n)).string()});
    }
  }
  return out;
}

std::vector<ModelVersion> ModelStore::List(std::vector<std::string>* problems) const {
  std::vector<ModelVersion> out;
  for (const VersionDir& d : VersionDirs()) {
    absl::StatusOr<ModelVersion> v = ValidVersion(d.name, d.version);
    if (v.ok()) {
      out.push_back(*std::move(v));
    } else if (problems) {
      problems->push_back(std::string(v.status().message()));
    }
  }
  return out;
}

absl::StatusOr<ModelVersion> ModelStore::Find(const std::string& name, int version) const {
  std::vector<int> versions = ValidName(name) ? VersionNumbers(name) : std::vector<int>{};
  std::reverse(versions.begin(), versions.end());  // Newest first.
  std::string skipped;
  for (int n : versions) {
    if (version != 0 && n != version) continue;
    absl::StatusOr<ModelVersion> v = ValidVersion(name, n);
    if (v.ok()) return v;
    absl::StrAppend(&skipped,
                    "; skipped: ", absl::StrReplaceAll(v.status().message(), {{root_, "<store>"}}));
  }
  return absl::NotFoundError(absl::StrCat("no valid model ", name,
                                          version ? absl::StrCat(" version ", version) : "",
                                          " in the model store", skipped));
}

absl::StatusOr<nn::QNetwork> ModelStore::Load(const ModelVersion& version) const {
  const std::string path = (fs::path(version.dir) / kWeightsFile).string();
  absl::StatusOr<std::string> bytes = nn::ReadFile(path, kMaxWeightsBytes);
  if (!bytes.ok()) {
    return absl::DataLossError(absl::StrCat(version.dir, ": no readable ", kWeightsFile, " (",
                                            bytes.status().message(), ")"));
  }
  const std::string want = version.metadata.value("weights_fnv1a64", "");
  if (want != Hex64(nn::Checksum64(*bytes))) {
    return absl::DataLossError(absl::StrCat(path, ": checksum does not match ", kMetadataFile));
  }
  return nn::ParseModel(*bytes, path);
}

absl::StatusOr<ModelVersion> ModelStore::Publish(const std::string& name, const nn::QNetwork& net,
                                                 nlohmann::json metadata) const {
  if (!ValidName(name))
    return absl::InvalidArgumentError(
        absl::StrCat("'", name, "' is not a model name (", kModelNameRule, ")"));
  const fs::path model_dir = fs::path(root_) / name;
  std::error_code ec;
  fs::create_directories(model_dir, ec);
  if (ec)
    return absl::InternalError(
        absl::StrCat("cannot create ", model_dir.string(), ": ", ec.message()));
  const std::string weights = nn::SerializeModel(net);
  const fs::path tmp =
      model_dir / absl::StrCat(kPublishingPrefix, ::getpid(), "-",
                               std::chrono::steady_clock::now().time_since_epoch().count());
  // The temporary folder goes on every way out but the rename (a full disk, say).
  struct RemoveOnExit {
    const fs::path& dir;
    ~RemoveOnExit() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } remove_tmp{tmp};
  fs::create_directories(tmp, ec);
  if (ec)
    return absl::InternalError(absl::StrCat("cannot create ", tmp.string(), ": ", ec.message()));
  for (int attempt = 0; attempt < 100; ++attempt) {
    int next = 1;
    for (const auto& ver : fs::directory_iterator(model_dir, ec)) {
      int n = 0;
      if (absl::SimpleAtoi(ver.path().filename().string(), &n)) next = std::max(next, n + 1);
    }
    metadata["name"] = name;
    metadata["version"] = next;
    metadata["created"] = NowIso8601();
    metadata["architecture"] = net.spec().ToString();
    metadata["weights_file"] = kWeightsFile;
    metadata["weights_fnv1a64"] = Hex64(nn::Checksum64(weights));
    if (absl::Status s = nn::WriteFileAtomic((tmp / kWeightsFile).string(), weights); !s.ok())
      return s;
    if (absl::Status s =
            nn::WriteFileAtomic((tmp / kMetadataFile).string(), metadata.dump(2) + "\n");
        !s.ok()) {
      return s;
    }
    FsyncPath(tmp.string(), true);
    const fs::path final_dir = model_dir / std::to_string(next);
    if (::rename(tmp.c_str(), final_dir.c_str()) == 0) {
      FsyncPath(model_dir.string(), true);
      return ReadVersion(name, next);
    }
    if (errno != EEXIST && errno != ENOTEMPTY) {
      return absl::InternalError(
          absl::StrCat("cannot publish ", final_dir.string(), ": ", std::strerror(errno)));
    }
  }
  return absl::AbortedError("could not claim a version number after 100 tries");
}

int ModelStore::RemoveUnfinishedPublishes(std::chrono::seconds min_age) const {
  int removed = 0;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (const auto& model : fs::directory_iterator(root_, ec)) {
    if (!model.is_directory(ec)) continue;
    for (const auto& entry : fs::directory_iterator(model.path(), ec)) {
      const std::string file = entry.path().filename().string();
      if (file.rfind(kPublishingPrefix, 0) != 0 && file.rfind(kRemovingPrefix, 0) != 0) continue;
      const auto written = fs::last_write_time(entry.path(), ec);
      if (ec || now - written < min_age) continue;
      if (fs::remove_all(entry.path(), ec) > 0 && !ec) ++removed;
    }
  }
  return removed;
}

int ModelStore::PruneTaggedVersions(const std::string& name, int keep) const {
  if (!ValidName(name)) return 0;
  std::vector<int> tagged;
  for (int n : VersionNumbers(name)) {
    absl::StatusOr<ModelVersion> v = ReadVersion(name, n);
    if (!v.ok()) continue;
    const nlohmann::json& m = v->metadata;
    if (m.contains("layout_hashes") && m["layout_hashes"].is_array() &&
        !m["layout_hashes"].empty()) {
      tagged.push_back(n);
    }
  }
  int removed = 0;
  const fs::path model_dir = fs::path(root_) / name;
  const size_t kept = static_cast<size_t>(std::max(keep, 0));
  for (size_t i = 0; i + kept < tagged.size(); ++i) {  // Oldest first.
    const fs::path from = model_dir / std::to_string(tagged[i]);
    const fs::path gone =
        model_dir / absl::StrCat(kRemovingPrefix, tagged[i], "-", ::getpid(), "-",
                                 std::chrono::steady_clock::now().time_since_epoch().count());
    std::error_code ec;
    fs::rename(from, gone, ec);
    if (ec) continue;
    fs::remove_all(gone, ec);
    ++removed;
  }
  return removed;
}

}  // namespace radsearch
