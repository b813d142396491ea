// The object dictionary and expedited SDO server of the emulated CANopen nodes.
#include <gtest/gtest.h>

#include "hal/protocol/cia301.hpp"
#include "sim/devices/object_dictionary.hpp"

namespace gk::sim {
namespace {

namespace co = proto::canopen;

ObjectDictionary make_od(std::uint32_t& applied) {
  ObjectDictionary od;
  od.add({0x1000, 0, 4, OdAccess::kConst, 0x00020192, OdArea::kCommunication, {}, {}});
  od.add({0x1017, 0, 2, OdAccess::kReadWrite, 100, OdArea::kCommunication, {}, {}});
  od.add({0x2000, 0, 1, OdAccess::kConst, 2, OdArea::kApplication, {}, {}});
  od.add({0x2000, 1, 4, OdAccess::kReadWrite, 7, OdArea::kApplication, {}, [&applied](std::uint32_t v) {
            if (v > 1000) return co::sdo_abort::kValueTooHigh;
            applied = v;
            return 0u;
          }});
  od.add({0x2001, 0, 2, OdAccess::kWriteOnly, 0, OdArea::kApplication, {}, {}});
  od.add({0x2002, 0, 4, OdAccess::kReadOnly, 0, OdArea::kApplication, [] { return 0xCAFEu; }, {}});
  return od;
}

std::uint32_t abort_of(const Expected<hal::CanFrame>& f) {
  const auto s = co::decode_sdo(*f);
  return s && s->kind == co::SdoKind::kAbort ? s->data : 0u;
}

TEST(SimObjectDictionary, ChecksOfCia301) {
  std::uint32_t applied = 0;
  ObjectDictionary od = make_od(applied);
  EXPECT_EQ(od.read(0x3000, 0).abort, co::sdo_abort::kNoObject);
  EXPECT_EQ(od.read(0x2000, 5).abort, co::sdo_abort::kNoSubIndex);
  EXPECT_EQ(od.read(0x2001, 0).abort, co::sdo_abort::kWriteOnly);
  EXPECT_EQ(od.write(0x1000, 0, 1, 4).abort, co::sdo_abort::kReadOnly);
  EXPECT_EQ(od.write(0x2002, 0, 1, 4).abort, co::sdo_abort::kReadOnly);
  EXPECT_EQ(od.write(0x1017, 0, 50, 4).abort, co::sdo_abort::kLengthMismatch);
  EXPECT_EQ(od.write(0x2000, 1, 5000, 4).abort, co::sdo_abort::kValueTooHigh);
  EXPECT_EQ(od.get(0x2000, 1), 7u) << "a refused write changes nothing";
  EXPECT_TRUE(od.write(0x2000, 1, 500, 0).ok()) << "size not indicated: taken as the entry's";
  EXPECT_EQ(applied, 500u);
  EXPECT_EQ(od.read(0x2002, 0).value, 0xCAFEu);
  EXPECT_TRUE(od.write(0x1017, 0, 0x12345, 2).ok());
  EXPECT_EQ(od.get(0x1017, 0), 0x2345u) << "masked to the entry size";
  od.reset(OdArea::kCommunication);
  EXPECT_EQ(od.get(0x1017, 0), 100u);
  EXPECT_EQ(od.get(0x2000, 1), 500u);
  od.reset(OdArea::kApplication);
  EXPECT_EQ(od.get(0x2000, 1), 7u);
}

TEST(SimObjectDictionary, SdoServerFrames) {
  std::uint32_t applied = 0;
  ObjectDictionary od = make_od(applied);
  auto r = serve_sdo(od, 5, *co::sdo_upload(5, 0x1000, 0));
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->id, 0x585u);
  EXPECT_EQ(r->data[0], co::sdo_cs::kUpload4);
  EXPECT_EQ(co::decode_sdo(*r)->data, 0x00020192u);
  r = serve_sdo(od, 5, *co::sdo_upload(5, 0x1017, 0));
  EXPECT_EQ(r->data[0], co::sdo_cs::kUpload2);
  r = serve_sdo(od, 5, *co::sdo_download(5, 0x2000, 1, 9, 4));
  EXPECT_EQ(r->data[0], co::sdo_cs::kDownloadResponse);
  EXPECT_EQ(applied, 9u);
  EXPECT_EQ(abort_of(serve_sdo(od, 5, *co::sdo_upload(5, 0x6000, 0))), co::sdo_abort::kNoObject);
  EXPECT_EQ(abort_of(serve_sdo(od, 5, *co::sdo_download(5, 0x1017, 0, 1, 1))),
            co::sdo_abort::kLengthMismatch);
  hal::CanFrame f = *co::sdo_upload(5, 0x1000, 0);
  f.data[0] = 0xE0;  // unknown command specifier
  EXPECT_EQ(abort_of(serve_sdo(od, 5, f)), co::sdo_abort::kInvalidCommand);
  // A client abort needs no answer; short frames and other nodes' ids are not for this server.
  EXPECT_EQ(serve_sdo(od, 5,
                      *co::sdo_abort_frame(5, 0x1000, 0, co::sdo_abort::kTimeout,
                                           co::SdoDirection::kClientToServer))
                .status(),
            Status::kEmpty);
  f = *co::sdo_upload(5, 0x1000, 0);
  f.len = 7;
  EXPECT_EQ(serve_sdo(od, 5, f).status(), Status::kMalformed);
  EXPECT_EQ(serve_sdo(od, 5, *co::sdo_upload(6, 0x1000, 0)).status(), Status::kMalformed);
}

}  // namespace
}  // namespace gk::sim
