// The python-can 4.1 udp_multicast datagram codec: golden bytes from python-can, cross-checks against
// msgpack-cxx in both directions, decoder defaults and rejections, allocation-freedom.
#include <gtest/gtest.h>

#include <msgpack.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "hal/backends/udp/datagram.hpp"
#include "tests/support/alloc_guard.hpp"

namespace {

using gk::Status;
using gk::hal::CanFrame;
using gk::hal::udp::decode_datagram;
using gk::hal::udp::DecodeError;
using gk::hal::udp::encode_datagram;
using gk::hal::udp::kMaxEncodedDatagram;

std::vector<std::uint8_t> from_hex(const std::string& hex) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    out.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return out;
}

std::vector<std::uint8_t> encode(const CanFrame& f) {
  std::vector<std::uint8_t> buf(kMaxEncodedDatagram);
  auto n = encode_datagram(f, buf);
  EXPECT_TRUE(n.has_value()) << gk::to_string(n.status());
  buf.resize(n.value_or(0));
  return buf;
}

CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> data, bool ext = false) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.len = static_cast<std::uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

// `pack_message()` output of python-can 4.1.0 / python-msgpack 1.0.3 (Debian), captured with
//   from can.interfaces.udp_multicast.utils import pack_message; pack_message(msg).hex()
struct Golden {
  const char* what;
  CanFrame frame;
  const char* hex;
};

