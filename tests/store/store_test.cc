// Tests of store/store.h: the campaign and run-state round trips, buffered writes and Commit, the
// workers' records, genome blobs, lineage reconstruction from checkpoints, the lineage hash and the
// performance views. (The schema, refusals and migrations: schema_test.cc.) Every database lives in
// a scratch directory of the test, removed afterwards.
#include "store/store.h"

#include <chrono>
#include <thread>

#include "tests/store/store_test_util.h"

namespace chainlab {
namespace {

using namespace store_testing;

TEST(StoreCampaign, CreateAndReadTheCampaign) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = OpenStore(dir.File("c.db"));
  ASSERT_TRUE(store);
  EXPECT_FALSE(store->HasCampaign());
  ASSERT_TRUE(store->CreateCampaign(config, {kFingerprint, kNumerics, {}}, "9.9.9", 5, InitialRuns(config)).ok());
  EXPECT_TRUE(store->HasCampaign());
  auto record = store->ReadCampaign();
  ASSERT_TRUE(record.ok()) << record.status().message();
  const CampaignRecord& c = record.value();
  EXPECT_EQ(c.name, "store");
  EXPECT_EQ(c.config_toml, FormatCampaignConfig(config));
  EXPECT_EQ(c.model_fingerprint, kFingerprint);
  EXPECT_EQ(c.numerics_fingerprint, kNumerics);
  EXPECT_EQ(c.chainlab_version, "9.9.9");
  EXPECT_EQ(c.protocol_version, 5);
  EXPECT_EQ(c.seed, 77u);
  EXPECT_EQ(c.total_runs, 4);
  EXPECT_TRUE(std::regex_match(c.created_at, std::regex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z")))
      << c.created_at;
  // The stored config parses back to the campaign.
  auto stored = ParseCampaignConfig(c.config_toml, "stored");
  ASSERT_TRUE(stored.ok()) << stored.status().message();
  EXPECT_EQ(FormatCampaignConfig(stored.value()), c.config_toml);
}

TEST(StoreCampaign, ReadCampaignOfAnEmptyDatabaseIsNotFound) {
  ScratchDir dir;
  std::unique_ptr<Store> store = OpenStore(dir.File("none.db"));
  ASSERT_TRUE(store);
  auto record = store->ReadCampaign();
  ASSERT_FALSE(record.ok());
  EXPECT_EQ(record.status().code(), Status::Code::kNotFound);
}

TEST(StoreRuns, InitialRunsRoundTrip) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("r.db"), config);
  ASSERT_TRUE(store);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  const std::vector<RunState> expected = InitialRuns(config);
  ASSERT_EQ(runs.value().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(i);
    ExpectSameRunState(runs.value()[i], expected[i]);
  }
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM runs WHERE parent_genome IS NULL"), 4);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM runs WHERE status = 'initial'"), 4);
}

