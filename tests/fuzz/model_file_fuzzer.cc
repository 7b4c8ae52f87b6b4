// The model file loader (nn::ParseModel): any bytes are a network or a refusal, within the
// bounds of nn::NetworkSpec, never a crash or an unbounded allocation.
#include <cstdlib>

#include "models/nn/model_file.h"
#include "models/policy/policy_registry.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<radsearch::nn::QNetwork> net = radsearch::nn::ParseModel(bytes, "fuzz.rsqn");
  if (net.ok() && radsearch::nn::SerializeModel(*net) != bytes) std::abort();
  return 0;
}

namespace radsearch::fuzz {

std::vector<std::string> Seeds() {
  std::vector<std::string> seeds;
  if (absl::StatusOr<nn::QNetwork> shipped = LoadDefaultModel(); shipped.ok()) {
    seeds.push_back(nn::SerializeModel(*shipped));
  }
  nn::NetworkSpec small;
  small.input_height = small.input_width = 4;
  small.convs = {{2, nn::Activation::kRelu, false}};
  small.dense = {};
  absl::StatusOr<nn::QNetwork> net = nn::QNetwork::Create(small);
  if (net.ok()) seeds.push_back(nn::SerializeModel(*net));
  return seeds;
}

}  // namespace radsearch::fuzz
