// `chainlab forgive --db FILE (--worker ID | --key KEY --machine MACHINE) [--note TEXT]`: lifts a
// cut-off (docs/verification.md, "Lifting a cut-off"). A worker the master cut off stays refused,
// also by a restarted master, until an operator lifts it here: the lift is recorded in the database
// (cut_off_lifts, one row per worker let in again, and the worker's row 'cut_off' -> 'lifted'), a
// running master reads it within kAllowListPollSeconds (as it re-reads the allow-list) and lets the
// worker in again, and `chainlab status` shows it. --worker ID lifts that worker and, if it had a
// CURVE key, every worker cut off with that key from the same machine (the master refuses the pair);
// --key (Z85 text, or a .pub file) with --machine (as `chainlab status` names it: "local" or an IP
// address) lifts every worker cut off with that key from that machine. Run it on the master's
// machine (where "local" means the master's). No campaign lock: a master may be running. A key cut
// off because it left the allow-list must also be put back in the list.
#include <iostream>
#include <memory>
#include <set>

#include "cli/commands.h"
#include "cli/fail.h"
#include "common/host.h"
#include "common/net_address.h"
#include "proto/curve_keys.h"
#include "store/schema.h"
#include "store/store.h"

namespace chainlab {
namespace {

struct ForgiveOptions {
  std::string db, worker, key, machine, note;
};

// The cut-off workers as `chainlab status` lists them, one a line.
std::string CutOffList(const std::vector<CutOffWorker>& cut, const std::set<std::string>& own) {
  if (cut.empty()) return "no worker is cut off in it";
  std::string out = "the workers cut off in it:";
  for (const CutOffWorker& c : cut) {
    out += "\n  " + c.worker_id + " (machine " + MachineOfAddress(c.peer_address, own) +
           (c.public_key.empty() ? "" : ", key " + c.public_key) + ")";
  }
  return out;
}

// --key as Z85 text, or read from the .pub file it names.
Result<std::string> KeyOf(const std::string& text) {
  if (Z85KeyProblem(text).empty()) return text;
  auto from_file = ReadPublicKeyFile(text);
  if (from_file.ok()) return from_file;
  return Status::InvalidArgument("--key " + text + ": not a Z85 key (" + Z85KeyProblem(text) +
                                 ") nor a readable .pub file (" + from_file.status().message() + ")");
}

int Forgive(const ForgiveOptions& o) {
  std::string key;
  if (!o.key.empty()) {
    auto k = KeyOf(o.key);
    if (!k.ok()) return Fail("forgive", k.status().message());
    key = k.value();
  }
  {
    // An older schema has no cut_off_lifts; migrating it here, maybe under an older master, is not
    // this command's to do.
    auto peek = Store::Open(o.db, Store::Access::kReadOnly);
    if (!peek.ok()) return Fail("forgive", peek.status().message());
    if (peek.value()->schema_version() < kSchemaVersion) {
      return Fail("forgive", "database '" + o.db + "' has schema version " +
                                 std::to_string(peek.value()->schema_version()) +
                                 ", before lifts were recorded: resume it with this chainlab first (it migrates it)");
    }
  }
  auto opened = Store::Open(o.db);  // refuses a damaged file (store/integrity.h)
  if (!opened.ok()) return Fail("forgive", opened.status());
  Store& store = *opened.value();
  if (!store.HasCampaign()) return Fail("forgive", "database '" + o.db + "' holds no campaign");
  auto workers = store.WorkerTotals();
  if (!workers.ok()) return Fail("forgive", workers.status().message());
  std::set<std::string> own;
  if (auto addresses = OwnAddresses(); addresses.ok()) own = addresses.value();
  const std::vector<CutOffWorker>& cut = workers.value().cut_off;

  // Which (key, machine) pair, if any, is let in again.
  std::string machine = o.machine.empty() ? "" : MachineOfAddress(o.machine, own);
  if (!o.worker.empty()) {
    const CutOffWorker* named = nullptr;
    for (const CutOffWorker& c : cut) {
      if (c.worker_id == o.worker) named = &c;
    }
    if (!named) {
      return Fail("forgive", "worker '" + o.worker + "' is not cut off in '" + o.db + "'; " + CutOffList(cut, own));
    }
    key = named->public_key;
    machine = MachineOfAddress(named->peer_address, own);
  }
  std::vector<CutOffLift> lifts;
  for (const CutOffWorker& c : cut) {
    const std::string of = MachineOfAddress(c.peer_address, own);
    const bool same_key = !key.empty() && c.public_key == key && of == machine;
    if (c.worker_id == o.worker || same_key) lifts.push_back({0, "", c.worker_id, c.public_key, of, o.note});
  }
  if (lifts.empty()) {
    return Fail("forgive", "no worker is cut off with key " + key + " from machine " + machine + " in '" + o.db +
                               "'; " + CutOffList(cut, own));
  }
  if (Status s = store.RecordCutOffLifts(lifts); !s.ok()) return Fail("forgive", s.message());
  for (const CutOffLift& l : lifts) {
    std::cout << "lifted the cut-off of worker " << l.worker_id << " (machine " << l.machine
              << (l.public_key.empty() ? "" : ", key " + l.public_key) << ")\n";
  }
  std::cout << "a running master lets " << (lifts.size() == 1 ? "it" : "them")
            << " in again within a few seconds (it reads the lifts as it re-reads --allow); one started later does "
               "not load "
            << (lifts.size() == 1 ? "it" : "them") << " as cut off"
            << (key.empty() ? "" : "; a key removed from --allow must be put back there too") << "\n";
  return 0;
}

}  // namespace

void AddForgiveCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<ForgiveOptions>();
  CLI::App* cmd = app.add_subcommand(
      "forgive", "Lift a cut-off: let a worker (or a CURVE key from a machine) the master cut off in again");
  cmd->add_option("--db", o->db, "The campaign database (a master may be running on it)")->required();
  auto* worker = cmd->add_option("--worker", o->worker, "The cut-off worker's id, as chainlab status names it");
  auto* key = cmd->add_option("--key", o->key, "A cut-off CURVE public key: Z85 text or its .pub file");
  auto* machine = cmd->add_option("--machine", o->machine,
                                  "With --key: the machine it is cut off from, as chainlab status names it "
                                  "(local, or an IP address)");
  cmd->add_option("--note", o->note, "Why, in your words (recorded with the lift)");
  worker->excludes(key)->excludes(machine);
  key->needs(machine);
  machine->needs(key);
  cmd->callback([o, exit_code] {
    if (o->worker.empty() && o->key.empty()) {
      *exit_code = Fail("forgive", "give --worker ID, or --key KEY --machine MACHINE");
      return;
    }
    *exit_code = Forgive(*o);
  });
}

}  // namespace chainlab
