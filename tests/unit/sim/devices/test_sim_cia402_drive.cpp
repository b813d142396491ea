// CiA 301/402 conformance of the emulated drives (sim/devices/cia402_drive), driven by a scripted
// master that uses only hal/protocol encoders and decoders.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "hal/protocol/cia301.hpp"
#include "hal/protocol/cia402.hpp"
#include "tests/unit/sim/devices/sim_master.hpp"

namespace gk::sim::test {
namespace {

namespace co = proto::canopen;
namespace ds = proto::cia402;

constexpr int kSyncTicks = 4;  // 250 Hz

class ArmMaster : public Master {
 public:
  using Master::Master;

  // One expedited SDO exchange; the decoded response (or nullopt after 50 ms).
  std::optional<co::Sdo> sdo(const hal::CanFrame& request, std::uint8_t node) {
    send(request);
    const auto r = wait_for(id_is(co::cob_id(co::Function::kSdoTx, node)), 50);
    if (!r) return std::nullopt;
    const Expected<co::Sdo> s = co::decode_sdo(*r);
    if (!s) return std::nullopt;
    return *s;
  }
  std::optional<co::Sdo> write(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                               std::uint8_t size) {
    return sdo(*co::sdo_download(node, index, sub, value, size), node);
  }
  std::optional<co::Sdo> read(std::uint8_t node, std::uint16_t index, std::uint8_t sub) {
    return sdo(*co::sdo_upload(node, index, sub), node);
  }
  void nmt(co::NmtCommand c, std::uint8_t node) {
    send(co::encode_nmt(c, node));
    step(2);
  }
  // One SYNC cycle: RPDO1 (controlword + target) to each node, SYNC, then the rest of the period.
  // Returns the TPDO1 of each node received in this cycle.
  std::map<std::uint8_t, ds::Tpdo1> cycle(
      const std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>>& cmd) {
    for (const auto& [node, c] : cmd) send(ds::encode_rpdo1_counts(node, c.first, c.second));
    send(co::encode_sync());
    const std::size_t from = mark();
    step(kSyncTicks);
    std::map<std::uint8_t, ds::Tpdo1> out;
    for (const hal::CanFrame& f : matching(
             [](const hal::CanFrame& fr) { return co::classify_cob_id(fr.id).kind == co::CobKind::kTpdo1; },
             from)) {
      const Expected<ds::Tpdo1> t = ds::decode_tpdo1(f);
      if (t) {
        out[t->node] = *t;
        counts_[t->node] = *ds::pdo1_position_counts(f);
      }
    }
    return out;
  }
  std::int32_t counts(std::uint8_t node) const { return counts_.at(node); }

  // NMT start, CSP mode, then 0x06 / 0x07 / 0x0F with the target held at the actual position.
  void bring_up(const std::vector<std::uint8_t>& nodes) {
    for (std::uint8_t n : nodes) {
      nmt(co::NmtCommand::kStart, n);
      const auto r = write(n, ds::object::kModesOfOperation, 0, 8, 1);
      ASSERT_TRUE(r.has_value());
      ASSERT_EQ(r->kind, co::SdoKind::kDownloadResponse);
    }
    std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd;
    for (std::uint8_t n : nodes) cmd[n] = {0x00, 0};
    auto t = cycle(cmd);  // learn the positions
    for (const std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x07}, std::uint16_t{0x0F}}) {
      for (std::uint8_t n : nodes) cmd[n] = {cw, counts(n)};
      t = cycle(cmd);
    }
    t = cycle(cmd);
    for (std::uint8_t n : nodes) {
      ASSERT_EQ(ds::decode_state(t.at(n).statusword), ds::State::kOperationEnabled) << "node " << int(n);
    }
  }

 private:
  std::map<std::uint8_t, std::int32_t> counts_;
};