TEST(StoreRuns, CommittedTransitionsGiveTheStateAfter) {
  ScratchDir dir;
  const std::string path = dir.File("t.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(path, config);
  ASSERT_TRUE(store);
  // Run 1: a few children, a success and its hardening, a failed re-evaluation, with CPU time.
  const Driven driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
  ASSERT_EQ(driven.state.successes, 1);
  ASSERT_GT(driven.state.lineage_length, 1);
  store.reset();
  std::unique_ptr<Store> reopened = OpenStore(path);
  ASSERT_TRUE(reopened);
  auto runs = reopened->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ASSERT_EQ(runs.value().size(), 4u);
  ExpectSameRunState(runs.value()[1], driven.state);
  ExpectSameRunState(runs.value()[0], InitialRunState(config, 0));
  ExpectSameRunState(runs.value()[3], InitialRunState(config, 3));
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM lineage WHERE run_id = 1"), driven.state.lineage_length);
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM successes WHERE run_id = 1"), 1);
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM scaffold_events WHERE run_id = 1 AND kind = 'harden'"), 1);
  // The success row holds the genome that succeeded, at the distance it succeeded at.
  Database raw = Raw(*reopened);
  Statement q = raw.Prepare("SELECT target_distance, genome, fitness FROM successes WHERE run_id = 1");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Real(0), 1.0);
  EXPECT_EQ(q.Real(2), 1.5);
  auto genome = GenomeFromBlob(q.Blob(1), driven.state.parent.shape());
  ASSERT_TRUE(genome.ok());
  // Evaluation 3 succeeded: the fourth parent adopted (lineage ordinal 3), later replaced.
  ASSERT_GE(driven.adopted.size(), 5u);
  EXPECT_TRUE(SameGenome(genome.value(), driven.adopted[3]));
  EXPECT_FALSE(SameGenome(genome.value(), driven.state.parent));
  // The run_state view follows.
  EXPECT_EQ(Count(*reopened, "SELECT evaluations FROM run_state WHERE run_id = 1"), 7);
  // Evaluation 3 (the success) is the success's and its lineage entry's evaluation ordinal.
  EXPECT_EQ(Count(*reopened, "SELECT evaluation_ordinal FROM successes WHERE run_id = 1"), 3);
  EXPECT_EQ(Count(*reopened, "SELECT evaluation_ordinal FROM lineage WHERE run_id = 1 AND ordinal = 3"), 3);
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM lineage WHERE run_id = 1 AND evaluation_ordinal IS NULL"), 0);
}

TEST(StoreRuns, ReevaluationsRecordTheParentsFitnessAfterEachHarden) {
  ScratchDir dir;
  const std::string path = dir.File("r.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(path, config);
  ASSERT_TRUE(store);
  // Evaluation 3 succeeds, so the parent is re-evaluated (evaluation 4) 0.01 m further, and fails
  // there with fitness 0.05; then children again.
  const Driven driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
  ASSERT_EQ(driven.state.successes, 1);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM reevaluations"), 1);
  Database raw = Raw(*store);
  Statement q = raw.Prepare(
      "SELECT run_id, ordinal, target_distance, evaluation_steps, fitness, success, steps_spent FROM reevaluations");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Int(0), 1);
  EXPECT_EQ(q.Int(1), 4);
  EXPECT_DOUBLE_EQ(q.Real(2), 1.01);
  EXPECT_EQ(q.Int(3), config.scaffold.initial_steps);
  EXPECT_DOUBLE_EQ(q.Real(4), 0.05);
  EXPECT_EQ(q.Int(5), 0);
  EXPECT_EQ(q.Int(6), 90 * 4 + 100);  // evaluations 0-2 and 4 took 90 steps, evaluation 3 100
}

TEST(StoreRuns, RecordRunStateAloneIsCommitted) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig(150);
  std::unique_ptr<Store> store = CreateStore(dir.File("d.db"), config);
  ASSERT_TRUE(store);
  const Driven driven = Drive(config, store.get(), 2, Growing, [](const RunState&) { return false; });
  ASSERT_EQ(driven.state.phase, RunPhase::kDone);  // Drive stops when NextEvaluation says done
  store->RecordRunState(driven.state);
  ASSERT_TRUE(store->Commit().ok());
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok());
  EXPECT_EQ(runs.value()[2].phase, RunPhase::kDone);
  // The phase it stopped in is kept, for a campaign grown to a larger budget.
  EXPECT_NE(driven.state.resume_phase, RunPhase::kDone);
  EXPECT_EQ(runs.value()[2].resume_phase, driven.state.resume_phase);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM runs WHERE resume_status = '" +
                              std::string(RunPhaseName(driven.state.resume_phase)) + "'"),
            1);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM runs WHERE resume_status IS NULL"), config.total_runs() - 1);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_state WHERE status = 'done'"), 1);
}

TEST(StoreRuns, LoadRunsRefusesAConfigWithOtherRuns) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("o.db"), config);
  ASSERT_TRUE(store);
  CampaignConfig fewer = config;
  fewer.initial_distances = {0.0};
  EXPECT_FALSE(store->LoadRuns(fewer).ok());
  CampaignConfig more = config;
  more.runs_per_trial = 2;
  auto loaded = store->LoadRuns(more);
  ASSERT_FALSE(loaded.ok());
  EXPECT_TRUE(Contains(loaded.status().message(), "4 runs"));
}

