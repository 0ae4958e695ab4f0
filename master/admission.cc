#include "master/admission.h"

namespace chainlab {
namespace {

Admission RefusedAtDoor(wire::RejectCode code, DoorRefusal door, std::string message) {
  Admission a;
  a.verdict = Admission::Verdict::kRefusedAtDoor;
  a.code = code;
  a.door = door;
  a.message = std::move(message);
  return a;
}

std::string CpuOf(const wire::Hello& hello) { return hello.cpu().empty() ? "CPU not said" : hello.cpu(); }

}  // namespace

Admission CheckHello(const wire::Hello& hello, const PublicKey& key, const Machine& machine, const DoorPolicy& policy,
                     const CutOffLists& cut_off) {
  if (hello.model_fingerprint() != policy.model_fingerprint) {
    return RefusedAtDoor(wire::REJECT_MODEL_FINGERPRINT, DoorRefusal::kModel,
                         "model fingerprint " + hello.model_fingerprint() + " differs from the master's " +
                             policy.model_fingerprint + ": this worker simulates another robot model or rules");
  }
  const std::string& numerics = policy.numerics_fingerprint;
  if (!hello.null_evaluator() && hello.numerics_fingerprint() != numerics) {
    return RefusedAtDoor(
        wire::REJECT_NUMERICS_FINGERPRINT, DoorRefusal::kNumerics,
        "numerics fingerprint " + (hello.numerics_fingerprint().empty() ? "(none)" : hello.numerics_fingerprint()) +
            " differs from the campaign's " + numerics + ": this machine (" + CpuOf(hello) +
            ") computes other bits than the campaign was created with. Run `chainlab worker --check` there: a "
            "chainlab of the same build and Debian libraries prints " +
            numerics +
            " (is CHAINLAB_NATIVE_LIBM set, or GLIBC_TUNABLES dropped, or another libode or libm installed?); "
            "README, \"Determinism\"");
  }
  if (hello.null_evaluator() && !policy.allow_null_evaluators) {
    return RefusedAtDoor(wire::REJECT_NULL_EVALUATOR, DoorRefusal::kNullEvaluator,
                         "null evaluators are not allowed by this master");
  }
  if (hello.capacity() < 1 || hello.capacity() > kMaxHelloCapacity || hello.worker_id().empty()) {
    return RefusedAtDoor(wire::REJECT_BAD_HELLO, DoorRefusal::kBadHello,
                         "hello with capacity " + std::to_string(hello.capacity()) + " or an empty worker id");
  }
  if (cut_off.worker_ids.count(WorkerId(hello.worker_id())) > 0 ||
      (!key.empty() && cut_off.keys.count({key, machine}) > 0)) {
    Admission a;
    a.verdict = Admission::Verdict::kCutOff;
    a.code = wire::REJECT_CUT_OFF;
    a.message = "this worker was cut off by the master (chainlab status says why)";
    return a;
  }
  return Admission{};
}

Admission OtherProtocol(const std::string& decode_message, std::uint32_t protocol,
                        const std::string& chainlab_version) {
  return RefusedAtDoor(wire::REJECT_PROTOCOL_VERSION, DoorRefusal::kProtocol,
                       decode_message + ": every machine needs the same chainlab build (protocol " +
                           std::to_string(protocol) + ", chainlab " + chainlab_version + ")");
}

}  // namespace chainlab
