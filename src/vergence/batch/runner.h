// Running a manifest's runs as child processes of the `vergence` binary: resumable,
// parallel, shardable.
//
// Each run gets a folder DIR/<experiment>/<id>/: params.json (written first), the
// command's outputs (summary.json and the files its CommandSpec names), stdout.txt,
// stderr.txt, and done.json written LAST, durably and atomically (temporary file, fsync, rename). A
// run is complete when done.json says "ok" and params.json matches the manifest's run; resume skips
// complete runs, reruns failed or unfinished ones. A killed batch loses at most the runs in flight:
// their folders have no done.json (children die with the batch, PR_SET_PDEATHSIG). A run folder is
// locked (flock) while it runs, so two batches sharing DIR never run the same run twice at once.
#pragma once

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "vergence/batch/manifest.h"
#include "vergence/batch/results.h"
#include "vergence/util/error.h"

namespace vergence::batch {

// Shard I of N (1 <= I <= N).
struct Shard {
  int index = 1, count = 1;
  bool Sharded() const { return count > 1; }
  std::string ToString() const;  // "2/3"
};

// Parses "I/N"; throws InputError naming `what`.
Shard ParseShard(const std::string& text, const std::string& what = Param("shard"));

// The shard from SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_MIN/MAX (and _STEP), or
// SLURM_ARRAY_TASK_COUNT (MIN then taken as 0 when absent); std::nullopt when
// SLURM_ARRAY_TASK_ID is not set. `getenv` is std::getenv in the app.
std::optional<Shard> ShardFromSlurm(const std::function<const char*(const char*)>& getenv);

// Deterministic, balanced subset: all runs sorted by id (then experiment), every N-th
// from position I-1. Shard sizes differ by at most one; the shards partition the runs.
// The result keeps the order of `runs`.
std::vector<const Run*> SelectShard(const std::vector<const Run*>& runs, const Shard& shard);

struct BatchOptions {
  std::string out_dir;     // DIR
  std::string executable;  // the vergence binary (/proc/self/exe in the app)
  // The command line as a function (the app's RunCommandLine: the words after the program
  // name -> exit code). Set: each run is a forked copy of this process that calls it and
  // exits, without exec: no process start, no library loading per run, the same isolation
  // (its own address space; a crash, a hang or memory it takes end with it; stdout and
  // stderr go to the run's files). Used only while this process has one thread (a fork of
  // a threaded process may inherit a lock another thread held); otherwise, or when unset,
  // the run execs `executable`.
  std::function<int(const std::vector<std::string>&)> entry;
  int jobs = 1;  // runs at once (>= 1)
  Shard shard;
  bool force = false;     // rerun complete runs too
  bool progress = false;  // progress line on a terminal (plain lines otherwise)
  // Throws InputError when out of range.
  void Check() const;
};

struct BatchSummary {
  int total = 0;             // runs in the manifest
  int selected = 0;          // in this shard
  int skipped = 0;           // already complete
  int ran = 0;               // started and finished here
  int ok = 0, failed = 0;    // of those that ran here
  int busy = 0;              // locked by another batch sharing DIR
  int missing = 0;           // selected runs without a result at the end
  bool interrupted = false;  // stopped by SIGINT or SIGTERM
  int stop_signal = 0;       // which one (SIGINT or SIGTERM) when interrupted
  int interrupted_runs = 0;  // in flight then: recorded "interrupted", rerun on resume
  double seconds = 0;
  std::vector<ExpectationFailure> expectation_failures;
  std::vector<std::string> failed_runs;  // "exp/id: error" of every selected failed run
  std::string results_file;              // DIR/results.csv or DIR/results-shard-I-of-N.csv
};

// The order a batch starts its runs in: longest expected first, so that parallel jobs do not
// wait at the end for a long run started last. estimates[i]: the seconds run i is expected to
// take (a previous batch's record of it, else the manifest's `expected_seconds`), negative
// when unknown; an unknown run counts as the median of the known ones (ties: known runs
// first), and with nothing known the order is the given one. Returns indices into estimates.
std::vector<size_t> StartOrder(const std::vector<double>& estimates);

// One line per selected run: "EXPERIMENT ID STATE vergence ARGS..." (STATE: complete | todo).
std::string DryRun(const Manifest& m, const BatchOptions& options);

// Runs the selected runs and writes the results (results.csv and report.md, or, for a
// shard, results-shard-I-of-N.csv). Log lines go to `log`. Stops launching on SIGINT or
// SIGTERM, sends SIGTERM to the runs in flight and records them "interrupted" (a resumed batch
// runs them again), and returns with `interrupted` and `stop_signal` set.
BatchSummary RunBatch(const Manifest& m, const BatchOptions& options, std::ostream& log);

struct MergeSummary {
  int total = 0, ok = 0, failed = 0, missing = 0, copied = 0;
  std::vector<ExpectationFailure> expectation_failures;
  std::vector<std::string> failed_runs;
  std::vector<std::string> missing_runs;  // "experiment/id" of runs no folder holds a result of
};

// Combines batch folders (shards of one manifest, each holding manifest.json) into
// `out_dir`: run folders are copied there when they come from elsewhere, and
// results.csv / report.md are written as a single unsharded batch would write them.
MergeSummary MergeBatches(const std::vector<std::string>& dirs, const std::string& out_dir,
                          const ManifestOptions& options);

// The manifest copy a batch keeps in DIR.
inline constexpr char kManifestCopy[] = "manifest.json";

}  // namespace vergence::batch
