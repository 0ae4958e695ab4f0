// Tests of common/net_address.h: host and port text, what counts as loopback for a host and for a
// ZeroMQ endpoint.
#include "common/net_address.h"

#include <gtest/gtest.h>

#include "common/host.h"

namespace chainlab {
namespace {

TEST(SplitHostPort, HostPortAndBracketedIPv6) {
  HostPort a = SplitHostPort("127.0.0.1:9000");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, "9000");
  EXPECT_TRUE(a.problem.empty());
  HostPort b = SplitHostPort("[::1]:0");
  EXPECT_EQ(b.host, "::1");
  EXPECT_EQ(b.port, "0");
  HostPort c = SplitHostPort("localhost");
  EXPECT_EQ(c.host, "localhost");
  EXPECT_FALSE(c.port.has_value());
  HostPort d = SplitHostPort("[::1]");
  EXPECT_EQ(d.host, "::1");
  EXPECT_FALSE(d.port.has_value());
  EXPECT_EQ(SplitHostPort("127.0.0.1:").port, "");  // empty, but there: callers decide
}

TEST(SplitHostPort, MalformedTextSaysWhyAndStillReadsAHost) {
  EXPECT_EQ(SplitHostPort("[::1").problem, "'[' without ']'");
  HostPort after = SplitHostPort("[::1]x");
  EXPECT_EQ(after.problem, "expected ':PORT' after ']'");
  EXPECT_EQ(after.host, "::1");
  HostPort bare = SplitHostPort("::1:80");
  EXPECT_NE(bare.problem.find("brackets"), std::string::npos);
  EXPECT_EQ(bare.host, "");  // the text before the first colon
}

TEST(BracketedHost, OnlyIPv6GetsBrackets) {
  EXPECT_EQ(BracketedHost("::1"), "[::1]");
  EXPECT_EQ(BracketedHost("127.0.0.1"), "127.0.0.1");
  EXPECT_EQ(BracketedHost("localhost"), "localhost");
}

TEST(IsLoopbackHost, OnlyAddressesThisMachineAloneReaches) {
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackHost("127.8.9.10"));
  EXPECT_TRUE(IsLoopbackHost("::1"));
  EXPECT_TRUE(IsLoopbackHost("localhost"));
  EXPECT_FALSE(IsLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(IsLoopbackHost("::"));
  EXPECT_FALSE(IsLoopbackHost("10.0.0.1"));
  EXPECT_FALSE(IsLoopbackHost("example.org"));
  EXPECT_FALSE(IsLoopbackHost(""));
}

TEST(IsLoopbackEndpoint, LocalTransportsAndLoopbackTcpOnly) {
  EXPECT_TRUE(IsLoopbackEndpoint("tcp://127.0.0.1:5555"));
  EXPECT_TRUE(IsLoopbackEndpoint("tcp://127.0.0.1:*"));
  EXPECT_TRUE(IsLoopbackEndpoint("tcp://127.1:5555"));  // ZeroMQ's resolver reads it as 127.0.0.1
  EXPECT_TRUE(IsLoopbackEndpoint("tcp://localhost:5555"));
  EXPECT_TRUE(IsLoopbackEndpoint("tcp://[::1]:5555"));
  EXPECT_TRUE(IsLoopbackEndpoint("ipc:///tmp/master.sock"));
  EXPECT_TRUE(IsLoopbackEndpoint("inproc://master"));
  EXPECT_FALSE(IsLoopbackEndpoint("tcp://*:5555"));
  EXPECT_FALSE(IsLoopbackEndpoint("tcp://0.0.0.0:5555"));
  EXPECT_FALSE(IsLoopbackEndpoint("tcp://10.0.0.1:5555"));
  EXPECT_FALSE(IsLoopbackEndpoint("tcp://eth0:5555"));
  EXPECT_FALSE(IsLoopbackEndpoint("tcp://::1:5555"));  // IPv6 without brackets is no endpoint
  EXPECT_FALSE(IsLoopbackEndpoint("tcp://localhost.example.org:5555"));
  EXPECT_FALSE(IsLoopbackEndpoint("127.0.0.1:5555"));  // no transport
}

TEST(MachineOfAddress, LoopbackAndTheGivenOwnAddressesAreLocal) {
  EXPECT_EQ(MachineOfAddress("127.0.0.2"), "local");
  EXPECT_EQ(MachineOfAddress(""), "local");
  EXPECT_EQ(MachineOfAddress("10.0.0.1"), "10.0.0.1");
  EXPECT_EQ(MachineOfAddress("10.0.0.1", {"10.0.0.1"}), "local");
  EXPECT_EQ(MachineOfAddress("::ffff:10.0.0.1", {"10.0.0.1"}), "local");
  EXPECT_EQ(MachineOfAddress("10.0.0.2", {"10.0.0.1"}), "10.0.0.2");
  EXPECT_EQ(CanonicalAddress("FE80::0:1"), "fe80::1");
  EXPECT_EQ(CanonicalAddress("not an address"), "not an address");
}

TEST(OwnAddresses, IncludeLoopback) {
  auto own = OwnAddresses();
  ASSERT_TRUE(own.ok()) << own.status().message();
  EXPECT_EQ(own.value().count("127.0.0.1"), 1u);
}

}  // namespace
}  // namespace chainlab
