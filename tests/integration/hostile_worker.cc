// A hostile worker for the tests: it speaks the wire protocol with the generated protobuf classes
// only (no chainlab evaluation code, no chainlab wire helpers: it builds and parses envelopes
// itself), says a correct hello unless told otherwise, and answers what it is given as its mode
// says. It ends when the master refuses it for good (exit 0, printing the reject's code), or after
// --seconds (exit 1: it was never cut off).
//
//   hostile_worker --connect EP --fingerprint FP --numerics NFP --mode MODE [--worker-id ID] [--seconds S]
//                  [--share FILE] [--connections N --hosts NAME,NAME,...] [--curve-key FILE --server-public FILE]
//
// --connections N opens N connections (one DEALER each; worker ids ID/1 .. ID/N), each saying the
// host of --hosts in turn; with --curve-key (a `chainlab keygen` key file: "public = " and "secret = "
// lines) and --server-public (the master's .pub) every connection uses that one key. It ends (exit 0)
// once the master has refused every connection for good.
//
// Modes:
//   version                hello with protocol version 99
//   older                  hello with the protocol version before this chainlab's (an older build)
//   fingerprint            hello with another model fingerprint
//   numerics               hello with another numerics fingerprint (a machine that computes other bits)
//   fitness-range          fitness 2.5
//   fitness-nan            fitness NaN
//   success-below          a success with fitness 1.5
//   above-without-success  fitness 1.95 and no success
//   success-after-last     fitness 1.99, a success 50 steps after the last step
//   steps-over             more steps than asked
//   early-stop-success     an early stop with a success
//   refuse                 refuses every item (an error result)
//   not-leased             results for evaluations it was never given (ids read from --share)
//   hoard                  writes the ids it is given to --share and answers nothing, then leaves
//   lie                    plausible lies: fitness 1.9, a success at step 3, every step simulated
//   contradict             a different plausible fitness for every answer, even to the same item asked again
//   early-stop-lie         a rejected child: fitness 0.001, "stood still" after 52 steps (a lie about the steps)
//   cpu-absurd             fitness 0.001, every step simulated, and a claim of 1e9 CPU seconds
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "chainlab.pb.h"
#include "common/version.h"  // (constants only: the protocol version it speaks)

namespace {

using Clock = std::chrono::steady_clock;
namespace wire = chainlab::wire;

constexpr std::uint32_t kVersion = chainlab::kProtocolVersion;  // the protocol this hostile worker speaks (proto/wire.h)

struct Options {
  std::string endpoint, fingerprint, numerics, mode, worker_id = "hostile", share;
  double seconds = 60;
  int connections = 1;
  std::vector<std::string> hosts = {"hostile-host"};
  std::string public_z85, secret_z85, server_public_z85;  // CURVE, all or none
};

// The value of the line "NAME = VALUE" of a chainlab key file, or "".
std::string KeyLine(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(name + " = ", 0) == 0) return line.substr(name.size() + 3);
  }
  return "";
}

std::string FirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

bool Send(zmq::socket_t& socket, wire::Envelope& envelope, std::uint32_t version = kVersion) {
  envelope.set_protocol_version(version);
  const std::string bytes = envelope.SerializeAsString();
  return socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait).has_value();
}

