#include "vergence/batch/runner.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <thread>

#include "vergence/report/plot.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/parallel.h"
#include "vergence/util/progress.h"

namespace vergence::batch {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0;  // the signal that stopped the batch (0: none)
void OnStop(int signal) { g_stop = signal; }

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

int ParseInt(const std::string& s, const std::string& what) {
  size_t pos = 0;
  long v = 0;
  try {
    v = std::stol(s, &pos);
  } catch (const std::exception&) {
    pos = std::string::npos;
  }
  Require(pos == s.size() && !s.empty(), what + ": expected an integer, got '" + s + "'");
  // A long beyond int would wrap (4294967297 -> 1).
  Require(v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max(),
          what + ": " + s + " is too large");
  return static_cast<int>(v);
}

std::string Tail(const std::string& text, size_t max_chars) {
  std::string s = text;
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  return s;
}

// The files of a finished run folder and their sizes (RunRecord::files): what a resumed
// batch checks instead of trusting that every write reached the disk (no fsync per file).
std::map<std::string, uint64_t> FolderFiles(const fs::path& dir) {
  std::map<std::string, uint64_t> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || name == ".lock" || name == kDoneFile) continue;
    if (name.find(".tmp.") != std::string::npos) continue;  // a killed write's leftover
    const uint64_t bytes = entry.file_size(ec);
    if (!ec) out[name] = bytes;
  }
  return out;
}

// Everything written under `dir` reaches the disk (one syncfs for the whole batch instead of
// an fsync per file; a crash before it costs the runs whose files are short, which the
// records' sizes catch).
void SyncFileSystem(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::syncfs(fd);
  ::close(fd);
}

json ParamsJson(const Run& r, const std::vector<std::string>& args) {
  json j = r.Canonical();
  j["format"] = "vergence.batch-params/1";
  j["experiment"] = r.experiment;
  j["id"] = r.id;
  json argv = json::array({"vergence"});
  for (const std::string& a : args) argv.push_back(a);
  j["argv"] = argv;
  return j;
}

struct Child {
  const Run* run = nullptr;
  pid_t pid = -1;
  int lock_fd = -1;
  int pidfd = -1;  // readable when the child exits (-1: poll every 10 ms instead)
  Clock::time_point start;
  bool timed_out = false;
  bool complete = false;  // finished by another batch sharing the folder since RunsToDo
};

