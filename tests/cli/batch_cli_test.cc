// End-to-end tests of `vergence batch` and `vergence batch-merge`: real child runs,
// a batch really killed mid-way and resumed, shards merged, GNU parallel and Slurm.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "testing/shell.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr char kBinary[] = VERGENCE_BINARY;
constexpr char kSourceDir[] = VERGENCE_SOURCE_DIR;

// Eight quick runs over two experiments (each a fraction of a second).
constexpr char kQuick[] = R"({
  "title": "Quick batch",
  "experiments": [
    {"name": "cmp", "command": "compare-bounds",
     "params": {"x": "-3:3:41", "z": "0.05:6:40"},
     "sweep": {"alpha": [-10, 5, 10, 15]},
     "expect": {"agreement": ">= 0.9"}},
    {"name": "margin", "command": "margin",
     "params": {"planar": 2, "family": "inward+", "region": "point:0,${z}"},
     "sweep": {"$z": {"from": 3, "to": 6, "step": 1}}}
  ]
})";
constexpr int kQuickRuns = 8;

using vergence::testing::Quote;
using vergence::testing::Result;
using vergence::testing::Shell;
using vergence::testing::Slurp;
using vergence::testing::Spit;

Result Vergence(const std::string& args, const fs::path& dir, const fs::path& cwd = {}) {
  return Shell(Quote(kBinary) + " " + args, dir, cwd);
}

// results.csv without its last column (seconds: the only one that varies between reruns).
std::string WithoutSeconds(const std::string& csv) {
  std::stringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

std::vector<fs::path> DoneFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename() == "done.json") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

