// Tests of proto/curve_keys.h: key pairs written and read back, the NAME.key parser, allow-lists
// from a file or a folder, and the errors that name the file and line.
#include "proto/curve_keys.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <zmq.h>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

mode_t ModeOf(const std::string& path) {
  struct stat info {};
  EXPECT_EQ(stat(path.c_str(), &info), 0) << path;
  return info.st_mode & 07777;
}

class CurveKeysTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(CurveAvailable()) << "this libzmq lacks CURVE";
    auto a = GenerateKeyPair(), b = GenerateKeyPair();
    ASSERT_TRUE(a.ok() && b.ok());
    a_ = a.value();
    b_ = b.value();
  }
  std::string File(const std::string& name) const { return (dir_.path() / name).string(); }
  std::string KeyFileText(const CurveKeyPair& keys) const {
    return "# a comment\n\npublic = " + keys.public_z85 + "\nsecret = " + keys.secret_z85 + "\n";
  }

  testing::ScratchDir dir_;
  CurveKeyPair a_, b_;
};

TEST_F(CurveKeysTest, GeneratedKeysDecodeTo32BytesAndThePublicKeyIsTheSecretKeys) {
  ASSERT_EQ(a_.public_z85.size(), kZ85KeyLength);
  ASSERT_EQ(a_.secret_z85.size(), kZ85KeyLength);
  std::uint8_t binary[kCurveKeyBytes];
  EXPECT_NE(zmq_z85_decode(binary, a_.public_z85.c_str()), nullptr);
  EXPECT_NE(zmq_z85_decode(binary, a_.secret_z85.c_str()), nullptr);
  char derived[kZ85KeyLength + 1] = {0};
  ASSERT_EQ(zmq_curve_public(derived, a_.secret_z85.c_str()), 0);
  EXPECT_EQ(a_.public_z85, derived);
  EXPECT_NE(a_.public_z85, b_.public_z85);
}

TEST_F(CurveKeysTest, WrittenKeyPairHasTheRightModesAndReadsBack) {
  const std::string base = File("worker-1");
  ASSERT_TRUE(WriteKeyPairFiles(base, a_, false).ok());
  EXPECT_EQ(ModeOf(base + ".pub"), 0644u);
  EXPECT_EQ(ModeOf(base + ".key"), 0600u);
  EXPECT_EQ(ReadAll(base + ".pub"), a_.public_z85 + "\n");
  auto read = ReadKeyPairFile(base + ".key");
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read.value().public_z85, a_.public_z85);
  EXPECT_EQ(read.value().secret_z85, a_.secret_z85);
  auto pub = ReadPublicKeyFile(base + ".pub");
  ASSERT_TRUE(pub.ok()) << pub.status().message();
  EXPECT_EQ(pub.value(), a_.public_z85);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_.path()), {}), 2) << "temporary files left behind";
}

TEST_F(CurveKeysTest, WritingOverAnExistingPairNeedsForceAndLeavesItUntouchedWithout) {
  const std::string base = File("master");
  ASSERT_TRUE(WriteKeyPairFiles(base, a_, false).ok());
  Status again = WriteKeyPairFiles(base, b_, false);
  EXPECT_FALSE(again.ok());
  EXPECT_TRUE(Contains(again.message(), "--force"));
  EXPECT_EQ(ReadAll(base + ".pub"), a_.public_z85 + "\n");
  EXPECT_EQ(ReadKeyPairFile(base + ".key").value().secret_z85, a_.secret_z85);
  // Only the .key there is enough to refuse, and the .pub is then not written either.
  std::filesystem::remove(base + ".pub");
  EXPECT_FALSE(WriteKeyPairFiles(base, b_, false).ok());
  EXPECT_FALSE(std::filesystem::exists(base + ".pub"));
  ASSERT_TRUE(WriteKeyPairFiles(base, b_, true).ok());
  EXPECT_EQ(ReadAll(base + ".pub"), b_.public_z85 + "\n");
  EXPECT_EQ(ReadKeyPairFile(base + ".key").value().secret_z85, b_.secret_z85);
  EXPECT_EQ(ModeOf(base + ".key"), 0600u);
}

// --force replacing a pair where one of the two cannot be installed (a folder in its place): the
// pair left behind is the old one, whole, and no temporary file remains.
TEST_F(CurveKeysTest, AForcedReplacementThatFailsAtThePubLeavesTheOldKey) {
  const std::string base = File("w");
  ASSERT_TRUE(WriteKeyPairFiles(base, a_, false).ok());
  std::filesystem::remove(base + ".pub");
  std::filesystem::create_directory(base + ".pub");
  EXPECT_FALSE(WriteKeyPairFiles(base, b_, true).ok());
  auto key = ReadKeyPairFile(base + ".key");
  ASSERT_TRUE(key.ok()) << key.status().message();
  EXPECT_EQ(key.value().secret_z85, a_.secret_z85) << "the .key was replaced though its .pub could not be";
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_.path()), {}), 2) << "temporary files left behind";
}