// Locks a run folder; -1 when another process holds it.
int LockFolder(const fs::path& dir) {
  const int fd = ::open((dir / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError((dir / ".lock").string() + ": cannot create (" + std::strerror(errno) + ")");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void CleanFolder(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().filename() == ".lock") continue;
    fs::remove_all(entry.path(), ec);
  }
}

// Whether this process runs one thread (Linux: one entry in /proc/self/task).
bool SingleThreaded() {
  std::error_code ec;
  int threads = 0;
  for (auto it = fs::directory_iterator("/proc/self/task", ec);
       !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (++threads > 1) return false;
  }
  return threads == 1;
}

// Writes out everything buffered for stdout and stderr (C++ streams and stdio), so that no
// buffered text is written twice by a parent and its forked child.
void FlushOutput() {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
}

// A forked run (BatchOptions::entry; the batch's signal handlers are already reset): the
// batch's open files are the parent's, not the run's; the exit code is the command's (1 for
// an escaped exception).
int RunInChild(const std::function<int(const std::vector<std::string>&)>& entry,
               const std::vector<std::string>& args) {
  ::close_range(3, ~0U, 0);  // other runs' folder locks, the batch's own files
  int code = 1;
  try {
    code = entry(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vergence: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "vergence: internal error\n");
  }
  FlushOutput();
  return code;
}

// Sets VERGENCE_THREADS for the runs while a batch runs (inherited by forked and exec'd
// runs alike) and restores it after; a value the user set is kept.
class ThreadBudget {
 public:
  explicit ThreadBudget(int jobs) {
    if (std::getenv(util::kThreadsEnv) != nullptr) return;
    const int cores = util::ResolveThreads(0);  // all of them: the variable is not set
    ::setenv(util::kThreadsEnv, std::to_string(std::max(1, cores / std::max(1, jobs))).c_str(), 1);
    set_ = true;
  }
  ~ThreadBudget() {
    if (set_) ::unsetenv(util::kThreadsEnv);
  }
  ThreadBudget(const ThreadBudget&) = delete;
  ThreadBudget& operator=(const ThreadBudget&) = delete;

 private:
  bool set_ = false;
};

// Starts a run; returns the child (pid -1 and lock_fd -1 when the folder is busy; also
// `complete` when another batch sharing the folder finished the run after RunsToDo looked:
// without this check both batches would run it).
Child Start(const Run& run, const BatchOptions& o) {
  Child c;
  c.run = &run;
  const fs::path dir = RunDir(o.out_dir, run);
  fs::create_directories(dir);
  c.lock_fd = LockFolder(dir);
  if (c.lock_fd < 0) return c;
  if (!o.force) {
    const auto rec = ReadRecord(dir.string(), run);
    if (rec && rec->status == "ok") {
      ::close(c.lock_fd);
      c.lock_fd = -1;
      c.complete = true;
      return c;
    }
  }
  CleanFolder(dir);
  const std::vector<std::string> args = BuildArgs(run, dir.string());
  WriteFileAtomic((dir / kParamsFile).string(), ParamsJson(run, args).dump(2) + "\n");
  const int out =
      ::open((dir / kStdoutFile).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err =
      ::open((dir / kStderrFile).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (out < 0 || err < 0 || in < 0) {
    throw InputError(dir.string() + ": cannot create the run's output files (" +
                     std::strerror(errno) + ")");
  }
  std::vector<char*> argv;
  std::string exe = o.executable;
  argv.push_back(exe.data());
  std::vector<std::string> storage = args;
  for (std::string& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const bool in_process = o.entry && SingleThreaded();
  FlushOutput();
  const pid_t parent = ::getpid();
  c.start = Clock::now();
  // SIGINT and SIGTERM stay blocked across fork until the child has put back their default
  // action: a SIGTERM the batch sends a run that has just started (the batch being stopped)
  // would otherwise reach the batch's own handler in the child, which would only set a flag
  // and run on to completion.
  sigset_t stop_signals, previous;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  ::pthread_sigmask(SIG_BLOCK, &stop_signals, &previous);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(137);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    if (in_process) ::_exit(RunInChild(o.entry, args));
    // Only async-signal-safe calls until exec.
    ::execv(exe.c_str(), argv.data());
    const char msg[] = "vergence batch: cannot execute the vergence binary\n";
    (void)!::write(2, msg, sizeof(msg) - 1);
    ::_exit(127);
  }
  ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  ::close(out);
  ::close(err);
  ::close(in);
  if (pid < 0) {
    ::close(c.lock_fd);
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  }
  c.pid = pid;
  c.pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));  // glibc 2.36: no C++ decl
  return c;
}

// Sleeps until a child exits, a signal arrives, or the nearest run timeout is due (at most
// 100 ms; 10 ms polls where pidfds are missing).
void WaitForChildren(const std::vector<Child>& running) {
  std::vector<pollfd> fds;
  double wait_s = 0.1;
  for (const Child& c : running) {
    if (c.pidfd < 0) {
      wait_s = std::min(wait_s, 0.01);
    } else {
      fds.push_back({c.pidfd, POLLIN, 0});
    }
    if (c.run->timeout > 0 && !c.timed_out) {
      const double left =
          c.run->timeout - std::chrono::duration<double>(Clock::now() - c.start).count();
      wait_s = std::min(wait_s, std::max(0.0, left) + 0.001);
    }
  }
  ::poll(fds.data(), fds.size(), static_cast<int>(std::ceil(wait_s * 1000)));
}

// Records a finished child: reads its summary and writes done.json last. `stopped_by`: the
// signal that stopped the batch while the run was in flight (0: none); a run it ended before
// completion is recorded "interrupted" (rerun on resume), one that had completed is kept.
RunRecord Finish(const Child& c, int status, const BatchOptions& o, int stopped_by = 0) {
  const Run& run = *c.run;
  const fs::path dir = RunDir(o.out_dir, run);
  RunRecord r;
  r.seconds = std::chrono::duration<double>(Clock::now() - c.start).count();
  r.finished_at = NowUtc();
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else {
    r.exit_code = 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  }
  std::string err;
  try {
    err = ReadFile((dir / kStderrFile).string());
  } catch (const InputError&) {
  }
  r.status = r.exit_code == 0 && !c.timed_out ? "ok" : "failed";
  if (stopped_by != 0 && r.status != "ok") {
    r.status = "interrupted";
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "interrupted by %s after %.1f s (the batch was stopped); rerun the batch to "
                  "resume it",
                  stopped_by == SIGINT ? "SIGINT" : "SIGTERM", r.seconds);
    r.error = buf;
  } else if (c.timed_out) {
    r.error = "timed out after " + json(run.timeout).dump() + " s";
  } else if (r.exit_code != 0) {
    r.error = Tail(err, 2000);
    if (r.error.empty()) r.error = "exit code " + std::to_string(r.exit_code);
  }
  if (r.status == "ok" && run.spec && run.spec->summary) {
    try {
      r.metrics = FlattenMetrics(json::parse(ReadFile((dir / run.spec->summary->file).string())));
    } catch (const std::exception& e) {
      r.status = "failed";
      r.error = std::string("the run's JSON summary is missing or unreadable: ") + e.what();
    }
  }
  r.files = FolderFiles(dir);
  WriteFileAtomic((dir / kDoneFile).string(), r.ToJson(run).dump(2) + "\n");
  return r;
}