int64_t MtimeNs(const fs::path& p) {
  struct stat st {};
  ::stat(p.c_str(), &st);
  return static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

class BatchCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("vergence_batch_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    Spit(root_ / "quick.json", kQuick);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }
  std::string Manifest() const { return Quote((root_ / "quick.json").string()); }
  // The reference: one uninterrupted, unsharded run (made on first use; ctest runs every
  // test in a process of its own).
  static fs::path Ref() {
    if (ref_.code < 0) {
      ref_ = Vergence("batch " + Quote((root_ / "quick.json").string()) + " --out " +
                          Quote((root_ / "ref").string()) + " --jobs 2",
                      root_);
    }
    EXPECT_EQ(ref_.code, 0) << ref_.err;
    return root_ / "ref";
  }
  static std::string RefCsv() { return WithoutSeconds(Slurp(Ref() / "results.csv")); }
  // The merged/other folder equals the reference: results (minus seconds), report, plots and
  // the page.
  static void ExpectSameAsReference(const fs::path& d) {
    Ref();
    EXPECT_EQ(WithoutSeconds(Slurp(d / "results.csv")), RefCsv());
    EXPECT_EQ(Slurp(d / "report.md"), Slurp(root_ / "ref" / "report.md"));
    EXPECT_EQ(Slurp(d / "report.html"), Slurp(root_ / "ref" / "report.html"));
    for (const auto& e : fs::directory_iterator(root_ / "ref" / "plots")) {
      EXPECT_EQ(Slurp(d / "plots" / e.path().filename()), Slurp(e.path())) << e.path().filename();
    }
  }

  static fs::path root_;
  static Result ref_;
  fs::path dir_;
};
fs::path BatchCli::root_;
Result BatchCli::ref_;

TEST_F(BatchCli, RunsEveryRunAndWritesResults) {
  const fs::path ref = Ref();
  EXPECT_EQ(DoneFiles(ref).size(), static_cast<size_t>(kQuickRuns));
  const std::string csv = Slurp(ref / "results.csv");
  std::stringstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("experiment,id,status,z,alpha,", 0), 0u) << header;
  EXPECT_EQ(header.substr(header.size() - 14), ",error,seconds");
  EXPECT_EQ(header.find("compute_seconds"), std::string::npos);  // timing stays out
  int rows = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    EXPECT_NE(line.find(",ok,"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, kQuickRuns);
  // Every run folder: params.json with the exact command line, the summary, done.json.
  for (const fs::path& done : DoneFiles(ref)) {
    const fs::path run = done.parent_path();
    const json p = json::parse(Slurp(run / "params.json"));
    const json d = json::parse(Slurp(done));
    EXPECT_EQ(d["status"], "ok");
    EXPECT_EQ(d["id"], run.filename().string());
    EXPECT_TRUE(fs::exists(run / "summary.json"));
    EXPECT_EQ(p["argv"][0], "vergence");
    if (p["command"] == "compare-bounds") {
      EXPECT_EQ(p["argv"][1], "compare-bounds");
      EXPECT_EQ(p["argv"][2], "--alpha=" + p["params"]["alpha"].dump());
      EXPECT_TRUE(d["metrics"].contains("agreement"));
    } else {
      EXPECT_EQ(p["argv"][3], "--planar=2");
      EXPECT_EQ(p["argv"][4], "--region=point:0," + p["params"]["$z"].dump());
      EXPECT_TRUE(d["metrics"].contains("largest_radius"));
    }
  }
  const std::string report = Slurp(ref / "report.md");
  EXPECT_NE(report.find("# Quick batch"), std::string::npos);
  EXPECT_NE(report.find("![largest_radius vs z](plots/margin--largest_radius--z.png)"),
            std::string::npos)
      << report;
  EXPECT_TRUE(fs::exists(ref / "plots" / "margin--largest_radius--z.png"));
  EXPECT_NE(ref_.err.find("8 ran (8 ok, 0 failed)"), std::string::npos) << ref_.err;
}

TEST_F(BatchCli, RerunSkipsCompleteRunsAndForceRerunsThem) {
  const fs::path d = dir_ / "out";
  fs::copy(Ref(), d, fs::copy_options::recursive);
  std::map<fs::path, int64_t> before;
  for (const fs::path& p : DoneFiles(d)) before[p] = MtimeNs(p);
  Result r = Vergence("batch " + Manifest() + " --out " + Quote(d.string()), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("8 already complete, 0 to run"), std::string::npos) << r.err;
  for (const auto& [p, t] : before) EXPECT_EQ(MtimeNs(p), t) << p;
  // A changed params.json makes its run incomplete: only that run reruns.
  const fs::path one = DoneFiles(d).front().parent_path();
  json p = json::parse(Slurp(one / "params.json"));
  p["params"]["baseline"] = 3;
  Spit(one / "params.json", p.dump());
  r = Vergence("batch " + Manifest() + " --out " + Quote(d.string()) + " --resume", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("7 already complete, 1 to run"), std::string::npos) << r.err;
  r = Vergence("batch " + Manifest() + " --out " + Quote(d.string()) + " --force --jobs 2", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("0 already complete, 8 to run"), std::string::npos) << r.err;
  for (const auto& [p, t] : before) EXPECT_NE(MtimeNs(p), t) << p;
  EXPECT_EQ(WithoutSeconds(Slurp(d / "results.csv")), RefCsv());
}

// A node that died mid-write leaves a truncated done.json or a corrupt params.json: the run
// counts as not done, is named in a warning and runs again; the results are as if nothing
// had happened.
// What a machine crash before the batch's final sync can leave: a done.json whose outputs
// came back empty or short (the runner does not fsync every file). Such a run is not trusted
// on resume: named in a warning with the file and its sizes, and run again.
TEST_F(BatchCli, ARunWhoseFilesAreShortOrMissingIsRerun) {
  const fs::path d = dir_ / "out";
  fs::copy(Ref(), d, fs::copy_options::recursive);
  const std::vector<fs::path> done = DoneFiles(d);
  ASSERT_GE(done.size(), 2u);
  const fs::path summary = done[0].parent_path() / "summary.json";
  const json rec = json::parse(Slurp(done[0]));
  ASSERT_EQ(rec["files"]["summary.json"].get<uint64_t>(), fs::file_size(summary)) << rec;
  Spit(summary, "");
  fs::remove(done[1].parent_path() / "stdout.txt");
  const Result r = Vergence("batch " + Manifest() + " --out " + Quote(d.string()), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("6 already complete, 2 to run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(done[0].parent_path().string() +
                       ": summary.json has 0 bytes, done.json "
                       "recorded " +
                       std::to_string(rec["files"]["summary.json"].get<uint64_t>())),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(done[1].parent_path().string() + ": stdout.txt is missing"),
            std::string::npos)
      << r.err;
  EXPECT_GT(fs::file_size(summary), 0u);
  EXPECT_EQ(WithoutSeconds(Slurp(d / "results.csv")), RefCsv());
}

TEST_F(BatchCli, TruncatedOrCorruptRecordsAreRerunWithAWarning) {
  const fs::path d = dir_ / "out";
  fs::copy(Ref(), d, fs::copy_options::recursive);
  const std::vector<fs::path> done = DoneFiles(d);
  ASSERT_GE(done.size(), 3u);
  const std::string truncated = Slurp(done[0]);
  Spit(done[0], truncated.substr(0, truncated.size() / 2));
  Spit(done[1].parent_path() / "params.json", "{\"command\": \"stab");
  Spit(done[2], "");
  const Result r = Vergence("batch " + Manifest() + " --out " + Quote(d.string()), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("5 already complete, 3 to run"), std::string::npos) << r.err;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NE(r.err.find("vergence: warning: " + done[i].parent_path().string() +
                         ": unreadable record ("),
              std::string::npos)
        << i << "\n"
        << r.err;
    EXPECT_NO_THROW(json::parse(Slurp(done[i]))) << done[i];  // written again, whole
  }
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_EQ(WithoutSeconds(Slurp(d / "results.csv")), RefCsv());
}

