// The layout parser (Area::FromLayoutText): any text is an area or a refusal, never a crash,
// and an area it accepts reads back as itself.
#include <cstdlib>

#include "models/sim/area.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<radsearch::Area> area = radsearch::Area::FromLayoutText(text);
  if (area.ok()) {
    absl::StatusOr<radsearch::Area> again = radsearch::Area::FromLayoutText(area->ToLayoutText());
    if (!again.ok() || again->Hash() != area->Hash()) std::abort();
  }
  return 0;
}

namespace radsearch::fuzz {

std::vector<std::string> Seeds() {
  return {"..........\n.....#....\n..........\n", "#.\n.#\n", "...\n...\n", ""};
}

}  // namespace radsearch::fuzz
