// Lockstep HIL of the authenticated host link (docs/can-protocol.md, host link security) and of the host
// watchdog, with the real firmware and the cell's parameters (config/firmware/sim-cell.json: its own key,
// host.watchdog_ms 500 by default):
//  - the host -> firmware frames of a whole pick, recorded off the bus and replayed at their times into
//    a new boot (another seed, so another boot nonce): nothing is accepted, every message is counted as
//    of the wrong session, nothing moves; replayed into the same boot nonce they would be obeyed (the
//    control that shows the replay reaches the firmware whole);
//  - the host falls silent mid-lift (its application stops sending; ISO-TP flow control still answers):
//    the host watchdog latches, the FaultReport reaches the host, the arm holds, the gripper keeps the box
//    up; the host comes back and a Reset clears it;
//  - the normal pick: stable, Heartbeats flowing, no refusals, no fault.
// Every run is 10,000+ ticks with the allocation guard armed in every firmware tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "hal/backends/inproc/inproc_bus.hpp"
#include "hal/protocol/host_link.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

namespace hl = proto::host_link;

constexpr double kLiftS = 5.9;  // pick-box with the cell config: lift runs from ~5.68 s to ~6.2 s

bool has_fault(const sim::HilResult& r, fw::FaultCode code, hal::DeviceId device) {
  return std::any_of(r.faults.begin(), r.faults.end(), [&](const sim::HilFault& f) {
    return (f.code >> 8) == static_cast<std::uint16_t>(code) && f.device == device;
  });
}

struct RecordedFrame {
  TimeNs t_ns;
  hal::CanFrame frame;
};

// Every host -> firmware frame of one pick-box run (seed 1), with its time.
struct Recording {
  std::vector<RecordedFrame> frames;
  std::uint64_t commands = 0;  // messages the host sent
  std::uint32_t session = 0;
};

Recording record_pick() {
  Rig rig("pick-box", {}, 10.0, true, 1);
  hal::inproc::InprocEndpoint& tap = rig.sim().attach("host", "recorder");
  Recording rec;
  hal::CanFrame f;
  auto drain = [&] {
    while (tap.receive(f) == Status::kOk) {
      if (f.id == hl::kHostToFirmwareId) rec.frames.push_back({rig.sim().now(), f});
    }
  };
  rig.run_until([&] {
    drain();
    return false;
  });
  const sim::HilResult r = rig.session->result();
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kStable) << "the recorded run itself";
  rec.commands = rig.session->host().counters().commands_sent;
  rec.session = rig.session->host().session();
  return rec;
}

struct ReplayOutcome {
  hal::HostLinkAuth auth;
  std::uint32_t accepted = 0;  // commands queued by the endpoint
  std::uint32_t heartbeats = 0;
  std::uint32_t session = 0;
  double object_rise_m = 0.0;
  bool moved_normal = false;  // the supervisor ever allowed motion
  fw::SequencerPhase last_phase = fw::SequencerPhase::kIdle;
};

