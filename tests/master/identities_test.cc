// Tests of master/identities.h: each identity is its own type, made from a string only on purpose,
// compared and hashed by its string.
#include "master/identities.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <type_traits>
#include <unordered_map>

namespace chainlab {
namespace {

// The compiler tells them apart: no identity is made from a string, or from another, implicitly.
static_assert(!std::is_convertible_v<std::string, RoutingId>);
static_assert(!std::is_convertible_v<const char*, WorkerId>);
static_assert(!std::is_convertible_v<RoutingId, WorkerId>);
static_assert(!std::is_convertible_v<Machine, PublicKey>);
static_assert(!std::is_convertible_v<PublicKey, std::string>);
static_assert(!std::is_same_v<RoutingId, WorkerId> && !std::is_same_v<Machine, Culprit>);

TEST(Identity, ComparesOrdersAndHashesByItsString) {
  const WorkerId a("node7:412/0"), b("node7:412/1");
  EXPECT_EQ(a, WorkerId("node7:412/0"));
  EXPECT_NE(a, b);
  EXPECT_TRUE(a < b);
  EXPECT_EQ(a.str(), "node7:412/0");
  EXPECT_EQ(std::hash<WorkerId>{}(a), std::hash<std::string>{}("node7:412/0"));
  EXPECT_TRUE(PublicKey().empty()) << "the plaintext key";
  EXPECT_EQ((std::set<Machine>{Machine("local"), Machine("10.0.0.2"), Machine("local")}).size(), 2u);
}

TEST(Identity, KeysAnUnorderedMap) {
  std::unordered_map<RoutingId, int> in_flight;
  in_flight[RoutingId(std::string("\0\x01", 2))] = 3;  // routing ids are bytes, not text
  in_flight[RoutingId("conn")] = 1;
  EXPECT_EQ(in_flight.at(RoutingId(std::string("\0\x01", 2))), 3);
  EXPECT_EQ(in_flight.count(RoutingId(std::string("\0", 1))), 0u);
  EXPECT_EQ(in_flight.size(), 2u);
}

}  // namespace
}  // namespace chainlab