std::size_t count_heartbeats(const Master& m, std::uint8_t node, co::NmtState state, std::size_t from = 0) {
  return m.count(
      [&](const hal::CanFrame& f) {
        const auto hb = co::decode_heartbeat(f);
        return f.id == co::cob_id(co::Function::kNmtErrorControl, node) && hb && hb->state == state;
      },
      from);
}

std::optional<co::Emcy> last_emcy(const Master& m, std::uint8_t node, std::size_t from) {
  std::optional<co::Emcy> out;
  for (const hal::CanFrame& f : m.matching(id_is(co::cob_id(co::Function::kEmcy, node)), from)) {
    const auto e = co::decode_emcy(f);
    if (e) out = *e;
  }
  return out;
}

TEST(SimCia402Drive, BootUpHeartbeatAndNmtStates) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);
  for (std::uint8_t n = 3; n <= 8; ++n)
    EXPECT_EQ(count_heartbeats(m, n, co::NmtState::kBootUp), 1u) << int(n);
  m.step(300);  // heartbeats every 100 ms in pre-operational
  EXPECT_EQ(count_heartbeats(m, 3, co::NmtState::kPreOperational), 3u);

  m.nmt(co::NmtCommand::kStart, 3);
  std::size_t from = m.mark();
  m.step(101);
  EXPECT_EQ(count_heartbeats(m, 3, co::NmtState::kOperational, from), 1u);
  EXPECT_EQ(count_heartbeats(m, 4, co::NmtState::kPreOperational, from), 1u);
  EXPECT_EQ(sim.drive_for_node(3)->nmt_state(), co::NmtState::kOperational);

  m.nmt(co::NmtCommand::kStop, 0);  // broadcast
  from = m.mark();
  m.step(101);
  EXPECT_EQ(count_heartbeats(m, 3, co::NmtState::kStopped, from), 1u);
  EXPECT_EQ(count_heartbeats(m, 8, co::NmtState::kStopped, from), 1u);
  EXPECT_FALSE(m.read(3, ds::object::kStatusword, 0).has_value()) << "no SDO while stopped";

  m.nmt(co::NmtCommand::kEnterPreOperational, 3);
  ASSERT_TRUE(m.read(3, ds::object::kStatusword, 0).has_value());
  ASSERT_TRUE(m.write(3, ds::object::kModesOfOperation, 0, 8, 1).has_value());
  EXPECT_EQ(m.read(3, ds::object::kModesOfOperationDisplay, 0)->data, 8u);

  // Reset node: a new boot-up and the application objects back to their defaults.
  from = m.mark();
  m.nmt(co::NmtCommand::kResetNode, 3);
  EXPECT_EQ(count_heartbeats(m, 3, co::NmtState::kBootUp, from), 1u);
  EXPECT_EQ(m.read(3, ds::object::kModesOfOperationDisplay, 0)->data, 0u);
  // Reset communication: boot-up again, 0x1017 back to its default, the mode kept.
  ASSERT_EQ(m.write(3, co::object::kProducerHeartbeatTime, 0, 50, 2)->kind, co::SdoKind::kDownloadResponse);
  ASSERT_TRUE(m.write(3, ds::object::kModesOfOperation, 0, 8, 1).has_value());
  from = m.mark();
  m.nmt(co::NmtCommand::kResetCommunication, 3);
  EXPECT_EQ(count_heartbeats(m, 3, co::NmtState::kBootUp, from), 1u);
  EXPECT_EQ(m.read(3, co::object::kProducerHeartbeatTime, 0)->data, 100u);
  EXPECT_EQ(m.read(3, ds::object::kModesOfOperationDisplay, 0)->data, 8u);
}

