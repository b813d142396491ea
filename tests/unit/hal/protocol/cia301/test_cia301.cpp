// CiA 301: COB-IDs, NMT, heartbeat, SYNC, EMCY and expedited SDO against real traces and by round trip.
#include "hal/protocol/cia301.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/unit/hal/protocol/proto_test_util.hpp"

namespace gk::proto::canopen {
namespace {

using test::cansend;
using test::text;

TEST(Cia301CobId, ClassifiesThePredefinedConnectionSet) {
  EXPECT_EQ(classify_cob_id(0x000).kind, CobKind::kNmt);
  EXPECT_EQ(classify_cob_id(0x080).kind, CobKind::kSync);
  EXPECT_EQ(classify_cob_id(0x100).kind, CobKind::kTime);
  const struct {
    std::uint32_t id;
    CobKind kind;
  } cases[] = {{0x083, CobKind::kEmcy},  {0x183, CobKind::kTpdo1}, {0x203, CobKind::kRpdo1},
               {0x283, CobKind::kTpdo2}, {0x303, CobKind::kRpdo2}, {0x383, CobKind::kTpdo3},
               {0x403, CobKind::kRpdo3}, {0x483, CobKind::kTpdo4}, {0x503, CobKind::kRpdo4},
               {0x583, CobKind::kSdoTx}, {0x603, CobKind::kSdoRx}, {0x703, CobKind::kNmtErrorControl}};
  for (const auto& c : cases) {
    const CobIdInfo info = classify_cob_id(c.id);
    EXPECT_EQ(info.kind, c.kind) << std::hex << c.id;
    EXPECT_EQ(info.node, 3);
  }
  EXPECT_EQ(classify_cob_id(0x700).kind, CobKind::kUnknown);  // node 0 is not a node
  EXPECT_EQ(classify_cob_id(0x780).kind, CobKind::kUnknown);
  EXPECT_EQ(classify_cob_id(0x800).kind, CobKind::kUnknown);
  EXPECT_EQ(cob_id(Function::kSdoRx, 2), 0x602u);
  // Every (function, node) maps back to itself.
  for (std::uint8_t node = 1; node <= 127; ++node) {
    EXPECT_EQ(classify_cob_id(cob_id(Function::kTpdo1, node)).node, node);
    EXPECT_EQ(classify_cob_id(cob_id(Function::kNmtErrorControl, node)).kind, CobKind::kNmtErrorControl);
  }
}

TEST(Cia301Nmt, EncodesCommandsAndRoundTrips) {
  EXPECT_EQ(text(encode_nmt(NmtCommand::kStart, 0)), "000#0100");
  EXPECT_EQ(text(encode_nmt(NmtCommand::kResetCommunication, 5)), "000#8205");
  for (const NmtCommand c : {NmtCommand::kStart, NmtCommand::kStop, NmtCommand::kEnterPreOperational,
                             NmtCommand::kResetNode, NmtCommand::kResetCommunication}) {
    for (const int n : {0, 1, 3, 127}) {
      const auto node = static_cast<std::uint8_t>(n);
      const auto d = decode_nmt(encode_nmt(c, node));
      ASSERT_TRUE(d);
      EXPECT_EQ(d->command, c);
      EXPECT_EQ(d->node, node);
    }
  }
  EXPECT_EQ(decode_nmt(cansend("000#0300")).status(), Status::kMalformed);  // no command 3
  EXPECT_EQ(decode_nmt(cansend("000#01")).status(), Status::kMalformed);
  EXPECT_EQ(decode_nmt(cansend("000#0180")).status(), Status::kInvalid);  // node 128
  EXPECT_EQ(decode_nmt(cansend("001#0100")).status(), Status::kMalformed);
}

TEST(Cia301Heartbeat, BootUpAndStatesMatchTheWire) {
  EXPECT_EQ(text(*encode_heartbeat(3, NmtState::kBootUp)), "703#00");
  EXPECT_EQ(text(*encode_heartbeat(127, NmtState::kOperational)), "77F#05");  // ros_canopen master heartbeat
  const auto hb = decode_heartbeat(cansend("705#7F"));
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->node, 5);
  EXPECT_EQ(hb->state, NmtState::kPreOperational);
  EXPECT_FALSE(hb->toggle);
  const auto guarded = decode_heartbeat(cansend("705#85"));  // node-guarding reply with toggle
  ASSERT_TRUE(guarded);
  EXPECT_TRUE(guarded->toggle);
  EXPECT_EQ(guarded->state, NmtState::kOperational);
  EXPECT_EQ(decode_heartbeat(cansend("705#06")).status(), Status::kMalformed);
  EXPECT_EQ(decode_heartbeat(cansend("705#0500")).status(), Status::kMalformed);
  EXPECT_EQ(decode_heartbeat(cansend("605#05")).status(), Status::kMalformed);
  EXPECT_EQ(encode_heartbeat(0, NmtState::kOperational).status(), Status::kInvalid);
  EXPECT_EQ(encode_heartbeat(128, NmtState::kOperational).status(), Status::kInvalid);
}

TEST(Cia301Sync, WithAndWithoutCounter) {
  EXPECT_EQ(text(encode_sync()), "080#");
  EXPECT_EQ(text(*encode_sync(240)), "080#F0");
  EXPECT_EQ(encode_sync(0).status(), Status::kInvalid);
  EXPECT_EQ(encode_sync(241).status(), Status::kInvalid);
  EXPECT_FALSE(decode_sync(cansend("080#"))->has_counter);
  const auto s = decode_sync(cansend("080#07"));
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->has_counter);
  EXPECT_EQ(s->counter, 7);
  EXPECT_FALSE(decode_sync(cansend("080#0102")));
  EXPECT_FALSE(decode_sync(cansend("081#")));
}