TEST(StoreRuns, LoadRunsRefusesAnUnknownStatus) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("u.db"), config);
  ASSERT_TRUE(store);
  ASSERT_TRUE(Raw(*store).Exec("UPDATE runs SET status = 'finished' WHERE run_id = 2").ok());
  auto loaded = store->LoadRuns(config);
  ASSERT_FALSE(loaded.ok()) << "an unknown status must not be read as any phase";
  EXPECT_TRUE(Contains(loaded.status().message(), "run 2"));
  EXPECT_TRUE(Contains(loaded.status().message(), "'finished'"));
}

TEST(StoreCommit, BufferedWritesAreInvisibleUntilCommit) {
  ScratchDir dir;
  const std::string path = dir.File("b.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> writer = CreateStore(path, config);
  ASSERT_TRUE(writer);
  std::unique_ptr<Store> reader = OpenStore(path);
  ASSERT_TRUE(reader);

  RunState s = InitialRunState(config, 0);
  for (int i = 0; i < 5; ++i) {
    auto p = NextEvaluation(config, s);
    ASSERT_TRUE(p);
    const EvaluationResult r = Outcome(0.1 * (i + 1));
    const Transition t = Apply(config, s, *p, r);
    writer->RecordTransition(config, s, *p, r, t, "w");
  }
  EXPECT_GT(writer->buffered(), 0u);
  EXPECT_EQ(Count(*reader, "SELECT count(*) FROM lineage"), 0);
  EXPECT_EQ(Count(*reader, "SELECT evaluations FROM runs WHERE run_id = 0"), 0);

  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_EQ(writer->buffered(), 0u);
  EXPECT_EQ(Count(*reader, "SELECT count(*) FROM lineage"), 5);
  EXPECT_EQ(Count(*reader, "SELECT evaluations FROM runs WHERE run_id = 0"), 5);
  // A commit with nothing buffered changes nothing and succeeds.
  EXPECT_TRUE(writer->Commit().ok());
  EXPECT_EQ(Count(*reader, "SELECT count(*) FROM lineage"), 5);
}

TEST(StoreCommit, DroppedStoreLosesOnlyItsUncommittedBuffer) {
  ScratchDir dir;
  const std::string path = dir.File("k.db");
  const CampaignConfig config = StoreConfig();
  RunState committed;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    RunState s = InitialRunState(config, 0);
    for (int i = 0; i < 6; ++i) {
      auto p = NextEvaluation(config, s);
      ASSERT_TRUE(p);
      const EvaluationResult r = Outcome(0.1 * (i + 1));
      const Transition t = Apply(config, s, *p, r);
      store->RecordTransition(config, s, *p, r, t, "w");
      if (i == 2) {
        ASSERT_TRUE(store->Commit().ok());
        committed = s;
      }
    }
  }  // "killed" with three transitions buffered
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok());
  ExpectSameRunState(runs.value()[0], committed);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage"), 3);
}

