// `chainlab keygen` as a real process (cli/keygen_command.cc): the two files, their modes and
// their format as docs/security.md describes it, checked with libzmq itself rather than with
// chainlab's own parser; and the refusal to overwrite without --force.
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <zmq.h>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

mode_t ModeOf(const std::string& path) {
  struct stat info {};
  EXPECT_EQ(stat(path.c_str(), &info), 0) << path;
  return info.st_mode & 07777;
}

// The value of the `name = value` line of a key file, or "".
std::string Field(const std::string& text, const std::string& name) {
  for (const std::string& line : LinesWith(text, {name + " = "})) {
    if (line.rfind(name + " = ", 0) == 0) return line.substr(name.size() + 3);
  }
  return "";
}

bool DecodesTo32Bytes(const std::string& z85) {
  std::uint8_t binary[32];
  return z85.size() == 40 && zmq_z85_decode(binary, z85.c_str()) != nullptr;
}

TEST(KeygenCommandTest, WritesAPublicFileAndASecretFileWithTheirModesAndAMatchingPair) {
  TempDir dir;
  const std::string base = dir.File("worker-7");
  RunResult keygen = RunChainlab({"keygen", "--out", base}, 30s);
  ASSERT_EQ(keygen.code(), 0) << keygen.Describe();

  EXPECT_EQ(ModeOf(base + ".pub"), 0644u);
  EXPECT_EQ(ModeOf(base + ".key"), 0600u);
  const std::string pub = ReadFile(base + ".pub");
  ASSERT_EQ(pub.size(), 41u) << "one line of 40 characters: '" << pub << "'";
  EXPECT_EQ(pub.back(), '\n');
  const std::string public_key = pub.substr(0, 40);
  EXPECT_EQ(Trim(keygen.out), public_key) << "stdout is the public key";

  const std::string key_file = ReadFile(base + ".key");
  EXPECT_EQ(key_file.front(), '#') << "a comment header";
  EXPECT_EQ(Field(key_file, "public"), public_key);
  const std::string secret_key = Field(key_file, "secret");
  ASSERT_TRUE(DecodesTo32Bytes(public_key)) << public_key;
  ASSERT_TRUE(DecodesTo32Bytes(secret_key)) << secret_key;
  char derived[41] = {0};
  ASSERT_EQ(zmq_curve_public(derived, secret_key.c_str()), 0);
  EXPECT_EQ(public_key, derived);
}

TEST(KeygenCommandTest, RefusesToOverwriteWithoutForceAndReplacesWithIt) {
  TempDir dir;
  const std::string base = dir.File("master");
  ASSERT_EQ(RunChainlab({"keygen", "--out", base}, 30s).code(), 0);
  const std::string pub = ReadFile(base + ".pub"), key = ReadFile(base + ".key");

  RunResult again = RunChainlab({"keygen", "--out", base}, 30s);
  EXPECT_EQ(again.code(), 2) << again.Describe();
  EXPECT_NE(again.err.find("exists; add --force"), std::string::npos) << again.Describe();
  EXPECT_EQ(ReadFile(base + ".pub"), pub);
  EXPECT_EQ(ReadFile(base + ".key"), key);

  RunResult forced = RunChainlab({"keygen", "--out", base, "--force"}, 30s);
  EXPECT_EQ(forced.code(), 0) << forced.Describe();
  EXPECT_NE(ReadFile(base + ".pub"), pub);
  EXPECT_NE(ReadFile(base + ".key"), key);
  EXPECT_EQ(ModeOf(base + ".key"), 0600u);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 2) << "temporary files left behind";
}

// As root, for a service account (docs/security.md, "Who reads each key"): both files are that
// account's, the .key still 0600, so the account reads it and nobody else does.
TEST(KeygenCommandTest, OwnerGivesBothFilesToTheAccountThatReadsTheKey) {
  if (geteuid() != 0) GTEST_SKIP() << "giving files to another user needs root (CI runs as root)";
  TempDir dir;
  const std::string base = dir.File("master");
  RunResult keygen = RunChainlab({"keygen", "--out", base, "--owner", "nobody:nogroup"}, 30s);
  ASSERT_EQ(keygen.code(), 0) << keygen.Describe();
  struct stat key {}, pub {};
  ASSERT_EQ(stat((base + ".key").c_str(), &key), 0);
  ASSERT_EQ(stat((base + ".pub").c_str(), &pub), 0);
  const passwd* nobody = getpwnam("nobody");
  ASSERT_NE(nobody, nullptr);
  EXPECT_EQ(key.st_uid, nobody->pw_uid);
  EXPECT_EQ(pub.st_uid, nobody->pw_uid);
  EXPECT_EQ(key.st_gid, pub.st_gid);
  EXPECT_NE(key.st_gid, 0u) << "the group given, not root's";
  EXPECT_EQ(key.st_mode & 07777, 0600u);
  EXPECT_EQ(pub.st_mode & 07777, 0644u);
  EXPECT_NE(keygen.err.find("readable by nobody:nogroup only"), std::string::npos) << keygen.Describe();
}

TEST(KeygenCommandTest, AnUnknownOwnerIsRefusedBeforeAnythingIsWritten) {
  TempDir dir;
  const std::string base = dir.File("master");
  RunResult keygen = RunChainlab({"keygen", "--out", base, "--owner", "no-such-user-here"}, 30s);
  EXPECT_EQ(keygen.code(), 2) << keygen.Describe();
  EXPECT_NE(keygen.err.find("--owner: no user 'no-such-user-here' on this machine"), std::string::npos)
      << keygen.Describe();
  EXPECT_FALSE(FileExists(base + ".key"));
  EXPECT_FALSE(FileExists(base + ".pub"));
}

TEST(KeygenCommandTest, AMissingFolderFailsClearly) {
  TempDir dir;
  RunResult keygen = RunChainlab({"keygen", "--out", dir.File("no-such-folder/master")}, 30s);
  EXPECT_EQ(keygen.code(), 2) << keygen.Describe();
  EXPECT_NE(keygen.err.find("no-such-folder"), std::string::npos) << keygen.Describe();
}

}  // namespace
}  // namespace chainlab::itest