TEST(SimCia402Drive, SdoServerAnswersAndAborts) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);  // pre-operational: SDO works without NMT start
  auto r = m.read(4, co::object::kDeviceType, 0);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->kind, co::SdoKind::kUploadResponse);
  EXPECT_EQ(r->size, 4);
  EXPECT_EQ(r->data, 0x00020192u);
  EXPECT_EQ(m.read(4, co::object::kIdentity, 0)->data, 4u);
  EXPECT_EQ(m.read(4, co::object::kIdentity, 4)->data, 1004u);
  EXPECT_EQ(ds::decode_state(static_cast<std::uint16_t>(m.read(4, ds::object::kStatusword, 0)->data)),
            ds::State::kSwitchOnDisabled);
  EXPECT_EQ(m.read(4, co::object::kTpdoMapping, 1)->data, ds::kMapStatusword);

  const auto abort_code = [](const std::optional<co::Sdo>& s) -> std::uint32_t {
    return s && s->kind == co::SdoKind::kAbort ? s->data : 0u;
  };
  EXPECT_EQ(abort_code(m.read(4, 0x2000, 0)), co::sdo_abort::kNoObject);
  EXPECT_EQ(abort_code(m.write(4, 0x2000, 0, 1, 4)), co::sdo_abort::kNoObject);
  EXPECT_EQ(abort_code(m.read(4, co::object::kIdentity, 7)), co::sdo_abort::kNoSubIndex);
  EXPECT_EQ(abort_code(m.write(4, ds::object::kStatusword, 0, 0, 2)), co::sdo_abort::kReadOnly);
  EXPECT_EQ(abort_code(m.write(4, co::object::kDeviceType, 0, 0, 4)), co::sdo_abort::kReadOnly);
  EXPECT_EQ(abort_code(m.write(4, ds::object::kModesOfOperation, 0, 8, 2)), co::sdo_abort::kLengthMismatch);
  EXPECT_EQ(abort_code(m.write(4, ds::object::kModesOfOperation, 0, 3, 1)), co::sdo_abort::kInvalidValue);
  EXPECT_EQ(abort_code(m.write(4, co::object::kTpdoMapping, 1, 0x60770010, 4)), co::sdo_abort::kNotMappable);
  EXPECT_EQ(m.write(4, co::object::kTpdoMapping, 1, ds::kMapStatusword, 4)->kind,
            co::SdoKind::kDownloadResponse);
  // A segmented download is not supported by this server.
  hal::CanFrame seg = *co::sdo_download(4, 0x1008, 0, 0, 4);
  seg.data[0] = 0x21;
  EXPECT_EQ(abort_code(m.sdo(seg, 4)), co::sdo_abort::kInvalidCommand);
  // A short SDO frame is not answered, only counted.
  const std::uint32_t malformed = sim.drive_for_node(4)->counters().rx_malformed;
  hal::CanFrame short_frame = *co::sdo_upload(4, ds::object::kStatusword, 0);
  short_frame.len = 4;
  EXPECT_FALSE(m.sdo(short_frame, 4).has_value());
  EXPECT_EQ(sim.drive_for_node(4)->counters().rx_malformed, malformed + 1);
  // No node 9 on this bus.
  EXPECT_FALSE(m.read(9, co::object::kDeviceType, 0).has_value());

  // 0x1017 changes the heartbeat period at once.
  ASSERT_EQ(m.write(4, co::object::kProducerHeartbeatTime, 0, 20, 2)->kind, co::SdoKind::kDownloadResponse);
  const std::size_t from = m.mark();
  m.step(200);
  const std::size_t beats = count_heartbeats(m, 4, co::NmtState::kPreOperational, from);
  EXPECT_GE(beats, 9u);
  EXPECT_LE(beats, 11u);
}