TEST(StoreCommit, WorkersAndTheirEvaluationCountsAreRecorded) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("w.db"), config);
  ASSERT_TRUE(store);
  store->RecordWorker({"host:1", "host", 1, 2, false, "host:9", "KEY1", "nfp", "Some CPU (fma)", "tcp://127.0.0.1:4000"});
  WorkerCounts first;
  first.accepted = 5;
  first.rejected[static_cast<std::size_t>(ResultRule::kFirstSuccessStep)] = 2;
  store->RecordWorkerCounts("host:1", first);
  ASSERT_TRUE(store->Commit().ok());
  store->RecordWorker({"host:1", "host", 1, 4, true, "host:9", "KEY1", "nfp", "Some CPU (fma)", "tcp://127.0.0.1:4001"});  // a repeated hello replaces the record
  WorkerCounts second;
  second.accepted = 3;
  second.rejected[static_cast<std::size_t>(ResultRule::kFirstSuccessStep)] = 1;
  second.rejected[static_cast<std::size_t>(ResultRule::kFitnessRange)] = 4;
  second.verified = 6;
  second.disagreements = 1;
  store->RecordWorkerCounts("host:1", second);
  store->RecordCutOff("host:1", "3 invalid results in a row");
  ASSERT_TRUE(store->Commit().ok());
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM workers"), 1);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM workers WHERE numerics_fingerprint = 'nfp' AND cpu = 'Some CPU (fma)'"), 1);
  EXPECT_EQ(Count(*store, "SELECT evaluations FROM workers WHERE worker_id = 'host:1'"), 8);
  EXPECT_EQ(Count(*store, "SELECT capacity FROM workers WHERE worker_id = 'host:1'"), 4);
  EXPECT_EQ(Count(*store, "SELECT results_rejected FROM workers WHERE worker_id = 'host:1'"), 7);
  EXPECT_EQ(Count(*store, "SELECT results_verified FROM workers WHERE worker_id = 'host:1'"), 6);
  EXPECT_EQ(Count(*store, "SELECT count FROM worker_rejections WHERE rule = 'first_success_step'"), 3);
  EXPECT_EQ(Count(*store, "SELECT count FROM worker_rejections WHERE rule = 'fitness_range'"), 4);
  auto workers = store->WorkerTotals();
  ASSERT_TRUE(workers.ok());
  ASSERT_EQ(workers.value().cut_off.size(), 1u);
  EXPECT_EQ(workers.value().cut_off[0].public_key, "KEY1");
  EXPECT_EQ(workers.value().cut_off[0].reason, "3 invalid results in a row");
  EXPECT_EQ(workers.value().disagreements, 1);
}

TEST(StoreCommit, DoorRefusalsAreCountedPerWorkerAndReasonAndNeverMakeAWorker) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("door.db"), config);
  ASSERT_TRUE(store);
  DoorRefusalRecord refusal;
  refusal.worker_id = "old:7/0";
  refusal.reason = DoorRefusal::kNumerics;
  refusal.host = "old";
  refusal.cpu = "Old CPU (no FMA or AVX)";
  refusal.detail = "numerics fingerprint 1111 differs from the campaign's 2222";
  store->RecordDoorRefusal(refusal);
  store->RecordDoorRefusal(refusal);
  ASSERT_TRUE(store->Commit().ok());
  store->RecordDoorRefusal(refusal);
  refusal.reason = DoorRefusal::kModel;
  refusal.detail = "model fingerprint 3333 differs";
  store->RecordDoorRefusal(refusal);
  ASSERT_TRUE(store->Commit().ok());
  auto refusals = store->DoorRefusals();
  ASSERT_TRUE(refusals.ok()) << refusals.status().message();
  ASSERT_EQ(refusals.value().size(), 2u);
  for (const DoorRefusalRecord& r : refusals.value()) {
    EXPECT_EQ(r.worker_id, "old:7/0");
    EXPECT_EQ(r.cpu, "Old CPU (no FMA or AVX)");
    if (r.reason == DoorRefusal::kNumerics) {
      EXPECT_EQ(r.count, 3);
    } else {
      EXPECT_EQ(r.reason, DoorRefusal::kModel);
      EXPECT_EQ(r.count, 1);
      EXPECT_EQ(r.detail, "model fingerprint 3333 differs");
    }
  }
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM workers"), 0);
}

