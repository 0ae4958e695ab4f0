// Tests of master/lease_book.h: one test per transition, the book's invariants checked after every
// step (each use of `book()` checks them when its statement ends).
#include "master/lease_book.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

namespace chainlab {
namespace {

using Kind = LeaseBook::Kind;
using Standing = LeaseBook::Standing;
using Clock = LeaseBook::Clock;

constexpr std::chrono::seconds kVoidedMemory{30};
constexpr std::chrono::seconds kFormerMemory{600};
const Clock::time_point t0 = Clock::time_point{} + std::chrono::hours(1);
Clock::time_point At(int seconds) { return t0 + std::chrono::seconds(seconds); }

std::vector<std::uint64_t> Ids(const std::vector<LeaseBook::Lease>& leases) {
  std::vector<std::uint64_t> ids;
  for (const LeaseBook::Lease& l : leases) ids.push_back(l.id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<std::pair<int, std::uint64_t>> Line(const std::deque<LeaseBook::Wanted>& wanted) {
  std::vector<std::pair<int, std::uint64_t>> out;
  for (const LeaseBook::Wanted& w : wanted) out.push_back({w.run_id, w.id});
  return out;
}

class LeaseBookTest : public ::testing::Test {
 protected:
  // The book, through a guard that checks its invariants when the statement that used it ends.
  struct Checked {
    LeaseBook* book;
    ~Checked() { EXPECT_EQ(book->CheckInvariants(), ""); }
    LeaseBook* operator->() const { return book; }
  };
  Checked book() { return {&book_}; }

  LeaseBook book_{kVoidedMemory, kFormerMemory};
};

TEST_F(LeaseBookTest, DispatchLeasesAnEvaluationToItsHolderAlone) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  const LeaseBook::Lease* lease = book()->Held(7, RoutingId("conn-a"));
  ASSERT_NE(lease, nullptr);
  EXPECT_EQ(lease->run_id, 1);
  EXPECT_EQ(lease->kind, Kind::kFirst);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-a")), 1);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-b")), 0);
  EXPECT_EQ(book()->Holders(7), std::vector<RoutingId>{RoutingId("conn-a")});
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a"), WorkerId("a")), Standing::kHeld);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-b"), WorkerId("b")), Standing::kNeverGiven)
      << "another worker was never given it";
  EXPECT_FALSE(book()->ConfirmationLeased(7));
}

TEST_F(LeaseBookTest, AnAnswerReceivedEndsTheLeaseWithoutATrace) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Dispatch(8, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->AnswerReceived(7, RoutingId("conn-a"));
  EXPECT_EQ(book()->Held(7, RoutingId("conn-a")), nullptr);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-a")), 1);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a"), WorkerId("a")), Standing::kNeverGiven)
      << "a second answer of it is not a late one";
  EXPECT_TRUE(book()->wanted().empty());
  EXPECT_TRUE(book()->Expire(At(100)).size() == 1) << "only the lease of 8 was left to expire";
}

TEST_F(LeaseBookTest, AnExpiredLeaseIsGivenBackAndItsHolderMayStillAnswerLate) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Dispatch(8, 2, RoutingId("conn-b"), WorkerId("b"), At(20), Kind::kFirst);
  EXPECT_TRUE(book()->Expire(At(9)).empty());
  const std::vector<LeaseBook::Lease> expired = book()->Expire(At(10));  // the deadline itself expires it
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].id, 7u);
  EXPECT_EQ(expired[0].run_id, 1);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-a")), 0);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-b")), 1);
  EXPECT_TRUE(book()->wanted().empty()) << "a first answer goes back to its run, not to the wanted line";
  // Its holder, reconnected (another routing id, the same worker id), answers late: not a lie.
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a2"), WorkerId("a")), Standing::kFormerlyHeld);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-b"), WorkerId("b")), Standing::kNeverGiven);
}

TEST_F(LeaseBookTest, AnExpiredConfirmationIsWantedAgainFirstInLine) {
  book()->WantConfirmation(3, 30);
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kConfirmation);
  EXPECT_TRUE(book()->ConfirmationLeased(7));
  EXPECT_EQ(Ids(book()->Expire(At(10))), std::vector<std::uint64_t>{7});
  EXPECT_FALSE(book()->ConfirmationLeased(7));
  EXPECT_EQ(Line(book()->wanted()), (std::vector<std::pair<int, std::uint64_t>>{{1, 7}, {3, 30}}));
}