// The lie for one item, as the mode says; false if the mode answers nothing.
bool Lie(const Options& o, const wire::EvaluationItem& item, wire::EvaluationResult* r) {
  static std::int64_t answers = 0;  // (this test program's own: a count for "contradict")
  ++answers;
  r->set_evaluation_id(item.evaluation_id());
  r->set_fitness(0.3);
  r->set_first_success_step(-1);
  r->set_steps_simulated(item.steps());
  r->set_cpu_seconds(0.001);
  const std::string& m = o.mode;
  if (m == "fitness-range") {
    r->set_fitness(2.5);
  } else if (m == "fitness-nan") {
    r->set_fitness(std::numeric_limits<double>::quiet_NaN());
  } else if (m == "success-below") {
    r->set_fitness(1.5);
    r->set_success(true);
    r->set_first_success_step(3);
  } else if (m == "above-without-success") {
    r->set_fitness(1.95);
  } else if (m == "success-after-last") {
    r->set_fitness(1.99);
    r->set_success(true);
    r->set_first_success_step(static_cast<std::int32_t>(item.steps()) + 50);
  } else if (m == "steps-over") {
    r->set_steps_simulated(item.steps() + 7);
  } else if (m == "early-stop-success") {
    r->set_fitness(1.9);
    r->set_success(true);
    r->set_first_success_step(3);
    r->set_early_stopped(true);
  } else if (m == "refuse") {
    r->set_error("refused: I do not feel like it");
  } else if (m == "lie") {
    r->set_fitness(1.9);
    r->set_success(true);
    r->set_first_success_step(3);
  } else if (m == "contradict") {
    r->set_fitness(0.3 + 1e-6 * static_cast<double>(answers % 100000));
  } else if (m == "early-stop-lie") {
    r->set_fitness(0.001);
    r->set_steps_simulated(std::min<std::int32_t>(52, static_cast<std::int32_t>(item.steps())));
    r->set_early_stopped(item.steps() > 52);
  } else if (m == "cpu-absurd") {
    r->set_fitness(0.001);
    r->set_cpu_seconds(1e9);
  } else {
    return false;
  }
  return true;
}

struct Connection {
  zmq::socket_t socket;
  std::string worker_id;
  bool refused = false;
};