TEST(SimCia402Drive, StateMachineWalksAndPositionFollowsTargets) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);
  m.nmt(co::NmtCommand::kStart, 0);
  for (std::uint8_t n = 3; n <= 8; ++n) {
    const auto r = m.write(n, ds::object::kModesOfOperation, 0, 8, 1);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->kind, co::SdoKind::kDownloadResponse);
    EXPECT_EQ(r->index, ds::object::kModesOfOperation);
  }
  EXPECT_EQ(m.read(5, ds::object::kModesOfOperationDisplay, 0)->data, 8u);

  std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd;
  for (std::uint8_t n = 3; n <= 8; ++n) cmd[n] = {0x00, 0};
  auto t = m.cycle(cmd);
  ASSERT_EQ(t.size(), 6u) << "one TPDO1 per node and SYNC";
  for (auto& [n, tp] : t) EXPECT_EQ(ds::decode_state(tp.statusword), ds::State::kSwitchOnDisabled) << int(n);
  const struct {
    std::uint16_t cw;
    ds::State state;
  } walk[] = {{0x06, ds::State::kReadyToSwitchOn},
              {0x07, ds::State::kSwitchedOn},
              {0x0F, ds::State::kOperationEnabled}};
  for (const auto& w : walk) {
    for (std::uint8_t n = 3; n <= 8; ++n) cmd[n] = {w.cw, m.counts(n)};
    t = m.cycle(cmd);
    for (auto& [n, tp] : t) {
      EXPECT_EQ(ds::decode_state(tp.statusword), w.state) << "node " << int(n) << " cw " << w.cw;
      EXPECT_TRUE(tp.statusword & ds::sw::kVoltageEnabled);
      EXPECT_TRUE(tp.statusword & ds::sw::kRemote);
    }
  }
  EXPECT_TRUE(t.at(3).statusword & ds::sw::kFollowsTarget);

  // Ramp joint 2 (node 4, shoulder) by +0.2 rad and joint 6 (node 8, wrist) by -0.3 rad in 1 s.
  std::map<std::uint8_t, std::int32_t> start;
  for (std::uint8_t n = 3; n <= 8; ++n) start[n] = m.counts(n);
  const std::map<std::uint8_t, double> delta = {{4, 0.2}, {8, -0.3}};
  double worst_tracking = 0.0;
  const int ramp_cycles = 250;
  for (int k = 1; k <= ramp_cycles + 100; ++k) {
    const double s = std::min(1.0, static_cast<double>(k) / ramp_cycles);
    for (std::uint8_t n = 3; n <= 8; ++n) {
      const double d = delta.count(n) ? delta.at(n) * s : 0.0;
      cmd[n] = {0x0F, start[n] + static_cast<std::int32_t>(std::lround(d * ds::kCountsPerRadian))};
    }
    const std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> sent = cmd;
    t = m.cycle(cmd);
    for (std::uint8_t n : {std::uint8_t{4}, std::uint8_t{8}}) {
      ASSERT_EQ(ds::decode_state(t.at(n).statusword), ds::State::kOperationEnabled);
      const double err = std::fabs(ds::counts_to_rad(sent.at(n).second - m.counts(n)));
      worst_tracking = std::max(worst_tracking, err);
    }
  }
  EXPECT_LT(worst_tracking, 0.02) << "tracking error during the ramp (rad)";
  for (std::uint8_t n = 3; n <= 8; ++n) {
    const double err = ds::counts_to_rad(cmd[n].second - m.counts(n));
    EXPECT_NEAR(err, 0.0, 0.002) << "node " << int(n);
  }
  EXPECT_NEAR(sim.plant().joint_position(1) - ds::counts_to_rad(start[4]), 0.2, 0.002);
  EXPECT_NEAR(sim.plant().joint_position(5) - ds::counts_to_rad(start[8]), -0.3, 0.002);
  EXPECT_TRUE(t.at(4).statusword & ds::sw::kTargetReached);
  // The position actual object agrees with the PDO.
  const auto pos = m.read(8, ds::object::kPositionActual, 0);
  ASSERT_TRUE(pos.has_value());
  EXPECT_NEAR(co::sdo_value_signed(pos->data, 4), m.counts(8), 60);
}