// A new boot (seed `seed`) whose own host stays silent; the recorded frames go onto the host bus at their
// recorded times from an attacker's endpoint.
ReplayOutcome replay_into(const Recording& rec, std::uint64_t seed) {
  Rig rig("pick-box", {}, 10.0, false, seed);
  rig.session->host().set_muted(true);
  hal::inproc::InprocEndpoint& attacker = rig.sim().attach("host", "attacker");
  const double z0 = rig.object_z("box");
  std::size_t next = 0;
  ReplayOutcome out;
  rig.run_until([&] {
    while (next < rec.frames.size() && rec.frames[next].t_ns <= rig.sim().now()) {
      EXPECT_EQ(attacker.send(rec.frames[next].frame, hal::kNoDeadline), Status::kOk);
      ++next;
    }
    out.moved_normal = out.moved_normal || rig.fw().topics().safety.latest().allow_motion;
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  EXPECT_EQ(next, rec.frames.size());
  const hal::HostLinkEndpoint& link = rig.fw().host_endpoint();
  out.auth = link.auth();
  out.accepted = link.counters().rx_messages;
  out.heartbeats = link.counters().heartbeats;
  out.session = out.auth.session;
  out.object_rise_m = rig.object_z("box") - z0;
  out.last_phase = rig.phase();
  return out;
}

TEST(HilHostLink, RecordedSessionReplayedIntoANewBootIsRefused) {
  const Recording rec = record_pick();
  ASSERT_GT(rec.frames.size(), 100u);
  ASSERT_GT(rec.commands, 50u);  // Reset, GraspCommand and ~100 Heartbeats

  const ReplayOutcome other = replay_into(rec, 2);
  std::printf(
      "replay into a new boot: %zu frames, %llu messages recorded under session %08x; new session %08x: "
      "accepted %u, heartbeats %u, wrong session %u, stale %u, bad MAC %u, rise %.4f m\n",
      rec.frames.size(), static_cast<unsigned long long>(rec.commands), rec.session, other.session,
      other.accepted, other.heartbeats, other.auth.wrong_session, other.auth.stale_counter,
      other.auth.bad_mac, other.object_rise_m);
  EXPECT_NE(other.session, rec.session);
  EXPECT_EQ(other.accepted, 0u);
  EXPECT_EQ(other.heartbeats, 0u);
  EXPECT_EQ(other.auth.host_counter, 0u);
  EXPECT_EQ(other.auth.bad_mac, 0u);                  // authentic, only not fresh
  EXPECT_EQ(other.auth.wrong_session, rec.commands);  // every recorded message arrived whole and was refused
  EXPECT_FALSE(other.moved_normal);                   // the replayed Reset did not enable motion
  EXPECT_EQ(other.last_phase, fw::SequencerPhase::kIdle);
  EXPECT_LT(std::abs(other.object_rise_m), 0.002);

  // Control: the same frames into a boot with the recorded session are obeyed (so the refusal above is
  // the freshness check, not a damaged replay).
  const ReplayOutcome same = replay_into(rec, 1);
  EXPECT_EQ(same.session, rec.session);
  EXPECT_GT(same.accepted, 0u);
  EXPECT_EQ(same.auth.wrong_session, 0u);
  EXPECT_TRUE(same.moved_normal);
  EXPECT_GT(same.object_rise_m, 0.05);
}

// What the safe state looks like from the plant, from the first sample on.
struct SafeStateProbe {
  double q_ref[6] = {};
  double max_joint_drift = 0.0;
  double z_ref = 0.0, max_object_drop = 0.0;
  double max_opening = 0.0, min_opening = 1.0;
  bool armed = false;
  void sample(Rig& rig) {
    auto& plant = rig.sim().plant();
    if (!armed) {
      armed = true;
      for (int j = 0; j < 6; ++j) q_ref[j] = plant.joint_position(j);
      z_ref = rig.object_z("box");
    }
    for (int j = 0; j < 6; ++j)
      max_joint_drift = std::max(max_joint_drift, std::fabs(plant.joint_position(j) - q_ref[j]));
    max_object_drop = std::max(max_object_drop, z_ref - rig.object_z("box"));
    max_opening = std::max(max_opening, plant.gripper_opening_m());
    min_opening = std::min(min_opening, plant.gripper_opening_m());
  }
};

TEST(HilHostLink, HostSilentMidLiftLatchesTheHostWatchdogAndHolds) {
  Rig rig("pick-box", {}, 10.5);
  const double z0 = rig.object_z("box");
  auto& host = rig.session->host();
  SafeStateProbe probe;
  double t_latched = -1.0, t_report = -1.0;
  bool reset_sent = false;
  std::uint64_t heartbeats_at_mute = 0, heartbeats_at_unmute = 0;
  rig.run_until([&] {
    const double t = rig.t();
    if (!host.muted() && !reset_sent && t >= kLiftS) {
      host.set_muted(true);
      heartbeats_at_mute = host.counters().heartbeats_sent;
    }
    const auto& safety = rig.fw().topics().safety.latest();
    if (t_latched < 0 &&
        (safety.latched_codes & (1u << static_cast<unsigned>(fw::FaultCode::kHostWatchdog))) != 0) {
      t_latched = t;
    }
    if (t_report < 0 && !host.faults().empty()) t_report = t;
    if (t_latched > 0 && t >= t_latched + 0.5 && t < 9.0) probe.sample(rig);
    if (!reset_sent && t >= 9.0) {  // the host is back: Heartbeats resume, a Reset clears the latch
      heartbeats_at_unmute = host.counters().heartbeats_sent;
      host.set_muted(false);
      host.send(hal::ResetCommand{31});
      reset_sent = true;
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf(
      "host silent at %.2f s: watchdog latched %.3f s later, report at the host %.3f s later; outcome %s; "
      "joint drift %.2e rad, opening %.4f..%.4f m, drop %.4f m, object %.4f m up\n",
      kLiftS, t_latched - kLiftS, t_report - kLiftS, sim::outcome_name(r).c_str(), probe.max_joint_drift,
      probe.min_opening, probe.max_opening, probe.max_object_drop, rig.object_z("box") - z0);
  EXPECT_EQ(heartbeats_at_unmute, heartbeats_at_mute);  // silent means silent
  // The watchdog: 500 ms after the last Heartbeat (at most 100 ms before the silence).
  ASSERT_GT(t_latched, 0.0);
  EXPECT_GT(t_latched - kLiftS, 0.39);
  EXPECT_LT(t_latched - kLiftS, 0.52);
  // Reported on the host link although the host sends nothing (its ISO-TP still takes the transfer).
  EXPECT_TRUE(has_fault(r, fw::FaultCode::kHostWatchdog, hal::DeviceId::kHostLink));
  ASSERT_FALSE(r.faults.empty());
  EXPECT_EQ(r.faults.front().code >> 8, static_cast<std::uint16_t>(fw::FaultCode::kHostWatchdog));
  EXPECT_LT(t_report - t_latched, 0.05);
  // The grasp ended with a fault: the arm held, the gripper kept its grip on the 55 mm box, up in the air.
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kFault) << r.reason_name;
  EXPECT_TRUE(probe.armed);
  EXPECT_LT(probe.max_joint_drift, 2e-3);
  EXPECT_GT(probe.min_opening, 0.050);
  EXPECT_LT(probe.max_opening, 0.058);
  EXPECT_LT(probe.max_object_drop, 0.003);
  EXPECT_GT(rig.object_z("box") - z0, 0.01);
  // Back: the Reset (authenticated, fresh) cleared the latch.
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
  EXPECT_GT(host.counters().heartbeats_sent, heartbeats_at_mute);
}

TEST(HilHostLink, NormalPickIsAuthenticatedAndKeepsTheWatchdogFed) {
  Rig rig("pick-box");
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
  const auto& host = rig.session->host();
  const hal::HostLinkEndpoint& link = rig.fw().host_endpoint();
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kStable) << r.reason_name;
  EXPECT_TRUE(r.faults.empty()) << r.faults.front().name;
  EXPECT_EQ(host.counters().sessions, 1u);
  EXPECT_EQ(host.session(), link.auth().session);
  EXPECT_NE(host.session(), 0u);
  EXPECT_GT(host.counters().heartbeats_sent, 80u);                              // 10 s at 100 ms
  EXPECT_LE(host.counters().heartbeats_sent - link.counters().heartbeats, 1u);  // the last may be in flight
  EXPECT_LE(host.counter() - link.auth().host_counter, 1u);
  EXPECT_EQ(link.auth().bad_mac + link.auth().stale_counter + link.auth().wrong_session, 0u);
  EXPECT_EQ(host.counters().bad_mac + host.counters().wrong_session + host.counters().stale_counter, 0u);
  ASSERT_TRUE(host.last_status().has_value());
  EXPECT_EQ(host.last_status()->session, host.session());
  EXPECT_LE(host.counter() - host.last_status()->host_counter, 2u);
}

}  // namespace
}  // namespace gk::hiltest
