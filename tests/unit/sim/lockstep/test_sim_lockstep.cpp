// The lockstep harness (sim/lockstep/simulator): tick order, the controller hook, faults, logs and
// determinism (same scenario and seed -> bit-identical bus logs).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hal/protocol/ati_ft.hpp"
#include "hal/protocol/candump.hpp"
#include "hal/protocol/cia301.hpp"
#include "hal/protocol/cia402.hpp"
#include "hal/protocol/smp.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"
#include "tests/unit/sim/devices/sim_master.hpp"

namespace gk::sim {
namespace {

namespace co = proto::canopen;
namespace ds = proto::cia402;
namespace smp = proto::smp;
namespace ft = proto::ati_ft;
namespace fs = std::filesystem;

const std::string kDir = std::string(GK_SOURCE_DIR) + "/config/scenarios";

// A scripted firmware stand-in: brings the arm up (NMT, CSP, 0x06/0x07/0x0F), moves two joints with a
// SYNC every 4 ms, polls the F/T sensor every tick, references the gripper and grips.
class ScriptedMaster final : public LockstepController {
 public:
  explicit ScriptedMaster(Simulator& sim) : arm_(sim.attach("arm", "fw")), tool_(sim.attach("tool", "fw")) {}

  void tick(const Tick& t) override {
    hal::CanFrame f;
    while (arm_.receive(f) == Status::kOk) {
      if (co::classify_cob_id(f.id).kind == co::CobKind::kTpdo1) {
        const auto c = ds::pdo1_position_counts(f);
        if (c) actual_[f.id & 0x7F] = *c;
        ++tpdos_;
      }
      ++arm_rx_;
    }
    while (tool_.receive(f) == Status::kOk) ++tool_rx_;
    const std::uint64_t k = t.index;
    if (k == 5) send(arm_, co::encode_nmt(co::NmtCommand::kStart, 0));
    if (k >= 6 && k < 12)
      send(arm_,
           *co::sdo_download(static_cast<std::uint8_t>(3 + k - 6), ds::object::kModesOfOperation, 0, 8, 1));
    if (k == 20) send(tool_, *smp::reference(12));
    if (k == 400) send(tool_, *smp::move_grip(12, 1.0));
    send(tool_, ft::encode_read_gauges());
    if (k >= 20 && k % 4 == 0) {
      const std::uint16_t cw = k < 40 ? 0x06 : k < 60 ? 0x07 : 0x0F;
      for (std::uint8_t n = 3; n <= 8; ++n) {
        std::int32_t target = actual_.count(n) ? start_.try_emplace(n, actual_[n]).first->second : 0;
        if (k >= 80 && (n == 4 || n == 8))
          target += static_cast<std::int32_t>(std::min<std::uint64_t>(k - 80, 500) * 20);
        send(arm_, *ds::encode_rpdo1_counts(n, cw, target));
      }
      send(arm_, co::encode_sync());
    }
    ++ticks_;
  }

  std::uint64_t ticks_ = 0, tpdos_ = 0, arm_rx_ = 0, tool_rx_ = 0;