TEST(SimCia402Drive, FollowingErrorFaultsAndFaultResetRecovers) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);
  m.bring_up({6});
  const std::int32_t here = m.counts(6);
  const std::size_t from = m.mark();
  std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd{
      {6, {0x0F, here + 60000}}};  // +1.05 rad at once
  bool fault = false;
  for (int k = 0; k < 50 && !fault; ++k)
    fault = ds::decode_state(m.cycle(cmd).at(6).statusword) == ds::State::kFault;
  ASSERT_TRUE(fault);
  const auto e = last_emcy(m, 6, from);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->error_code, co::emcy_code::kFollowingError);
  EXPECT_TRUE(e->error_register & co::error_register::kGeneric);
  EXPECT_EQ(m.read(6, ds::object::kErrorCode, 0)->data, co::emcy_code::kFollowingError);
  // Held by the brake in fault: it stops the joint and then keeps it there.
  m.step(60);
  auto t = m.cycle(cmd);
  EXPECT_LT(std::fabs(sim.plant().joint_velocity(3)), 0.05);
  const std::int32_t held = m.counts(6);
  m.step(100);
  t = m.cycle(cmd);
  EXPECT_NEAR(m.counts(6), held, 120);
  // Bit 7 held high does nothing more; its rising edge resets the fault.
  const std::size_t before_reset = m.mark();
  cmd[6] = {0x80, m.counts(6)};
  t = m.cycle(cmd);
  EXPECT_EQ(ds::decode_state(t.at(6).statusword), ds::State::kSwitchOnDisabled);
  const auto cleared = last_emcy(m, 6, before_reset);
  ASSERT_TRUE(cleared.has_value());
  EXPECT_EQ(cleared->error_code, co::emcy_code::kNoError);
  EXPECT_EQ(m.read(6, co::object::kErrorRegister, 0)->data, 0u);
  // Back to OperationEnabled and following again.
  for (const std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x0F}}) {
    cmd[6] = {cw, m.counts(6)};
    t = m.cycle(cmd);
  }
  EXPECT_EQ(ds::decode_state(t.at(6).statusword), ds::State::kOperationEnabled);
}

TEST(SimCia402Drive, TorqueSaturationForTooLongFaults) {
  Scenario s = base_scenario(ToolKind::kGripper);
  s.drive.saturation_fault_time_s = 0.03;
  Simulator sim(s);
  ArmMaster m(sim, "arm");
  m.step(2);
  m.bring_up({4});
  ASSERT_EQ(m.write(4, ds::object::kFollowingErrorWindow, 0, 0xFFFFFFFFu, 4)->kind,
            co::SdoKind::kDownloadResponse);
  const std::size_t from = m.mark();
  std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd{{4, {0x0F, m.counts(4) - 57296}}};
  bool fault = false;
  bool limit_flag = false;
  for (int k = 0; k < 60 && !fault; ++k) {
    const auto t = m.cycle(cmd);
    limit_flag = limit_flag || (t.at(4).statusword & ds::sw::kInternalLimit) != 0;
    fault = ds::decode_state(t.at(4).statusword) == ds::State::kFault;
  }
  ASSERT_TRUE(fault);
  EXPECT_TRUE(limit_flag) << "internal limit bit while saturated";
  const auto e = last_emcy(m, 4, from);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->error_code, co::emcy_code::kContinuousOverCurrent);
  EXPECT_TRUE(e->error_register & co::error_register::kCurrent);
}

