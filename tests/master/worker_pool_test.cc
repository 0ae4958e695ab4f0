// Tests of master/worker_pool.h: which worker gives the next answer of an evaluation, by machine.
#include "master/worker_pool.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>

namespace chainlab {
namespace {

WorkerRecord Record(const std::string& id, const std::string& address, const std::string& key = "",
                    const std::string& group = "") {
  WorkerRecord r;
  r.worker_id = id;
  r.host = "says-" + id;
  r.capacity = 1;
  r.group = group;
  r.public_key = key;
  r.peer_address = address;
  return r;
}

Answer AnswerBy(const WorkerPool& pool, const std::string& identity) {
  return SourceOf(pool.connected().at(identity));
}

// A lease book in which nobody holds anything (every connected worker has room).
LeaseBook NoLeases() { return LeaseBook(std::chrono::seconds(60), std::chrono::seconds(600)); }

// A lease book in which `identity` holds `count` first answers (more than a 1-slot worker has room for).
LeaseBook Holding(const std::string& identity, int count) {
  LeaseBook book = NoLeases();
  for (int i = 1; i <= count; ++i) book.Dispatch(i, 0, identity, identity, {}, LeaseBook::Kind::kFirst);
  return book;
}

TEST(WorkerPoolChooseConfirmer, AnotherMachineIsChosenWheneverOneIsConnected) {
  WorkerPool pool;
  pool.Join("a", Record("a", "10.0.0.1"), {});
  pool.Join("a2", Record("a2", "10.0.0.1", "", "g"), {});
  pool.Join("b", Record("b", "10.0.0.2"), {});
  bool lone = true;
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->identity, "b");
  EXPECT_FALSE(lone);
  // A confirmation may go one item beyond a worker's room (it is evaluated first).
  w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, Holding("b", 1), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->identity, "b");
  // The other machine busy: the evaluation queues for it rather than asking a's neighbour.
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, Holding("b", 2), 0, &lone), nullptr);
  EXPECT_TRUE(pool.CanConfirm({AnswerBy(pool, "a")}, false, {}));
}

TEST(WorkerPoolChooseConfirmer, ALoneMachineAsksAnotherProcessThenItselfButNeverForADispute) {
  WorkerPool pool;
  pool.Join("a", Record("a", "127.0.0.1"), {});
  pool.Join("b", Record("b", "::1"), {});
  bool lone = false;
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->identity, "b") << "another process of this machine first";
  EXPECT_TRUE(lone);
  // b busy: the evaluation waits for it rather than asking a again (a would confirm only itself).
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, Holding("b", 5), 0, &lone), nullptr);
  // Both answered and agree: nobody left but them; undisputed, one of them again.
  EXPECT_NE(pool.ChooseConfirmer({AnswerBy(pool, "a"), AnswerBy(pool, "b")}, false, {}, NoLeases(), 0, &lone), nullptr);
  // Disputed between the two: a third worker is needed.
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "a"), AnswerBy(pool, "b")}, true, {}, NoLeases(), 0, &lone), nullptr);
  EXPECT_FALSE(pool.CanConfirm({AnswerBy(pool, "a"), AnswerBy(pool, "b")}, true, {}));
}

TEST(WorkerPoolChooseConfirmer, ADisputeBetweenTwoMachinesWaitsForAThird) {
  WorkerPool pool;
  pool.Join("liar", Record("liar", "10.0.0.9"), {});
  pool.Join("liar-2", Record("liar-2", "10.0.0.9"), {});
  Worker gone;  // answered, then left
  gone.identity = "h";
  gone.record = Record("honest", "10.0.0.1");
  Answer honest = SourceOf(gone);
  bool lone = false;
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "liar"), honest}, true, {}, NoLeases(), 0, &lone), nullptr)
      << "the liar's machine decided its own dispute";
  EXPECT_FALSE(pool.CanConfirm({AnswerBy(pool, "liar"), honest}, true, {}));
  pool.Join("third", Record("third", "10.0.0.3"), {});
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "liar"), honest}, true, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->identity, "third");
}