std::vector<Golden> goldens() {
  std::vector<Golden> g;
  // Message(arbitration_id=0x123, data=[1,2,3,4], is_extended_id=False)
  g.push_back(
      {"std4", frame(0x123, {1, 2, 3, 4}),
       "8ba974696d657374616d70cb0000000000000000ae6172626974726174696f6e5f6964cd0123ae69735f657874656e6465645"
       "f6964c2af"
       "69735f72656d6f74655f6672616d65c2ae69735f6572726f725f6672616d65c2a76368616e6e656cc0a3646c6304a46461746"
       "1c40401"
       "020304a569735f6664c2ae626974726174655f737769746368c2b56572726f725f73746174655f696e64696361746f72c2"});
  // Message(arbitration_id=0x18FF1234, data=[1,2], is_extended_id=True, timestamp=1797140204.039316)
  CanFrame ext = frame(0x18FF1234, {1, 2}, true);
  ext.timestamp_ns = 1797140204039316000;
  g.push_back({"ext", ext,
               "8ba974696d657374616d70cb41dac78bbb028427ae6172626974726174696f6e5f6964ce18ff1234ae69735f65787"
               "4656e6465645f69"
               "64c3af69735f72656d6f74655f6672616d65c2ae69735f6572726f725f6672616d65c2a76368616e6e656cc0a3646"
               "c6302a464617461"
               "c4020102a569735f6664c2ae626974726174655f737769746368c2b56572726f725f73746174655f696e646963617"
               "46f72c2"});
  // Message(arbitration_id=0x7FF, is_remote_frame=True, dlc=7, is_extended_id=False)
  CanFrame rtr = frame(0x7FF, {});
  rtr.rtr = true;
  rtr.len = 7;
  g.push_back({"rtr7", rtr,
               "8ba974696d657374616d70cb0000000000000000ae6172626974726174696f6e5f6964cd07ffae69735f657874656"
               "e6465645f6964c2af"
               "69735f72656d6f74655f6672616d65c3ae69735f6572726f725f6672616d65c2a76368616e6e656cc0a3646c6307a"
               "464617461c400a5"
               "69735f6664c2ae626974726174655f737769746368c2b56572726f725f73746174655f696e64696361746f72c2"});
  // Message(arbitration_id=0x123, data=bytes(range(12)), is_fd=True, bitrate_switch=True,
  // is_extended_id=False)
  CanFrame fd = frame(0x123, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  fd.fd = fd.brs = true;
  g.push_back({"fd12", fd,
               "8ba974696d657374616d70cb0000000000000000ae6172626974726174696f6e5f6964cd0123ae69735f657874656"
               "e6465645f6964c2af"
               "69735f72656d6f74655f6672616d65c2ae69735f6572726f725f6672616d65c2a76368616e6e656cc0a3646c630ca"
               "464617461c40c00"
               "0102030405060708090a0ba569735f6664c3ae626974726174655f737769746368c3b56572726f725f73746174655"
               "f696e64696361746f"
               "72c2"});
  // Message(arbitration_id=0x1ABCDEF0, data=bytes(range(64)), is_fd=True, bitrate_switch=True,
  //         error_state_indicator=True, is_extended_id=True)  -- the largest datagram
  std::vector<std::uint8_t> d64;
  for (int i = 0; i < 64; ++i) d64.push_back(static_cast<std::uint8_t>(i));
  CanFrame fd64 = frame(0x1ABCDEF0, d64, true);
  fd64.fd = fd64.brs = fd64.esi = true;
  g.push_back({"fd64", fd64,
               "8ba974696d657374616d70cb0000000000000000ae6172626974726174696f6e5f6964ce1abcdef0ae69735f65787"
               "4656e6465645f69"
               "64c3af69735f72656d6f74655f6672616d65c2ae69735f6572726f725f6672616d65c2a76368616e6e656cc0a3646"
               "c6340a464617461"
               "c440000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f202122232425262728292a2b2"
               "c2d2e2f30313233"
               "3435363738393a3b3c3d3e3fa569735f6664c3ae626974726174655f737769746368c3b56572726f725f737461746"
               "55f696e64696361"
               "746f72c3"});
  // Message(arbitration_id=0x40, is_error_frame=True, data=[0,0,0,0,0,0,0x10,0x20], is_extended_id=False)
  CanFrame err = frame(0x40, {0, 0, 0, 0, 0, 0, 0x10, 0x20});
  err.error = true;
  g.push_back({"error", err,
               "8ba974696d657374616d70cb0000000000000000ae6172626974726174696f6e5f696440ae69735f657874656e646"
               "5645f6964c2af69"
               "735f72656d6f74655f6672616d65c2ae69735f6572726f725f6672616d65c3a76368616e6e656cc0a3646c6308a46"
               "4617461c4080000"
               "000000001020a569735f6664c2ae626974726174655f737769746368c2b56572726f725f73746174655f696e64696"
               "361746f72c2"});
  return g;
}

TEST(Datagram, EncoderIsByteIdenticalToPythonCan) {
  for (const Golden& g : goldens()) {
    EXPECT_EQ(encode(g.frame), from_hex(g.hex)) << g.what;
  }
}

TEST(Datagram, DecodesPythonCanBytes) {
  for (const Golden& g : goldens()) {
    const auto bytes = from_hex(g.hex);
    CanFrame out;
    DecodeError e;
    ASSERT_EQ(decode_datagram(bytes, out, &e), Status::kOk) << g.what << ": " << e.reason;
    EXPECT_EQ(out, g.frame) << g.what;
    EXPECT_EQ(out.timestamp_ns, 0) << "sender timestamp must be ignored";
  }
  // python-can with a channel string: Message(arbitration_id=0x7F, data=b'\xff'*8, channel="vcan0")
  const auto chan = from_hex(
      "8ba974696d657374616d70cb0000000000000000ae6172626974726174696f6e5f69647fae69735f657874656e6465645f6964"
      "c2af6973"
      "5f72656d6f74655f6672616d65c2ae69735f6572726f725f6672616d65c2a76368616e6e656ca57663616e30a3646c6308a464"
      "617461c4"
      "08ffffffffffffffffa569735f6664c2ae626974726174655f737769746368c2b56572726f725f73746174655f696e64696361"
      "746f72c2");
  CanFrame out;
  ASSERT_EQ(decode_datagram(chan, out), Status::kOk);
  EXPECT_EQ(out, frame(0x7F, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(Datagram, LargestDatagramFitsTheConstant) {
  const Golden g = goldens()[4];
  EXPECT_EQ(encode(g.frame).size(), kMaxEncodedDatagram);
  std::vector<std::uint8_t> small(kMaxEncodedDatagram - 1);
  EXPECT_EQ(encode_datagram(g.frame, small).status(), Status::kFull);
}

// Our encoding read back by msgpack-cxx: exactly 11 keys in python-can's order with python-can's types.
TEST(Datagram, MsgpackCxxReadsOurEncoding) {
  CanFrame f = frame(0x1FFFFFFF, {9, 8, 7}, true);
  f.timestamp_ns = 1'500'000'000;
  const auto bytes = encode(f);
  msgpack::object_handle oh = msgpack::unpack(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const msgpack::object& o = oh.get();
  ASSERT_EQ(o.type, msgpack::type::MAP);
  ASSERT_EQ(o.via.map.size, 11u);
  const char* keys[] = {
      "timestamp", "arbitration_id", "is_extended_id", "is_remote_frame", "is_error_frame",       "channel",
      "dlc",       "data",           "is_fd",          "bitrate_switch",  "error_state_indicator"};
  for (std::uint32_t i = 0; i < 11; ++i) {
    EXPECT_EQ(o.via.map.ptr[i].key.as<std::string>(), keys[i]);
  }
  const msgpack::object_kv* kv = o.via.map.ptr;
  EXPECT_EQ(kv[0].val.type, msgpack::type::FLOAT64);
  EXPECT_DOUBLE_EQ(kv[0].val.via.f64, 1.5);
  EXPECT_EQ(kv[1].val.as<std::uint32_t>(), 0x1FFFFFFFu);
  EXPECT_TRUE(kv[2].val.as<bool>());
  EXPECT_FALSE(kv[3].val.as<bool>());
  EXPECT_FALSE(kv[4].val.as<bool>());
  EXPECT_EQ(kv[5].val.type, msgpack::type::NIL);
  EXPECT_EQ(kv[6].val.as<int>(), 3);
  ASSERT_EQ(kv[7].val.type, msgpack::type::BIN);
  EXPECT_EQ(std::string(kv[7].val.via.bin.ptr, kv[7].val.via.bin.size), std::string("\x09\x08\x07"));
  EXPECT_FALSE(kv[8].val.as<bool>());
  EXPECT_FALSE(kv[9].val.as<bool>());
  EXPECT_FALSE(kv[10].val.as<bool>());
}

// Datagrams built with msgpack-cxx's packer, in forms python-can also accepts.
class Packed {
 public:
  Packed& map(std::uint32_t n) { return pk_.pack_map(n), *this; }
  Packed& key(const std::string& k) { return pk_.pack(k), *this; }
  template <typename T>
  Packed& val(const T& v) {
    return pk_.pack(v), *this;
  }
  Packed& nil() { return pk_.pack_nil(), *this; }
  Packed& bin(const std::vector<std::uint8_t>& d) {
    pk_.pack_bin(static_cast<std::uint32_t>(d.size()));
    pk_.pack_bin_body(reinterpret_cast<const char*>(d.data()), static_cast<std::uint32_t>(d.size()));
    return *this;
  }
  Packed& raw(std::uint8_t b) { return buf_.write(reinterpret_cast<const char*>(&b), 1), *this; }
  std::vector<std::uint8_t> bytes() const { return {buf_.data(), buf_.data() + buf_.size()}; }
  msgpack::packer<msgpack::sbuffer>& packer() { return pk_; }

 private:
  msgpack::sbuffer buf_;
  msgpack::packer<msgpack::sbuffer> pk_{buf_};
};

Status decode(const std::vector<std::uint8_t>& bytes, CanFrame& out, std::string* reason = nullptr) {
  DecodeError e;
  const Status s = decode_datagram(bytes, out, &e);
  if (reason) *reason = e.reason;
  return s;
}

TEST(Datagram, AcceptsOtherIntegerWidthsArrayDataAndChannels) {
  // Wide ints (uint64 id, int8 dlc), array data, int channel, float32 timestamp, map16, is_rx.
  Packed p;
  p.packer().pack_map(7);
  p.key("timestamp").packer().pack_float(1.25f);
  p.key("arbitration_id").packer().pack_fix_uint64(0x321);
  p.key("is_extended_id").val(false);
  p.key("channel").val(3);
  p.key("dlc").packer().pack_fix_int8(3);
  p.key("data").val(std::vector<int>{1, 2, 255});
  p.key("is_rx").val(true);
  CanFrame out;
  std::string why;
  ASSERT_EQ(decode(p.bytes(), out, &why), Status::kOk) << why;
  EXPECT_EQ(out, frame(0x321, {1, 2, 255}));

  Packed q;  // map16 header, str8 key, bin16 data, int timestamp, str channel
  q.raw(0xDE).raw(0x00).raw(0x03);
  q.raw(0xD9).raw(14).packer().pack_str_body("arbitration_id", 14);
  q.val(5);
  q.key("data").raw(0xC5).raw(0x00).raw(0x02).raw(0xAA).raw(0xBB);
  q.key("channel").val(std::string("can7"));
  ASSERT_EQ(decode(q.bytes(), out, &why), Status::kOk) << why;
  CanFrame want = frame(5, {0xAA, 0xBB}, true);  // is_extended_id missing: python-can default True
  EXPECT_EQ(out, want);
}

TEST(Datagram, MissingKeysTakePythonCanDefaults) {
  CanFrame out;
  Packed empty;
  empty.map(0);
  ASSERT_EQ(decode(empty.bytes(), out), Status::kOk);
  EXPECT_EQ(out.id, 0u);
  EXPECT_TRUE(out.extended);
  EXPECT_FALSE(out.rtr || out.error || out.fd || out.brs || out.esi);
  EXPECT_EQ(out.len, 0);

  Packed rtr;  // RTR with dlc and no data
  rtr.map(3).key("arbitration_id").val(0x80).key("is_remote_frame").val(true).key("dlc").val(4);
  ASSERT_EQ(decode(rtr.bytes(), out), Status::kOk);
  EXPECT_TRUE(out.rtr);
  EXPECT_EQ(out.len, 4);

  Packed nodlc;  // dlc missing: len(data)
  nodlc.map(2).key("is_extended_id").val(false).key("data").bin({1, 2, 3});
  ASSERT_EQ(decode(nodlc.bytes(), out), Status::kOk);
  EXPECT_EQ(out, frame(0, {1, 2, 3}));

  Packed intflags;  // 0/1 integers as flags, nil dlc and nil timestamp
  intflags.map(4).key("is_extended_id").val(0).key("is_fd").val(1).key("dlc").nil().key("timestamp").nil();
  ASSERT_EQ(decode(intflags.bytes(), out), Status::kOk);
  EXPECT_FALSE(out.extended);
  EXPECT_TRUE(out.fd);
}

TEST(Datagram, ErrorFramesWithPythonDefaultsAreStandard) {
  Packed p;  // Message(is_error_frame=True, arbitration_id=0x40, data=[0]*8): is_extended_id defaults to True
  p.map(3)
      .key("is_error_frame")
      .val(true)
      .key("arbitration_id")
      .val(0x40)
      .key("data")
      .bin(std::vector<std::uint8_t>(8, 0));
  CanFrame out;
  ASSERT_EQ(decode(p.bytes(), out), Status::kOk);
  EXPECT_TRUE(out.error);
  EXPECT_FALSE(out.extended);
  EXPECT_EQ(out.id, 0x40u);
}

TEST(Datagram, ChannelStringMustBeUtf8) {
  auto with_channel = [](std::vector<std::uint8_t> bytes) {
    std::vector<std::uint8_t> d = {0x81, 0xA7, 'c', 'h', 'a',
                                   'n',  'n',  'e', 'l', static_cast<std::uint8_t>(0xA0 | bytes.size())};
    for (std::uint8_t b : bytes) d.push_back(b);
    return d;
  };
  CanFrame out;
  EXPECT_EQ(decode(with_channel({'c', 'a', 'n', '0'}), out), Status::kOk);
  EXPECT_EQ(decode(with_channel({0xC3, 0xA9}), out), Status::kOk);              // U+00E9
  EXPECT_EQ(decode(with_channel({0xF0, 0x9F, 0x98, 0x80}), out), Status::kOk);  // U+1F600
  EXPECT_EQ(decode(with_channel({0xFF}), out), Status::kMalformed);
  EXPECT_EQ(decode(with_channel({0xC3}), out), Status::kMalformed);                    // truncated sequence
  EXPECT_EQ(decode(with_channel({0xC0, 0x80}), out), Status::kMalformed);              // overlong NUL
  EXPECT_EQ(decode(with_channel({0xED, 0xA0, 0x80}), out), Status::kMalformed);        // surrogate U+D800
  EXPECT_EQ(decode(with_channel({0xF4, 0x90, 0x80, 0x80}), out), Status::kMalformed);  // > U+10FFFF
}

TEST(Datagram, FdLengthIsPaddedToADlcLength) {
  Packed p;
  p.map(3)
      .key("is_fd")
      .val(true)
      .key("is_extended_id")
      .val(false)
      .key("data")
      .bin({1, 2, 3, 4, 5, 6, 7, 8, 9});
  CanFrame out;
  ASSERT_EQ(decode(p.bytes(), out), Status::kOk);
  EXPECT_EQ(out.len, 12);
  EXPECT_EQ(out.data[8], 9);
  EXPECT_EQ(out.data[9], 0);
  EXPECT_EQ(out.data[11], 0);
}

struct Bad {
  const char* what;
  std::vector<std::uint8_t> bytes;
};

TEST(Datagram, RejectsWhatPythonCanRejects) {
  std::vector<Bad> bad;
  auto add = [&](const char* what, Packed& p) { bad.push_back({what, p.bytes()}); };
  {
    Packed p;
    p.map(1).key("is_rx_frame").val(true);
    add("unknown key", p);
  }
  {
    Packed p;
    p.map(2).key("dlc").val(1).key("dlc").val(1);
    add("duplicate key", p);
  }
  {
    Packed p;
    p.val(std::vector<int>{1, 2});
    add("array, not map", p);
  }
  {
    Packed p;
    p.map(1).val(1).val(2);
    add("int key", p);
  }
  {
    Packed p;
    p.map(1).key("is_extended_id").val(false);
    p.raw(0xC0);
    add("trailing byte", p);
  }
  {
    Packed p;
    p.map(2).key("is_extended_id").val(false).key("arbitration_id").val(0x800);
    add("sff id >= 0x800", p);
  }
  {
    Packed p;
    p.map(1).key("arbitration_id").val(0x20000000);
    add("eff id >= 2^29", p);
  }
  {
    Packed p;
    p.map(1).key("arbitration_id").val(-1);
    add("negative id", p);
  }
  {
    Packed p;
    p.map(2).key("dlc").val(3).key("data").bin({1, 2});
    add("dlc != len(data)", p);
  }
  {
    Packed p;
    p.map(1).key("data").bin({1, 2, 3, 4, 5, 6, 7, 8, 9});
    add("classic 9 bytes", p);
  }
  {
    Packed p;
    p.map(2).key("is_remote_frame").val(true).key("is_fd").val(true);
    add("FD remote", p);
  }
  {
    Packed p;
    p.map(2).key("is_remote_frame").val(true).key("is_error_frame").val(true);
    add("remote+error", p);
  }
  {
    Packed p;
    p.map(2).key("is_remote_frame").val(true).key("dlc").val(9);
    add("RTR dlc 9", p);
  }
  {
    Packed p;
    p.map(1).key("bitrate_switch").val(true);
    add("BRS without FD", p);
  }
  {
    Packed p;
    p.map(1).key("error_state_indicator").val(true);
    add("ESI without FD", p);
  }
  {
    Packed p;
    p.map(1).key("is_fd").val(2);
    add("flag 2", p);
  }
  {
    Packed p;
    p.map(1).key("is_fd").val(std::string("yes"));
    add("flag str", p);
  }
  {
    Packed p;
    p.map(1).key("data").val(std::string("ab"));
    add("data str", p);
  }
  {
    Packed p;
    p.map(1).key("data").val(std::vector<int>{1, 256});
    add("data element 256", p);
  }
  {
    Packed p;
    p.map(1).key("channel").val(1.5);
    add("channel float", p);
  }
  {
    Packed p;
    p.map(1).key("timestamp").val(std::string("now"));
    add("timestamp str", p);
  }
  {
    Packed p;
    p.map(1).key("arbitration_id").val(1.5);
    add("float id", p);
  }
  {
    Packed p;
    p.map(1).key("data").bin(std::vector<std::uint8_t>(65, 0));
    add("65 data bytes", p);
  }
  bad.push_back({"empty datagram", {}});
  bad.push_back({"nil", {0xC0}});
  bad.push_back({"reserved 0xC1", {0x81, 0xA3, 'd', 'l', 'c', 0xC1}});
  bad.push_back({"ext type", {0x81, 0xA3, 'd', 'l', 'c', 0xD4, 0x01, 0x00}});
  bad.push_back({"map32 count huge", {0xDF, 0xFF, 0xFF, 0xFF, 0xFF}});
  bad.push_back({"truncated bin", {0x81, 0xA4, 'd', 'a', 't', 'a', 0xC4, 0x05, 1, 2}});
  bad.push_back({"truncated key", {0x81, 0xA9, 't', 'i', 'm'}});
  bad.push_back({"truncated float64", {0x81, 0xA9, 't', 'i', 'm', 'e', 's', 't', 'a', 'm', 'p', 0xCB, 0, 0}});
  bad.push_back({"truncated array", {0x81, 0xA4, 'd', 'a', 't', 'a', 0x93, 1, 2}});
  for (const Bad& b : bad) {
    CanFrame out;
    std::string why;
    EXPECT_EQ(decode(b.bytes, out, &why), Status::kMalformed) << b.what;
    EXPECT_FALSE(why.empty()) << b.what;
  }
  // Every strict prefix of a valid datagram is malformed.
  const auto full = from_hex(goldens()[3].hex);
  for (std::size_t n = 0; n < full.size(); ++n) {
    CanFrame out;
    EXPECT_EQ(decode_datagram(std::span<const std::uint8_t>(full.data(), n), out), Status::kMalformed) << n;
  }
}

TEST(Datagram, EncoderRefusesWhatPythonCanWouldReject) {
  std::vector<std::uint8_t> buf(kMaxEncodedDatagram);
  CanFrame sff = frame(0x800, {});
  EXPECT_EQ(encode_datagram(sff, buf).status(), Status::kInvalid);
  CanFrame err = frame(0x1000, {0, 0, 0, 0, 0, 0, 0, 0});
  err.error = true;  // hal accepts any error class bits; python-can checks the id width anyway
  EXPECT_EQ(encode_datagram(err, buf).status(), Status::kInvalid);
  CanFrame rtr_err = frame(0x10, {});
  rtr_err.rtr = rtr_err.error = true;
  EXPECT_EQ(encode_datagram(rtr_err, buf).status(), Status::kInvalid);
  CanFrame brs = frame(0x10, {1});
  brs.brs = true;
  EXPECT_EQ(encode_datagram(brs, buf).status(), Status::kInvalid);
  CanFrame neg = frame(0x10, {1});
  neg.timestamp_ns = -5;
  const auto bytes = encode(neg);  // negative time is sent as 0.0 (python-can rejects negative)
  msgpack::object_handle oh = msgpack::unpack(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  EXPECT_EQ(oh.get().via.map.ptr[0].val.via.f64, 0.0);
}

TEST(Datagram, RoundTripsEveryFrameKind) {
  std::vector<CanFrame> frames;
  for (std::uint8_t len = 0; len <= 8; ++len) {
    CanFrame f = frame(0x7FF - len, std::vector<std::uint8_t>(len, static_cast<std::uint8_t>(0xA0 + len)));
    frames.push_back(f);
    f.extended = true;
    f.id = 0x1FFFFFFF - len;
    frames.push_back(f);
  }
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) {
    CanFrame f = frame(dlc * 100u, std::vector<std::uint8_t>(gk::hal::fd_dlc_to_len(dlc), dlc));
    f.fd = true;
    f.brs = dlc % 2 == 0;
    f.esi = dlc % 3 == 0;
    frames.push_back(f);
  }
  for (const CanFrame& f : frames) {
    CanFrame out;
    ASSERT_EQ(decode(encode(f), out), Status::kOk);
    EXPECT_EQ(out, f);
  }
}

TEST(Datagram, EncodeAndDecodeDoNotAllocate) {
  const auto bytes = from_hex(goldens()[4].hex);
  std::uint8_t buf[kMaxEncodedDatagram];
  CanFrame out;
  gk::test::AllocGuard guard;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(decode_datagram(bytes, out), Status::kOk);
    ASSERT_TRUE(encode_datagram(out, buf).has_value());
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
