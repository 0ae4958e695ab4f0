// How many connections the dashboard holds open at once: at most `per_address` from one client
// address and `total` from all together (the door's caps, dashboard/door.h). A connection counts from
// the moment it is accepted until it is closed, also while it waits for a request thread; a Lease is
// that count, given back when the Lease is destroyed.
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace chainlab {

class ConnectionLimit {
 public:
  // REQUIRES: per_address >= 1 and total >= 1.
  ConnectionLimit(int per_address, int total);
  ConnectionLimit(const ConnectionLimit&) = delete;
  ConnectionLimit& operator=(const ConnectionLimit&) = delete;

  // One open connection from an address; movable, not copyable. Destroying it (or assigning over
  // it) gives the connection back. A moved-from or default Lease holds nothing.
  class Lease {
   public:
    Lease() = default;
    Lease(Lease&& other) noexcept;
    Lease& operator=(Lease&& other) noexcept;
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease();

   private:
    friend class ConnectionLimit;
    Lease(ConnectionLimit* limit, std::string address);
    void Release();
    ConnectionLimit* limit_ = nullptr;
    std::string address_;
  };

  // A lease for one more connection from `address` (any text naming the client, e.g. "127.0.0.1");
  // nullopt when `address` already holds per_address leases or all addresses together hold `total`.
  // Thread-safe: leases may be taken and given back from any thread.
  // REQUIRES: this ConnectionLimit outlives every Lease it gives.
  std::optional<Lease> TryAcquire(const std::string& address);

  // The leases `address` holds now, and all of them (for tests and logs).
  int HeldBy(const std::string& address) const;
  int Held() const;

 private:
  void Give(const std::string& address);

  const int per_address_;
  const int total_;
  mutable std::mutex mutex_;
  std::map<std::string, int> held_;  // address -> leases; no entry for 0
  int held_total_ = 0;
};

}  // namespace chainlab
