// Tests of the door's pure parts: dashboard/connection_limit.h (the per-address and total caps, and
// their leases) and where a request head ends (dashboard/door.h). The door against real clients is
// tests/dashboard/test_dashboard_door.py.
#include <gtest/gtest.h>

#include <optional>
#include <utility>
#include <vector>

#include "dashboard/connection_limit.h"
#include "dashboard/door.h"

namespace chainlab {
namespace {

TEST(ConnectionLimit, OneAddressGetsItsCapAndNoMore) {
  ConnectionLimit limit(2, 10);
  std::optional<ConnectionLimit::Lease> a = limit.TryAcquire("10.0.0.1");
  std::optional<ConnectionLimit::Lease> b = limit.TryAcquire("10.0.0.1");
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(limit.TryAcquire("10.0.0.1"));
  EXPECT_TRUE(limit.TryAcquire("10.0.0.2"));  // another address is not affected (and gives it back)
  EXPECT_EQ(limit.HeldBy("10.0.0.1"), 2);
  EXPECT_EQ(limit.Held(), 2);
}

TEST(ConnectionLimit, ALeaseIsGivenBackWhenDestroyedNotWhenMoved) {
  ConnectionLimit limit(1, 10);
  std::optional<ConnectionLimit::Lease> a = limit.TryAcquire("10.0.0.1");
  ASSERT_TRUE(a);
  ConnectionLimit::Lease moved = std::move(*a);
  a.reset();  // the moved-from lease holds nothing
  EXPECT_EQ(limit.HeldBy("10.0.0.1"), 1);
  EXPECT_FALSE(limit.TryAcquire("10.0.0.1"));
  moved = ConnectionLimit::Lease();  // assigning over a lease gives it back
  EXPECT_EQ(limit.HeldBy("10.0.0.1"), 0);
  EXPECT_TRUE(limit.TryAcquire("10.0.0.1"));
  EXPECT_EQ(limit.Held(), 0);
}

TEST(ConnectionLimit, AllAddressesTogetherGetTheTotal) {
  ConnectionLimit limit(5, 3);
  std::vector<ConnectionLimit::Lease> held;
  for (const char* address : {"10.0.0.1", "10.0.0.2", "10.0.0.3"}) held.push_back(*limit.TryAcquire(address));
  EXPECT_FALSE(limit.TryAcquire("10.0.0.4"));
  EXPECT_EQ(limit.HeldBy("10.0.0.4"), 0);  // a refusal leaves no trace
  held.pop_back();
  EXPECT_TRUE(limit.TryAcquire("10.0.0.4"));
}

TEST(RequestHeadEnd, OnlyTheEmptyLineEndsAHead) {
  EXPECT_EQ(RequestHeadEnd(""), std::string::npos);
  EXPECT_EQ(RequestHeadEnd("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n"), std::string::npos);  // half a request
  EXPECT_EQ(RequestHeadEnd("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r"), std::string::npos);
  EXPECT_EQ(RequestHeadEnd("GET / HTTP/1.1\n\n"), std::string::npos);  // cpp-httplib needs CRLF too
  const std::string head = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  EXPECT_EQ(RequestHeadEnd(head), head.size());
  EXPECT_EQ(RequestHeadEnd(head + "body"), head.size());
}

TEST(TooLongAnswer, A414WhileTheRequestLineHasNotEndedElseA431) {
  const std::string line = TooLongAnswer("GET /" + std::string(70000, 'a'));
  EXPECT_EQ(line.rfind("HTTP/1.1 414 URI Too Long\r\n", 0), 0u) << line.substr(0, 60);
  EXPECT_NE(line.find("\"status\":414"), std::string::npos);
  const std::string head = TooLongAnswer("GET / HTTP/1.1\r\nX-Big: " + std::string(70000, 'b'));
  EXPECT_EQ(head.rfind("HTTP/1.1 431 Request Header Fields Too Large\r\n", 0), 0u) << head.substr(0, 60);
  for (const std::string& answer : {line, head}) {
    EXPECT_NE(answer.find("\r\nConnection: close\r\n"), std::string::npos);
    const std::size_t body = RequestHeadEnd(answer);
    ASSERT_NE(body, std::string::npos);
    EXPECT_NE(answer.find("Content-Length: " + std::to_string(answer.size() - body) + "\r\n"), std::string::npos);
  }
}

}  // namespace
}  // namespace chainlab