TEST(StoreCommit, TheLatestProgressRowSaysWhatTheRunsWaitFor) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("wait.db"), config);
  ASSERT_TRUE(store);
  EXPECT_FALSE(store->LatestProgress().value().has_value());
  ProgressRecord p;
  p.waiting = "no worker connected (since 10:00:00)";
  store->RecordProgress(p);
  ASSERT_TRUE(store->Commit().ok());
  auto latest = store->LatestProgress();
  ASSERT_TRUE(latest.ok() && latest.value().has_value());
  EXPECT_EQ(latest.value()->waiting, "no worker connected (since 10:00:00)");
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM master_progress WHERE waiting IS NOT NULL"), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));  // rows are keyed by their time
  store->RecordProgress(ProgressRecord{});
  ASSERT_TRUE(store->Commit().ok());
  EXPECT_EQ(store->LatestProgress().value()->waiting, "");
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM master_progress WHERE waiting IS NULL"), 1);
}

TEST(StoreCampaignChanges, ASettingChangedWhileRunningIsWrittenAtOnceAndToldApartFromGrowth) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("changes.db"), config);
  ASSERT_TRUE(store);
  ASSERT_TRUE(store->RecordSettingChange({"scheduler.confirm_machines", "1", "2 (auto: worker w connected from 10.0.0.2)"})
                  .ok());
  EXPECT_EQ(store->buffered(), 0u) << "written at once, not buffered";
  auto changes = store->CampaignChanges();
  ASSERT_TRUE(changes.ok()) << changes.status().message();
  ASSERT_EQ(changes.value().size(), 1u);
  EXPECT_TRUE(IsSettingChange(changes.value()[0].second));
  EXPECT_EQ(changes.value()[0].second.new_value, "2 (auto: worker w connected from 10.0.0.2)");
  EXPECT_FALSE(IsSettingChange({"budget.per_run", "1000", "2000"}));
}

TEST(StoreCommit, EvaluationsAreRecordedOnlyWhenConfigured) {
  ScratchDir dir;
  for (bool record : {false, true}) {
    SCOPED_TRACE(record);
    const CampaignConfig config = StoreConfig(1e12, 40, record);
    std::unique_ptr<Store> store = CreateStore(dir.File(record ? "e1.db" : "e0.db"), config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 0, Growing, [](const RunState& s) { return s.evaluations >= 9; });
    EXPECT_EQ(Count(*store, "SELECT count(*) FROM evaluations"), record ? 9 : 0);
    if (record) {
      EXPECT_EQ(Count(*store, "SELECT count(*) FROM evaluations WHERE worker_id = 'worker-a'"), 9);
    }
  }
}

TEST(StoreGenomeBlob, RoundTripIsBitIdentical) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  Rng rng(3);
  Genome genome = RandomGenome(shape, PaperRanges(), rng);
  genome.genes()[0] = -0.0;
  genome.genes()[1] = std::numeric_limits<double>::denorm_min();
  genome.genes()[2] = 0.1 + 0.2;
  genome.genes()[3] = -1.7976931348623157e308;
  const std::vector<std::uint8_t> blob = GenomeToBlob(genome);
  ASSERT_EQ(blob.size(), 345u * 8u);
  // Little-endian IEEE doubles: gene 2's first byte is its least significant one.
  std::uint64_t bits;
  std::memcpy(&bits, &genome.genes()[2], 8);
  EXPECT_EQ(blob[16], static_cast<std::uint8_t>(bits & 0xff));
  EXPECT_EQ(blob[23], static_cast<std::uint8_t>(bits >> 56));
  auto back = GenomeFromBlob(blob, shape);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(std::memcmp(back.value().genes().data(), genome.genes().data(), blob.size()), 0);
  EXPECT_TRUE(std::signbit(back.value().genes()[0]));
  EXPECT_EQ(back.value().shape().neurons, shape.neurons);
}

TEST(StoreGenomeBlob, WrongSizeIsRefused) {
  const GenomeShape quadruped = GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard);
  const GenomeShape hexapod = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  const std::vector<std::uint8_t> blob = GenomeToBlob(Genome(quadruped));
  auto wrong = GenomeFromBlob(blob, hexapod);
  ASSERT_FALSE(wrong.ok());
  EXPECT_TRUE(Contains(wrong.status().message(), std::to_string(209 * 8)));
  EXPECT_TRUE(Contains(wrong.status().message(), std::to_string(345 * 8)));
  std::vector<std::uint8_t> short_blob(blob.begin(), blob.end() - 1);
  EXPECT_FALSE(GenomeFromBlob(short_blob, quadruped).ok());
  EXPECT_FALSE(GenomeFromBlob({}, quadruped).ok());
}