Records CollectRecords(const std::vector<const Run*>& runs, const std::string& dir) {
  Records rec;
  for (const Run* r : runs) {
    if (auto x = ReadRecord(RunDir(dir, *r), *r)) rec[RunKey(*r)] = *x;
  }
  return rec;
}

void CopyRun(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  std::error_code ec;
  fs::remove(to / kDoneFile, ec);
  for (const auto& entry : fs::directory_iterator(from)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || name == kDoneFile || !entry.is_regular_file()) continue;
    WriteFileDurable((to / name).string(), ReadFile(entry.path().string()));
  }
  WriteFileDurable((to / kDoneFile).string(), ReadFile((from / kDoneFile).string()));
}

}  // namespace

std::string Shard::ToString() const { return std::to_string(index) + "/" + std::to_string(count); }

Shard ParseShard(const std::string& text, const std::string& what) {
  const size_t slash = text.find('/');
  Require(slash != std::string::npos, what + ": expected I/N (e.g. 2/3), got '" + text + "'");
  Shard s;
  s.index = ParseInt(text.substr(0, slash), what + " I");
  s.count = ParseInt(text.substr(slash + 1), what + " N");
  Require(s.count >= 1 && s.index >= 1 && s.index <= s.count,
          what + ": expected 1 <= I <= N, got '" + text + "'");
  return s;
}