// The lone-liar sequence: a machine in an undecided dispute with another, once alone, does not
// confirm its new answers itself either (it would confirm its lies while the other is away).
TEST(WorkerPoolChooseConfirmer, AMachineInADisputeDoesNotConfirmItselfWhenAlone) {
  WorkerPool pool;
  pool.Join("liar", Record("liar", "10.0.0.9", "K"), {});
  pool.Join("liar-2", Record("liar-2", "10.0.0.9", "L"), {});
  bool lone = false;
  ASSERT_NE(pool.ChooseConfirmer({AnswerBy(pool, "liar")}, false, {}, NoLeases(), 0, &lone), nullptr);
  pool.SetDisputedMachines({"10.0.0.9"});
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "liar")}, false, {}, NoLeases(), 0, &lone), nullptr);
  EXPECT_FALSE(pool.CanConfirm({AnswerBy(pool, "liar")}, false, {}));
  pool.Join("third", Record("third", "10.0.0.3"), {});
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "liar")}, false, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->identity, "third");
}

TEST(WorkerPoolCutOff, AKeyIsCutOffFromItsMachineOnlyWithEveryConnectionOfIt) {
  WorkerPool pool;
  pool.Join("h1", Record("rack1-node07", "10.0.0.9", "K"), {});
  pool.Join("h2", Record("rack4-node31", "10.0.0.9", "K"), {});
  pool.Join("x", Record("other", "10.0.0.2", "K"), {});  // the same cluster key, another machine
  pool.Join("p", Record("plain", "10.0.0.9"), {});
  std::vector<std::string> same = pool.SameCulprit(SourceOf(pool.connected().at("h1")));
  EXPECT_EQ(same, (std::vector<std::string>{"h1", "h2"}));
  pool.MarkCutOff(pool.connected().at("h1"));
  EXPECT_EQ(pool.cut_off_keys(), (std::set<std::pair<std::string, std::string>>{{"K", "10.0.0.9"}}));
  EXPECT_EQ(pool.cut_off_ids(), (std::set<std::string>{"rack1-node07"}));
  EXPECT_EQ(pool.SameCulprit(SourceOf(pool.connected().at("p"))), (std::vector<std::string>{"p"}))
      << "without a key a worker is cut off alone";
}

TEST(WorkerPoolChooseConfirmer, WhereTwoMachinesMustConfirmALoneMachineWaitsForAnother) {
  const ConfirmRules two{.keys_name_machines = false, .lone_machine_confirms = false};
  WorkerPool pool;
  pool.Join("a", Record("a", "10.0.0.9", "K"), {});
  pool.Join("a2", Record("a2", "10.0.0.9", "K"), {});  // the same key on a second connection
  bool lone = true;
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, two, NoLeases(), 0, &lone), nullptr)
      << "a second connection of the lone machine was asked to confirm";
  EXPECT_FALSE(pool.CanConfirm({AnswerBy(pool, "a")}, false, two)) << "the evaluation must wait for a machine";
  EXPECT_NE(pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, NoLeases(), 0, &lone), nullptr) << "under 1 it may";
  pool.Join("b", Record("b", "10.0.0.2"), {});
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, two, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->identity, "b");
  EXPECT_FALSE(lone);
}

TEST(WorkerPoolMachineOf, TheMastersOwnAddressesAreItsMachineAsLoopbackIs) {
  WorkerPool pool;
  pool.SetOwnAddresses({"10.0.0.1", "fe80::1"});
  pool.Join("lo", Record("lo", "127.0.0.1"), {});
  pool.Join("own", Record("own", "10.0.0.1"), {});
  pool.Join("other", Record("other", "10.0.0.2"), {});
  EXPECT_EQ(pool.connected().at("lo").machine, "local");
  EXPECT_EQ(pool.connected().at("own").machine, "local");
  EXPECT_EQ(pool.connected().at("other").machine, "10.0.0.2");
  EXPECT_TRUE(pool.IsOwnMachine("::ffff:10.0.0.1")) << "an IPv4-mapped address is its IPv4 address";
  EXPECT_TRUE(pool.IsOwnMachine("fe80:0:0::1"));
  EXPECT_FALSE(pool.IsOwnMachine("10.0.0.2"));
  // Two workers of the master's machine never confirm each other, whatever address each came from.
  EXPECT_FALSE(OtherMachines(AnswerBy(pool, "lo"), AnswerBy(pool, "own"), false));
}

}  // namespace
}  // namespace chainlab