TEST(StoreLineage, EveryAdoptedGenomeIsRebuiltFromCheckpoints) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  ASSERT_EQ(config.checkpoint_every, 64);
  std::unique_ptr<Store> store = CreateStore(dir.File("l.db"), config);
  ASSERT_TRUE(store);
  const Driven d = Drive(config, store.get(), 0, Growing, AtGeneration150);
  ASSERT_EQ(d.state.generation, 150);
  ASSERT_EQ(d.adopted.size(), 151u);  // every child adopted: ordinal k is generation k
  ASSERT_GE(d.state.easings, 3);      // re-evaluations interleaved (failure every 40 generations)
  // Full genomes only at the checkpoints.
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage WHERE run_id = 0 AND genome IS NOT NULL"), 3);
  EXPECT_EQ(Count(*store, "SELECT sum(ordinal) FROM lineage WHERE run_id = 0 AND genome IS NOT NULL"), 0 + 64 + 128);
  for (std::int64_t k : {0, 1, 2, 63, 64, 65, 127, 128, 129, 150}) {
    SCOPED_TRACE(k);
    auto genome = store->LineageGenome(config, 0, k);
    ASSERT_TRUE(genome.ok()) << genome.status().message();
    EXPECT_TRUE(SameGenome(genome.value(), d.adopted[k]));
  }
  auto beyond = store->LineageGenome(config, 0, 151);
  ASSERT_FALSE(beyond.ok());
  EXPECT_EQ(beyond.status().code(), Status::Code::kNotFound);
  EXPECT_FALSE(store->LineageGenome(config, 1, 0).ok());  // run 1 never ran
}

TEST(StoreLineage, RebuiltAcrossRejectedChildren) {
  // Half the children are worse than their parent: lineage ordinal and generation part ways, and
  // the rebuild must replay the generations' own mutations.
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("h.db"), config);
  ASSERT_TRUE(store);
  auto outcome = [](std::int64_t n, const RunState& s) {
    const bool worse = s.phase == RunPhase::kChild && (n * 7) % 3 != 0;
    return Outcome(worse ? 0.0 : 0.001 * static_cast<double>(n + 1));
  };
  const Driven d = Drive(config, store.get(), 2, outcome, [](const RunState& s) { return s.generation >= 300; });
  ASSERT_GT(d.adopted.size(), 70u);
  ASSERT_LT(d.adopted.size(), 250u);
  for (std::size_t k = 0; k < d.adopted.size(); ++k) {
    auto genome = store->LineageGenome(config, 2, static_cast<std::int64_t>(k));
    ASSERT_TRUE(genome.ok()) << k << ": " << genome.status().message();
    ASSERT_TRUE(SameGenome(genome.value(), d.adopted[k])) << "ordinal " << k;
  }
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok());
  EXPECT_TRUE(SameGenome(runs.value()[2].parent, d.adopted.back()));
}

// Runs 0 and 3 through a few hundred evaluations with successes, easings and rejected children.
std::string HashAfter(const std::string& path, double cpu, std::int64_t perturbed_ordinal = -1) {
  const CampaignConfig config = StoreConfig(1e12, 20);
  std::unique_ptr<Store> store = CreateStore(path, config);
  if (!store) return "";
  auto outcome = [&](std::int64_t n, const RunState&) {
    double fitness = 0.3 + 0.5 * static_cast<double>((n * 7919) % 101) / 101.0;
    if (n == perturbed_ordinal) fitness += 1e-9;
    return Outcome(n % 37 == 5 ? 1.2 + fitness / 2 : fitness, n % 37 == 5, 100, cpu * static_cast<double>(n + 1));
  };
  for (int run : {0, 3})
    Drive(config, store.get(), run, outcome, [](const RunState& s) { return s.evaluations >= 300; });
  auto hash = store->LineageHash();
  EXPECT_TRUE(hash.ok());
  EXPECT_GT(Count(*store, "SELECT count(*) FROM successes"), 0);
  EXPECT_GT(Count(*store, "SELECT count(*) FROM scaffold_events WHERE kind = 'ease'"), 0);
  return hash.ok() ? hash.value() : "";
}