std::optional<Shard> ShardFromSlurm(const std::function<const char*(const char*)>& getenv) {
  const char* id = getenv("SLURM_ARRAY_TASK_ID");
  if (!id || !*id) return std::nullopt;
  auto get = [&](const char* name) -> std::optional<int> {
    const char* v = getenv(name);
    if (!v || !*v) return std::nullopt;
    return ParseInt(v, name);
  };
  const int task = ParseInt(id, "SLURM_ARRAY_TASK_ID");
  const std::optional<int> min = get("SLURM_ARRAY_TASK_MIN"), max = get("SLURM_ARRAY_TASK_MAX"),
                           count = get("SLURM_ARRAY_TASK_COUNT"),
                           step = get("SLURM_ARRAY_TASK_STEP");
  const int st = step.value_or(1);
  Require(st >= 1, "SLURM_ARRAY_TASK_STEP: must be >= 1");
  const int lo = min.value_or(0);
  int n = 0;
  if (max) {
    Require(*max >= lo, "SLURM_ARRAY_TASK_MAX is below SLURM_ARRAY_TASK_MIN");
    n = (*max - lo) / st + 1;
    Require(!count || *count == n, "SLURM_ARRAY_TASK_COUNT=" + std::to_string(count.value_or(0)) +
                                       " disagrees with SLURM_ARRAY_TASK_MIN/MAX/STEP (" +
                                       std::to_string(n) +
                                       " tasks): use a contiguous sbatch array A-B[:S]");
  } else {
    Require(count.has_value(),
            "SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor "
            "SLURM_ARRAY_TASK_MIN/MAX are");
    n = *count;
  }
  Require(n >= 1, "SLURM_ARRAY_TASK_COUNT must be >= 1");
  Require(task >= lo && (task - lo) % st == 0 && (task - lo) / st < n,
          "SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " is outside the array");
  return Shard{(task - lo) / st + 1, n};
}

std::vector<const Run*> SelectShard(const std::vector<const Run*>& runs, const Shard& shard) {
  std::vector<const Run*> sorted = runs;
  std::sort(sorted.begin(), sorted.end(), [](const Run* a, const Run* b) {
    return a->id != b->id ? a->id < b->id : a->experiment < b->experiment;
  });
  std::set<const Run*> take;
  for (size_t i = shard.index - 1; i < sorted.size(); i += shard.count) take.insert(sorted[i]);
  std::vector<const Run*> out;
  for (const Run* r : runs) {
    if (take.count(r)) out.push_back(r);
  }
  return out;
}

void BatchOptions::Check() const {
  Require(!out_dir.empty(), Parameter{"out"}, "the output folder must not be empty");
  Require(jobs >= 1 && jobs <= 1024, Parameter{"jobs"},
          "expected 1 to 1024, got " + std::to_string(jobs));
  Require(shard.count >= 1 && shard.index >= 1 && shard.index <= shard.count, Parameter{"shard"},
          "expected 1 <= I <= N");
}

std::string DryRun(const Manifest& m, const BatchOptions& o) {
  o.Check();
  const std::vector<const Run*> runs = SelectShard(m.AllRuns(), o.shard);
  std::string out;
  int complete = 0;
  for (const Run* r : runs) {
    const bool done = !o.force && [&] {
      const auto rec = ReadRecord(RunDir(o.out_dir, *r), *r);
      return rec && rec->status == "ok";
    }();
    complete += done;
    out += r->experiment + " " + r->id + " " + (done ? "complete" : "todo") + " vergence";
    for (const std::string& a : BuildArgs(*r, RunDir(o.out_dir, *r))) out += " " + a;
    out += "\n";
  }
  out += std::to_string(runs.size()) + " run(s)" +
         (o.shard.Sharded()
              ? " in shard " + o.shard.ToString() + " of " + std::to_string(m.AllRuns().size())
              : "") +
         ", " + std::to_string(complete) + " complete, " + std::to_string(runs.size() - complete) +
         " to run\n";
  return out;
}

std::vector<size_t> StartOrder(const std::vector<double>& estimates) {
  std::vector<double> known;
  for (const double e : estimates) {
    if (e >= 0) known.push_back(e);
  }
  std::vector<size_t> order(estimates.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (known.empty()) return order;
  std::sort(known.begin(), known.end());
  const size_t h = known.size() / 2;
  const double median = known.size() % 2 ? known[h] : 0.5 * (known[h - 1] + known[h]);
  const auto key = [&](size_t i) {
    return std::make_pair(estimates[i] >= 0 ? estimates[i] : median, estimates[i] >= 0);
  };
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) > key(b); });
  return order;
}