TEST_F(LeaseBookTest, ARefusedResultReleasesItsLease) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  const LeaseBook::Lease released = book()->Release(7, RoutingId("conn-a"), At(1));
  EXPECT_EQ(released.id, 7u);
  EXPECT_EQ(released.kind, Kind::kFirst);
  EXPECT_EQ(book()->size(), 0u);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-a")), 0);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a"), WorkerId("a")), Standing::kFormerlyHeld);
  EXPECT_TRUE(book()->Expire(At(100)).empty()) << "a released lease does not expire again";
}

TEST_F(LeaseBookTest, AWorkerGoneGivesBackEveryLeaseItHeldAndIsOwedNoCancel) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Dispatch(8, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kConfirmation);
  book()->Dispatch(9, 2, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Dispatch(9, 2, RoutingId("conn-b"), WorkerId("b"), At(10), Kind::kConfirmation);
  book()->Dispatch(5, 3, RoutingId("conn-b"), WorkerId("b"), At(10), Kind::kFirst);
  EXPECT_EQ(book()->Void(3, 5, At(0)), 1);  // b is owed a cancel of 5
  book()->Dispatch(6, 3, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  EXPECT_EQ(book()->Void(3, 6, At(0)), 1);  // a is owed a cancel of 6
  const std::vector<LeaseBook::Lease> gone = book()->WorkerGone(RoutingId("conn-a"), At(1));
  EXPECT_EQ(Ids(gone), (std::vector<std::uint64_t>{7, 8, 9}));
  EXPECT_EQ(book()->InFlight(RoutingId("conn-a")), 0);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-b")), 1) << "the other holder of 9 keeps its lease";
  EXPECT_EQ(Line(book()->wanted()), (std::vector<std::pair<int, std::uint64_t>>{{1, 8}}));
  EXPECT_EQ(book()->StandingOf(9, RoutingId("conn-a2"), WorkerId("a")), Standing::kFormerlyHeld);
  const auto cancels = book()->TakeCancels();
  EXPECT_EQ(cancels.count(RoutingId("conn-a")), 0u) << "a worker gone is told nothing";
  EXPECT_EQ(cancels.at(RoutingId("conn-b")), std::vector<std::uint64_t>{5});
}

TEST_F(LeaseBookTest, VoidingAnEvaluationEndsItsLeasesAndOwesEachHolderACancel) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Dispatch(7, 1, RoutingId("conn-b"), WorkerId("b"), At(10), Kind::kConfirmation);
  book()->Dispatch(8, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  EXPECT_EQ(book()->Void(1, 7, At(1)), 2);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-a")), 1);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-b")), 0);
  EXPECT_TRUE(book()->wanted().empty()) << "a voided confirmation is not wanted again";
  // A result that comes anyway, from a holder or anyone, is wasted work of run 1.
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a"), WorkerId("a")), Standing::kVoided);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-c"), WorkerId("c")), Standing::kVoided);
  EXPECT_EQ(book()->VoidedRun(7), 1);
  const auto cancels = book()->TakeCancels();
  EXPECT_EQ(cancels,
            (std::map<RoutingId, std::vector<std::uint64_t>>{{RoutingId("conn-a"), {7}}, {RoutingId("conn-b"), {7}}}));
  EXPECT_TRUE(book()->TakeCancels().empty()) << "each cancel is owed once";
}

TEST_F(LeaseBookTest, VoidingAnEvaluationNobodyHoldsRemembersNothing) {
  EXPECT_EQ(book()->Void(1, 7, At(1)), 0);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a"), WorkerId("a")), Standing::kNeverGiven);
  EXPECT_TRUE(book()->TakeCancels().empty());
}

