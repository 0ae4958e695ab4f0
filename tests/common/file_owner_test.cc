// common/file_owner.h: owners named as chown(1) names them, against this machine's user database
// (Debian's base users root and nobody, group nogroup), and a real chown of a temp file as root.
#include "common/file_owner.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

namespace chainlab {
namespace {

TEST(FileOwnerTest, AUserAloneTakesItsPrimaryGroup) {
  auto root = ParseFileOwner("root");
  ASSERT_TRUE(root.ok()) << root.status().message();
  EXPECT_EQ(root.value().uid, 0u);
  EXPECT_EQ(root.value().gid, 0u);
  EXPECT_EQ(root.value().text, "root");
}

TEST(FileOwnerTest, UserAndGroupByNameOrNumber) {
  auto named = ParseFileOwner("root:nogroup");
  ASSERT_TRUE(named.ok()) << named.status().message();
  EXPECT_EQ(named.value().uid, 0u);
  EXPECT_NE(named.value().gid, 0u);
  auto numeric = ParseFileOwner("4242:4343");
  ASSERT_TRUE(numeric.ok()) << numeric.status().message();
  EXPECT_EQ(numeric.value().uid, 4242u);
  EXPECT_EQ(numeric.value().gid, 4343u);
}

TEST(FileOwnerTest, UnknownOrMalformedOwnersNameTheProblem) {
  auto user = ParseFileOwner("no-such-user-here");
  ASSERT_FALSE(user.ok());
  EXPECT_EQ(user.status().message(), "no user 'no-such-user-here' on this machine");
  auto group = ParseFileOwner("root:no-such-group-here");
  ASSERT_FALSE(group.ok());
  EXPECT_EQ(group.status().message(), "no group 'no-such-group-here' on this machine");
  for (const char* bad : {"", ":root", "root:"}) {
    auto parsed = ParseFileOwner(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_NE(parsed.status().message().find("not USER or USER:GROUP: '"), std::string::npos) << bad;
  }
  // An id without an entry has no primary group to take.
  auto lone = ParseFileOwner("4242");
  ASSERT_FALSE(lone.ok());
  EXPECT_NE(lone.status().message().find("give USER:GROUP"), std::string::npos);
}

TEST(FileOwnerTest, RootGivesAFileToAnotherUser) {
  if (geteuid() != 0) GTEST_SKIP() << "chown to another user needs root (CI runs as root)";
  char path[] = "/tmp/chainlab-file-owner-XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  auto nobody = ParseFileOwner("nobody:nogroup");
  ASSERT_TRUE(nobody.ok()) << nobody.status().message();
  EXPECT_EQ(FileOwnerProblem(nobody.value()), "");
  ASSERT_TRUE(GiveFileTo(path, nobody.value()).ok());
  struct stat info {};
  ASSERT_EQ(stat(path, &info), 0);
  EXPECT_EQ(info.st_uid, nobody.value().uid);
  EXPECT_EQ(info.st_gid, nobody.value().gid);
  Status missing = GiveFileTo(std::string(path) + ".gone", nobody.value());
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("No such file"), std::string::npos) << missing.message();
  std::remove(path);
}

}  // namespace
}  // namespace chainlab
