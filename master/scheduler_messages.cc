// The scheduler (scheduler_impl.h): its set-up (cut-off workers, CURVE, the allow-list) and the socket: receiving,
// decoding, refusing, hello.
#include "master/scheduler_impl.h"

#include "common/host.h"
#include "common/net_address.h"
#include "master/admission.h"

namespace chainlab::scheduling {

// The campaign_changes field that records `auto` going to 2 (docs/schema.md).
constexpr const char* kConfirmMachinesField = "scheduler.confirm_machines";

Status Scheduler::SetUpMachines() {
  auto own = OwnAddresses();
  if (own.ok()) own_addresses_ = own.value();
  else spdlog::warn("cannot read this machine's addresses ({}): only loopback workers count as this machine", own.status().message());
  pool_.SetOwnAddresses(own_addresses_);
  confirm_rules_.lone_machine_confirms = confirm_machines_ == 1;
  if (confirm_machines_ != kConfirmMachinesAuto) return Status::Ok();
  auto changes = store_.CampaignChanges();
  if (!changes.ok()) return changes.status();
  confirm_rules_.lone_machine_confirms = true;
  for (const auto& [at, change] : changes.value()) {
    if (change.field == kConfirmMachinesField && change.new_value.rfind("2", 0) == 0) {
      confirm_rules_.lone_machine_confirms = false;
      spdlog::info("two machines confirm every result that changes a lineage (scheduler.confirm_machines = auto: "
                   "since {}, {})", at, change.new_value);
    }
  }
  return Status::Ok();
}

void Scheduler::NoteMachine(const wire::Hello& hello, const std::string& peer) {
  if (confirm_machines_ != kConfirmMachinesAuto || !confirm_rules_.lone_machine_confirms ||
      verify_ == VerifyPolicy::kNone || pool_.IsOwnMachine(peer)) {
    return;
  }
  confirm_rules_.lone_machine_confirms = false;
  const std::string why = "2 (auto: worker " + hello.worker_id() + " connected from " + peer + ")";
  if (Status s = store_.RecordSettingChange({kConfirmMachinesField, "1", why}); !s.ok()) {
    spdlog::error("cannot record that two machines confirm from now on ({}): a restarted master would start at 1 "
                  "again until a worker of another machine connects",
                  s.message());
  }
  spdlog::warn("worker {} connected from {}, another machine than this one: from now on a result that changes a "
               "lineage needs two machines to confirm it (scheduler.confirm_machines = auto; docs/verification.md)",
               hello.worker_id(), peer);
}

Status Scheduler::LoadCutOffWorkers() {
  auto workers = store_.WorkerTotals();
  if (!workers.ok()) return workers.status();
  for (const CutOffWorker& w : workers.value().cut_off)
    pool_.MarkCutOff(WorkerId(w.worker_id), PublicKey(w.public_key), pool_.MachineOf(w.peer_address));
  if (!workers.value().cut_off.empty()) {
    spdlog::info("{} worker(s) cut off in earlier sessions stay cut off", workers.value().cut_off.size());
  }
  return Status::Ok();
}

Status Scheduler::SetUpCurve() {
  if (!options_.curve) return Status::Ok();
  zap_ = std::make_unique<ZapHandler>(context_, options_.curve->allowed, own_addresses_);
  confirm_rules_.keys_name_machines = options_.curve->allowed.size() > 1;
  for (const auto& [key, machine] : pool_.cut_off_keys()) zap_->Deny(key, machine);
  if (!options_.curve->allow_path.empty()) allow_signature_ = AllowListSignature(options_.curve->allow_path);
  if (Status s = zap_->Bind(); !s.ok()) return s;
  try {
    socket_.set(zmq::sockopt::zap_domain, kZapDomain);
    socket_.set(zmq::sockopt::curve_server, 1);
    socket_.set(zmq::sockopt::curve_secretkey, options_.curve->secret_z85);
  } catch (const zmq::error_t& error) {
    return Status::FailedPrecondition(std::string("cannot make the master a CURVE server: ") + error.what());
  }
  monitor_ = std::make_unique<HandshakeMonitor>(context_, socket_);
  if (!monitor_->ok()) spdlog::warn("cannot monitor handshakes: failed ones (plaintext clients) will not be logged");
  return Status::Ok();
}

void Scheduler::LogHandshakeFailures() {
  if (!monitor_) return;
  for (const HandshakeFailure& failure : monitor_->Drain()) {
    if (failure.kind == HandshakeFailure::Kind::kAuth) continue;
    const std::string hint = IsMechanismMismatch(failure)    ? ": a client without CURVE keys (plaintext)?"
                             : IsCryptographicError(failure) ? ": a worker with the wrong --server-public key?"
                                                             : "";
    const std::string what = DescribeHandshakeFailure(failure);
    if (const int count = handshake_log_.Occurred(what)) {
      spdlog::warn("refused a connection on {}: {}{}{}", failure.endpoint, what, hint,
                   count > 1 ? " (" + std::to_string(count) + " since the last report)" : "");
    }
  }
}

void Scheduler::WatchAllowList(Clock::time_point now) {
  last_allow_poll_ = now;
  if (!zap_ || options_.curve->allow_path.empty()) return;
  const std::string signature = AllowListSignature(options_.curve->allow_path);
  if (signature == allow_signature_) return;
  allow_signature_ = signature;
  auto allowed = ReadAllowList(options_.curve->allow_path);
  if (!allowed.ok()) {
    spdlog::error("--allow {} changed but cannot be read ({}): keeping the list as it was", options_.curve->allow_path,
                  allowed.status().message());
    return;
  }
  zap_->SetAllowed(allowed.value());
  confirm_rules_.keys_name_machines = allowed.value().size() > 1;
  spdlog::info("--allow {} changed: {} worker key(s) allowed now", options_.curve->allow_path, allowed.value().size());
  std::vector<RoutingId> removed;
  for (const auto& [routing_id, worker] : pool_.connected()) {
    if (!worker.key().empty() && !zap_->Allowed(worker.key(), worker.machine)) removed.push_back(routing_id);
  }
  for (const RoutingId& routing_id : removed) CutOff(routing_id, "its CURVE key was removed from the allow-list");
}

std::int64_t Scheduler::TotalSteps() const {
  std::int64_t n = 0;
  for (const RunPipeline& r : queue_.runs()) n += r.state().steps_spent;
  return n;
}

void Scheduler::SendTo(const RoutingId& routing_id, wire::Envelope& envelope) {
  const std::string bytes = EncodeEnvelope(envelope);
  socket_.send(zmq::buffer(routing_id.str()), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  if (Worker* w = pool_.Find(routing_id)) w->last_sent = Clock::now();
}

void Scheduler::Reject(const RoutingId& routing_id, wire::RejectCode code, const std::string& reason, bool fatal) {
  wire::Envelope reject = MakeReject(code, reason, fatal);
  SendTo(routing_id, reject);
}

void Scheduler::ReceiveAll() {
  while (true) {
    zmq::message_t identity_frame, body;
    if (!socket_.recv(identity_frame, zmq::recv_flags::dontwait)) return;
    if (!identity_frame.more()) continue;  // not from a DEALER: ignore
    // The frames of one message arrive together: reading them never blocks.
    (void)socket_.recv(body, zmq::recv_flags::dontwait);
    const RoutingId routing_id(identity_frame.to_string());
    if (pool_.IsCutOffRoutingId(routing_id)) {  // ignored from then on, whatever it sends
      while (body.more()) (void)socket_.recv(body, zmq::recv_flags::dontwait);
      continue;
    }
    if (body.more()) {  // a chainlab message is one frame: drain the rest and refuse the message
      int frames = 1;
      for (zmq::message_t extra; body.more(); body = std::move(extra), ++frames) {
        (void)socket_.recv(extra, zmq::recv_flags::dontwait);
      }
      const std::string why = "message of " + std::to_string(frames) + " frames (a chainlab message is one frame)";
      spdlog::warn("peer {}: {}; message refused", Hex(routing_id.str()), why);
      Reject(routing_id, wire::REJECT_MALFORMED, why, false);
      continue;
    }
    auto decoded = DecodeEnvelope(body.data(), body.size());
    if (!decoded.ok()) {
      spdlog::warn("peer {}: {}; message refused", Hex(routing_id.str()), decoded.message());
      if (decoded.error() == DecodeError::kProtocolVersion) {
        RefuseProtocol(routing_id, decoded, body.data(), body.size());
        continue;
      }
      Reject(routing_id, decoded.reject_code(), decoded.message(), decoded.fatal());
      continue;
    }
    // The CURVE key the ZAP handler let in (its user id), or "" in plaintext; the peer's address.
    const char* key = zap_ ? zmq_msg_gets(body.handle(), "User-Id") : nullptr;
    const char* peer = zmq_msg_gets(body.handle(), "Peer-Address");
    Handle(routing_id, decoded.value(), PublicKey(key != nullptr ? key : ""), peer != nullptr ? peer : "");
  }
}

void Scheduler::RefuseProtocol(const RoutingId& routing_id, const DecodedEnvelope& decoded, const void* data,
                               std::size_t size) {
  const Admission refusal = OtherProtocol(decoded.message());
  const std::string& why = refusal.message;
  wire::Envelope reject = MakeReject(refusal.code, why, true);
  // In the peer's own version where its Reject reads as ours, so that it can say why it stops.
  const std::uint32_t peer = decoded.peer_version();
  const std::uint32_t version = peer >= kOldestReadableReject && peer < kProtocolVersion ? peer : kProtocolVersion;
  const std::string bytes = EncodeEnvelope(reject, version);
  socket_.send(zmq::buffer(routing_id.str()), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  // An older worker's Hello still parses (its fields are ours): recorded as a refusal at the door.
  wire::Envelope older;
  if (older.ParseFromArray(data, static_cast<int>(size)) && older.has_hello()) {
    NoteDoorRefusal(older.hello(), refusal.door, why);
  } else if (const int count = door_log_.Occurred(Hex(routing_id.str()))) {
    spdlog::warn("peer {}: {}; refused{}", Hex(routing_id.str()), why,
                 count > 1 ? " (" + std::to_string(count) + " since the last report)" : "");
  }
  DropWorker(routing_id, "speaks another protocol version");
}

void Scheduler::Handle(const RoutingId& routing_id, const wire::Envelope& envelope, const PublicKey& key,
                       const std::string& peer) {
  if (envelope.body_case() == wire::Envelope::kHello) return HandleHello(routing_id, envelope.hello(), key, peer);
  Worker* worker = pool_.Find(routing_id);
  if (worker == nullptr) {
    if (envelope.body_case() != wire::Envelope::kDrain) {
      Reject(routing_id, wire::REJECT_UNKNOWN_WORKER, "unknown worker: send hello first", false);
    }
    return;
  }
  worker->last_seen = Clock::now();
  switch (envelope.body_case()) {
    case wire::Envelope::kResults:
      for (const wire::EvaluationResult& result : envelope.results().results()) {
        HandleResult(routing_id, result);
        if (pool_.Find(routing_id) == nullptr) break;  // cut off by this result
      }
      break;
    case wire::Envelope::kHeartbeat: break;
    case wire::Envelope::kDrain:
      spdlog::info("worker {} is leaving: {}", worker->record.worker_id, envelope.drain().reason());
      DropWorker(routing_id, "left");
      break;
    default:
      spdlog::warn("worker {}: unexpected {}", worker->record.worker_id, BodyName(envelope));
      Reject(routing_id, wire::REJECT_UNEXPECTED_MESSAGE, "unexpected " + BodyName(envelope), false);
  }
}

void Scheduler::RefuseAtDoor(const RoutingId& routing_id, const wire::Hello& hello, wire::RejectCode code,
                             DoorRefusal reason, const std::string& message) {
  NoteDoorRefusal(hello, reason, message);
  Reject(routing_id, code, message, true);
}

void Scheduler::NoteDoorRefusal(const wire::Hello& hello, DoorRefusal reason, const std::string& message) {
  if (const int count = door_log_.Occurred(hello.worker_id() + "/" + std::string(DoorRefusalName(reason)))) {
    spdlog::warn("refused worker {} ({}:{}, {}): {}{}", hello.worker_id(), hello.host(), hello.pid(),
                 hello.cpu().empty() ? "CPU not said" : hello.cpu(), message,
                 count > 1 ? " (" + std::to_string(count) + " attempts since the last report)" : "");
  }
  DoorRefusalRecord record;
  record.worker_id = hello.worker_id().empty() ? "(no id)" : hello.worker_id();
  record.reason = reason;
  record.host = hello.host();
  record.cpu = hello.cpu();
  record.detail = message;
  store_.RecordDoorRefusal(record);
}

void Scheduler::HandleHello(const RoutingId& routing_id, const wire::Hello& hello, const PublicKey& key,
                            const std::string& peer) {
  NoteMachine(hello, peer);  // (whether or not it is let in: the master serves other machines)
  const Admission admission =
      CheckHello(hello, key, pool_.MachineOf(peer), {fingerprint_, numerics_, options_.allow_null_evaluators},
                 {pool_.cut_off_ids(), pool_.cut_off_keys()});
  switch (admission.verdict) {
    case Admission::Verdict::kAdmitted: break;
    case Admission::Verdict::kRefusedAtDoor:
      return RefuseAtDoor(routing_id, hello, admission.code, admission.door, admission.message);
    case Admission::Verdict::kCutOff:
      if (const int count = cut_off_log_.Occurred(hello.worker_id())) {
        spdlog::warn("refused worker {} ({}): it was cut off{}", hello.worker_id(), hello.host(),
                     count > 1 ? " (" + std::to_string(count) + " attempts since the last report)" : "");
      }
      return Reject(routing_id, admission.code, admission.message, true);
  }
  // A repeated hello on the same connection (the same routing id) is the same worker session: its
  // leases stay; the record is refreshed and the worker welcomed again.
  WorkerRecord record{hello.worker_id(),
                      hello.host(),
                      static_cast<int>(hello.pid()),
                      static_cast<int>(hello.capacity()),
                      hello.null_evaluator(),
                      hello.group(),
                      key.str(),
                      hello.numerics_fingerprint(),
                      hello.cpu(),
                      peer};
  const bool joined = pool_.Join(routing_id, record, Clock::now());
  book_.RenameHolder(routing_id, WorkerId(record.worker_id));
  store_.RecordWorker(record);
  if (joined) {
    spdlog::info("worker {} joined ({} slot{}), {} connected", hello.worker_id(), hello.capacity(),
                 hello.capacity() == 1 ? "" : "s", pool_.size());
  }
  wire::Envelope welcome;
  welcome.mutable_welcome()->set_campaign(config_.name);
  welcome.mutable_welcome()->set_heartbeat_ms(static_cast<std::uint32_t>(options_.heartbeat_ms));
  SendTo(routing_id, welcome);
}

}  // namespace chainlab::scheduling
