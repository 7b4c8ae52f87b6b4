#include "models/nn/binary_io.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/scratch_dir.h"

namespace radsearch::nn {
namespace {

// Model files, checkpoints and stores hold these values (the shipped models in
// models/pretrained among them): they must never change.
TEST(Checksum64Test, KeepsTheValuesOfTheFilesAlreadyWritten) {
  EXPECT_EQ(Checksum64(""), kChecksum64Basis);
  EXPECT_EQ(Checksum64("a"), (kChecksum64Basis ^ 'a') * 1099511628211ULL);
  EXPECT_EQ(Checksum64("foobar"), 0x88fad7c0a8ff07f2ULL);
}

TEST(Checksum64Test, ChangesWithAnyByte) {
  const std::string bytes(64, 'x');
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string flipped = bytes;
    flipped[i] ^= 1;
    EXPECT_NE(Checksum64(flipped), Checksum64(bytes)) << i;
  }
}

TEST(ByteIoTest, ReadsBackWhatWasWritten) {
  ByteWriter w;
  w.U32(0xdeadbeefU);
  w.U64(0x0123456789abcdefULL);
  w.F32(-1.5f);
  w.F64(3.25);
  w.Floats({1.0f, 2.0f, 3.0f});
  w.Bytes("layout");
  // Little-endian: the lowest byte first.
  EXPECT_EQ(static_cast<unsigned char>(w.data()[0]), 0xef);

  ByteReader r(w.data());
  std::uint32_t u32 = 0;
  std::uint64_t u64 = 0;
  float f32 = 0;
  double f64 = 0;
  FloatVector floats;
  std::string bytes;
  ASSERT_TRUE(r.U32(&u32) && r.U64(&u64) && r.F32(&f32) && r.F64(&f64));
  ASSERT_TRUE(r.Floats(&floats, 3));
  ASSERT_TRUE(r.Bytes(&bytes, 6));
  EXPECT_EQ(u32, 0xdeadbeefU);
  EXPECT_EQ(u64, 0x0123456789abcdefULL);
  EXPECT_EQ(f32, -1.5f);
  EXPECT_EQ(f64, 3.25);
  EXPECT_EQ(floats, (FloatVector{1.0f, 2.0f, 3.0f}));
  EXPECT_EQ(bytes, "layout");
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_EQ(r.position(), w.data().size());
}

// Empty vectors and strings read back empty: nothing is copied into a vector that has no
// storage yet (memcpy into a null pointer is undefined even for 0 bytes; UBSan checks it).
TEST(ByteIoTest, EmptyVectorsAndStringsReadBack) {
  ByteWriter w;
  w.Floats({});
  w.Bytes("");
  w.U32(7);
  ByteReader r(w.data());
  FloatVector floats;
  std::string bytes = "old";
  std::uint32_t after = 0;
  ASSERT_TRUE(r.Floats(&floats, 10));
  ASSERT_TRUE(r.Bytes(&bytes, 10));
  ASSERT_TRUE(r.U32(&after));
  EXPECT_TRUE(floats.empty());
  EXPECT_TRUE(bytes.empty());
  EXPECT_EQ(after, 7u);
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(ByteIoTest, AReadPastTheEndFailsAndConsumesNothing) {
  ByteWriter w;
  w.U32(7);
  ByteReader r(w.data());
  std::uint64_t u64 = 0;
  EXPECT_FALSE(r.U64(&u64));
  EXPECT_EQ(r.position(), 0u);
  std::uint32_t u32 = 0;
  EXPECT_TRUE(r.U32(&u32));
  EXPECT_EQ(u32, 7u);
  EXPECT_FALSE(r.U32(&u32));
}

TEST(ByteIoTest, LengthsOverTheLimitOrPastTheEndAreRefused) {
  ByteWriter w;
  w.Floats({1.0f, 2.0f, 3.0f});
  FloatVector floats;
  EXPECT_FALSE(ByteReader(w.data()).Floats(&floats, 2));
  EXPECT_TRUE(ByteReader(w.data()).Floats(&floats, 3));

  ByteWriter s;
  s.Bytes("abcdef");
  std::string bytes;
  EXPECT_FALSE(ByteReader(s.data()).Bytes(&bytes, 5));

  // A corrupt length larger than what follows: refused, nothing allocated for it.
  ByteWriter huge;
  huge.U64(std::uint64_t{1} << 40);
  huge.F32(1.0f);
  EXPECT_FALSE(ByteReader(huge.data()).Floats(&floats, std::uint64_t{1} << 50));
  EXPECT_FALSE(ByteReader(huge.data()).Bytes(&bytes, std::uint64_t{1} << 50));
}

class FileIoTest : public ::testing::Test {
 protected:
  radsearch::testing::ScratchDir scratch_;
};

TEST_F(FileIoTest, AtomicWriteReplacesTheFileAndLeavesNoTemporaryFile) {
  const std::string path = (scratch_.path() / "x.bin").string();
  ASSERT_TRUE(WriteFileAtomic(path, "hello").ok());
  ASSERT_TRUE(WriteFileAtomic(path, "world").ok());
  EXPECT_EQ(*ReadFile(path), "world");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(scratch_.path()))
    files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(FileIoTest, ReadsBinaryAndEmptyFiles) {
  const std::string binary("a\0b\xff", 4);
  const std::string path = (scratch_.path() / "b.bin").string();
  ASSERT_TRUE(WriteFileAtomic(path, binary).ok());
  EXPECT_EQ(*ReadFile(path), binary);
  ASSERT_TRUE(WriteFileAtomic(path, "").ok());
  absl::StatusOr<std::string> empty = ReadFile(path);
  ASSERT_TRUE(empty.ok()) << empty.status();
  EXPECT_EQ(*empty, "");
}

TEST_F(FileIoTest, ErrorsNameThePath) {
  const std::string missing = (scratch_.path() / "missing").string();
  absl::StatusOr<std::string> r = ReadFile(missing);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find(missing), std::string::npos) << r.status();

  // A folder is not a file: an error, not an empty string.
  r = ReadFile(scratch_.str());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(scratch_.str()), std::string::npos) << r.status();

  const std::string in_missing_folder = (scratch_.path() / "no" / "x.bin").string();
  absl::Status w = WriteFileAtomic(in_missing_folder, "x");
  EXPECT_FALSE(w.ok());
  EXPECT_NE(w.message().find("x.bin"), std::string::npos) << w;
}

}  // namespace
}  // namespace radsearch::nn
