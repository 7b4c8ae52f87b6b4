// What every fuzz target defines. Built with clang's -fsanitize=fuzzer (RADSEARCH_LIBFUZZER)
// a target is a libFuzzer binary; otherwise standalone_main.cc drives it: its seeds, the
// files of a corpus, then a fixed number of seeded mutations of them (the test suite's run).
#ifndef RADSEARCH_TESTS_FUZZ_FUZZ_TARGET_H_
#define RADSEARCH_TESTS_FUZZ_FUZZ_TARGET_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

// One input; returns 0. A crash, an abort or a sanitizer report is the finding.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace radsearch::fuzz {

// Valid inputs written in code, which `--write-seeds DIR` of the standalone driver writes out
// as the start of a corpus (the committed one in tests/fuzz/corpus/<target>/).
std::vector<std::string> Seeds();

}  // namespace radsearch::fuzz

#endif  // RADSEARCH_TESTS_FUZZ_FUZZ_TARGET_H_