TEST_F(CurveKeysTest, AForcedReplacementThatFailsAtTheKeyPutsTheOldPubBack) {
  const std::string base = File("w");
  ASSERT_TRUE(WriteKeyPairFiles(base, a_, false).ok());
  std::filesystem::remove(base + ".key");
  std::filesystem::create_directory(base + ".key");
  EXPECT_FALSE(WriteKeyPairFiles(base, b_, true).ok());
  EXPECT_EQ(ReadAll(base + ".pub"), a_.public_z85 + "\n") << "the .pub is not the old one";
  EXPECT_EQ(ModeOf(base + ".pub"), 0644u);
  EXPECT_TRUE(std::filesystem::is_directory(base + ".key"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_.path()), {}), 2) << "temporary files left behind";
}

TEST_F(CurveKeysTest, AFailedKeyWithoutAnOldPubLeavesNoPub) {
  const std::string base = File("w");
  std::filesystem::create_directory(base + ".key");
  EXPECT_FALSE(WriteKeyPairFiles(base, b_, true).ok());
  EXPECT_FALSE(std::filesystem::exists(base + ".pub"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_.path()), {}), 1) << "temporary files left behind";
}

TEST_F(CurveKeysTest, AKeyFileOthersCanReadGetsAPermissionWarning) {
  const std::string base = File("w");
  ASSERT_TRUE(WriteKeyPairFiles(base, a_, false).ok());
  EXPECT_EQ(KeyFilePermissionProblem(base + ".key"), "");
  ASSERT_EQ(chmod((base + ".key").c_str(), 0640), 0);
  EXPECT_TRUE(Contains(KeyFilePermissionProblem(base + ".key"), "mode 0640"));
  EXPECT_TRUE(ReadKeyPairFile(base + ".key").ok()) << "a warning, not a refusal";
}

TEST_F(CurveKeysTest, KeyFileAcceptsCommentsSpacesAndEitherOrder) {
  Write(File("k.key"),
        "# header\n  # indented comment\n\nsecret=" + a_.secret_z85 + "\r\n\tpublic   =  " + a_.public_z85 + "  \n");
  auto read = ReadKeyPairFile(File("k.key"));
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read.value().public_z85, a_.public_z85);
}

TEST_F(CurveKeysTest, MalformedKeyFilesNameTheFileAndLine) {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"# c\npublic = " + a_.public_z85 + "\nsecret: " + a_.secret_z85 + "\n",
       "k.key:3: expected `public = <z85 key>`"},
      {"public = " + a_.public_z85.substr(1) + "\nsecret = " + a_.secret_z85 + "\n",
       "k.key:1: the public key is 39 characters"},
      {"public = " + a_.public_z85 + "\nsecret = " + a_.secret_z85 + "x\n", "k.key:2: the secret key is 41 characters"},
      {"public = " + a_.public_z85 + "\nsecret = " + std::string(39, 'a') + "~\n",
       "k.key:2: the secret key holds '~' (character 40)"},
      {"public = " + std::string(40, '%') + "\nsecret = " + a_.secret_z85 + "\n",
       "k.key:1: the public key is not valid Z85"},
      {"public = " + a_.public_z85 + "\npublic = " + a_.public_z85 + "\n", "k.key:2: a second public key"},
      {"public = " + a_.public_z85 + "\n", "k.key: no secret key"},
      {"", "k.key: no secret key"},
      {"public = " + b_.public_z85 + "\nsecret = " + a_.secret_z85 + "\n", "not the one of the secret key"},
      {a_.public_z85 + "\n", "k.key:1: a bare public key: this is a .pub file"},
  };
  for (const Case& c : cases) {
    Write(File("k.key"), c.text);
    auto read = ReadKeyPairFile(File("k.key"));
    ASSERT_FALSE(read.ok()) << c.text;
    EXPECT_TRUE(Contains(read.status().message(), c.expected)) << c.text;
  }
  auto missing = ReadKeyPairFile(File("absent.key"));
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(Contains(missing.status().message(), "absent.key"));
}

TEST_F(CurveKeysTest, AllowListFileSkipsBlankLinesCommentsAndDuplicates) {
  Write(File("workers.txt"), "# the lab's workers\n\n" + a_.public_z85 + "\n   \n# " + b_.public_z85 + " retired\n" +
                                 a_.public_z85 + "\n  " + b_.public_z85 + "  \n");
  auto keys = ReadAllowList(File("workers.txt"));
  ASSERT_TRUE(keys.ok()) << keys.status().message();
  EXPECT_EQ(keys.value(), (std::vector<std::string>{a_.public_z85, b_.public_z85}));
}