TEST(Cia301Emcy, LayoutAndRoundTrip) {
  Emcy e;
  e.error_code = emcy_code::kFollowingError;
  e.error_register = error_register::kGeneric | error_register::kDeviceProfile;
  e.manufacturer = {0xDE, 0xAD, 0xBE, 0xEF, 0x01};
  const auto f = encode_emcy(4, e);
  ASSERT_TRUE(f);
  EXPECT_EQ(text(*f), "084#118621DEADBEEF01");
  const auto d = decode_emcy(*f);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->node, 4);
  EXPECT_EQ(d->error_code, 0x8611);
  EXPECT_EQ(d->error_register, 0x21);
  EXPECT_EQ(d->manufacturer, e.manufacturer);
  EXPECT_FALSE(decode_emcy(cansend("080#1186210000000000")));  // that is SYNC's id
  EXPECT_FALSE(decode_emcy(cansend("084#11862100")));
}

TEST(Cia301Sdo, DecodesTheRealTraces) {
  // eRob README: fault reset, shutdown, switch on, enable operation written to 0x6040 on node 2.
  const struct {
    const char* frame;
    std::uint32_t value;
  } cases[] = {{"602#2B40600080000000", 0x80},
               {"602#2B40600006000000", 0x06},
               {"602#2B40600007000000", 0x07},
               {"602#2B4060000F000000", 0x0F}};
  for (const auto& c : cases) {
    const auto s = decode_sdo(cansend(c.frame));
    ASSERT_TRUE(s) << c.frame;
    EXPECT_EQ(s->kind, SdoKind::kDownloadRequest);
    EXPECT_EQ(s->node, 2);
    EXPECT_EQ(s->index, 0x6040);
    EXPECT_EQ(s->subindex, 0);
    EXPECT_EQ(s->size, 2);
    EXPECT_EQ(s->data, c.value);
    EXPECT_EQ(text(*sdo_download(2, 0x6040, 0, c.value, 2)), c.frame);
  }
}

TEST(Cia301Sdo, CommandSpecifiersForEverySize) {
  const std::uint8_t download[] = {0, 0x2F, 0x2B, 0x27, 0x23};
  const std::uint8_t upload[] = {0, 0x4F, 0x4B, 0x47, 0x43};
  for (std::uint8_t size = 1; size <= 4; ++size) {
    const auto req = sdo_download(3, 0x1017, 0, 0xAABBCCDD, size);
    ASSERT_TRUE(req);
    EXPECT_EQ(req->id, 0x603u);
    EXPECT_EQ(req->data[0], download[size]);
    const auto rsp = sdo_upload_response(3, 0x1017, 0, 0xAABBCCDD, size);
    ASSERT_TRUE(rsp);
    EXPECT_EQ(rsp->id, 0x583u);
    EXPECT_EQ(rsp->data[0], upload[size]);
    // Bytes beyond the size are zero on the wire and in the decoded value.
    for (std::uint8_t b = size; b < 4; ++b) EXPECT_EQ(rsp->data[4 + b], 0);
    const auto d = decode_sdo(*rsp);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->size, size);
    EXPECT_EQ(d->data, 0xAABBCCDDu & (size == 4 ? 0xFFFFFFFFu : ((1u << (8 * size)) - 1)));
  }
  EXPECT_EQ(text(*sdo_upload(3, 0x6041, 0)), "603#4041600000000000");
  EXPECT_EQ(text(*sdo_download_response(3, 0x6060, 0)), "583#6060600000000000");
  EXPECT_EQ(sdo_download(3, 0x6060, 0, 8, 0).status(), Status::kInvalid);
  EXPECT_EQ(sdo_download(3, 0x6060, 0, 8, 5).status(), Status::kInvalid);
  EXPECT_EQ(sdo_download(0, 0x6060, 0, 8, 1).status(), Status::kInvalid);
}

