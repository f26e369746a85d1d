#include "core/sha256.hpp"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "temp_dir.hpp"

namespace noctua {
namespace {

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // Embedded NUL bytes are part of the content.
  EXPECT_NE(sha256_hex(std::string("a\0b", 3)), sha256_hex("a"));
}

TEST(Sha256, FileHashEqualsContentHash) {
  test::TempDir dir;
  const std::string path = dir.file("data.bin");
  std::string content;
  for (int i = 0; i < 3 * 1024 * 1024 + 17; ++i) content += static_cast<char>((i * 131) & 0xff);
  {
    std::ofstream out(path, std::ios::binary);
    out << content;
  }
  EXPECT_EQ(sha256_file(path), sha256_hex(content));  // spans several 1 MiB reads

  const std::string abc = dir.file("abc.txt");
  { std::ofstream(abc, std::ios::binary) << "abc"; }
  EXPECT_EQ(sha256_file(abc), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string empty = dir.file("empty");
  { std::ofstream(empty, std::ios::binary); }
  EXPECT_EQ(sha256_file(empty), sha256_hex(""));
}

TEST(Sha256, MissingFileIsARuntimeErrorNamingIt) {
  test::TempDir dir;
  const std::string path = dir.file("missing.png");
  try {
    sha256_file(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kRuntime);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace noctua
