#include "dashboard/connection_limit.h"

#include <utility>

namespace chainlab {

ConnectionLimit::ConnectionLimit(int per_address, int total) : per_address_(per_address), total_(total) {}

std::optional<ConnectionLimit::Lease> ConnectionLimit::TryAcquire(const std::string& address) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (held_total_ >= total_) return std::nullopt;
  int& held = held_[address];
  if (held >= per_address_) return std::nullopt;
  ++held;
  ++held_total_;
  return Lease(this, address);
}

int ConnectionLimit::HeldBy(const std::string& address) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = held_.find(address);
  return it == held_.end() ? 0 : it->second;
}

int ConnectionLimit::Held() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return held_total_;
}

void ConnectionLimit::Give(const std::string& address) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = held_.find(address);
  if (it == held_.end()) return;
  if (--it->second == 0) held_.erase(it);
  --held_total_;
}

ConnectionLimit::Lease::Lease(ConnectionLimit* limit, std::string address)
    : limit_(limit), address_(std::move(address)) {}

ConnectionLimit::Lease::Lease(Lease&& other) noexcept
    : limit_(std::exchange(other.limit_, nullptr)), address_(std::move(other.address_)) {}

ConnectionLimit::Lease& ConnectionLimit::Lease::operator=(Lease&& other) noexcept {
  if (this != &other) {
    Release();
    limit_ = std::exchange(other.limit_, nullptr);
    address_ = std::move(other.address_);
  }
  return *this;
}

ConnectionLimit::Lease::~Lease() { Release(); }

void ConnectionLimit::Lease::Release() {
  if (limit_ != nullptr) limit_->Give(address_);
  limit_ = nullptr;
}

}  // namespace chainlab