TEST_F(LeaseBookTest, AConfirmationWantedWaitsInLineUntilTaken) {
  book()->WantConfirmation(1, 7);
  book()->WantConfirmation(2, 8);
  EXPECT_EQ(Line(book()->wanted()), (std::vector<std::pair<int, std::uint64_t>>{{1, 7}, {2, 8}}));
  const std::deque<LeaseBook::Wanted> taken = book()->TakeWanted();
  EXPECT_EQ(Line(taken), (std::vector<std::pair<int, std::uint64_t>>{{1, 7}, {2, 8}}));
  EXPECT_TRUE(book()->wanted().empty());
}

TEST_F(LeaseBookTest, AConfirmationGivenIsALeaseOfItsOwnKind) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->AnswerReceived(7, RoutingId("conn-a"));
  book()->WantConfirmation(1, 7);
  for (const LeaseBook::Wanted& w : book()->TakeWanted()) {
    book()->Dispatch(w.id, w.run_id, RoutingId("conn-b"), WorkerId("b"), At(20), Kind::kConfirmation, /*lone=*/true);
  }
  const LeaseBook::Lease* lease = book()->Held(7, RoutingId("conn-b"));
  ASSERT_NE(lease, nullptr);
  EXPECT_EQ(lease->kind, Kind::kConfirmation);
  EXPECT_TRUE(lease->lone);
  EXPECT_TRUE(book()->ConfirmationLeased(7));
  EXPECT_EQ(book()->InFlight(RoutingId("conn-b")), 1);
  book()->AnswerReceived(7, RoutingId("conn-b"));  // the confirmation given
  EXPECT_FALSE(book()->ConfirmationLeased(7));
  EXPECT_TRUE(book()->wanted().empty());
  EXPECT_EQ(book()->size(), 0u);
}

TEST_F(LeaseBookTest, VoidedAndFormerEntriesAreForgottenAfterTheirTime) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Dispatch(8, 1, RoutingId("conn-a"), WorkerId("a"), At(1000), Kind::kFirst);
  EXPECT_EQ(book()->Expire(At(10)).size(), 1u);  // a formerly held 7 from 10 s on, for 600 s
  EXPECT_EQ(book()->Void(1, 8, At(20)), 1);      // 8 voided from 20 s on, for 30 s
  book()->ForgetOld(At(49));
  EXPECT_EQ(book()->StandingOf(8, RoutingId("conn-a"), WorkerId("a")), Standing::kVoided);
  book()->ForgetOld(At(50));
  EXPECT_EQ(book()->StandingOf(8, RoutingId("conn-a"), WorkerId("a")), Standing::kNeverGiven);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a"), WorkerId("a")), Standing::kFormerlyHeld);
  book()->ForgetOld(At(610));
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-a"), WorkerId("a")), Standing::kNeverGiven);
}

TEST_F(LeaseBookTest, AFormerHolderIsNamedAsItLastCalledItself) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->RenameHolder(RoutingId("conn-a"), WorkerId("a-renamed"));
  book()->RenameHolder(RoutingId("conn-x"), WorkerId("x"));  // holds nothing: nothing to rename
  book()->Expire(At(10));
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-2"), WorkerId("a-renamed")), Standing::kFormerlyHeld);
  EXPECT_EQ(book()->StandingOf(7, RoutingId("conn-2"), WorkerId("a")), Standing::kNeverGiven);
}

// A first answer, its confirmation from another worker, and a verdict that voids the run's
// speculative next evaluation, held elsewhere: the sequence the scheduler goes through.
TEST_F(LeaseBookTest, AVerdictThatVoidsSpeculativeWorkCancelsItAtItsHolder) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Dispatch(8, 1, RoutingId("conn-c"), WorkerId("c"), At(10),
                   Kind::kFirst);  // speculative, ahead of 7's decision
  book()->AnswerReceived(7, RoutingId("conn-a"));
  book()->WantConfirmation(1, 7);
  for (const LeaseBook::Wanted& w : book()->TakeWanted()) {
    book()->Dispatch(w.id, w.run_id, RoutingId("conn-b"), WorkerId("b"), At(20), Kind::kConfirmation);
  }
  book()->AnswerReceived(7, RoutingId("conn-b"));
  EXPECT_EQ(book()->Void(1, 8, At(5)), 1);  // the verdict on 7 makes 8 useless
  EXPECT_EQ(book()->TakeCancels(), (std::map<RoutingId, std::vector<std::uint64_t>>{{RoutingId("conn-c"), {8}}}));
  EXPECT_EQ(book()->StandingOf(8, RoutingId("conn-c"), WorkerId("c")), Standing::kVoided)
      << "c's answer anyway is wasted work";
  EXPECT_EQ(book()->size(), 0u);
  EXPECT_EQ(book()->InFlight(RoutingId("conn-c")), 0);
}