TEST(SimCia402Drive, QuickStopRampsDownThenDisablesOrStays) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);
  m.bring_up({8});
  // Move at 1 rad/s, then quick stop (option 2): QuickStopActive, then SwitchOnDisabled at standstill.
  std::int32_t target = m.counts(8);
  std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd;
  for (int k = 0; k < 100; ++k) {
    target += 229;  // 0.004 rad per 4 ms
    cmd[8] = {0x0F, target};
    m.cycle(cmd);
  }
  EXPECT_GT(std::fabs(sim.plant().joint_velocity(5)), 0.8);
  cmd[8] = {0x02, target};
  std::vector<ds::State> states;
  for (int k = 0; k < 40; ++k) states.push_back(ds::decode_state(m.cycle(cmd).at(8).statusword));
  EXPECT_EQ(states.front(), ds::State::kQuickStopActive);
  EXPECT_EQ(states.back(), ds::State::kSwitchOnDisabled);
  EXPECT_LT(std::fabs(sim.plant().joint_velocity(5)), 0.01);

  // Option 6: stay in QuickStopActive; EnableOperation resumes.
  ASSERT_EQ(m.write(8, ds::object::kQuickStopOptionCode, 0, 6, 2)->kind, co::SdoKind::kDownloadResponse);
  for (const std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x0F}}) {
    cmd[8] = {cw, m.counts(8)};
    m.cycle(cmd);
  }
  target = m.counts(8);
  for (int k = 0; k < 50; ++k) {
    target -= 229;
    cmd[8] = {0x0F, target};
    m.cycle(cmd);
  }
  cmd[8] = {0x02, target};
  ds::State st = ds::State::kUnknown;
  for (int k = 0; k < 60; ++k) st = ds::decode_state(m.cycle(cmd).at(8).statusword);
  EXPECT_EQ(st, ds::State::kQuickStopActive);
  EXPECT_LT(std::fabs(sim.plant().joint_velocity(5)), 0.01);
  cmd[8] = {0x0F, m.counts(8)};
  m.cycle(cmd);
  EXPECT_EQ(ds::decode_state(m.cycle(cmd).at(8).statusword), ds::State::kOperationEnabled);
}

TEST(SimCia402Drive, MalformedAndUnexpectedFramesAreHandledLikeADrive) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);
  // RPDO and SYNC in pre-operational: ignored (no TPDO).
  std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd{{3, {0x06, 0}}};
  EXPECT_TRUE(m.cycle(cmd).empty());
  EXPECT_GT(sim.drive_for_node(3)->counters().rx_unexpected, 0u);
  m.nmt(co::NmtCommand::kStart, 3);
  // A too short RPDO: EMCY 0x8210, not applied.
  const std::size_t from = m.mark();
  hal::CanFrame shorty = *ds::encode_rpdo1_counts(3, 0x06, 0);
  shorty.len = 3;
  m.send(shorty);
  m.send(co::encode_sync());
  m.step(kSyncTicks);
  const auto e = last_emcy(m, 3, from);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->error_code, co::emcy_code::kPdoLengthError);
  EXPECT_EQ(sim.drive_for_node(3)->state(), ds::State::kSwitchOnDisabled);
  // A malformed NMT frame is counted and ignored.
  hal::CanFrame nmt = co::encode_nmt(co::NmtCommand::kStop, 3);
  nmt.len = 1;
  m.send(nmt);
  m.step(2);
  EXPECT_EQ(sim.drive_for_node(3)->nmt_state(), co::NmtState::kOperational);
  EXPECT_GT(sim.drive_for_node(3)->counters().rx_malformed, 0u);
}