TEST(StoreLineageHash, EqualForEqualDecisionsWhateverTheCpuTime) {
  ScratchDir dir;
  const std::string a = HashAfter(dir.File("a.db"), 0.01);
  const std::string b = HashAfter(dir.File("b.db"), 0.01);
  const std::string other_cpu = HashAfter(dir.File("c.db"), 0.02);
  ASSERT_EQ(a.size(), 16u);
  EXPECT_TRUE(std::regex_match(a, std::regex("[0-9a-f]{16}")));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, other_cpu);
}

TEST(StoreLineageHash, DiffersWhenOneFitnessDiffers) {
  ScratchDir dir;
  const std::string a = HashAfter(dir.File("a.db"), 0.01);
  // The initial evaluation's fitness (lineage entry 0), a tiny change that alters no decision.
  const std::string b = HashAfter(dir.File("b.db"), 0.01, 0);
  EXPECT_NE(a, b);
  std::unique_ptr<Store> empty = CreateStore(dir.File("e.db"), StoreConfig());
  ASSERT_TRUE(empty);
  auto empty_hash = empty->LineageHash();
  ASSERT_TRUE(empty_hash.ok());
  EXPECT_NE(empty_hash.value(), a);
}

TEST(StoreViews, PerformanceByShareHasNineteenRowsPerRun) {
  ScratchDir dir;
  // Budget 1800 steps: share s covers the first 100 * s steps.
  const CampaignConfig config = StoreConfig(1800);
  std::unique_ptr<Store> store = CreateStore(dir.File("v.db"), config);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_by_share"), 19 * 4);
  for (int run = 0; run < 4; ++run) {
    EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_by_share WHERE run_id = " + std::to_string(run)), 19);
  }
  EXPECT_EQ(Count(*store, "SELECT min(share) FROM run_performance_by_share"), 0);
  EXPECT_EQ(Count(*store, "SELECT max(share) FROM run_performance_by_share"), 18);

  // Run 1 (d0 = 1): the initial parent succeeds (harden at 100 steps), so does its first
  // re-evaluation (200 steps), then the second fails.
  auto outcome = [](std::int64_t n, const RunState&) { return n < 2 ? Outcome(1.5, true) : Outcome(0.5); };
  Drive(config, store.get(), 1, outcome, [](const RunState& s) { return s.evaluations >= 3; });
  Database raw = Raw(*store);
  Statement q =
      raw.Prepare("SELECT share, target_distance FROM run_performance_by_share WHERE run_id = 1 ORDER BY share");
  std::vector<double> distances;
  while (q.Step()) distances.push_back(q.Real(1));
  ASSERT_EQ(distances.size(), 19u);
  EXPECT_EQ(distances[0], 1.0);
  EXPECT_NEAR(distances[1], 1.01, 1e-12);
  EXPECT_NEAR(distances[2], 1.02, 1e-12);
  EXPECT_NEAR(distances[18], 1.02, 1e-12);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_by_share WHERE run_id = 0 AND target_distance = 0"),
            19);
}

TEST(StoreViews, PerformanceHourlyHasOneRowPerCpuHourStarted) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("hr.db"), config);
  ASSERT_TRUE(store);
  auto outcome = [](std::int64_t, const RunState&) { return Outcome(0.1, false, 100, 2000.0); };
  Drive(config, store.get(), 0, outcome, [](const RunState& s) { return s.evaluations >= 4; });  // 8000 s
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_hourly WHERE run_id = 0"), 3);   // hours 0, 1, 2
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_hourly WHERE run_id = 1"), 1);
}

}  // namespace
}  // namespace chainlab