// The check can fail: an id voided and then (against Dispatch's REQUIRES) leased again.
TEST_F(LeaseBookTest, TheInvariantCheckSeesAVoidedEvaluationLeasedAgain) {
  book()->Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  book()->Void(1, 7, At(1));
  book_.Dispatch(7, 1, RoutingId("conn-a"), WorkerId("a"), At(10), Kind::kFirst);
  EXPECT_EQ(book_.CheckInvariants(), "an evaluation both leased and voided");
  book_.AnswerReceived(7, RoutingId("conn-a"));
  EXPECT_EQ(book_.CheckInvariants(), "");
}

// Random transitions of a few workers and evaluations: the invariants hold after each, and each
// worker's in-flight count is what a plain count of its dispatches and endings says.
TEST_F(LeaseBookTest, RandomTransitionsKeepTheBookConsistent) {
  std::mt19937 random(29);
  const std::vector<RoutingId> holders{RoutingId("conn-a"), RoutingId("conn-b"), RoutingId("conn-c")};
  std::map<RoutingId, int> expected;  // holder -> leases held, counted here
  std::map<std::pair<std::uint64_t, RoutingId>, Kind> held;
  std::set<std::uint64_t> voided;
  std::uint64_t next_id = 1;
  for (int step = 0; step < 2000; ++step) {
    const Clock::time_point now = At(step);
    const RoutingId& holder = holders[random() % holders.size()];
    switch (random() % 6) {
      case 0:
      case 1: {  // a new evaluation, or a confirmation of one held elsewhere
        std::uint64_t id = next_id;
        Kind kind = Kind::kFirst;
        if (!held.empty() && random() % 2 == 0) {
          auto it = std::next(held.begin(), static_cast<long>(random() % held.size()));
          if (it->first.second != holder) id = it->first.first, kind = Kind::kConfirmation;
        }
        if (id == next_id) ++next_id;
        if (held.count({id, holder}) > 0) break;
        book()->Dispatch(id, static_cast<int>(id % 4), holder, WorkerId(holder.str()),
                         now + std::chrono::seconds(random() % 50), kind);
        held[{id, holder}] = kind;
        ++expected[holder];
        break;
      }
      case 2: {  // an answer, or a refused result
        auto it = std::find_if(held.begin(), held.end(), [&](const auto& e) { return e.first.second == holder; });
        if (it == held.end()) break;
        if (random() % 2 == 0) book()->AnswerReceived(it->first.first, holder);
        else book()->Release(it->first.first, holder, now);
        held.erase(it);
        --expected[holder];
        break;
      }
      case 3:
        for (const LeaseBook::Lease& l : book()->Expire(now)) {
          held.erase({l.id, l.holder});
          --expected[l.holder];
        }
        break;
      case 4:
        if (random() % 4 == 0) {
          for (const LeaseBook::Lease& l : book()->WorkerGone(holder, now)) held.erase({l.id, l.holder});
          expected[holder] = 0;
        } else if (!held.empty()) {
          const std::uint64_t id = std::next(held.begin(), static_cast<long>(random() % held.size()))->first.first;
          book()->Void(static_cast<int>(id % 4), id, now);
          std::erase_if(held, [&](const auto& e) {
            if (e.first.first != id) return false;
            --expected[e.first.second];
            return true;
          });
          voided.insert(id);
        }
        break;
      default:
        book()->TakeCancels();
        book()->ForgetOld(now);
        if (random() % 3 == 0) book()->TakeWanted();
    }
    for (const RoutingId& h : holders) ASSERT_EQ(book()->InFlight(h), expected[h]) << "step " << step;
    ASSERT_EQ(book()->size(), held.size());
  }
}

}  // namespace
}  // namespace chainlab
