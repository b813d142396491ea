// Schunk Motion Protocol: manual examples, reply kinds, errors, framing checks, round trips.
#include "hal/protocol/smp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/unit/hal/protocol/proto_test_util.hpp"

namespace gk::proto::smp {
namespace {

using test::cansend;
using test::text;

constexpr std::uint8_t kModule = 12;  // tool-bus default (0x50C / 0x70C / 0x30C)

TEST(SmpIds, DirectionBases) {
  EXPECT_EQ(to_module_id(1), 0x501u);
  EXPECT_EQ(from_module_id(1), 0x701u);
  EXPECT_EQ(error_id(1), 0x301u);
  EXPECT_EQ(to_module_id(kModule), 0x50Cu);
}

TEST(SmpManual, MovePosTenMillimetres) {
  // STM-48V p.61: M->S 05 B0 00 00 20 41 (10.0 mm) -> S->M 05 B0 CD CC 04 41 (8.3 s).
  const auto f = move_pos(1, 0.010);
  ASSERT_TRUE(f);
  EXPECT_EQ(text(*f), "501#05B000002041");
  const auto r = decode_request(*f);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->command, cmd::kMovePos);
  EXPECT_EQ(r->module, 1);
  EXPECT_NEAR(r->value, 0.010, 1e-9);
  const auto reply = decode_reply(cansend("701#05B0CDCC0441"));
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->kind, ReplyKind::kMoveTime);
  EXPECT_NEAR(reply->value, 8.3, 1e-6);
  EXPECT_EQ(text(*move_time(1, 8.3)), "701#05B0CDCC0441");
}

TEST(SmpManual, CurrentAndGrip) {
  EXPECT_EQ(text(*move_cur(1, 3.5)), "501#05B300006040");
  EXPECT_EQ(text(*move_grip(1, 3.5)), "501#05B700006040");
  const auto ok_reply = decode_reply(cansend("701#03B74F4B"));
  ASSERT_TRUE(ok_reply);
  EXPECT_EQ(ok_reply->kind, ReplyKind::kOk);
  EXPECT_EQ(ok_reply->command, cmd::kMoveGrip);
  EXPECT_EQ(text(*ok(1, cmd::kMoveGrip)), "701#03B74F4B");
}

TEST(SmpManual, GetStatePeriodic) {
  // docu314: 0x501: 06 95 00 00 80 3F 01 -> 0x701: 07 95 36 89 81 3F 02 00 (1.011 mm, moving, no error).
  const auto req = get_state(1, 1.0, kModePosition);
  ASSERT_TRUE(req);
  EXPECT_EQ(text(*req), "501#06950000803F01");
  const auto r = decode_request(cansend("501#06950000803F01"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->command, cmd::kGetState);
  EXPECT_DOUBLE_EQ(r->value, 1.0);
  EXPECT_EQ(r->mode, kModePosition);
  const auto s = decode_reply(cansend("701#07953689813F0200"));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->kind, ReplyKind::kState);
  // The manual calls this 1.011 mm; the float 0x3F818936 is 1.0120 mm exactly to 7 digits.
  EXPECT_NEAR(s->value, 1.011e-3, 1.5e-6);
  EXPECT_FLOAT_EQ(m_to_mm_f32(s->value), 1.012f);
  EXPECT_EQ(s->state, state_bit::kMoving);
  EXPECT_EQ(s->error, error::kNone);
  EXPECT_EQ(text(*state(1, s->value, s->state, s->error)), "701#07953689813F0200");
}

TEST(SmpCommands, ParameterlessFrames) {
  EXPECT_EQ(text(*reference(kModule)), "50C#0192");
  EXPECT_EQ(text(*stop(kModule)), "50C#0191");
  EXPECT_EQ(text(*ack(kModule)), "50C#018B");
  for (const std::uint8_t c : {cmd::kReference, cmd::kStop, cmd::kAck}) {
    const auto r = decode_request(*encode_request(kModule, {0, c}));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->command, c);
    EXPECT_EQ(r->module, kModule);
  }
  EXPECT_EQ(text(*move_vel(kModule, 0.020)), "50C#05B50000A041");  // 20 mm/s
  EXPECT_EQ(encode_request(kModule, {0, 0x42}).status(), Status::kInvalid);
  EXPECT_EQ(move_pos(kModule, std::nan("")).status(), Status::kInvalid);
  EXPECT_EQ(get_state(kModule, -1.0).status(), Status::kInvalid);
}

