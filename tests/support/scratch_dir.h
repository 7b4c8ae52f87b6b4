// A scratch folder for one test: fresh when the test starts, gone when it ends.
#ifndef RADSEARCH_TESTS_SUPPORT_SCRATCH_DIR_H_
#define RADSEARCH_TESTS_SUPPORT_SCRATCH_DIR_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <string>

namespace radsearch::testing {

// The folder's name: "radsearch_<suite>_<test>_<pid>" directly under the system's temporary
// folder. A parameterised test's names hold slashes ("Planes/TrainerPlanesTest",
// "LearnsTheCorridorToOptimal/0"), which would nest the folder one level below a parent that
// nothing removes, so every character but letters, digits, '-' and '_' becomes '_'.
inline std::filesystem::path ScratchPathFor(const std::string& suite, const std::string& test) {
  std::string name = "radsearch_" + suite + "_" + test + "_" + std::to_string(::getpid());
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return std::filesystem::temp_directory_path() / name;
}

// A fresh folder named after the running test; removed when the object goes.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = ScratchPathFor(info->test_suite_name(), info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string str() const { return path_.string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_SCRATCH_DIR_H_
