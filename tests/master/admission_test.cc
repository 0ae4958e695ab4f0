// Tests of master/admission.h: the verdict on a worker's Hello, one test per refusal (each Reject code
// and door_refusals reason), the order of the checks, the cut-off lists by id and by (key, machine),
// and the refusal of another protocol version.
#include "master/admission.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>

namespace chainlab {
namespace {

constexpr const char* kModel = "model-fp-1";
constexpr const char* kNumerics = "numerics-fp-1";

DoorPolicy Policy(bool allow_null_evaluators = false) { return {kModel, kNumerics, allow_null_evaluators}; }

// A Hello the policy above admits.
wire::Hello GoodHello(const std::string& worker_id = "node7:412") {
  wire::Hello hello;
  hello.set_worker_id(worker_id);
  hello.set_host("node7");
  hello.set_pid(412);
  hello.set_capacity(1);
  hello.set_model_fingerprint(kModel);
  hello.set_numerics_fingerprint(kNumerics);
  hello.set_cpu("AMD EPYC (fma avx avx2)");
  return hello;
}

struct Lists {
  std::set<WorkerId> ids;
  std::set<std::pair<PublicKey, Machine>> keys;
  CutOffLists view() const { return {ids, keys}; }
};

Admission Check(const wire::Hello& hello, const DoorPolicy& policy = Policy(), const Lists& cut_off = {},
                const std::string& key = "", const std::string& machine = "local") {
  return CheckHello(hello, PublicKey(key), Machine(machine), policy, cut_off.view());
}

void ExpectRefusedAtDoor(const Admission& a, wire::RejectCode code, DoorRefusal door) {
  EXPECT_FALSE(a.admitted());
  EXPECT_EQ(a.verdict, Admission::Verdict::kRefusedAtDoor);
  EXPECT_EQ(a.code, code);
  EXPECT_EQ(a.door, door);
  EXPECT_FALSE(a.message.empty());
}

TEST(CheckHello, AdmitsAWorkerOfTheCampaignsModelAndNumerics) {
  const Admission a = Check(GoodHello());
  EXPECT_TRUE(a.admitted());
  EXPECT_EQ(a.verdict, Admission::Verdict::kAdmitted);
  EXPECT_EQ(a.code, wire::REJECT_UNSPECIFIED);
  EXPECT_TRUE(a.message.empty());
}

TEST(CheckHello, AdmitsTheLargestCapacity) {
  wire::Hello hello = GoodHello();
  hello.set_capacity(kMaxHelloCapacity);
  EXPECT_TRUE(Check(hello).admitted());
}

TEST(CheckHello, RefusesAnotherModelFingerprintNamingBoth) {
  wire::Hello hello = GoodHello();
  hello.set_model_fingerprint("model-fp-2");
  const Admission a = Check(hello);
  ExpectRefusedAtDoor(a, wire::REJECT_MODEL_FINGERPRINT, DoorRefusal::kModel);
  EXPECT_EQ(a.message,
            "model fingerprint model-fp-2 differs from the master's model-fp-1: this worker simulates another robot "
            "model or rules");
}

TEST(CheckHello, RefusesAnotherNumericsFingerprintNamingTheMachinesCpu) {
  wire::Hello hello = GoodHello();
  hello.set_numerics_fingerprint("numerics-fp-2");
  const Admission a = Check(hello);
  ExpectRefusedAtDoor(a, wire::REJECT_NUMERICS_FINGERPRINT, DoorRefusal::kNumerics);
  EXPECT_EQ(a.message.rfind("numerics fingerprint numerics-fp-2 differs from the campaign's numerics-fp-1: this "
                            "machine (AMD EPYC (fma avx avx2)) computes other bits",
                            0),
            0u)
      << a.message;
  EXPECT_NE(a.message.find("prints numerics-fp-1 (is CHAINLAB_NATIVE_LIBM set"), std::string::npos) << a.message;
}

TEST(CheckHello, RefusesAHelloWithoutNumericsSayingNoneAndCpuNotSaid) {
  wire::Hello hello = GoodHello();
  hello.clear_numerics_fingerprint();
  hello.clear_cpu();
  const Admission a = Check(hello);
  ExpectRefusedAtDoor(a, wire::REJECT_NUMERICS_FINGERPRINT, DoorRefusal::kNumerics);
  EXPECT_EQ(a.message.rfind("numerics fingerprint (none) differs from the campaign's numerics-fp-1: this machine "
                            "(CPU not said)",
                            0),
            0u)
      << a.message;
}

TEST(CheckHello, RefusesANullEvaluatorWhereNoneIsAllowed) {
  wire::Hello hello = GoodHello();
  hello.set_null_evaluator(true);
  const Admission a = Check(hello, Policy(/*allow_null_evaluators=*/false));
  ExpectRefusedAtDoor(a, wire::REJECT_NULL_EVALUATOR, DoorRefusal::kNullEvaluator);
  EXPECT_EQ(a.message, "null evaluators are not allowed by this master");
}

TEST(CheckHello, AdmitsANullEvaluatorWhereAllowedWhateverItsNumerics) {
  wire::Hello hello = GoodHello();
  hello.set_null_evaluator(true);
  hello.set_numerics_fingerprint("synthetic");
  EXPECT_TRUE(Check(hello, Policy(/*allow_null_evaluators=*/true)).admitted());
}

TEST(CheckHello, RefusesNoCapacity) {
  wire::Hello hello = GoodHello();
  hello.set_capacity(0);
  const Admission a = Check(hello);
  ExpectRefusedAtDoor(a, wire::REJECT_BAD_HELLO, DoorRefusal::kBadHello);
  EXPECT_EQ(a.message, "hello with capacity 0 or an empty worker id");
}

TEST(CheckHello, RefusesACapacityAboveTheLimit) {
  wire::Hello hello = GoodHello();
  hello.set_capacity(kMaxHelloCapacity + 1);
  ExpectRefusedAtDoor(Check(hello), wire::REJECT_BAD_HELLO, DoorRefusal::kBadHello);
}

TEST(CheckHello, RefusesAnEmptyWorkerId) {
  const Admission a = Check(GoodHello(""));
  ExpectRefusedAtDoor(a, wire::REJECT_BAD_HELLO, DoorRefusal::kBadHello);
  EXPECT_EQ(a.message, "hello with capacity 1 or an empty worker id");
}

TEST(CheckHello, RefusesACutOffWorkerIdWithoutRecordingItAtTheDoor) {
  Lists cut_off;
  cut_off.ids.insert(WorkerId("node7:412"));
  const Admission a = Check(GoodHello(), Policy(), cut_off);
  EXPECT_FALSE(a.admitted());
  EXPECT_EQ(a.verdict, Admission::Verdict::kCutOff);
  EXPECT_EQ(a.code, wire::REJECT_CUT_OFF);
  EXPECT_EQ(a.message, "this worker was cut off by the master (chainlab status says why)");
  EXPECT_TRUE(Check(GoodHello("node7:413"), Policy(), cut_off).admitted()) << "another worker id";
}

TEST(CheckHello, RefusesACutOffKeyFromItsMachineOnly) {
  Lists cut_off;
  cut_off.keys.insert({PublicKey("KEY"), Machine("10.0.0.9")});
  EXPECT_EQ(Check(GoodHello("fresh:1"), Policy(), cut_off, "KEY", "10.0.0.9").verdict, Admission::Verdict::kCutOff)
      << "a new worker id does not get the key back in";
  EXPECT_TRUE(Check(GoodHello("fresh:1"), Policy(), cut_off, "KEY", "10.0.0.2").admitted()) << "another machine";
  EXPECT_TRUE(Check(GoodHello("fresh:1"), Policy(), cut_off, "OTHER", "10.0.0.9").admitted()) << "another key";
}

TEST(CheckHello, APlaintextWorkerIsNeverRefusedForAKey) {
  Lists cut_off;
  cut_off.keys.insert({PublicKey(""), Machine("local")});  // (cannot be recorded: MarkCutOff skips an empty key)
  EXPECT_TRUE(Check(GoodHello(), Policy(), cut_off, "", "local").admitted());
}

TEST(CheckHello, TheModelIsCheckedFirst) {
  wire::Hello hello = GoodHello("");
  hello.set_model_fingerprint("other");
  hello.set_numerics_fingerprint("other");
  hello.set_null_evaluator(true);
  hello.set_capacity(0);
  EXPECT_EQ(Check(hello).code, wire::REJECT_MODEL_FINGERPRINT);
}

TEST(CheckHello, TheNumericsComeBeforeTheNullEvaluatorAndTheBadHello) {
  wire::Hello hello = GoodHello("");
  hello.set_numerics_fingerprint("other");
  hello.set_capacity(0);
  EXPECT_EQ(Check(hello).code, wire::REJECT_NUMERICS_FINGERPRINT);
  hello.set_null_evaluator(true);  // a null evaluator's numerics are not checked
  EXPECT_EQ(Check(hello).code, wire::REJECT_NULL_EVALUATOR);
}

TEST(CheckHello, ADoorRefusalComesBeforeTheCutOff) {
  Lists cut_off;
  cut_off.ids.insert(WorkerId("node7:412"));
  wire::Hello hello = GoodHello();
  hello.set_capacity(0);
  EXPECT_EQ(Check(hello, Policy(), cut_off).code, wire::REJECT_BAD_HELLO);
}

TEST(OtherProtocol, RefusesNamingThisBuild) {
  const Admission a = OtherProtocol("protocol version 3, this chainlab speaks 5", 5, "0.9.1");
  ExpectRefusedAtDoor(a, wire::REJECT_PROTOCOL_VERSION, DoorRefusal::kProtocol);
  EXPECT_EQ(a.message,
            "protocol version 3, this chainlab speaks 5: every machine needs the same chainlab build (protocol 5, "
            "chainlab 0.9.1)");
}

TEST(OtherProtocol, NamesThisChainlabByDefault) {
  const Admission a = OtherProtocol("x");
  EXPECT_NE(a.message.find("(protocol " + std::to_string(kProtocolVersion) + ", chainlab " + kChainlabVersion + ")"),
            std::string::npos)
      << a.message;
}

}  // namespace
}  // namespace chainlab
