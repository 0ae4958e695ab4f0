// A hostile worker for the tests: it speaks the wire protocol with the generated protobuf classes
// only (no chainlab evaluation code, no chainlab wire helpers: it builds and parses envelopes
// itself), says a correct hello unless told otherwise, and answers what it is given as its mode
// says. It ends when the master refuses it for good (exit 0, printing the reject's code), or after
// --seconds (exit 1: it was never cut off).
//
//   hostile_worker --connect EP --fingerprint FP --numerics NFP --mode MODE [--worker-id ID] [--seconds S]
//                  [--share FILE]
//
// Modes:
//   version                hello with protocol version 99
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
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "chainlab.pb.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace wire = chainlab::wire;

constexpr std::uint32_t kVersion = 3;  // the protocol this hostile worker speaks (proto/wire.h)

struct Options {
  std::string endpoint, fingerprint, numerics, mode, worker_id = "hostile", share;
  double seconds = 60;
};

bool Send(zmq::socket_t& socket, wire::Envelope& envelope, std::uint32_t version = kVersion) {
  envelope.set_protocol_version(version);
  const std::string bytes = envelope.SerializeAsString();
  return socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait).has_value();
}

// The lie for one item, as the mode says; false if the mode answers nothing.
bool Lie(const Options& o, const wire::EvaluationItem& item, wire::EvaluationResult* r) {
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
  } else {
    return false;
  }
  return true;
}

int Run(const Options& o) {
  zmq::context_t context(1);
  zmq::socket_t socket(context, zmq::socket_type::dealer);
  socket.set(zmq::sockopt::linger, 0);
  socket.connect(o.endpoint);
  wire::Envelope hello;
  wire::Hello* h = hello.mutable_hello();
  h->set_worker_id(o.worker_id);
  h->set_host("hostile-host");
  h->set_pid(static_cast<std::uint32_t>(getpid()));
  h->set_capacity(1);
  h->set_model_fingerprint(o.mode == "fingerprint" ? "00000000deadbeef" : o.fingerprint);
  h->set_numerics_fingerprint(o.mode == "numerics" ? "0000000000f1f1f1" : o.numerics);
  h->set_cpu("Hostile CPU (fma avx2)");
  Send(socket, hello, o.mode == "version" ? 99 : kVersion);

  std::set<std::uint64_t> given;
  std::int64_t sent = 0, rejects = 0;
  const Clock::time_point end = Clock::now() + std::chrono::milliseconds(static_cast<int>(o.seconds * 1000));
  Clock::time_point last_heartbeat = Clock::now();
  while (Clock::now() < end) {
    zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(50));
    if (Clock::now() - last_heartbeat > std::chrono::milliseconds(300)) {
      wire::Envelope heartbeat;
      heartbeat.mutable_heartbeat();
      Send(socket, heartbeat);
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
          Send(socket, results);
          sent += results.results().results_size();
        }
      }
    }
    if (!(item.revents & ZMQ_POLLIN)) continue;
    zmq::message_t message;
    if (!socket.recv(message, zmq::recv_flags::dontwait)) continue;
    wire::Envelope envelope;
    if (!envelope.ParseFromArray(message.data(), static_cast<int>(message.size()))) continue;
    if (envelope.has_reject()) {
      ++rejects;
      if (envelope.reject().fatal()) {
        std::printf("refused for good: code %d, after %lld results and %lld rejects: %s\n",
                    static_cast<int>(envelope.reject().code()), static_cast<long long>(sent),
                    static_cast<long long>(rejects), envelope.reject().reason().c_str());
        return 0;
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
      Send(socket, results);
      sent += results.results().results_size();
    }
  }
  if (o.mode == "hoard") {
    wire::Envelope drain;
    drain.mutable_drain()->set_reason("hoarder leaving");
    Send(socket, drain);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::printf("hoarded %zu items\n", given.size());
    return 0;
  }
  std::printf("never cut off: %lld results sent, %lld rejects\n", static_cast<long long>(sent),
              static_cast<long long>(rejects));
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
