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

Answer AnswerBy(const WorkerPool& pool, const std::string& routing_id) {
  return SourceOf(pool.connected().at(RoutingId(routing_id)));
}

// A lease book in which nobody holds anything (every connected worker has room).
LeaseBook NoLeases() { return LeaseBook(std::chrono::seconds(60), std::chrono::seconds(600)); }

// A lease book in which the worker of routing id (and worker id) `name` holds `count` first answers
// (more than a worker of capacity 1 has room for).
LeaseBook Holding(const std::string& name, int count) {
  LeaseBook book = NoLeases();
  for (int i = 1; i <= count; ++i) book.Dispatch(i, 0, RoutingId(name), WorkerId(name), {}, LeaseBook::Kind::kFirst);
  return book;
}

TEST(WorkerPoolChooseConfirmer, AnotherMachineIsChosenWheneverOneIsConnected) {
  WorkerPool pool;
  pool.Join(RoutingId("a"), Record("a", "10.0.0.1"), {});
  pool.Join(RoutingId("a2"), Record("a2", "10.0.0.1", "", "g"), {});
  pool.Join(RoutingId("b"), Record("b", "10.0.0.2"), {});
  bool lone = true;
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->routing_id, RoutingId("b"));
  EXPECT_FALSE(lone);
  // A confirmation may go one item beyond a worker's room (it is evaluated first).
  w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, Holding("b", 1), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->routing_id, RoutingId("b"));
  // The other machine busy: the evaluation queues for it rather than asking a's neighbour.
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, Holding("b", 2), 0, &lone), nullptr);
  EXPECT_TRUE(pool.CanConfirm({AnswerBy(pool, "a")}, false, {}));
}

TEST(WorkerPoolChooseConfirmer, ALoneMachineAsksAnotherProcessThenItselfButNeverForADispute) {
  WorkerPool pool;
  pool.Join(RoutingId("a"), Record("a", "127.0.0.1"), {});
  pool.Join(RoutingId("b"), Record("b", "::1"), {});
  bool lone = false;
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->routing_id, RoutingId("b")) << "another process of this machine first";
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
  pool.Join(RoutingId("liar"), Record("liar", "10.0.0.9"), {});
  pool.Join(RoutingId("liar-2"), Record("liar-2", "10.0.0.9"), {});
  Worker gone;  // answered, then left
  gone.routing_id = RoutingId("h");
  gone.record = Record("honest", "10.0.0.1");
  Answer honest = SourceOf(gone);
  bool lone = false;
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "liar"), honest}, true, {}, NoLeases(), 0, &lone), nullptr)
      << "the liar's machine decided its own dispute";
  EXPECT_FALSE(pool.CanConfirm({AnswerBy(pool, "liar"), honest}, true, {}));
  pool.Join(RoutingId("third"), Record("third", "10.0.0.3"), {});
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "liar"), honest}, true, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->routing_id, RoutingId("third"));
}

// The lone-liar sequence: a machine in an undecided dispute with another, once alone, does not
// confirm its new answers itself either (it would confirm its lies while the other is away).
TEST(WorkerPoolChooseConfirmer, AMachineInADisputeDoesNotConfirmItselfWhenAlone) {
  WorkerPool pool;
  pool.Join(RoutingId("liar"), Record("liar", "10.0.0.9", "K"), {});
  pool.Join(RoutingId("liar-2"), Record("liar-2", "10.0.0.9", "L"), {});
  bool lone = false;
  ASSERT_NE(pool.ChooseConfirmer({AnswerBy(pool, "liar")}, false, {}, NoLeases(), 0, &lone), nullptr);
  pool.SetDisputedMachines({Machine("10.0.0.9")});
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "liar")}, false, {}, NoLeases(), 0, &lone), nullptr);
  EXPECT_FALSE(pool.CanConfirm({AnswerBy(pool, "liar")}, false, {}));
  pool.Join(RoutingId("third"), Record("third", "10.0.0.3"), {});
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "liar")}, false, {}, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->routing_id, RoutingId("third"));
}