namespace {

// The selected runs without an "ok" record (all of them with --force); counts the others
// as skipped. In StartOrder: a previous batch's time of the run, else the manifest's hint.
std::vector<const Run*> RunsToDo(const std::vector<const Run*>& selected, const BatchOptions& o,
                                 BatchSummary* s, std::ostream& log) {
  std::vector<const Run*> todo;
  std::vector<double> estimates;
  for (const Run* r : selected) {
    std::string problem;
    const auto rec = ReadRecord(RunDir(o.out_dir, *r), *r, &problem);
    if (!o.force && !problem.empty()) {
      log << "vergence: warning: " << RunDir(o.out_dir, *r) << ": " << problem
          << "; running it again\n";
    }
    if (!o.force && rec && rec->status == "ok") {
      ++s->skipped;
    } else {
      todo.push_back(r);
      estimates.push_back(rec && rec->seconds >= 0  ? rec->seconds
                          : r->expected_seconds > 0 ? r->expected_seconds
                                                    : -1.0);
    }
  }
  std::vector<const Run*> out;
  for (const size_t i : StartOrder(estimates)) out.push_back(todo[i]);
  return out;
}

// After the runs: missing and failed runs from the records on disk, the results file (the
// shard's own, or results.csv and the report) and the expectations.
void SummariseRecords(const Manifest& m, const std::vector<const Run*>& selected,
                      const BatchOptions& o, BatchSummary* s) {
  const Records records = CollectRecords(selected, o.out_dir);
  for (const Run* r : selected) {
    const auto it = records.find(RunKey(*r));
    if (it == records.end()) {
      ++s->missing;
    } else if (it->second.status == "interrupted") {
      ++s->interrupted_runs;
    } else if (it->second.status != "ok") {
      s->failed_runs.push_back(RunKey(*r) + ": " +
                               it->second.error.substr(0, it->second.error.find('\n')));
    }
  }
  if (o.shard.Sharded()) {
    s->results_file = (fs::path(o.out_dir) / ("results-shard-" + std::to_string(o.shard.index) +
                                              "-of-" + std::to_string(o.shard.count) + ".csv"))
                          .string();
    WriteFileDurable(s->results_file, ResultsCsv(m, selected, records));
    s->expectation_failures = CheckExpectations(m, selected, records);
  } else {
    s->results_file = (fs::path(o.out_dir) / "results.csv").string();
    s->expectation_failures = WriteResults(m, records, o.out_dir, o.jobs);
  }
}

// Catches SIGINT and SIGTERM in g_stop while it lives (cleared on entry) and restores the
// handlers it replaced when it goes, also when the batch throws.
class StopSignalGuard {
 public:
  StopSignalGuard() {
    g_stop = 0;
    struct sigaction sa {};
    sa.sa_handler = OnStop;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignalGuard(const StopSignalGuard&) = delete;
  StopSignalGuard& operator=(const StopSignalGuard&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

// Runs the runs to do as child processes, at most `jobs` at a time, and counts them in the
// summary: starts, reaps, kills the ones past their time-out, stops the ones in flight on a
// signal and waits for the runs another batch holds.
class Scheduler {
 public:
  Scheduler(const std::vector<const Run*>& todo, const BatchOptions& o, BatchSummary* s,
            std::ostream& log)
      : todo_(todo),
        o_(o),
        s_(*s),
        log_(log),
        tty_(o.progress && ::isatty(STDERR_FILENO) == 1),
        progress_("batch", static_cast<int64_t>(todo.size()), tty_) {}

  // Until every run is done or a signal stops the batch; on an exception the runs in flight
  // are killed.
  void RunAll() {
    try {
      while (!g_stop && (next_ < todo_.size() || !running_.empty())) {
        StartRuns();
        if (!ReapRuns() && !running_.empty()) WaitForChildren(running_);
      }
    } catch (...) {
      KillRunning();
      throw;
    }
  }

  // After a signal: the runs in flight get it too and are recorded "interrupted" (a run that
  // completed meanwhile keeps its result); the lock is released after the record.
  void StopRunning() {
    if (!g_stop) return;
    s_.interrupted = true;
    const int stopped_by = g_stop;
    for (Child& c : running_) ::kill(c.pid, SIGTERM);
    for (Child& c : running_) {
      int status = 0;
      while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
      }
      const RunRecord r = Finish(c, status, o_, stopped_by);
      if (r.status != "interrupted") Report(c, r);
      ::close(c.lock_fd);
      if (c.pidfd >= 0) ::close(c.pidfd);
    }
  }

  // The runs another batch had in flight: wait for it to release them (it holds a run's lock
  // until its record is written), so that the results here include them. No deadlock: each
  // batch waits only after releasing every lock of its own.
  void WaitForOtherBatches() {
    for (const Run* r : busy_) {
      if (g_stop) break;
      log_ << (tty_ ? "\r" : "") << "batch: waiting for another batch to finish " << r->experiment
           << "/" << r->id << "\n";
      log_.flush();
      const fs::path lock = fs::path(RunDir(o_.out_dir, *r)) / ".lock";
      const int fd = ::open(lock.c_str(), O_RDWR | O_CLOEXEC);
      if (fd < 0) continue;
      while (::flock(fd, LOCK_EX) != 0 && errno == EINTR && !g_stop) {
      }
      ::close(fd);
    }
  }

  void FinishProgress() { progress_.Finish(); }

 private:
  // Starts runs while jobs are free; a run another batch completed or holds is counted and
  // not started.
  void StartRuns() {
    while (!g_stop && next_ < todo_.size() && static_cast<int>(running_.size()) < o_.jobs) {
      Child c = Start(*todo_[next_++], o_);
      if (c.complete) {
        ++s_.skipped;
        ++finished_;
        log_ << (tty_ ? "\r" : "") << "batch: " << c.run->experiment << "/" << c.run->id
             << " was completed by another batch\n";
        continue;
      }
      if (c.pid < 0) {
        ++s_.busy;
        ++finished_;
        busy_.push_back(c.run);
        log_ << (tty_ ? "\r" : "") << "batch: " << c.run->experiment << "/" << c.run->id
             << " is running in another batch; left to it\n";
        continue;
      }
      running_.push_back(c);
    }
  }

  // Records the children that exited and kills those past their time-out; true when one was
  // reaped.
  bool ReapRuns() {
    bool reaped = false;
    for (size_t i = 0; i < running_.size();) {
      Child& c = running_[i];
      int status = 0;
      const pid_t w = ::waitpid(c.pid, &status, WNOHANG);
      if (w == c.pid) {
        const RunRecord r = Finish(c, status, o_);
        ::close(c.lock_fd);
        if (c.pidfd >= 0) ::close(c.pidfd);
        Report(c, r);
        running_.erase(running_.begin() + static_cast<long>(i));
        reaped = true;
        continue;
      }
      KillIfTimedOut(c);
      ++i;
    }
    return reaped;
  }

  static void KillIfTimedOut(Child& c) {
    if (c.run->timeout > 0 && !c.timed_out &&
        std::chrono::duration<double>(Clock::now() - c.start).count() > c.run->timeout) {
      c.timed_out = true;
      ::kill(c.pid, SIGKILL);
    }
  }

  void KillRunning() {
    for (Child& c : running_) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, nullptr, 0);
      if (c.pidfd >= 0) ::close(c.pidfd);
    }
  }

