// Tests of dashboard/access.h: bind addresses, token files, the
// constant-time comparison, where a request's token is found, and the fixed list of static files.
#include "dashboard/access.h"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::ScratchDir;

TEST(ParseBindAddress, HostPortIPv6AndDefaults) {
  auto a = ParseBindAddress("127.0.0.1:9000");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.value().host, "127.0.0.1");
  EXPECT_EQ(a.value().port, 9000);
  auto b = ParseBindAddress("[::1]:0");
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(b.value().host, "::1");
  EXPECT_EQ(b.value().port, 0);
  EXPECT_EQ(ParseBindAddress("localhost").value().port, kDefaultDashboardPort);
}

TEST(ParseBindAddress, BadAddressesNameTheProblem) {
  EXPECT_TRUE(Contains(ParseBindAddress(":80").status().message(), "no host"));
  EXPECT_TRUE(Contains(ParseBindAddress("127.0.0.1:http").status().message(), "0 to 65535"));
  EXPECT_TRUE(Contains(ParseBindAddress("127.0.0.1:70000").status().message(), "0 to 65535"));
  EXPECT_TRUE(Contains(ParseBindAddress("127.0.0.1:").status().message(), "empty port"));
  EXPECT_TRUE(Contains(ParseBindAddress("::1:80").status().message(), "brackets"));
}

std::string Write(const ScratchDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.File(name);
  std::ofstream(path) << text;
  return path;
}

TEST(ReadTokenFile, TheFirstLineTrimmedAndChecked) {
  ScratchDir dir;
  auto token = ReadTokenFile(Write(dir, "t", "  abcdefghijklmnopqrstuvwx  \nsecond line\n"));
  ASSERT_TRUE(token.ok()) << token.status().message();
  EXPECT_EQ(token.value(), "abcdefghijklmnopqrstuvwx");
  EXPECT_TRUE(Contains(ReadTokenFile(dir.File("missing")).status().message(), "cannot read"));
  EXPECT_TRUE(Contains(ReadTokenFile(Write(dir, "e", "\n")).status().message(), "empty"));
  EXPECT_TRUE(Contains(ReadTokenFile(Write(dir, "s", "short\n")).status().message(), "16 to 4096"));
  EXPECT_TRUE(Contains(ReadTokenFile(Write(dir, "w", "abcdefgh ijklmnopqrst\n")).status().message(), "printable"));
}

TEST(ConstantTimeEquals, EqualOnlyForTheSameBytes) {
  EXPECT_TRUE(ConstantTimeEquals("secret-token-123", "secret-token-123"));
  EXPECT_FALSE(ConstantTimeEquals("secret-token-123", "secret-token-124"));
  EXPECT_FALSE(ConstantTimeEquals("secret-token-123", "secret-token-12"));
  EXPECT_FALSE(ConstantTimeEquals("", "x"));
  EXPECT_TRUE(ConstantTimeEquals("", ""));
}

TEST(RequestToken, BearerThenCookieThenQuery) {
  EXPECT_EQ(RequestToken("Bearer abc", "chainlab_token=def", "ghi"), "abc");
  EXPECT_EQ(RequestToken("", "a=1; chainlab_token=def; b=2", "ghi"), "def");
  EXPECT_EQ(RequestToken("Basic xyz", "a=1", "ghi"), "ghi");
  EXPECT_EQ(RequestToken("", "", ""), "");
}

TEST(StaticFiles, AFixedListAndEveryMissingFileNamed) {
  ScratchDir web, three;
  for (const char* f : {"index.html", "app.js", "charts.js", "replay.js", "style.css"}) Write(web, f, "x");
  auto missing = StaticFiles(web.path().string(), three.path().string());
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(Contains(missing.status().message(), "three.min.js"));
  EXPECT_TRUE(Contains(missing.status().message(), "OrbitControls.js"));
  Write(three, "three.min.js", "x");
  std::filesystem::create_directories(three.path() / "examples" / "js" / "controls");
  Write(three, "examples/js/controls/OrbitControls.js", "x");
  auto files = StaticFiles(web.path().string(), three.path().string());
  ASSERT_TRUE(files.ok()) << files.status().message();
  EXPECT_EQ(files.value().count("/"), 1u);
  EXPECT_EQ(files.value().count("/three.min.js"), 1u);
  EXPECT_EQ(files.value().count("/../etc/passwd"), 0u);
  EXPECT_EQ(files.value().size(), 8u);
}

}  // namespace
}  // namespace chainlab
