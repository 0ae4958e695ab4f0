// Whether the master lets a worker in: the check of its Hello (docs/protocol.md, "Reject codes"), on
// everything the decision reads, passed in. Pure: no sockets, no store, no logging, no clock. The
// scheduler acts on the answer (master/scheduler_messages.cc): a refusal becomes a fatal Reject with
// its code and message; a refusal at the door is also logged once per worker and reason and recorded
// in door_refusals; a cut-off worker's is logged (rate-limited) and recorded nowhere.
//
// The protocol version is decided before any Hello is read (DecodeEnvelope, proto/wire.h: a Hello of
// another version may not parse); its refusal's text is OtherProtocol's, below.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <utility>

#include "master/identities.h"
#include "proto/wire.h"
#include "store/store.h"

namespace chainlab {

// What a campaign's master admits: the campaign's fingerprints and the master's setting.
struct DoorPolicy {
  std::string model_fingerprint;     // the master's: a Hello's must equal it
  std::string numerics_fingerprint;  // the campaign's: a Hello's must equal it, but a null evaluator's
  bool allow_null_evaluators = false;
};

// The workers cut off (WorkerPool's lists; they must outlive the call): by worker id, and with CURVE
// by the pair (key, machine), so that the same key from another machine is still let in.
struct CutOffLists {
  const std::set<WorkerId>& worker_ids;
  const std::set<std::pair<PublicKey, Machine>>& keys;
};

// The answer to a Hello.
struct Admission {
  enum class Verdict {
    kAdmitted,       // let in (or, on the same connection, welcomed again)
    kRefusedAtDoor,  // not for this campaign (fingerprints, null evaluator, a bad hello): `door` says why
    kCutOff,         // the master cut this worker (its id, or its key on its machine) off
  };
  Verdict verdict = Verdict::kAdmitted;
  wire::RejectCode code = wire::REJECT_UNSPECIFIED;  // the fatal Reject's code, unless admitted
  DoorRefusal door = DoorRefusal::kBadHello;         // the door_refusals reason, with kRefusedAtDoor only
  std::string message;                               // the Reject's reason (and the log's), unless admitted

  bool admitted() const { return verdict == Verdict::kAdmitted; }
};

// The verdict on `hello`, which came with CURVE key `key` (empty in plaintext) from machine `machine`
// (WorkerPool::MachineOf its connection's peer address). The checks, in this order, the first that
// fails deciding: the model fingerprint; the numerics fingerprint (not for a null evaluator); a null
// evaluator where `policy` allows none; the capacity (1 to kMaxHelloCapacity) and a non-empty worker
// id; then the worker id, or the pair (key, machine) with a key, among `cut_off`. Nothing else is
// asked: a repeated hello, on the same connection or another, is admitted like a first one.
Admission CheckHello(const wire::Hello& hello, const PublicKey& key, const Machine& machine, const DoorPolicy& policy,
                     const CutOffLists& cut_off);

// The refusal of a message of another protocol version (REJECT_PROTOCOL_VERSION, DoorRefusal::kProtocol):
// `decode_message` is DecodeEnvelope's account of it; `protocol` and `chainlab_version` are this
// build's (kProtocolVersion, kChainlabVersion), named in the text so the operator sees what to align.
Admission OtherProtocol(const std::string& decode_message, std::uint32_t protocol = kProtocolVersion,
                        const std::string& chainlab_version = kChainlabVersion);

}  // namespace chainlab