  // Counts a finished run and logs it (every run without a terminal; failures always).
  void Report(const Child& c, const RunRecord& r) {
    ++finished_;
    if (r.status == "ok") {
      ++s_.ok;
    } else {
      ++s_.failed;
    }
    if (!tty_ || r.status != "ok") {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.2f s", r.seconds);
      log_ << (tty_ ? "\r" : "") << "batch: [" << finished_ << "/" << todo_.size() << "] "
           << (r.status == "ok" ? "ok     " : "FAILED ") << c.run->experiment << "/" << c.run->id
           << " " << buf;
      if (r.status != "ok") {
        const std::string first = r.error.substr(0, r.error.find('\n'));
        log_ << " (exit " << r.exit_code << "): " << first;
      }
      log_ << "\n";
      log_.flush();
    }
    progress_.Update(finished_);
  }

  const std::vector<const Run*>& todo_;
  const BatchOptions& o_;
  BatchSummary& s_;
  std::ostream& log_;
  const bool tty_;
  Progress progress_;
  std::vector<Child> running_;
  std::vector<const Run*> busy_;  // left to another batch sharing the folder
  size_t next_ = 0;
  int finished_ = 0;
};

// Forked runs inherit what the batch has loaded: the drawing library (OpenCV's core and
// imgproc behind it) is loaded here once, instead of by every run that writes a figure
// (9 ms each, measured on the paper manifest's maps) and by the report's plots at the end.
void PreloadRenderer(const std::vector<const Run*>& todo, const BatchOptions& o) {
  if (todo.empty() || !o.entry) return;
  try {
    report::LoadRenderer();
  } catch (const std::exception&) {
    // Left to the first figure, which reports it.
  }
}

// The runs' files reach the disk while the records are summarised beside it (results.csv
// and the report are each written durably on their own); nothing to sync when nothing ran.
void SyncAndSummarise(const Manifest& m, const std::vector<const Run*>& selected,
                      const std::vector<const Run*>& todo, const BatchOptions& o, BatchSummary* s) {
  std::thread sync;
  if (!todo.empty()) sync = std::thread(SyncFileSystem, o.out_dir);
  struct Join {
    std::thread& t;
    ~Join() {
      if (t.joinable()) t.join();
    }
  } join{sync};
  SummariseRecords(m, selected, o, s);
}

}  // namespace