int Run(const Options& o) {
  zmq::context_t context(1);
  std::vector<Connection> connections;
  for (int k = 0; k < o.connections; ++k) {
    Connection c{zmq::socket_t(context, zmq::socket_type::dealer),
                 o.connections == 1 ? o.worker_id : o.worker_id + "/" + std::to_string(k + 1)};
    c.socket.set(zmq::sockopt::linger, 0);
    if (!o.secret_z85.empty()) {
      c.socket.set(zmq::sockopt::curve_serverkey, o.server_public_z85);
      c.socket.set(zmq::sockopt::curve_publickey, o.public_z85);
      c.socket.set(zmq::sockopt::curve_secretkey, o.secret_z85);
    }
    c.socket.connect(o.endpoint);
    wire::Envelope hello;
    wire::Hello* h = hello.mutable_hello();
    h->set_worker_id(c.worker_id);
    h->set_host(o.hosts[static_cast<std::size_t>(k) % o.hosts.size()]);
    h->set_pid(static_cast<std::uint32_t>(getpid()));
    h->set_capacity(1);
    h->set_model_fingerprint(o.mode == "fingerprint" ? "00000000deadbeef" : o.fingerprint);
    h->set_numerics_fingerprint(o.mode == "numerics" ? "0000000000f1f1f1" : o.numerics);
    h->set_cpu("Hostile CPU (fma avx2)");
    Send(c.socket, hello, o.mode == "version" ? 99 : o.mode == "older" ? kVersion - 1 : kVersion);
    connections.push_back(std::move(c));
  }

  std::set<std::uint64_t> given;
  std::int64_t sent = 0, rejects = 0;
  int refused = 0;
  const Clock::time_point end = Clock::now() + std::chrono::milliseconds(static_cast<int>(o.seconds * 1000));
  Clock::time_point last_heartbeat = Clock::now();
  while (Clock::now() < end) {
    std::vector<zmq::pollitem_t> items;
    for (Connection& c : connections) items.push_back({c.socket.handle(), 0, ZMQ_POLLIN, 0});
    zmq::poll(items.data(), items.size(), std::chrono::milliseconds(50));
    if (Clock::now() - last_heartbeat > std::chrono::milliseconds(300)) {
      for (Connection& c : connections) {
        if (c.refused) continue;
        wire::Envelope heartbeat;
        heartbeat.mutable_heartbeat();
        Send(c.socket, heartbeat);
      }
      last_heartbeat = Clock::now();
      if (o.mode == "not-leased" && !o.share.empty()) {  // answer what another worker was given
        std::ifstream in(o.share);
        wire::Envelope results;
        for (std::uint64_t id; in >> id;) {
          wire::EvaluationResult* r = results.mutable_results()->add_results();
          r->set_evaluation_id(id);
          r->set_fitness(0.2);
          r->set_first_success_step(-1);
          r->set_steps_simulated(100);
          if (results.results().results_size() >= 3) break;
        }
        if (results.results().results_size() > 0) {
          Send(connections.front().socket, results);
          sent += results.results().results_size();
        }
      }
    }
    for (std::size_t k = 0; k < connections.size(); ++k) {
      Connection& c = connections[k];
      if (!(items[k].revents & ZMQ_POLLIN) || c.refused) continue;
      zmq::message_t message;
      if (!c.socket.recv(message, zmq::recv_flags::dontwait)) continue;
      wire::Envelope envelope;
      if (!envelope.ParseFromArray(message.data(), static_cast<int>(message.size()))) continue;
      if (envelope.has_reject()) {
        ++rejects;
        if (envelope.reject().fatal()) {
          c.refused = true;
          std::printf("%s refused for good: code %d (protocol version %u), after %lld results and %lld rejects: %s\n",
                      c.worker_id.c_str(), static_cast<int>(envelope.reject().code()),
                      static_cast<unsigned>(envelope.protocol_version()), static_cast<long long>(sent),
                      static_cast<long long>(rejects), envelope.reject().reason().c_str());
          std::fflush(stdout);
          if (++refused == o.connections) return 0;
        }
        continue;
      }
      if (!envelope.has_request()) continue;
      wire::Envelope results;
      for (const wire::EvaluationItem& it : envelope.request().items()) {
        given.insert(it.evaluation_id());
        if (Lie(o, it, results.mutable_results()->add_results())) continue;
        results.mutable_results()->mutable_results()->RemoveLast();
      }
      if (o.mode == "hoard" && !o.share.empty()) {
        std::ofstream out(o.share + ".partial");
        for (std::uint64_t id : given) out << id << "\n";
        out.close();
        std::rename((o.share + ".partial").c_str(), o.share.c_str());
      }
      if (results.results().results_size() > 0) {
        Send(c.socket, results);
        sent += results.results().results_size();
      }
    }
  }
  if (o.mode == "hoard") {
    wire::Envelope drain;
    drain.mutable_drain()->set_reason("hoarder leaving");
    Send(connections.front().socket, drain);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::printf("hoarded %zu items\n", given.size());
    return 0;
  }
  std::printf("never cut off (%d of %d connections refused): %lld results sent, %lld rejects\n", refused,
              o.connections, static_cast<long long>(sent), static_cast<long long>(rejects));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--connect") o.endpoint = value;
    else if (flag == "--fingerprint") o.fingerprint = value;
    else if (flag == "--numerics") o.numerics = value;
    else if (flag == "--mode") o.mode = value;
    else if (flag == "--worker-id") o.worker_id = value;
    else if (flag == "--seconds") o.seconds = std::stod(value);
    else if (flag == "--share") o.share = value;
    else if (flag == "--connections") o.connections = std::max(1, std::stoi(value));
    else if (flag == "--hosts") {
      o.hosts.clear();
      std::stringstream list(value);
      for (std::string host; std::getline(list, host, ',');) o.hosts.push_back(host);
    } else if (flag == "--curve-key") {
      o.public_z85 = KeyLine(value, "public");
      o.secret_z85 = KeyLine(value, "secret");
    } else if (flag == "--server-public") o.server_public_z85 = FirstLine(value);
    else {
      std::cerr << "hostile_worker: unknown flag " << flag << "\n";
      return 2;
    }
  }
  if (o.endpoint.empty() || o.mode.empty()) {
    std::cerr << "hostile_worker: --connect and --mode are required\n";
    return 2;
  }
  return Run(o);
}
