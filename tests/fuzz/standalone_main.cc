// The driver of a fuzz target without libFuzzer:
//   TARGET [--runs N] [--seed S] [--max-len BYTES] [--write-seeds DIR] [CORPUS_DIR_OR_FILE ...]
// runs the target on its seeds and every corpus file, then on N inputs made by seeded
// mutations of them (bit flips, byte changes, insertions, cuts, splices), and prints how many
// it ran. A finding crashes it, and the mutation that did is left in fuzz-input.bin in the
// working folder.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_target.h"

namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Run(const std::string& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

std::string Mutate(const std::vector<std::string>& pool, std::mt19937_64& rng, size_t max_len) {
  std::string s = pool[rng() % pool.size()];
  const int edits = 1 + static_cast<int>(rng() % 8);
  for (int e = 0; e < edits; ++e) {
    const size_t at = s.empty() ? 0 : rng() % (s.size() + 1);
    switch (rng() % 6) {
      case 0:  // Flip a bit.
        if (!s.empty()) s[at % s.size()] ^= static_cast<char>(1u << (rng() % 8));
        break;
      case 1:  // Change a byte, often to a boundary value.
        if (!s.empty()) {
          static const char kBoundary[] = {
              0, 1, 0x7f, static_cast<char>(0x80), static_cast<char>(0xff), '\n', '#', '-'};
          s[at % s.size()] =
              rng() % 2 ? kBoundary[rng() % sizeof kBoundary] : static_cast<char>(rng() % 256);
        }
        break;
      case 2:  // Insert bytes.
        s.insert(at, std::string(1 + rng() % 4, static_cast<char>(rng() % 256)));
        break;
      case 3:  // Cut a run.
        if (!s.empty()) s.erase(at % s.size(), 1 + rng() % 16);
        break;
      case 4: {  // Splice in a piece of another input.
        const std::string& other = pool[rng() % pool.size()];
        if (!other.empty()) {
          const size_t from = rng() % other.size();
          s.insert(at, other.substr(from, 1 + rng() % 32));
        }
        break;
      }
      default:  // Repeat a run.
        if (!s.empty()) {
          const size_t from = at % s.size();
          s.insert(at, s.substr(from, 1 + rng() % 16));
        }
    }
  }
  if (s.size() > max_len) s.resize(max_len);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 0;
  std::uint64_t seed = 1;
  size_t max_len = 1 << 16;
  std::vector<std::string> pool = radsearch::fuzz::Seeds();
  std::string crash_file = "fuzz-input.bin";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::atol(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--max-len" && i + 1 < argc) {
      max_len = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--write-seeds" && i + 1 < argc) {
      const fs::path dir = argv[++i];
      fs::create_directories(dir);
      const std::vector<std::string> seeds = radsearch::fuzz::Seeds();
      for (size_t k = 0; k < seeds.size(); ++k) {
        std::ofstream(dir / ("seed-" + std::to_string(k)), std::ios::binary) << seeds[k];
      }
      std::printf("%zu seeds written to %s\n", seeds.size(), dir.c_str());
      return 0;
    } else if (fs::is_directory(a)) {
      for (const auto& f : fs::directory_iterator(a)) {
        if (f.is_regular_file()) pool.push_back(ReadAll(f.path()));
      }
    } else if (fs::is_regular_file(a)) {
      pool.push_back(ReadAll(a));
    } else {
      std::fprintf(stderr, "%s: not an option, folder or file: %s\n", argv[0], a.c_str());
      return 2;
    }
  }
  if (pool.empty()) pool.push_back("");
  for (const std::string& input : pool) Run(input);
  std::mt19937_64 rng(seed);
  for (long r = 0; r < runs; ++r) {
    const std::string input = Mutate(pool, rng, max_len);
    std::ofstream(crash_file, std::ios::binary | std::ios::trunc) << input;  // Kept on a crash.
    Run(input);
  }
  std::error_code ec;
  fs::remove(crash_file, ec);
  std::printf("%zu corpus inputs and %ld mutations (seed %llu): no crash\n", pool.size(), runs,
              static_cast<unsigned long long>(seed));
  return 0;
}
