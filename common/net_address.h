// Host and port text as people write them (`--bind`, an HTTP Host header) and ZeroMQ endpoints
// carry them, parsed once: "HOST", "HOST:PORT", "[IPv6]" and "[IPv6]:PORT".
#pragma once

#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace chainlab {

// What SplitHostPort found. `host` is always its best reading of the host (IPv6 without brackets),
// so that a lenient caller (a Host header) can use it; `problem` is empty for well-formed text and
// otherwise says what is wrong, for a strict caller (a --bind flag) to report.
struct HostPort {
  std::string host;
  std::optional<std::string> port;  // the text after the colon, if there is a colon (may be empty)
  std::string problem;
};

// Splits `text`. Problems: "'[' without ']'", "expected ':PORT' after ']'", and an IPv6 address
// without brackets ("write an IPv6 address in brackets, e.g. [::1]:8080"; `host` is then the text
// before the first colon). An empty host or port is not a problem here: callers decide.
HostPort SplitHostPort(std::string_view text);

// `host` as it is written before ":PORT": an IPv6 address in brackets, anything else as it is.
std::string BracketedHost(std::string_view host);

// True for 127.0.0.0/8, ::1 and "localhost": addresses only this machine reaches.
bool IsLoopbackHost(std::string_view host);

// The name of the master's own machine (loopback and the master's interfaces) as MachineOfAddress gives it.
inline constexpr const char* kOwnMachine = "local";

// The machine a peer address names, as the master counts machines (docs/verification.md): every
// loopback address, an address the socket could not say (ipc://, inproc://) and an address of
// `own_addresses` (the master's own interfaces: OwnAddresses in common/host.h) is "local"; any
// other address is itself.
std::string MachineOfAddress(std::string_view peer_address, const std::set<std::string>& own_addresses = {});

// An IP address as inet_ntop writes it ("10.0.0.5", "fe80::1"; an IPv4-mapped IPv6 address as its
// IPv4 address), or `address` as it is if it is not an IP address.
std::string CanonicalAddress(std::string_view address);

// True for a ZeroMQ endpoint only this machine reaches, by its prefix (docs/security.md):
// tcp://127., tcp://localhost:, tcp://[::1]:, ipc:// and inproc://. False for wildcards
// (tcp://*:5555), interface names and every other host.
bool IsLoopbackEndpoint(std::string_view endpoint);

}  // namespace chainlab