TEST(SmpImpulses, BlockedReachedErrorAndAcknowledge) {
  const auto blocked = move_blocked(kModule, 0.0345);
  ASSERT_TRUE(blocked);
  EXPECT_EQ(blocked->id, 0x70Cu);
  EXPECT_EQ(blocked->data[0], 5);
  EXPECT_EQ(blocked->data[1], cmd::kMoveBlocked);
  const auto b = decode_reply(*blocked);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->kind, ReplyKind::kMoveBlocked);
  EXPECT_NEAR(b->value, 0.0345, 1e-8);
  const auto reached = decode_reply(*pos_reached(kModule, 0.069));
  ASSERT_TRUE(reached);
  EXPECT_EQ(reached->kind, ReplyKind::kPosReached);
  // CMD ERROR on 0x300|id: [02 88 err].
  const auto e = error_impulse(kModule, error::kEmergencyStop);
  ASSERT_TRUE(e);
  EXPECT_EQ(text(*e), "30C#0288D9");
  const auto de = decode_reply(*e);
  ASSERT_TRUE(de);
  EXPECT_EQ(de->kind, ReplyKind::kError);
  EXPECT_EQ(de->error, error::kEmergencyStop);
  EXPECT_EQ(decode_reply(cansend("70C#018A"))->kind, ReplyKind::kErrorAcknowledged);
}

TEST(SmpErrors, FailedRepliesAndTheCodeTable) {
  const auto f = failed(kModule, cmd::kMovePos, error::kSoftHigh);
  ASSERT_TRUE(f);
  EXPECT_EQ(text(*f), "70C#02B0D6");
  const auto d = decode_reply(*f);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ReplyKind::kFailed);
  EXPECT_EQ(d->command, cmd::kMovePos);
  EXPECT_EQ(d->error, error::kSoftHigh);
  EXPECT_STREQ(error_name(error::kSoftHigh), "soft limit high");
  EXPECT_STREQ(error_name(error::kMotorTemp), "motor temperature");
  EXPECT_STREQ(error_name(0x77), "unknown error");
  int known = 0;
  for (int c = 0; c < 256; ++c) {
    const bool named = std::string(error_name(static_cast<std::uint8_t>(c))) != "unknown error";
    EXPECT_EQ(named, is_known_error(static_cast<std::uint8_t>(c))) << c;
    known += named;
  }
  EXPECT_EQ(known, 29);  // the table in the reference: none + 28 codes
}

TEST(SmpFraming, RejectsInconsistentFrames) {
  EXPECT_EQ(decode_request(cansend("50C#09B000002041")).status(), Status::kMalformed);  // D-Len > 7
  EXPECT_EQ(decode_request(cansend("50C#06B000002041")).status(), Status::kMalformed);  // D-Len past frame
  EXPECT_EQ(decode_request(cansend("50C#00B0")).status(), Status::kMalformed);          // D-Len 0
  EXPECT_EQ(decode_request(cansend("50C#04B0000020")).status(), Status::kMalformed);    // 3 param bytes
  EXPECT_EQ(decode_request(cansend("50C#05")).status(), Status::kMalformed);
  EXPECT_EQ(decode_request(cansend("70C#0192")).status(), Status::kMalformed);  // wrong direction
  EXPECT_EQ(decode_request(cansend("50C#0142")).status(), Status::kUnsupported);
  EXPECT_EQ(decode_reply(cansend("50C#03B74F4B")).status(), Status::kMalformed);
  EXPECT_EQ(decode_reply(cansend("70C#04B74F4B00")).status(), Status::kUnsupported);
  EXPECT_EQ(decode_reply(cansend("30C#03B74F4B")).status(), Status::kUnsupported);
  // Padding after D-Len bytes is tolerated.
  EXPECT_TRUE(decode_request(cansend("50C#0192000000000000")));
}

TEST(SmpRoundTrip, RandomValuesThroughFloatMillimetres) {
  std::mt19937 rng(0x5B);
  std::uniform_real_distribution<double> pos(0.0, 0.069);
  for (int i = 0; i < 5000; ++i) {
    const auto module = static_cast<std::uint8_t>(rng());
    const double p = pos(rng);
    const auto r = decode_request(*move_pos(module, p));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->module, module);
    EXPECT_NEAR(r->value, p, 5e-9);  // float mm: half an ulp is 3.8e-6 mm at 64 mm
    const auto s =
        decode_reply(*state(module, p, static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng())));
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->value, p, 5e-9);
  }
}

}  // namespace
}  // namespace gk::proto::smp
