// Tests of master/worker_counts.h: a worker's results applied unconfirmed, counted per run.
#include "master/worker_counts.h"

#include <gtest/gtest.h>

namespace chainlab {
namespace {

TEST(WorkerCountsAddUnconfirmed, TheFirstResultOfARunSetsBothOrdinals) {
  WorkerCounts counts;
  AddUnconfirmed(counts, 3, 17);
  ASSERT_EQ(counts.unconfirmed.size(), 1u);
  const WorkerCounts::Unconfirmed& u = counts.unconfirmed.at(3);
  EXPECT_EQ(u.results, 1);
  EXPECT_EQ(u.first_ordinal, 17);
  EXPECT_EQ(u.last_ordinal, 17);
}

TEST(WorkerCountsAddUnconfirmed, LaterResultsMoveOnlyTheLastOrdinal) {
  WorkerCounts counts;
  AddUnconfirmed(counts, 3, 17);
  AddUnconfirmed(counts, 3, 20);
  AddUnconfirmed(counts, 3, 25);
  const WorkerCounts::Unconfirmed& u = counts.unconfirmed.at(3);
  EXPECT_EQ(u.results, 3);
  EXPECT_EQ(u.first_ordinal, 17);
  EXPECT_EQ(u.last_ordinal, 25);
}

TEST(WorkerCountsAddUnconfirmed, EachRunIsCountedApartAndNothingElseMoves) {
  WorkerCounts counts;
  AddUnconfirmed(counts, 0, 4);
  AddUnconfirmed(counts, 5, 9);
  AddUnconfirmed(counts, 0, 6);
  ASSERT_EQ(counts.unconfirmed.size(), 2u);
  EXPECT_EQ(counts.unconfirmed.at(0).results, 2);
  EXPECT_EQ(counts.unconfirmed.at(0).first_ordinal, 4);
  EXPECT_EQ(counts.unconfirmed.at(0).last_ordinal, 6);
  EXPECT_EQ(counts.unconfirmed.at(5).results, 1);
  EXPECT_EQ(counts.unconfirmed.at(5).first_ordinal, 9);
  EXPECT_EQ(counts.accepted, 0);
  EXPECT_EQ(counts.verified, 0);
  EXPECT_EQ(counts.self_confirmed, 0);
}

}  // namespace
}  // namespace chainlab
