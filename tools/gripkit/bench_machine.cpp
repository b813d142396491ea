#include "tools/gripkit/bench_machine.hpp"

#include <dirent.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace gk::tools::bench {

namespace {

std::string read_first_line(const char* path) {
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  return s;
}

std::string run_capture(const char* cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd, "r")) {
    std::array<char, 512> buf{};
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) out += buf.data();
    ::pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

}  // namespace

namespace {
// SCHED_FIFO / SCHED_RR threads of user processes other than this one (kernel threads left out): other
// real-time work that competes with the measured thread at its priority.
nlohmann::json other_rt_threads() {
  nlohmann::json out = nlohmann::json::array();
  const long self = static_cast<long>(::getpid());
  DIR* proc = ::opendir("/proc");
  if (!proc) return out;
  while (const dirent* p = ::readdir(proc)) {
    char* end = nullptr;
    const long pid = std::strtol(p->d_name, &end, 10);
    if (*end != '\0' || pid <= 2 || pid == self) continue;
    // ppid (field 4) 2: a kernel thread.
    const std::string pstat = read_first_line(("/proc/" + std::string(p->d_name) + "/stat").c_str());
    const auto rp = pstat.rfind(')');
    if (rp == std::string::npos) continue;
    std::istringstream pf(pstat.substr(rp + 2));
    std::string state;
    long ppid = 0;
    pf >> state >> ppid;
    if (ppid == 2) continue;
    const std::string task_dir = "/proc/" + std::string(p->d_name) + "/task";
    DIR* tasks = ::opendir(task_dir.c_str());
    if (!tasks) continue;
    while (const dirent* t = ::readdir(tasks)) {
      if (t->d_name[0] == '.') continue;
      const std::string st = read_first_line((task_dir + "/" + t->d_name + "/stat").c_str());
      const auto l = st.find('('), r = st.rfind(')');
      if (l == std::string::npos || r == std::string::npos) continue;
      std::istringstream f(st.substr(r + 2));
      std::vector<std::string> fields;
      for (std::string w; f >> w;) fields.push_back(w);
      // After "pid (comm) ": field 3 is fields[0]; rt_priority is field 40, policy field 41.
      if (fields.size() < 39) continue;
      const int policy = std::atoi(fields[38].c_str());
      if (policy != 1 && policy != 2) continue;
      out.push_back(st.substr(l + 1, r - l - 1) + "(" + t->d_name + ") " + (policy == 1 ? "FIFO " : "RR ") +
                    fields[37]);
    }
    ::closedir(tasks);
  }
  ::closedir(proc);
  return out;
}
}  // namespace

nlohmann::json load_snapshot() {
  nlohmann::json j;
  std::istringstream la(read_first_line("/proc/loadavg"));
  double l1 = 0, l5 = 0, l15 = 0;
  std::string tasks;
  la >> l1 >> l5 >> l15 >> tasks;
  j["loadavg_1m"] = l1;
  j["loadavg_5m"] = l5;
  j["loadavg_15m"] = l15;
  j["running_tasks"] = tasks.substr(0, tasks.find('/'));
  j["other_rt_threads"] = other_rt_threads();
  return j;
}

nlohmann::json machine_description() {
  nlohmann::json j;
  utsname u{};
  if (::uname(&u) == 0) {
    j["kernel_release"] = u.release;
    j["kernel_version"] = u.version;
    j["machine"] = u.machine;
    j["hostname"] = u.nodename;
  }
  j["cpus_online"] = ::sysconf(_SC_NPROCESSORS_ONLN);
  // lscpu: the lines that describe the CPU.
  nlohmann::json lscpu = nlohmann::json::object();
  std::istringstream ls(run_capture("lscpu 2>/dev/null"));
  for (std::string line; std::getline(ls, line);) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = trim(line.substr(0, colon));
    if (key == "Model name" || key == "CPU(s)" || key == "Thread(s) per core" ||
        key == "Core(s) per socket" || key == "Hypervisor vendor" || key == "Virtualization type" ||
        key == "CPU max MHz" || key == "BogoMIPS" || key == "L2 cache" || key == "L3 cache" ||
        key == "Vendor ID") {
      lscpu[key] = trim(line.substr(colon + 1));
    }
  }
  j["lscpu"] = lscpu;
  // Virtualisation: the CPUID hypervisor bit, and what systemd-detect-virt makes of VM and container.
  bool hypervisor_flag = false;
  {
    std::ifstream ci("/proc/cpuinfo");
    for (std::string line; std::getline(ci, line);) {
      if (line.rfind("flags", 0) == 0) {
        hypervisor_flag = line.find(" hypervisor") != std::string::npos;
        break;
      }
    }
  }
  const std::string cmdline = read_first_line("/proc/cmdline");
  j["virtualisation"] = {
      {"cpuid_hypervisor_flag", hypervisor_flag},
      {"kernel_cmdline_mentions_firecracker", cmdline.find("firecracker") != std::string::npos},
      {"detect_virt_vm", run_capture("systemd-detect-virt --vm 2>/dev/null")},
      {"detect_virt_container", run_capture("systemd-detect-virt --container 2>/dev/null")},
      {"clocksource", read_first_line("/sys/devices/system/clocksource/clocksource0/current_clocksource")}};
  // Preemption model: PREEMPT_RT shows /sys/kernel/realtime = 1; the version string names the build.
  const std::string rt = read_first_line("/sys/kernel/realtime");
  j["preempt_rt"] = rt == "1";
  const std::string dyn = read_first_line("/sys/kernel/debug/sched/preempt");
  j["preempt_model"] = dyn.empty() ? std::string("see kernel_version (") + u.version + ")" : dyn;
  // The build's preemption and tick options, when the kernel exposes its config.
  nlohmann::json config = nlohmann::json::array();
  std::istringstream kc(
      run_capture("zcat /proc/config.gz 2>/dev/null | grep -E "
                  "'^CONFIG_(PREEMPT_NONE|PREEMPT_VOLUNTARY|PREEMPT|PREEMPT_RT|PREEMPT_DYNAMIC|HZ|NO_HZ_IDLE|"
                  "NO_HZ_FULL)='"));
  for (std::string line; std::getline(kc, line);) config.push_back(line);
  j["kernel_config"] = config;
  j["sched_rt_runtime_us"] = read_first_line("/proc/sys/kernel/sched_rt_runtime_us");
  j["load"] = load_snapshot();
  // The command that measured this (argv of this process).
  {
    std::ifstream in("/proc/self/cmdline", std::ios::binary);
    std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (char& c : raw)
      if (c == '\0') c = ' ';
    j["command"] = trim(raw);
  }
  std::array<char, 64> when{};
  const std::time_t now = std::time(nullptr);
  std::strftime(when.data(), when.size(), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  j["measured_at"] = when.data();
  return j;
}

}  // namespace gk::tools::bench
