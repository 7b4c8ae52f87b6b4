// Little-endian byte encoding, checksums and crash-safe file writes for model files
// and checkpoints.
#ifndef RADSEARCH_MODELS_NN_BINARY_IO_H_
#define RADSEARCH_MODELS_NN_BINARY_IO_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/layer.h"

namespace radsearch::nn {

// The 64-bit checksum of model files, checkpoints and the store's "weights_fnv1a64": FNV-1a's
// step (xor in the byte, multiply by the 64-bit FNV prime 1099511628211) from the offset basis
// kChecksum64Basis. That basis is not FNV-1a's published one (14695981039346656037, a digit
// longer), so a standard FNV-1a tool gives other values. Every file and store already written
// holds values from this basis, so it stays; Area::Hash uses the same one.
inline constexpr std::uint64_t kChecksum64Basis = 1469598103934665603ULL;
std::uint64_t Checksum64(std::string_view bytes);

// Appends values in little-endian order (this code runs on little-endian hosts only;
// see the static_assert in binary_io.cc).
class ByteWriter {
 public:
  void U32(std::uint32_t v) { Raw(&v, sizeof v); }
  void U64(std::uint64_t v) { Raw(&v, sizeof v); }
  void F32(float v) { Raw(&v, sizeof v); }
  void F64(double v) { Raw(&v, sizeof v); }
  void Floats(const nn::FloatVector& v) {
    U64(v.size());
    Raw(v.data(), v.size() * sizeof(float));
  }
  void Bytes(std::string_view s) {
    U64(s.size());
    out_.append(s);
  }
  void Raw(const void* p, size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string& data() { return out_; }

 private:
  std::string out_;
};

// Reads what ByteWriter wrote; every read fails cleanly past the end.
class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}
  bool U32(std::uint32_t* v) { return Raw(v, sizeof *v); }
  bool U64(std::uint64_t* v) { return Raw(v, sizeof *v); }
  bool F32(float* v) { return Raw(v, sizeof *v); }
  bool F64(double* v) { return Raw(v, sizeof *v); }
  // Refuses counts above `max_count`, so a corrupt length cannot allocate without bound.
  bool Floats(nn::FloatVector* v, std::uint64_t max_count);
  bool Bytes(std::string* s, std::uint64_t max_size);
  bool Raw(void* p, size_t n);
  size_t position() const { return pos_; }
  size_t remaining() const { return in_.size() - pos_; }

 private:
  std::string_view in_;
  size_t pos_ = 0;
};

// Writes `bytes` to `path` so that a crash leaves either the old file or the new one:
// a temporary file in the same folder, fsync, rename, fsync of the folder.
absl::Status WriteFileAtomic(const std::string& path, std::string_view bytes);

// The whole file. FAILED_PRECONDITION for a file longer than `max_bytes`, checked before
// anything is read (a file from outside can be any size); NOT_FOUND for a missing one.
absl::StatusOr<std::string> ReadFile(const std::string& path, std::uint64_t max_bytes = UINT64_MAX);

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_BINARY_IO_H_