TEST(WorkerPoolCutOff, AKeyIsCutOffFromItsMachineOnlyWithEveryConnectionOfIt) {
  WorkerPool pool;
  pool.Join(RoutingId("h1"), Record("rack1-node07", "10.0.0.9", "K"), {});
  pool.Join(RoutingId("h2"), Record("rack4-node31", "10.0.0.9", "K"), {});
  pool.Join(RoutingId("x"), Record("other", "10.0.0.2", "K"), {});  // the same cluster key, another machine
  pool.Join(RoutingId("p"), Record("plain", "10.0.0.9"), {});
  std::vector<RoutingId> same = pool.SameCulprit(SourceOf(pool.connected().at(RoutingId("h1"))));
  EXPECT_EQ(same, (std::vector<RoutingId>{RoutingId("h1"), RoutingId("h2")}));
  pool.MarkCutOff(pool.connected().at(RoutingId("h1")));
  EXPECT_EQ(pool.cut_off_keys(), (std::set<std::pair<PublicKey, Machine>>{{PublicKey("K"), Machine("10.0.0.9")}}));
  EXPECT_EQ(pool.cut_off_ids(), (std::set<WorkerId>{WorkerId("rack1-node07")}));
  EXPECT_EQ(pool.SameCulprit(SourceOf(pool.connected().at(RoutingId("p")))), (std::vector<RoutingId>{RoutingId("p")}))
      << "without a key a worker is cut off alone";
}

TEST(WorkerPoolChooseConfirmer, WhereTwoMachinesMustConfirmALoneMachineWaitsForAnother) {
  const ConfirmRules two{.keys_name_machines = false, .lone_machine_confirms = false};
  WorkerPool pool;
  pool.Join(RoutingId("a"), Record("a", "10.0.0.9", "K"), {});
  pool.Join(RoutingId("a2"), Record("a2", "10.0.0.9", "K"), {});  // the same key on a second connection
  bool lone = true;
  EXPECT_EQ(pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, two, NoLeases(), 0, &lone), nullptr)
      << "a second connection of the lone machine was asked to confirm";
  EXPECT_FALSE(pool.CanConfirm({AnswerBy(pool, "a")}, false, two)) << "the evaluation must wait for a machine";
  EXPECT_NE(pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, {}, NoLeases(), 0, &lone), nullptr) << "under 1 it may";
  pool.Join(RoutingId("b"), Record("b", "10.0.0.2"), {});
  Worker* w = pool.ChooseConfirmer({AnswerBy(pool, "a")}, false, two, NoLeases(), 0, &lone);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->routing_id, RoutingId("b"));
  EXPECT_FALSE(lone);
}

TEST(WorkerPoolMachineOf, TheMastersOwnAddressesAreItsMachineAsLoopbackIs) {
  WorkerPool pool;
  pool.SetOwnAddresses({"10.0.0.1", "fe80::1"});
  pool.Join(RoutingId("lo"), Record("lo", "127.0.0.1"), {});
  pool.Join(RoutingId("own"), Record("own", "10.0.0.1"), {});
  pool.Join(RoutingId("other"), Record("other", "10.0.0.2"), {});
  EXPECT_EQ(pool.connected().at(RoutingId("lo")).machine, Machine("local"));
  EXPECT_EQ(pool.connected().at(RoutingId("own")).machine, Machine("local"));
  EXPECT_EQ(pool.connected().at(RoutingId("other")).machine, Machine("10.0.0.2"));
  EXPECT_TRUE(pool.IsOwnMachine("::ffff:10.0.0.1")) << "an IPv4-mapped address is its IPv4 address";
  EXPECT_TRUE(pool.IsOwnMachine("fe80:0:0::1"));
  EXPECT_FALSE(pool.IsOwnMachine("10.0.0.2"));
  // Two workers of the master's machine never confirm each other, whatever address each came from.
  EXPECT_FALSE(OtherMachines(AnswerBy(pool, "lo"), AnswerBy(pool, "own"), false));
}

}  // namespace
}  // namespace chainlab