TEST_F(CurveKeysTest, APubFileIsAOneKeyAllowList) {
  ASSERT_TRUE(WriteKeyPairFiles(File("w"), a_, false).ok());
  auto keys = ReadAllowList(File("w.pub"));
  ASSERT_TRUE(keys.ok()) << keys.status().message();
  EXPECT_EQ(keys.value(), std::vector<std::string>{a_.public_z85});
}

TEST_F(CurveKeysTest, AllowListFolderReadsEveryPubFileAndNothingElse) {
  const std::string folder = File("allowed");
  std::filesystem::create_directory(folder);
  ASSERT_TRUE(WriteKeyPairFiles(folder + "/b", b_, false).ok());  // b.key is in the folder too: ignored
  Write(folder + "/a.pub", a_.public_z85 + "\n");
  Write(folder + "/notes.txt", "not a key\n");
  std::filesystem::create_directory(folder + "/old.pub");  // a folder named *.pub: ignored
  auto keys = ReadAllowList(folder);
  ASSERT_TRUE(keys.ok()) << keys.status().message();
  EXPECT_EQ(keys.value(), (std::vector<std::string>{a_.public_z85, b_.public_z85}));  // name order
}

TEST_F(CurveKeysTest, ABadLineInAnAllowListNamesTheFileAndLine) {
  const std::string folder = File("allowed");
  std::filesystem::create_directory(folder);
  Write(folder + "/a.pub", a_.public_z85 + "\n");
  Write(folder + "/bad.pub", "# fine\n" + b_.public_z85 + "\npublic = " + a_.public_z85 + "\n");
  auto keys = ReadAllowList(folder);
  ASSERT_FALSE(keys.ok());
  EXPECT_TRUE(Contains(keys.status().message(), "bad.pub:3: not a public key")) << keys.status().message();
}

TEST_F(CurveKeysTest, AnEmptyAllowListIsAnError) {
  Write(File("empty.txt"), "# nobody yet\n\n");
  auto from_file = ReadAllowList(File("empty.txt"));
  ASSERT_FALSE(from_file.ok());
  EXPECT_TRUE(Contains(from_file.status().message(), "holds no key"));
  const std::string folder = File("empty-folder");
  std::filesystem::create_directory(folder);
  Write(folder + "/readme.txt", "keys go here\n");
  auto from_folder = ReadAllowList(folder);
  ASSERT_FALSE(from_folder.ok());
  EXPECT_TRUE(Contains(from_folder.status().message(), "no *.pub file"));
  EXPECT_FALSE(ReadAllowList(File("absent")).ok());
}

TEST_F(CurveKeysTest, ADeviceOrAHugeFileIsNotAKeyFile) {
  auto device = ReadAllowList("/dev/zero");
  ASSERT_FALSE(device.ok());
  EXPECT_TRUE(Contains(device.status().message(), "not a regular file"));
  Write(File("huge.txt"), std::string((1 << 20) + 1, '#'));
  auto huge = ReadAllowList(File("huge.txt"));
  ASSERT_FALSE(huge.ok());
  EXPECT_TRUE(Contains(huge.status().message(), "too large"));
}

TEST_F(CurveKeysTest, APublicKeyFileHoldsExactlyOneKey) {
  Write(File("two.pub"), a_.public_z85 + "\n" + b_.public_z85 + "\n");
  auto two = ReadPublicKeyFile(File("two.pub"));
  ASSERT_FALSE(two.ok());
  EXPECT_TRUE(Contains(two.status().message(), "expected one public key, found 2"));
  Write(File("none.pub"), "# empty\n");
  EXPECT_FALSE(ReadPublicKeyFile(File("none.pub")).ok());
}

TEST_F(CurveKeysTest, Z85KeyProblemAcceptsExactlyFortyZ85Characters) {
  EXPECT_EQ(Z85KeyProblem(a_.public_z85), "");
  EXPECT_NE(Z85KeyProblem(""), "");
  EXPECT_NE(Z85KeyProblem(std::string(40, ' ')), "");
  EXPECT_NE(Z85KeyProblem(std::string(40, '"')), "");
  EXPECT_EQ(Z85KeyProblem(std::string(40, '0')), "");
  // The binary key ZAP hands over encodes back to the text.
  std::uint8_t binary[kCurveKeyBytes];
  ASSERT_NE(zmq_z85_decode(binary, a_.public_z85.c_str()), nullptr);
  EXPECT_EQ(Z85EncodeKey(std::string(reinterpret_cast<char*>(binary), sizeof binary)), a_.public_z85);
}

}  // namespace
}  // namespace chainlab
