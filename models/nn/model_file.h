// The Q-network model file: a versioned, checksummed binary format.
//
//   "RSQN"                    4-byte magic
//   u32 format version        (kModelFormatVersion)
//   u32 input channels, height, width
//   u32 #convs, then per conv: u32 filters, u32 activation, u32 pool
//   u32 #dense, then per dense: u32 units, u32 activation
//   u32 num_actions
//   version 2 only: u32 input view (NetworkSpec::InputView), u32 window cell, u32 move features
//   u64 #params, then that many little-endian float32 parameters
//   u64 Checksum64 (binary_io.h) of every byte before it
#ifndef RADSEARCH_MODELS_NN_MODEL_FILE_H_
#define RADSEARCH_MODELS_NN_MODEL_FILE_H_

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "models/nn/binary_io.h"
#include "models/nn/q_network.h"

namespace radsearch::nn {

// The newest version this build writes and reads; it reads every older one. A network of
// the whole-area view is written as version 1, which every release reads.
inline constexpr std::uint32_t kModelFormatVersion = 2;

std::string SerializeModel(const QNetwork& net);

// The file's first part, from the magic to num_actions, for `spec`.
void WriteModelHeader(const NetworkSpec& spec, ByteWriter* out);

// Refuses a wrong magic, an unknown version, a bad architecture, a parameter count that
// does not match it, truncation, trailing bytes, or a checksum mismatch, with a message
// that says which. `name` labels the errors (usually the path).
absl::StatusOr<QNetwork> ParseModel(std::string_view bytes, const std::string& name);

// Writes atomically (temporary file, fsync, rename).
absl::Status SaveModel(const QNetwork& net, const std::string& path);
absl::StatusOr<QNetwork> LoadModel(const std::string& path);

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_MODEL_FILE_H_