TEST(SimCia402Drive, ProfilePositionModeWithSetPointHandshake) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);
  const std::uint8_t n = 7;
  m.nmt(co::NmtCommand::kStart, n);
  ASSERT_EQ(m.write(n, ds::object::kModesOfOperation, 0, 1, 1)->kind, co::SdoKind::kDownloadResponse);
  ASSERT_EQ(m.write(n, ds::object::kProfileVelocity, 0, 57296, 4)->kind,
            co::SdoKind::kDownloadResponse);  // 1 rad/s
  std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd{{n, {0x00, 0}}};
  m.cycle(cmd);
  const std::int32_t start = m.counts(n);
  for (const std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x07}, std::uint16_t{0x0F}}) {
    cmd[n] = {cw, start};
    m.cycle(cmd);
  }
  cmd[n] = {0x0F, start};
  auto t = m.cycle(cmd);
  ASSERT_EQ(ds::decode_state(t.at(n).statusword), ds::State::kOperationEnabled);
  EXPECT_FALSE(t.at(n).statusword & ds::sw::kSetPointAcknowledge);
  // New set-point: +0.5 rad, acknowledged while bit 4 is high.
  const std::int32_t goal = start + 28648;
  cmd[n] = {0x1F, goal};
  t = m.cycle(cmd);
  EXPECT_TRUE(t.at(n).statusword & ds::sw::kSetPointAcknowledge);
  EXPECT_FALSE(t.at(n).statusword & ds::sw::kTargetReached);
  cmd[n] = {0x0F, goal};
  t = m.cycle(cmd);
  EXPECT_FALSE(t.at(n).statusword & ds::sw::kSetPointAcknowledge);
  double peak = 0.0;
  bool reached = false;
  for (int k = 0; k < 300 && !reached; ++k) {
    t = m.cycle(cmd);
    peak = std::max(peak, std::fabs(sim.plant().joint_velocity(4)));
    reached = (t.at(n).statusword & ds::sw::kTargetReached) != 0;
  }
  ASSERT_TRUE(reached);
  EXPECT_NEAR(m.counts(n), goal, 60);
  EXPECT_LT(peak, 1.1) << "profile velocity 1 rad/s";
  EXPECT_GT(peak, 0.8);
  EXPECT_LT(gk::to_seconds(sim.now()), 2.0);
  // Relative set-point (bit 6): -0.2 rad from the last target.
  cmd[n] = {0x5F, -11459};
  m.cycle(cmd);
  cmd[n] = {0x4F, -11459};
  reached = false;
  for (int k = 0; k < 300 && !reached; ++k) {
    t = m.cycle(cmd);
    reached = (t.at(n).statusword & ds::sw::kTargetReached) != 0;
  }
  ASSERT_TRUE(reached);
  EXPECT_NEAR(m.counts(n), goal - 11459, 60);
}

TEST(SimCia402Drive, ConsumerHeartbeatLossAbortsTheConnection) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  ArmMaster m(sim, "arm");
  m.step(2);
  ASSERT_EQ(
      m.write(3, co::object::kConsumerHeartbeatTime, 1, co::consumer_heartbeat_entry(127, 100), 4)->kind,
      co::SdoKind::kDownloadResponse);
  m.bring_up({3});
  std::map<std::uint8_t, std::pair<std::uint16_t, std::int32_t>> cmd{{3, {0x0F, m.counts(3)}}};
  for (int k = 0; k < 100; ++k) {  // master heartbeat every 40 ms
    if (k % 10 == 0) m.send(*co::encode_heartbeat(127, co::NmtState::kOperational));
    m.cycle(cmd);
  }
  EXPECT_EQ(sim.drive_for_node(3)->state(), ds::State::kOperationEnabled);
  const std::size_t from = m.mark();
  for (int k = 0; k < 40; ++k) m.cycle(cmd);  // the master's heartbeat stops
  EXPECT_EQ(sim.drive_for_node(3)->state(), ds::State::kFault);
  const auto emcys = m.matching(id_is(co::cob_id(co::Function::kEmcy, 3)), from);
  ASSERT_FALSE(emcys.empty());
  EXPECT_EQ(co::decode_emcy(emcys.front())->error_code, co::emcy_code::kHeartbeatError);
}

TEST(SimCia402Drive, ReportsRecoveryFromBusOff) {
  Scenario s = base_scenario(ToolKind::kGripper);
  FaultEvent ev;
  std::string error;
  ASSERT_TRUE(parse_fault("busoff:arm.5@0.05:0.02", ev, error)) << error;
  s.faults.push_back(ev);
  Simulator sim(s);
  ArmMaster m(sim, "arm");
  m.step(60);
  EXPECT_EQ(sim.drive_for_node(5)->port().error_state().state, hal::BusErrorState::kBusOff);
  m.step(30);
  const auto e = last_emcy(m, 5, 0);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->error_code, co::emcy_code::kRecoveredFromBusOff);
}

}  // namespace
}  // namespace gk::sim::test