TEST(Cia301Sdo, AbortInBothDirections) {
  const auto from_server = sdo_abort_frame(3, 0x6060, 0, sdo_abort::kNoObject, SdoDirection::kServerToClient);
  ASSERT_TRUE(from_server);
  EXPECT_EQ(text(*from_server), "583#8060600000000206");
  const auto from_client = sdo_abort_frame(3, 0x6060, 0, sdo_abort::kTimeout, SdoDirection::kClientToServer);
  ASSERT_TRUE(from_client);
  EXPECT_EQ(from_client->id, 0x603u);
  const auto d = decode_sdo(*from_server);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, SdoKind::kAbort);
  EXPECT_EQ(d->data, sdo_abort::kNoObject);
  EXPECT_EQ(*sdo_direction(*from_server), SdoDirection::kServerToClient);
  EXPECT_STREQ(sdo_abort_name(sdo_abort::kNoObject), "object does not exist in the object dictionary");
  EXPECT_STREQ(sdo_abort_name(0x12345678), "unknown abort code");
}

TEST(Cia301Sdo, RejectsWhatIsNotExpedited) {
  EXPECT_EQ(decode_sdo(cansend("603#2140600004000000")).status(),
            Status::kUnsupported);  // segmented download
  EXPECT_EQ(decode_sdo(cansend("583#4140600004000000")).status(), Status::kUnsupported);  // segmented upload
  EXPECT_EQ(decode_sdo(cansend("603#A040600000000000")).status(), Status::kUnsupported);  // block upload
  EXPECT_EQ(decode_sdo(cansend("603#E040600000000000")).status(), Status::kMalformed);    // ccs 7
  EXPECT_EQ(decode_sdo(cansend("603#4140600000000000")).status(), Status::kMalformed);  // upload req w/ bits
  EXPECT_EQ(decode_sdo(cansend("603#2B406000800000")).status(), Status::kMalformed);    // DLC 7
  EXPECT_EQ(decode_sdo(cansend("683#2B40600080000000")).status(), Status::kMalformed);
  // e=1, s=0: 4 bytes of unspecified size.
  const auto d = decode_sdo(cansend("603#2240600001020304"));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->size, 4);
  EXPECT_EQ(d->data, 0x04030201u);
}

TEST(Cia301Sdo, RandomRoundTrip) {
  std::mt19937 rng(301);
  for (int i = 0; i < 5000; ++i) {
    Sdo s;
    s.kind = static_cast<SdoKind>(rng() % 5);
    const auto node = static_cast<std::uint8_t>(1 + rng() % 127);
    s.index = static_cast<std::uint16_t>(rng());
    s.subindex = static_cast<std::uint8_t>(rng());
    const bool sized = s.kind == SdoKind::kDownloadRequest || s.kind == SdoKind::kUploadResponse;
    s.size = sized ? static_cast<std::uint8_t>(1 + rng() % 4) : 0;
    s.data = (sized || s.kind == SdoKind::kAbort) ? static_cast<std::uint32_t>(rng()) : 0;
    if (sized && s.size < 4) s.data &= (1u << (8 * s.size)) - 1;
    const auto dir = (rng() & 1) ? SdoDirection::kClientToServer : SdoDirection::kServerToClient;
    const auto f = encode_sdo(node, s, dir);
    ASSERT_TRUE(f);
    const auto d = decode_sdo(*f);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->kind, s.kind);
    EXPECT_EQ(d->node, node);
    EXPECT_EQ(d->index, s.index);
    EXPECT_EQ(d->subindex, s.subindex);
    EXPECT_EQ(d->size, s.size);
    EXPECT_EQ(d->data, s.data);
  }
}

TEST(Cia301Sdo, SignExtension) {
  EXPECT_EQ(sdo_value_signed(0xFF, 1), -1);
  EXPECT_EQ(sdo_value_signed(0x7F, 1), 127);
  EXPECT_EQ(sdo_value_signed(0x8000, 2), -32768);
  EXPECT_EQ(sdo_value_signed(0xFFFFFE, 3), -2);
  EXPECT_EQ(sdo_value_signed(0xFFFFFFFF, 4), -1);
}

TEST(Cia301Objects, MappingAndConsumerHeartbeatEntries) {
  EXPECT_EQ(pdo_map_entry(0x6040, 0, 16), 0x60400010u);
  EXPECT_EQ(pdo_map_entry(0x607A, 0, 32), 0x607A0020u);
  const PdoMapEntry e = decode_pdo_map_entry(0x60C10120);
  EXPECT_EQ(e.index, 0x60C1);
  EXPECT_EQ(e.subindex, 1);
  EXPECT_EQ(e.bits, 32);
  EXPECT_EQ(consumer_heartbeat_entry(127, 100), 0x7F0064u);  // ros_canopen example
  const ConsumerHeartbeat c = decode_consumer_heartbeat_entry(0x7F0064);
  EXPECT_EQ(c.node, 127);
  EXPECT_EQ(c.time_ms, 100);
}

}  // namespace
}  // namespace gk::proto::canopen