TEST_F(BatchCli, ResumesAfterSigkillRecomputingOnlyUnfinishedRuns) {
  const fs::path d = dir_ / "out";
  const std::string m = (root_ / "quick.json").string(), out = d.string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setpgid(0, 0);  // its own process group, with the runs it starts
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(kBinary, kBinary, "batch", m.c_str(), "--out", out.c_str(), "--jobs", "1",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  size_t done = 0;
  while ((done = DoneFiles(d).size()) < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::killpg(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the batch was not killed";
  const std::vector<fs::path> finished = DoneFiles(d);
  ASSERT_GE(finished.size(), 2u);
  ASSERT_LT(finished.size(), static_cast<size_t>(kQuickRuns)) << "killed too late to test";
  EXPECT_FALSE(fs::exists(d / "results.csv"));
  std::map<fs::path, std::pair<int64_t, std::string>> before;
  for (const fs::path& p : finished) {
    before[p] = {MtimeNs(p), Slurp(p)};
    EXPECT_NO_THROW(json::parse(Slurp(p)));  // complete, never half written
  }
  const size_t left = kQuickRuns - finished.size();
  const Result r = Vergence("batch " + Manifest() + " --out " + Quote(out) + " --jobs 1", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(std::to_string(finished.size()) + " already complete, " +
                       std::to_string(left) + " to run"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(std::to_string(left) + " ran (" + std::to_string(left) + " ok"),
            std::string::npos)
      << r.err;
  for (const auto& [p, v] : before) {
    EXPECT_EQ(MtimeNs(p), v.first) << p << " was recomputed";
    EXPECT_EQ(Slurp(p), v.second);
  }
  EXPECT_EQ(DoneFiles(d).size(), static_cast<size_t>(kQuickRuns));
  for (const auto& e : fs::recursive_directory_iterator(d)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  ExpectSameAsReference(d);
}

TEST_F(BatchCli, ShardsMergeIntoTheSingleRun) {
  // Three shards into three folders, the third from Slurm's array variables.
  std::vector<std::string> dirs;
  size_t total = 0;
  for (int i = 1; i <= 3; ++i) {
    const fs::path d = dir_ / ("s" + std::to_string(i));
    dirs.push_back(Quote(d.string()));
    const std::string shard = i < 3 ? " --shard " + std::to_string(i) + "/3" : std::string();
    const std::string env = i < 3 ? ""
                                  : "SLURM_ARRAY_TASK_ID=7 SLURM_ARRAY_TASK_MIN=5 "
                                    "SLURM_ARRAY_TASK_MAX=7 SLURM_ARRAY_TASK_COUNT=3 ";
    const Result r =
        Shell(env + Quote(kBinary) + " batch " + Manifest() + " --out " + Quote(d.string()) + shard,
              dir_);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("in shard " + std::to_string(i) + "/3"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(d / ("results-shard-" + std::to_string(i) + "-of-3.csv")));
    EXPECT_FALSE(fs::exists(d / "results.csv"));
    const size_t n = DoneFiles(d).size();
    EXPECT_TRUE(n == 2 || n == 3) << n;  // balanced
    total += n;
  }
  EXPECT_EQ(total, static_cast<size_t>(kQuickRuns));  // a partition
  // Merging only two shards reports the missing runs and exits 1.
  Result r = Vergence(
      "batch-merge " + dirs[0] + " " + dirs[1] + " --out " + Quote((dir_ / "partial").string()),
      dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("without result"), std::string::npos) << r.err;
  // ... by id: exactly the runs of the shard left out (their folders under dirs[2]).
  const fs::path third = dir_ / "s3";
  const std::vector<fs::path> left_out = DoneFiles(third);
  for (const fs::path& done : left_out) {
    const std::string key = fs::relative(done.parent_path(), third).string();
    EXPECT_NE(r.err.find("vergence: no result: " + key + "\n"), std::string::npos) << key << "\n"
                                                                                   << r.err;
  }
  size_t listed = 0;
  for (size_t at = r.err.find("no result: "); at != std::string::npos;
       at = r.err.find("no result: ", at + 1)) {
    ++listed;
  }
  EXPECT_EQ(listed, left_out.size()) << r.err;
  const fs::path merged = dir_ / "merged";
  r = Vergence(
      "batch-merge " + dirs[2] + " " + dirs[0] + " " + dirs[1] + " --out " + Quote(merged.string()),
      dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(DoneFiles(merged).size(), static_cast<size_t>(kQuickRuns));
  ExpectSameAsReference(merged);
  // The merged folder is a complete batch: nothing left to run.
  r = Vergence("batch " + Manifest() + " --out " + Quote(merged.string()), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("8 already complete, 0 to run"), std::string::npos) << r.err;
}

TEST_F(BatchCli, GnuParallelShardsIntoOneFolder) {
  if (std::system("command -v parallel >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel is not installed (Debian package 'parallel', "
                    "scripts/setup-deps.sh installs it)";
  }
  const fs::path d = dir_ / "out";
  Result r = Shell("parallel --will-cite --halt never " + Quote(kBinary) + " batch " + Manifest() +
                       " --out " + Quote(d.string()) + " --jobs 1 --shard {}/3 ::: 1 2 3",
                   dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(DoneFiles(d).size(), static_cast<size_t>(kQuickRuns));
  r = Vergence("batch-merge " + Quote(d.string()), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectSameAsReference(d);
}

// A daemon of the single-node Slurm cluster, in its own process group.
pid_t StartDaemon(const std::string& exe, const std::string& conf, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::setenv("SLURM_CONF", conf.c_str(), 1);
    ::execlp(exe.c_str(), exe.c_str(), "-D", "-f", conf.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  if (pid > 0) ::setpgid(pid, pid);
  return pid;
}

void StopDaemon(pid_t pid) {
  if (pid <= 0) return;
  ::killpg(pid, SIGTERM);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid, nullptr, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::killpg(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

std::string Tail(const std::string& s, size_t n = 1500) {
  return s.size() > n ? s.substr(s.size() - n) : s;
}

// Brings up slurmctld + slurmd on this host (auth/none, no cgroups, configuration in a
// temporary folder), runs the manifest as a 3-task array job, and merges the result.
TEST_F(BatchCli, SlurmArrayJobMergesIntoTheSingleRun) {
  if (std::system("command -v slurmctld >/dev/null 2>&1 && command -v slurmd >/dev/null 2>&1 "
                  "&& command -v sbatch >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "Slurm is not installed (Debian packages slurm-wlm and munge)";
  }
  if (::geteuid() != 0) GTEST_SKIP() << "a private Slurm cluster needs root here (slurmd)";
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  std::string node = host;
  node = node.substr(0, node.find('.'));
  const fs::path t = dir_;
  fs::create_directories(t / "state");
  fs::create_directories(t / "spool");
  const int port = 20000 + static_cast<int>(::getpid() % 10000) * 2;
  const std::string conf = (t / "slurm.conf").string();
  std::string c;
  c += "ClusterName=vtest\nSlurmctldHost=" + node + "\nSlurmUser=root\nSlurmdUser=root\n";
  c += "AuthType=auth/none\nCredType=cred/none\n";
  c += "SlurmctldPort=" + std::to_string(port) + "\nSlurmdPort=" + std::to_string(port + 1) + "\n";
  c += "StateSaveLocation=" + (t / "state").string() +
       "\nSlurmdSpoolDir=" + (t / "spool").string() + "\n";
  c += "SlurmctldPidFile=" + (t / "ctld.pid").string() +
       "\nSlurmdPidFile=" + (t / "d.pid").string() + "\n";
  c += "SlurmctldLogFile=" + (t / "slurmctld.log").string() +
       "\nSlurmdLogFile=" + (t / "slurmd.log").string() + "\n";
  c += "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
       "JobAcctGatherType=jobacct_gather/none\nSelectType=select/cons_tres\n"
       "SelectTypeParameters=CR_CPU\nSchedulerType=sched/builtin\nMpiDefault=none\n"
       "ReturnToService=2\n";
  c += "NodeName=" + node +
       " CPUs=" + std::to_string(std::max(1u, std::thread::hardware_concurrency())) +
       " State=UNKNOWN\nPartitionName=batch Nodes=" + node +
       " Default=YES MaxTime=INFINITE State=UP\n";
  Spit(conf, c);
  const std::string env = "SLURM_CONF=" + Quote(conf) + " ";
  const pid_t ctld = StartDaemon("slurmctld", conf, t / "ctld.out");
  const pid_t slurmd = StartDaemon("slurmd", conf, t / "slurmd.out");
  struct Stop {
    pid_t a, b;
    ~Stop() {
      StopDaemon(b);
      StopDaemon(a);
    }
  } stop{ctld, slurmd};
  bool up = false;
  for (int i = 0; i < 75 && !up; ++i) {
    up = Shell(env + "timeout 3 sinfo -h -o %t", t).out.find("idle") != std::string::npos;
    if (!up) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  if (!up) {
    GTEST_SKIP() << "Slurm did not come up within 15 s on this machine; slurmctld: "
                 << Tail(Slurp(t / "ctld.out")) << "\nslurmd: " << Tail(Slurp(t / "slurmd.out"));
  }
  const fs::path d = t / "out";
  Spit(t / "job.sh", "#!/bin/sh\nexec " + Quote(kBinary) + " batch " + Manifest() + " --out " +
                         Quote(d.string()) + " --jobs 1\n");
  const Result sub =
      Shell(env + "timeout 20 sbatch --parsable --array=1-3 --output=" +
                Quote((t / "task-%a.out").string()) + " " + Quote((t / "job.sh").string()),
            t, t);
  ASSERT_EQ(sub.code, 0) << sub.err;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  bool finished = false;
  while (!finished && std::chrono::steady_clock::now() < deadline) {
    finished = true;
    for (int i = 1; i <= 3; ++i) {
      const fs::path f = t / ("task-" + std::to_string(i) + ".out");
      finished &= fs::exists(f) && Slurp(f).find("batch: results in") != std::string::npos;
    }
    if (!finished) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(finished) << "the array job did not finish within 90 s; squeue: "
                        << Shell(env + "timeout 3 squeue", t).out
                        << "\nslurmd log: " << Tail(Slurp(t / "slurmd.log"));
  for (int i = 1; i <= 3; ++i) {
    const std::string out = Slurp(t / ("task-" + std::to_string(i) + ".out"));
    EXPECT_NE(out.find("in shard " + std::to_string(i) + "/3"), std::string::npos) << out;
  }
  EXPECT_EQ(DoneFiles(d).size(), static_cast<size_t>(kQuickRuns));
  const Result r = Vergence("batch-merge " + Quote(d.string()), t);
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectSameAsReference(d);
}

TEST_F(BatchCli, DryRunListsRunsAndWritesNothing) {
  const fs::path d = dir_ / "out";
  const Result r = Vergence(
      "batch " + Manifest() + " --out " + Quote(d.string()) + " --dry-run --shard 2/3", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(d));
  std::stringstream in(r.out);
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find(" todo vergence ") != std::string::npos) ++lines;
  }
  EXPECT_TRUE(lines == 2 || lines == 3) << r.out;
  EXPECT_NE(r.out.find("run(s) in shard 2/3 of 8"), std::string::npos) << r.out;
  // Against the reference folder every run is complete.
  const Result c =
      Vergence("batch " + Manifest() + " --out " + Quote(Ref().string()) + " --dry-run", dir_);
  EXPECT_NE(c.out.find("8 run(s), 8 complete, 0 to run"), std::string::npos) << c.out;
}

TEST_F(BatchCli, BadManifestFailsBeforeAnythingRuns) {
  const fs::path bad = dir_ / "bad.json", d = dir_ / "out";
  json j = json::parse(kQuick);
  j["experiments"][1]["params"]["famliy"] = "inward";  // a typo of an option
  Spit(bad, j.dump(2));
  Result r = Vergence("batch " + Quote(bad.string()) + " --out " + Quote(d.string()), dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("field 'experiments[1].params.famliy': unknown parameter: 'margin' has "
                       "no option --famliy"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(d));
  j = json::parse(kQuick);
  j["experiments"][0]["sweep"]["alpha"] = json::array();
  Spit(bad, j.dump(2));
  r = Vergence("batch " + Quote(bad.string()) + " --out " + Quote(d.string()), dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("field 'experiments[0].sweep.alpha': empty sweep"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(d));
  r = Vergence("batch " + Manifest() + " --out " + Quote(d.string()) + " --shard 4/3", dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(d));
}

// A batch of analysis runs never loads the calibration commands' library (Ceres, OpenCV),
// in the batch or in its runs; one that names a calibration command loads it and runs it.
// Checked with the dynamic loader's own log (LD_DEBUG=files: every object it maps, dlopen
// included, on the stderr of the batch and of each run).
TEST_F(BatchCli, OnlyAManifestWithCalibrationCommandsLoadsTheirLibrary) {
  const auto loaded = [](const Result& r, const fs::path& out) {
    bool any = r.err.find("libvergence_cli_calibration") != std::string::npos;
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      if (e.path().filename() == "stderr.txt") {
        any = any || Slurp(e.path()).find("libvergence_cli_calibration") != std::string::npos;
      }
    }
    return any;
  };
  const Result a = Shell("LD_DEBUG=files " + Quote(kBinary) + " batch " + Manifest() + " --out " +
                             Quote((dir_ / "analysis").string()) + " --jobs 2 -q",
                         dir_);
  ASSERT_EQ(a.code, 0) << a.err.substr(0, 2000);
  EXPECT_NE(a.err.find("libvergence_stability"), std::string::npos);  // the log is there
  EXPECT_FALSE(loaded(a, dir_ / "analysis"));
  const fs::path cal = dir_ / "cal.json";
  Spit(cal, R"({"format": "vergence.batch/1", "experiments": [
      {"name": "log", "command": "simulate-log",
       "params": {"true": ")" +
                std::string(kSourceDir) +
                R"(/data/rigs/paper.json", "samples": 20, "seed": 3}}]})");
  const Result c = Shell("LD_DEBUG=files " + Quote(kBinary) + " batch " + Quote(cal.string()) +
                             " --out " + Quote((dir_ / "cal").string()) + " -q",
                         dir_);
  ASSERT_EQ(c.code, 0) << c.err.substr(0, 2000);
  EXPECT_TRUE(loaded(c, dir_ / "cal"));
  EXPECT_EQ(DoneFiles(dir_ / "cal").size(), 1u);
}

TEST_F(BatchCli, FailedRunsAndExpectationsExitOne) {
  const fs::path m = dir_ / "m.json", d = dir_ / "out";
  // One run of three fails (a bad grid); the others still run. One expectation fails.
  Spit(m, R"({"experiments": [{"name": "cmp", "command": "compare-bounds",
      "params": {"z": "0.05:6:30"},
      "zip": {"alpha": [5, 15, 20], "x": ["-3:3:31", "-3:3:31", "3:-3:31"]},
      "expect": {"numeric_stable_fraction": "> 0.5"}}]})");
  const Result r = Vergence("batch " + Quote(m.string()) + " --out " + Quote(d.string()), dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  std::string id5, id15, id20;
  for (const fs::path& done : DoneFiles(d)) {
    const json p = json::parse(Slurp(done.parent_path() / "params.json"));
    const int a = p["params"]["alpha"].get<int>();
    (a == 5 ? id5 : a == 15 ? id15 : id20) = p["id"].get<std::string>();
  }
  ASSERT_FALSE(id20.empty());
  const json d20 = json::parse(Slurp(d / "cmp" / id20 / "done.json"));
  EXPECT_EQ(d20["status"], "failed");
  EXPECT_EQ(d20["exit_code"], 2);
  EXPECT_NE(d20["error"].get<std::string>().find("--x"), std::string::npos) << d20;
  const json s15 = json::parse(Slurp(d / "cmp" / id15 / "summary.json"));
  const std::string v15 = s15["numeric_stable_fraction"].dump();
  EXPECT_NE(r.err.find("expectation failed: cmp/" + id15 +
                       " (alpha=15, x=-3:3:31): numeric_stable_fraction = " + v15 + " fails > 0.5"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run failed: cmp/" + id20), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cmp/" + id5 + " (alpha=5"), std::string::npos) << r.err;  // it holds
  const std::string report = Slurp(d / "report.md");
  EXPECT_NE(report.find("## Failed expectations"), std::string::npos);
  EXPECT_NE(Slurp(d / "results.csv").find("cmp," + id20 + ",failed,"), std::string::npos);
}

// The children of `pid` (Linux: /proc/PID/task/PID/children).
std::vector<pid_t> ChildrenOf(pid_t pid) {
  std::vector<pid_t> out;
  std::istringstream in(
      Slurp("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children"));
  for (pid_t c; in >> c;) out.push_back(c);
  return out;
}

// A run is a forked copy of the batch (no exec): killing one mid-run (SIGKILL) fails that run
// only, the batch finishes the others, and a rerun resumes with just the failed one. The
// killed run waits on a named pipe until it is killed, so the test does not race its end.
TEST_F(BatchCli, AWorkerKilledMidRunFailsOnlyItsRunAndTheBatchResumes) {
  const fs::path m = dir_ / "m.json", d = dir_ / "out", fifo = dir_ / "rig.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  Spit(m, R"({"experiments": [
      {"name": "waits", "command": "stability-map rig",
       "params": {"estimate": ")" +
              fifo.string() + R"(", "perturb": "inward=1",
                  "plane": "xz", "at": 0,
                  "x": "-0.1:0.1:3", "z": "1:2:3"}},
      {"name": "cmp", "command": "compare-bounds",
       "params": {"x": "-3:3:21", "z": "0.05:6:20"}, "sweep": {"alpha": [5, 10, 15]}}]})");
  const std::string ms = m.string(), out = d.string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::unsetenv("VERGENCE_BATCH_EXEC");
    ::execl(kBinary, kBinary, "batch", ms.c_str(), "--out", out.c_str(), "--jobs", "1",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The first run (manifest order, --jobs 1) blocks in openat() on the pipe; find it.
  const std::string in_open = std::to_string(SYS_openat) + " ";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  pid_t worker = -1;
  while (worker < 0 && std::chrono::steady_clock::now() < deadline) {
    for (pid_t c : ChildrenOf(pid)) {
      if (Slurp("/proc/" + std::to_string(c) + "/syscall").rfind(in_open, 0) == 0) worker = c;
    }
    if (worker < 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(worker, 0) << "no run of the batch is waiting on the pipe";
  // Forked, not exec'd: the worker's command line is still the batch's.
  std::string cmdline = Slurp("/proc/" + std::to_string(worker) + "/cmdline");
  std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
  EXPECT_NE(cmdline.find(" batch "), std::string::npos) << cmdline;
  ASSERT_EQ(::kill(worker, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << "a failed run makes the batch exit 1";
  const std::vector<fs::path> done = DoneFiles(d);
  ASSERT_EQ(done.size(), 4u);
  int failed = 0, ok = 0;
  for (const fs::path& p : done) {
    const json j = json::parse(Slurp(p));
    if (p.string().find("/waits/") != std::string::npos) {
      EXPECT_EQ(j["status"], "failed") << j;
      EXPECT_EQ(j["exit_code"], 128 + SIGKILL) << j;
      ++failed;
    } else {
      EXPECT_EQ(j["status"], "ok") << j;
      ++ok;
    }
  }
  EXPECT_EQ(failed, 1);
  EXPECT_EQ(ok, 3);
  EXPECT_NE(Slurp(d / "results.csv").find("waits,"), std::string::npos);
  // Resume: the rig is a plain file now; only the killed run runs again.
  fs::remove(fifo);
  fs::copy_file(fs::path(kSourceDir) / "data" / "rigs" / "paper.json", fifo);
  const Result r = Vergence("batch " + Quote(ms) + " --out " + Quote(out) + " --jobs 1", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("3 already complete, 1 to run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 ran (1 ok"), std::string::npos) << r.err;
}

// "N ran" of a batch's summary line.
int RanCount(const std::string& err) {
  const size_t at = err.find("(complete), ");
  return at == std::string::npos ? -1 : std::atoi(err.c_str() + at + 12);
}

// Two batches on one folder (two Slurm array tasks with overlapping shards, or a batch
// started twice): every run is executed exactly once between them, and both end with the
// complete results. Found by this test: the second batch decided what to run when it
// started, so a run the first finished meanwhile was run again, and runs still in flight in
// the other batch were reported "without result" (exit 1).
TEST_F(BatchCli, TwoBatchesOnOneFolderRunEveryRunOnce) {
  const fs::path d = dir_ / "out";
  const std::string cmd =
      Quote(kBinary) + " batch " + Manifest() + " --out " + Quote(d.string()) + " --jobs 1 2>";
  const Result r =
      Shell("(" + cmd + Quote((dir_ / "a.err").string()) + "; echo $? > " +
                Quote((dir_ / "a.rc").string()) + ") & (" + cmd + Quote((dir_ / "b.err").string()) +
                "; echo $? > " + Quote((dir_ / "b.rc").string()) + ") & wait",
            dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string a = Slurp(dir_ / "a.err"), b = Slurp(dir_ / "b.err");
  EXPECT_EQ(Slurp(dir_ / "a.rc"), "0\n") << a;
  EXPECT_EQ(Slurp(dir_ / "b.rc"), "0\n") << b;
  EXPECT_EQ(RanCount(a) + RanCount(b), kQuickRuns) << a << "\n" << b;
  EXPECT_EQ(DoneFiles(d).size(), static_cast<size_t>(kQuickRuns));
  ExpectSameAsReference(d);
}

// SIGTERM (Slurm's preemption and time limit) mid-batch: the exit code is 143 with
// "interrupted", results.csv marks the runs not finished "interrupted" (in flight) or
// "missing" (never started), every record is whole, and rerunning the same command finishes
// the batch with the results of an uninterrupted one.
TEST_F(BatchCli, SigtermMidBatchStopsAndTheRerunResumesIt) {
  const fs::path d = dir_ / "out", err = dir_ / "batch.err";
  const std::string m = (root_ / "quick.json").string(), out = d.string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    ::execl(kBinary, kBinary, "batch", m.c_str(), "--out", out.c_str(), "--jobs", "1",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (DoneFiles(d).size() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "the batch died of the signal instead of stopping";
  const std::string e = Slurp(err);
  size_t ok = 0, interrupted = 0;
  for (const fs::path& p : DoneFiles(d)) {
    json j;
    ASSERT_NO_THROW(j = json::parse(Slurp(p))) << p;  // whole, never half written
    ok += j["status"] == "ok";
    interrupted += j["status"] == "interrupted";
  }
  EXPECT_LE(interrupted, 1u) << "one job: at most one run in flight";
  if (ok < static_cast<size_t>(kQuickRuns)) {
    EXPECT_EQ(WEXITSTATUS(status), 143) << e;
    EXPECT_NE(e.find("vergence: interrupted by SIGTERM; " + std::to_string(interrupted) +
                     " run(s) in flight recorded as interrupted; rerun the same command to resume"),
              std::string::npos)
        << e;
    // The results so far: every run not finished marked (not left out).
    const std::string csv = Slurp(d / "results.csv");
    auto count = [&](const std::string& what) {
      size_t n = 0;
      for (size_t at = csv.find(what); at != std::string::npos; at = csv.find(what, at + 1)) ++n;
      return n;
    };
    EXPECT_EQ(count(",missing,"), kQuickRuns - ok - interrupted) << csv;
    EXPECT_EQ(count(",interrupted,"), interrupted) << csv;
  }
  const Result r = Vergence("batch " + Manifest() + " --out " + Quote(out) + " --jobs 1", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(RanCount(r.err), static_cast<int>(kQuickRuns - ok)) << r.err;
  ExpectSameAsReference(d);
}

// A run certainly in flight when the batch is stopped (a run of about a second, the signal
// sent once its folder is set up): SIGTERM and SIGINT both stop it, record it "interrupted"
// with the signal in its error (done.json valid against its schema's statuses), exit with 128 +
// the signal, and the rerun runs it and the one never started.
TEST_F(BatchCli, TheRunInFlightIsRecordedInterruptedAndRerun) {
  const fs::path m = dir_ / "slow.json";
  Spit(m, R"({"experiments": [{"name": "cmp", "command": "compare-bounds",
      "params": {"x": "-3:3:2001", "z": "0.05:6:2000"}, "sweep": {"alpha": [5, 10]}}]})");
  for (const int sig : {SIGTERM, SIGINT}) {
    const std::string name = sig == SIGTERM ? "SIGTERM" : "SIGINT";
    const fs::path d = dir_ / name, err = dir_ / (name + ".err");
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 2);
      ::execl(kBinary, kBinary, "batch", m.c_str(), "--out", d.c_str(), "--jobs", "1",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // The first run's params.json is written just before it starts.
    fs::path first;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (first.empty() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(d / "cmp", ec)) {
        if (fs::exists(e.path() / "params.json")) first = e.path();
      }
    }
    ASSERT_FALSE(first.empty()) << Slurp(err);
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << name;
    const std::string e = Slurp(err);
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig) << e;
    EXPECT_NE(e.find("vergence: interrupted by " + name + "; 1 run(s) in flight recorded as " +
                     "interrupted; rerun the same command to resume"),
              std::string::npos)
        << e;
    const json done = json::parse(Slurp(first / "done.json"));
    EXPECT_EQ(done["status"], "interrupted") << done;
    EXPECT_NE(done["error"].get<std::string>().find("interrupted by " + name), std::string::npos)
        << done;
    EXPECT_EQ(done["metrics"], json::object()) << done;
    const std::string csv = Slurp(d / "results.csv");
    EXPECT_NE(csv.find("cmp," + first.filename().string() + ",interrupted,"), std::string::npos)
        << csv;
    EXPECT_NE(csv.find(",missing,"), std::string::npos) << csv;  // the other, never started
    const Result r = Vergence("batch " + Quote(m.string()) + " --out " + Quote(d.string()), dir_);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(RanCount(r.err), 2) << r.err;
    EXPECT_EQ(json::parse(Slurp(first / "done.json"))["status"], "ok");
  }
}

// A full disk (here: a file-size limit, ulimit -f, with SIGXFSZ ignored so that writes fail
// with EFBIG as on a full file system): the runs that cannot write their outputs are
// recorded as failed with the OS error, no record is half written, the batch says so, and
// once there is room the rerun completes it. results.csv and report.md fit in the limit;
// report.html (it inlines its plotting library) does not, and the batch names it (exit 2).
TEST_F(BatchCli, AFullDiskFailsTheRunsWithTheOsErrorAndTheRerunCompletes) {
  const fs::path m = dir_ / "m.json", d = dir_ / "out";
  Spit(m, R"({"experiments": [{"name": "cmp", "command": "compare-bounds",
      "params": {"x": "-3:3:41", "z": "0.05:6:40"}, "outputs": ["png"],
      "sweep": {"alpha": [5, 15]}}]})");
  const std::string batch =
      Quote(kBinary) + " batch " + Quote(m.string()) + " --out " + Quote(d.string()) + " --jobs 1";
  Result r = Shell("trap '' XFSZ; ulimit -f 4; " + batch, dir_);  // 4 KiB per file
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("report.html: write failed (File too large)"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(d / "results.csv") && fs::exists(d / "report.md"));
  const std::vector<fs::path> done = DoneFiles(d);
  ASSERT_EQ(done.size(), 2u) << r.err;
  for (const fs::path& p : done) {
    const json j = json::parse(Slurp(p));  // whole, never half written
    EXPECT_EQ(j["status"], "failed") << p;
    EXPECT_NE(j["error"].get<std::string>().find("File too large"), std::string::npos) << j;
  }
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  r = Shell(batch, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(RanCount(r.err), 2) << r.err;
}

// batch-merge of a folder where a run's folder was lost (a node's scratch disk): exit 1, the
// run named by id, and results.csv marks it missing rather than leaving it out.
TEST_F(BatchCli, MergeWithARunFolderLostListsItsId) {
  const fs::path d = dir_ / "out";
  fs::copy(Ref(), d, fs::copy_options::recursive);
  const fs::path lost = DoneFiles(d)[3].parent_path();
  const std::string key = fs::relative(lost, d).string();
  fs::remove_all(lost);
  const Result r = Vergence("batch-merge " + Quote(d.string()), dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("vergence: no result: " + key + "\n"), std::string::npos) << r.err;
  const std::string csv = Slurp(d / "results.csv");
  EXPECT_NE(csv.find(lost.filename().string()), std::string::npos) << csv;
  EXPECT_NE(csv.find("missing"), std::string::npos) << csv;
}

TEST_F(BatchCli, ARunPastItsTimeoutIsKilledAndRecorded) {
  const fs::path m = dir_ / "m.json", d = dir_ / "out";
  Spit(m, R"({"experiments": [{"name": "slow", "command": "compare-bounds", "timeout": 0.01,
      "params": {"alpha": 15, "x": "-3:3:601", "z": "0.05:6:600"}}]})");
  const auto start = std::chrono::steady_clock::now();
  const Result r = Vergence("batch " + Quote(m.string()) + " --out " + Quote(d.string()), dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
  const std::vector<fs::path> done = DoneFiles(d);
  ASSERT_EQ(done.size(), 1u);
  const json j = json::parse(Slurp(done[0]));
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["error"], "timed out after 0.01 s");
  EXPECT_NE(r.err.find("run failed: slow/"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(done[0].parent_path() / "summary.json"));
}

TEST_F(BatchCli, PaperManifestHoldsThePapersClaims) {
  const fs::path d = dir_ / "paper";
  Result r = Vergence("batch data/experiments/paper.json --jobs 2 --out " + Quote(d.string()), dir_,
                      kSourceDir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(DoneFiles(d).size(), 19u);
  const std::string report = Slurp(d / "report.md");
  EXPECT_NE(report.find("Expectations: 20 condition(s) checked, 0 failed."), std::string::npos)
      << report;
  // The same claims, made wrong on purpose, fail with the run id and the value.
  json j = json::parse(Slurp(fs::path(kSourceDir) / "data/experiments/paper.json"), nullptr, true,
                       /*ignore_comments=*/true);
  json gains = j["experiments"][1];
  gains["expect"]["k_max"] = ">= 16";
  j["experiments"] = json::array({gains});
  Spit(dir_ / "wrong.json", j.dump(2));
  r = Vergence("batch " + Quote((dir_ / "wrong.json").string()) + " --out " +
                   Quote((dir_ / "wrong").string()),
               dir_, kSourceDir);
  EXPECT_EQ(r.code, 1);
  const std::vector<fs::path> done = DoneFiles(dir_ / "wrong");
  ASSERT_EQ(done.size(), 1u);
  EXPECT_NE(
      r.err.find("expectation failed: gain-bounds/" + done[0].parent_path().filename().string() +
                 ": k_max = 15.873015873015873 fails >= 16"),
      std::string::npos)
      << r.err;
}

}  // namespace
