// The distributed builds (scripts/db/build_slurm.sh, build_parallel.sh) give the local build's
// bytes. The Slurm test starts a single-node cluster on this machine — munged, slurmctld and
// slurmd on 127.0.0.1 ports, their configuration and state in a temporary folder — runs a small
// build through the script (a job array of 3 shards, an sbatch option passed through) and stops
// the daemons by their pids.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/run_cli.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;

namespace {

constexpr const char* kCount = "45";

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string which(const std::string& name) {
  for (const char* d : {"/usr/sbin", "/usr/bin", "/sbin", "/bin", "/usr/local/bin", "/usr/local/sbin"}) {
    const fs::path p = fs::path(d) / name;
    if (access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

int freePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  const int port = ntohs(a.sin_port);
  close(s);
  return port;
}

// In a forked child: runs argv with stdout and stderr appended to log; never returns.
[[noreturn]] void execLogged(const std::vector<std::string>& argv, const fs::path& log) {
  if (!freopen(log.c_str(), "a", stdout)) _exit(126);
  dup2(1, 2);
  std::vector<char*> a;
  std::vector<std::string> copy = argv;
  for (auto& s : copy) a.push_back(s.data());
  a.push_back(nullptr);
  execv(a[0], a.data());
  _exit(127);
}

// Runs a command (stdout and stderr appended to `log`, in its own process group) and returns its
// exit code; past `timeoutSeconds` the whole group is killed and 124 returned (never hangs).
int run(const std::vector<std::string>& argv, const fs::path& log, int timeoutSeconds = 60) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    execLogged(argv, log);
  }
  setpgid(pid, pid);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(timeoutSeconds);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      std::ofstream(log, std::ios::app) << "\n[test] " << argv[0] << " killed after " << timeoutSeconds << " s\n";
      return 124;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Removes the cluster's folder and SLURM_CONF when the test ends, however it ends (declared
// before the daemons: it runs after they are stopped).
struct ClusterFolder {
  fs::path path;
  ~ClusterFolder() {
    unsetenv("SLURM_CONF");
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// A daemon in the foreground, stopped by its pid (SIGTERM, then SIGKILL) when the guard goes.
class Daemon {
 public:
  Daemon(const std::vector<std::string>& argv, const fs::path& log) {
    pid_ = fork();
    if (pid_ == 0) {
      execLogged(argv, log);
    }
  }
  ~Daemon() { stop(); }
  bool alive() {
    int status;
    return pid_ > 0 && waitpid(pid_, &status, WNOHANG) == 0;
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 100; ++i) {
      int status;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

const fs::path& localBuild() {
  static const fs::path p = [] {
    const fs::path out = spt::test::freshTempDir("spt-db-dist") / "local.sptdb";
    const spt::test::CliResult r = spt::test::runSpt({"-q", "db", "build", "--count", kCount, "--out", out.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return out;
  }();
  return p;
}

}  // namespace

TEST(DbDistributed, GnuParallelBuildEqualsTheLocalBuild) {
  if (which("parallel").empty()) GTEST_SKIP() << "GNU parallel is not installed (scripts/bootstrap.sh installs it)";
  const fs::path dir = spt::test::freshTempDir("spt-db-dist");
  const fs::path out = dir / "parallel.sptdb", log = dir / "parallel.log";
  const int rc = run({"/bin/bash", std::string(SPT_SOURCE_DIR) + "/scripts/db/build_parallel.sh", "--count", kCount,
                      "--shards", "3", "--jobs", "2", "--spt", SPT_CLI_PATH, "--out", out.string()},
                     log, 240);
  ASSERT_EQ(rc, 0) << bytesOf(log);
  EXPECT_EQ(bytesOf(out), bytesOf(localBuild()));
  EXPECT_FALSE(fs::exists(dir / "parallel.sptdb.shards"));
}

TEST(DbDistributed, SlurmJobArrayOnASingleNodeClusterEqualsTheLocalBuild) {
  const std::string munged = which("munged"), mungekey = which("mungekey"), ctld = which("slurmctld"),
                    slurmd = which("slurmd"), sinfo = which("sinfo");
  if (munged.empty() || mungekey.empty() || ctld.empty() || slurmd.empty() || sinfo.empty() || which("sbatch").empty())
    GTEST_SKIP() << "slurm-wlm and munge are not installed (scripts/bootstrap.sh installs them)";
  // A short path: munge's socket path must fit a sockaddr_un.
  const fs::path T = fs::path("/tmp") / ("spt-slurm-" + std::to_string(getpid()));
  fs::remove_all(T);
  const ClusterFolder cleanup{T};
  for (const char* d : {"state", "spool", "run"}) fs::create_directories(T / d);
  chmod(T.c_str(), 0755);
  const fs::path key = T / "munge.key", log = T / "daemons.log";
  ASSERT_EQ(run({mungekey, "-c", "-k", key.string(), "-b", "1024"}, log), 0) << bytesOf(log);
  chmod(key.c_str(), 0400);
  const fs::path sock = T / "munge.sock";
  Daemon munge({munged, "-F", "-f", "--key-file=" + key.string(), "--socket=" + sock.string(),
                "--pid-file=" + (T / "munged.pid").string(), "--log-file=" + (T / "munged.log").string(),
                "--seed-file=" + (T / "munged.seed").string()},
               log);
  for (int i = 0; i < 100 && !fs::exists(sock); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(sock)) << bytesOf(log);

  char host[256] = {};
  gethostname(host, sizeof host - 1);
  const fs::path conf = T / "slurm.conf";
  {
    std::ofstream c(conf);
    c << "ClusterName=sptdbtest\nSlurmctldHost=localhost(127.0.0.1)\n"
      << "SlurmctldPort=" << freePort() << "\nSlurmdPort=" << freePort() << "\n"
      << "SlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\nCredType=cred/munge\n"
      << "AuthInfo=socket=" << sock.string() << "\n"
      << "StateSaveLocation=" << (T / "state").string() << "\nSlurmdSpoolDir=" << (T / "spool").string() << "\n"
      << "SlurmctldPidFile=" << (T / "run/slurmctld.pid").string() << "\nSlurmdPidFile=" << (T / "run/slurmd.pid").string()
      << "\nSlurmctldLogFile=" << (T / "slurmctld.log").string() << "\nSlurmdLogFile=" << (T / "slurmd.log").string()
      << "\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nJobAcctGatherType=jobacct_gather/none\n"
      << "AccountingStorageType=accounting_storage/none\nSelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
      << "MpiDefault=none\nReturnToService=2\nSchedulerType=sched/builtin\n"
      << "PlugStackConfig=" << (T / "plugstack.conf").string() << "\n"
      << "NodeName=sptnode NodeAddr=127.0.0.1 NodeHostname=" << host << " CPUs=2 State=UNKNOWN\n"
      << "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4\n";
  }
  std::ofstream(T / "plugstack.conf").close();
  setenv("SLURM_CONF", conf.c_str(), 1);
  Daemon controller({ctld, "-D", "-f", conf.string()}, log);
  Daemon node({slurmd, "-D", "-f", conf.string(), "-N", "sptnode"}, log);
  // Wait for the node to be idle (at most 90 s: daemons start slowly on a loaded machine).
  bool idle = false;
  const fs::path state = T / "sinfo.txt";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (!idle && std::chrono::steady_clock::now() < deadline) {
    fs::remove(state);
    run({sinfo, "-h", "-o", "%T"}, state, 15);
    idle = bytesOf(state).find("idle") != std::string::npos;
    if (!idle) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(idle) << "the node did not come up: " << bytesOf(state) << bytesOf(log) << bytesOf(T / "slurmctld.log");

  const fs::path out = T / "slurm.sptdb", slog = T / "build_slurm.log";
  // Bounded: 3 shards of 15 samples take well under a minute each even on a loaded machine.
  const int rc = run({"/bin/bash", std::string(SPT_SOURCE_DIR) + "/scripts/db/build_slurm.sh", "--count", kCount,
                      "--shards", "3", "--spt", SPT_CLI_PATH, "--out", out.string(), "--keep-shards", "--",
                      "--time=10", "--job-name=spt-db-test"},
                     slog, 240);
  if (rc != 0) {
    // Cancel whatever is left (job steps outlive slurmd otherwise), then fail with the logs.
    const std::string scancel = which("scancel");
    if (!scancel.empty()) run({scancel, "--full", "--quiet", "--name=spt-db-test"}, log, 20);
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
  ASSERT_EQ(rc, 0) << bytesOf(slog) << bytesOf(T / "slurmctld.log") << bytesOf(T / "slurmd.log");
  EXPECT_EQ(bytesOf(out), bytesOf(localBuild()));
  // Three array tasks ran, each left its log.
  int logs = 0;
  for (const auto& e : fs::directory_iterator(T / "slurm.sptdb.shards"))
    logs += e.path().filename().string().rfind("slurm-", 0) == 0;
  EXPECT_EQ(logs, 3);
  EXPECT_TRUE(controller.alive() && node.alive() && munge.alive());
  node.stop();
  controller.stop();
  munge.stop();
}