 private:
  static void send(hal::CanBus& bus, const hal::CanFrame& f) { (void)bus.send(f, hal::kNoDeadline); }
  hal::CanBus& arm_;
  hal::CanBus& tool_;
  std::map<std::uint8_t, std::int32_t> actual_, start_;
};

struct RunResult {
  std::map<std::string, std::uint64_t> digest, lines;
  std::map<std::string, std::string> files;
  double rtf = 0;
};

RunResult run(const Scenario& s, double seconds, std::optional<std::uint64_t> seed,
              const std::string& log_dir) {
  SimulatorOptions o;
  o.seed = seed;
  o.log_dir = log_dir;
  RunResult r;
  {
    Simulator sim(s, o);
    ScriptedMaster master(sim);
    sim.set_controller(&master);
    EXPECT_EQ(sim.run_for(seconds), Status::kOk);
    EXPECT_GT(master.tpdos_, 1000u);
    for (const std::string& b : sim.bus_names()) {
      r.digest[b] = sim.log_digest(b);
      r.lines[b] = sim.log_lines(b);
    }
    r.rtf = sim.stats().real_time_factor();
  }
  if (!log_dir.empty()) {
    for (const auto& [b, n] : r.lines) {
      (void)n;
      std::ifstream in(fs::path(log_dir) / (b + ".log"));
      std::stringstream text;
      text << in.rdbuf();
      r.files[b] = text.str();
    }
  }
  return r;
}

TEST(SimLockstep, SameScenarioAndSeedGiveIdenticalBusLogs) {
  const Scenario s = load_scenario(kDir + "/pick-box-faults.json");  // noise, frame loss, delays
  const fs::path tmp = fs::temp_directory_path() / ("gk_sim_det_" + std::to_string(::getpid()));
  const RunResult a = run(s, 1.5, std::nullopt, (tmp / "a").string());
  const RunResult b = run(s, 1.5, std::nullopt, (tmp / "b").string());
  for (const char* bus : {"arm", "tool"}) {
    EXPECT_GT(a.lines.at(bus), 1000u) << bus;
    EXPECT_EQ(a.digest.at(bus), b.digest.at(bus)) << bus;
    EXPECT_EQ(a.lines.at(bus), b.lines.at(bus)) << bus;
    EXPECT_EQ(a.files.at(bus), b.files.at(bus)) << bus;
    EXPECT_EQ(a.files.at(bus).size() > 0, true);
  }
  // The files are candump -L logs with virtual time.
  std::istringstream lines(a.files.at("arm"));
  std::string first;
  std::getline(lines, first);
  proto::LogLine parsed;
  ASSERT_EQ(proto::parse_log_line(first, parsed), Status::kOk) << first;
  EXPECT_STREQ(parsed.iface, "arm");
  EXPECT_EQ(parsed.frame.id, 0x703u);  // node 3's boot-up comes first
  EXPECT_LT(parsed.frame.timestamp_ns, ms(1));
  // Another seed changes the noise and the dropped frames.
  const RunResult c = run(s, 1.5, 99, std::string());
  EXPECT_NE(a.digest.at("arm"), c.digest.at("arm"));
  EXPECT_NE(a.digest.at("tool"), c.digest.at("tool"));
  EXPECT_GT(a.rtf, 0.0);
  fs::remove_all(tmp);
}

TEST(SimLockstep, TickOrderControllerThenDevicesThenPlant) {
  Simulator sim(test::base_scenario(ToolKind::kGripper));
  hal::inproc::InprocEndpoint& ep = sim.attach("arm", "fw");
  struct Probe final : LockstepController {
    Simulator* sim = nullptr;
    hal::CanBus* bus = nullptr;
    std::vector<std::pair<std::uint64_t, TimeNs>> ticks;
    std::uint64_t sent_at = 0, answered_at = 0;
    void tick(const Tick& t) override {
      EXPECT_EQ(t.now_ns, sim->now());
      EXPECT_EQ(t.period_ns, ms(1));
      ticks.emplace_back(t.index, t.now_ns);
      hal::CanFrame f;
      while (bus->receive(f) == Status::kOk) {
        if (f.id == 0x583 && answered_at == 0) answered_at = t.index;
      }
      if (t.index == 10) {
        (void)bus->send(*co::sdo_upload(3, co::object::kDeviceType, 0), hal::kNoDeadline);
        sent_at = t.index;
      }
    }
  } probe;
  probe.sim = &sim;
  probe.bus = &ep;
  sim.set_controller(&probe);
  sim.run_until(ms(20));
  ASSERT_EQ(probe.ticks.size(), 20u);
  EXPECT_EQ(probe.ticks[7].first, 7u);
  EXPECT_EQ(probe.ticks[7].second, ms(7));
  // Request queued at tick 10 -> on the wire -> the drive answers in tick 11 -> seen at tick 12.
  EXPECT_EQ(probe.answered_at, probe.sent_at + 2);
  EXPECT_EQ(sim.ticks(), 20u);
  EXPECT_EQ(sim.now(), ms(20));
  EXPECT_NEAR(sim.plant().time(), 0.020, 1e-12);

  // A command sent between ticks is acted on by the device in the next tick.
  (void)ep.send(co::encode_nmt(co::NmtCommand::kStart, 5), hal::kNoDeadline);
  EXPECT_EQ(sim.drive_for_node(5)->nmt_state(), co::NmtState::kPreOperational);
  sim.step();
  EXPECT_EQ(sim.drive_for_node(5)->nmt_state(), co::NmtState::kOperational);
}

TEST(SimLockstep, ScenarioFaultsReachTheBusesAndDevices) {
  Scenario s = test::base_scenario(ToolKind::kGripper);
  std::string error;
  for (const char* spec : {"busoff:tool.ft@0.1:0.1", "estop@0.3", "silent:arm.4@0"}) {
    FaultEvent ev;
    ASSERT_TRUE(parse_fault(spec, ev, error)) << error;
    s.faults.push_back(ev);
  }
  Simulator sim(s);
  test::Master tool(sim, "tool");
  test::Master arm(sim, "arm");
  tool.step(50);
  tool.send(ft::encode_read_gauges());
  tool.step(3);
  EXPECT_EQ(tool.count([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kGauges1; }), 1u);
  arm.drain();
  EXPECT_EQ(arm.count(test::id_is(0x704)), 0u) << "node 4 is silent: not even its boot-up";
  EXPECT_EQ(arm.count(test::id_is(0x703)), 1u);
  tool.step(60);  // bus-off at 0.1 s
  const std::size_t from = tool.mark();
  tool.send(ft::encode_read_gauges());
  tool.step(3);
  EXPECT_EQ(tool.count([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kGauges1; }, from),
            0u);
  EXPECT_EQ(sim.ft()->port().error_state().state, hal::BusErrorState::kBusOff);
  tool.step(100);  // held until 0.2 s, then restarted
  EXPECT_EQ(sim.ft()->port().error_state().state, hal::BusErrorState::kErrorActive);
  const std::size_t back = tool.mark();
  tool.send(ft::encode_read_gauges());
  tool.step(3);
  EXPECT_EQ(tool.count([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kGauges1; }, back),
            1u);
  tool.step(100);  // emergency stop at 0.3 s
  arm.drain();
  EXPECT_EQ(sim.drive_for_node(3)->state(), ds::State::kFault);
  EXPECT_EQ(sim.drive_for_node(3)->last_error_code(), co::emcy_code::kExternal);
  EXPECT_EQ(sim.gripper()->error(), smp::error::kEmergencyStop);
  const auto emcy = arm.matching(test::id_is(0x083));
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(co::decode_emcy(emcy[0])->error_code, co::emcy_code::kExternal);
}

TEST(SimLockstep, ConfigurationErrorsAreOneLineSimErrors) {
  Scenario s = test::base_scenario(ToolKind::kGripper);
  FaultEvent ev;
  std::string error;
  ASSERT_TRUE(parse_fault("drop:arm.42@0", ev, error));
  s.faults.push_back(ev);
  Simulator sim(s);
  try {
    sim.step();
    FAIL() << "unknown fault target accepted";
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("no endpoint '42' on bus arm"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim.attach("can9"), SimError);
  SimulatorOptions bad;
  bad.bus_uris["arm"] = "socketcan://vcan0";  // no kernel CAN here, or no such interface
  EXPECT_THROW(Simulator(test::base_scenario(ToolKind::kGripper), bad), SimError);
  bad.bus_uris = {{"wheel", "inproc"}};
  EXPECT_THROW(Simulator(test::base_scenario(ToolKind::kGripper), bad), SimError);
  Scenario broken = test::base_scenario(ToolKind::kGripper);
  broken.plant.gripper.max_current_a = -1;
  EXPECT_THROW(Simulator{broken}, SimError);
}

TEST(SimLockstep, EveryShippedScenarioBuildsAndSteps) {
  for (const ScenarioInfo& info : list_scenarios(kDir)) {
    SCOPED_TRACE(info.name);
    Simulator sim(load_scenario_file(info.path));
    EXPECT_EQ(sim.run_for(0.02), Status::kOk);
    EXPECT_EQ(sim.drives().size(), 6u);
    EXPECT_EQ(sim.hand() != nullptr, sim.scenario().plant.tool == ToolKind::kHand);
    EXPECT_EQ(sim.gripper() != nullptr, sim.scenario().plant.tool == ToolKind::kGripper);
    EXPECT_NE(sim.ft(), nullptr);
    EXPECT_EQ(sim.log_lines("arm"), 6u) << "six boot-up messages";
  }
}

}  // namespace
}  // namespace gk::sim