BatchSummary RunBatch(const Manifest& m, const BatchOptions& o, std::ostream& log) {
  o.Check();
  const auto t0 = Clock::now();
  BatchSummary s;
  const std::vector<const Run*> all = m.AllRuns();
  const std::vector<const Run*> selected = SelectShard(all, o.shard);
  s.total = static_cast<int>(all.size());
  s.selected = static_cast<int>(selected.size());
  fs::create_directories(o.out_dir);
  WriteFileDurable((fs::path(o.out_dir) / kManifestCopy).string(), m.json.dump(2) + "\n");

  const std::vector<const Run*> todo = RunsToDo(selected, o, &s, log);
  log << "batch: " << s.selected << " run(s)"
      << (o.shard.Sharded() ? " in shard " + o.shard.ToString() : std::string()) << ", "
      << s.skipped << " already complete, " << todo.size() << " to run with " << o.jobs
      << " job(s)\n";
  log.flush();

  // The runs share the cores: a run left at its default thread count (0: all cores) gets
  // cores / jobs of them (util::ResolveThreads), unless the user set VERGENCE_THREADS.
  const ThreadBudget budget(o.jobs);
  PreloadRenderer(todo, o);
  Scheduler scheduler(todo, o, &s, log);
  {
    const StopSignalGuard signals;
    scheduler.RunAll();
    scheduler.StopRunning();
    scheduler.WaitForOtherBatches();
    if (g_stop && !s.interrupted) s.interrupted = true;
    s.stop_signal = s.interrupted ? (g_stop != 0 ? static_cast<int>(g_stop) : SIGTERM) : 0;
  }
  scheduler.FinishProgress();
  s.ran = s.ok + s.failed;
  SyncAndSummarise(m, selected, todo, o, &s);
  s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return s;
}

MergeSummary MergeBatches(const std::vector<std::string>& dirs, const std::string& out_dir,
                          const ManifestOptions& options) {
  Require(!dirs.empty(), "batch-merge: give at least one batch folder");
  Require(!out_dir.empty(), Parameter{"out"}, "the output folder must not be empty");
  std::optional<Manifest> m;
  std::string first_path;
  for (const std::string& d : dirs) {
    const std::string path = (fs::path(d) / kManifestCopy).string();
    Require(fs::is_regular_file(path), d + ": not a batch folder (no " + kManifestCopy +
                                           "; run vergence batch with the output folder " + d +
                                           " first)");
    if (!m) {
      m = ParseManifest(ReadFile(path), path, options);
      first_path = path;
      continue;
    }
    const json other = json::parse(ReadFile(path), nullptr, false, true);
    Require(other == m->json, path + ": a different manifest than " + first_path +
                                  " (merge shards of one manifest only)");
  }
  fs::create_directories(out_dir);
  const std::string out_manifest = (fs::path(out_dir) / kManifestCopy).string();
  if (fs::is_regular_file(out_manifest)) {
    const json existing = json::parse(ReadFile(out_manifest), nullptr, false, true);
    Require(existing == m->json, out_manifest + ": the output folder holds a different manifest");
  }
  WriteFileDurable(out_manifest, m->json.dump(2) + "\n");
  MergeSummary s;
  Records records;
  const std::vector<const Run*> runs = m->AllRuns();
  s.total = static_cast<int>(runs.size());
  for (const Run* r : runs) {
    std::optional<RunRecord> best;
    std::string from;
    for (const std::string& d : dirs) {
      const auto rec = ReadRecord(RunDir(d, *r), *r);
      if (rec && (!best || (best->status != "ok" && rec->status == "ok"))) {
        best = rec;
        from = d;
      }
    }
    if (!best) {
      ++s.missing;
      s.missing_runs.push_back(RunKey(*r));
      continue;
    }
    const fs::path src = RunDir(from, *r), dst = RunDir(out_dir, *r);
    std::error_code ec;
    if (!fs::equivalent(src, dst, ec)) {
      CopyRun(src, dst);
      ++s.copied;
    }
    (best->status == "ok" ? s.ok : s.failed)++;
    if (best->status != "ok") {
      s.failed_runs.push_back(RunKey(*r) + ": " + best->error.substr(0, best->error.find('\n')));
    }
    records[RunKey(*r)] = *best;
  }
  s.expectation_failures = WriteResults(*m, records, out_dir);
  return s;
}

}  // namespace vergence::batch
