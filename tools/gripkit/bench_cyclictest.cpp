#include "tools/gripkit/bench_cyclictest.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace gk::tools::bench {

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A private temporary directory, removed with its files.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/gk-bench-XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) throw std::runtime_error(std::string("mkdtemp: ") + std::strerror(errno));
    path_ = tmpl;
  }
  ~TempDir() {
    for (const char* f : {"/ct.json", "/ct.out", "/ct.err"}) ::unlink((path_ + f).c_str());
    ::rmdir(path_.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

bool cyclictest_available(const std::string& program) {
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');) {
    if (!d.empty() && ::access((d + "/" + program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

CyclictestRun run_cyclictest(const CyclictestOptions& o) {
  TempDir dir;
  CyclictestRun run;
  const std::string json = dir.path() + "/ct.json";
  run.argv = {o.program,
              "-q",
              "-t1",
              "-p",
              std::to_string(o.priority),
              "-i",
              std::to_string(o.period_us),
              "-l",
              std::to_string(o.loops),
              "-h",
              std::to_string(o.histogram_max_us),
              "-m",
              "--json=" + json};
  if (o.priority == 0) run.argv.push_back("--policy=other");
  if (o.cpu >= 0) {
    run.argv.push_back("-a");
    run.argv.push_back(std::to_string(o.cpu));
  }
  std::vector<char*> argv;
  for (std::string& a : run.argv) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, (dir.path() + "/ct.out").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, (dir.path() + "/ct.err").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid = -1;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = ::posix_spawnp(&pid, o.program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot run " + o.program + ": " + std::strerror(rc));

  // Its expected run time, three times over, plus start-up: then it is stuck and the watchdog ends it.
  // (A blocking waitpid, not a polling loop: nothing of ours wakes up while cyclictest measures.)
  const double expected_s = static_cast<double>(o.loops) * o.period_us * 1e-6;
  const double limit_s = 3.0 * expected_s + 30.0;
  std::mutex m;
  std::condition_variable cv;
  bool finished = false, killed = false;
  std::thread watchdog([&] {
    std::unique_lock<std::mutex> lock(m);
    if (!cv.wait_for(lock, std::chrono::duration<double>(limit_s), [&] { return finished; })) {
      killed = true;
      ::kill(pid, SIGKILL);  // the process we started, by its id
    }
  });
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  {
    std::lock_guard<std::mutex> lock(m);
    finished = true;
  }
  cv.notify_all();
  watchdog.join();
  if (killed) throw std::runtime_error("cyclictest did not finish within " + std::to_string(limit_s) + " s");
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.stderr_text = slurp(dir.path() + "/ct.err");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string first = run.stderr_text.substr(0, run.stderr_text.find('\n'));
    throw std::runtime_error("cyclictest failed (status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")" +
                             (first.empty() ? "" : ": " + first));
  }
  run.result = parse_cyclictest(slurp(json), slurp(dir.path() + "/ct.out"), o.histogram_max_us);
  return run;
}

}  // namespace gk::tools::bench
