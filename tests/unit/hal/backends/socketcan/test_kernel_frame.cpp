// SocketCAN pure parts: CanFrame <-> struct canfd_frame, error-frame decoding, filter mapping.
// No socket needed (this machine has no AF_CAN).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "hal/backends/socketcan/kernel_frame.hpp"

namespace {

using gk::Status;
using gk::hal::BusErrorState;
using gk::hal::CanFilter;
using gk::hal::CanFrame;
using namespace gk::hal::socketcan;

CanFrame make(std::uint32_t id, std::uint8_t len, bool ext = false) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0xC0 + i);
  return f;
}

TEST(KernelFrame, LayoutMatchesTheKernelAbi) {
  EXPECT_EQ(sizeof(can_frame), 16u);
  EXPECT_EQ(sizeof(canfd_frame), 72u);
  EXPECT_EQ(CAN_MTU, 16u);
  EXPECT_EQ(CANFD_MTU, 72u);
  EXPECT_EQ(offsetof(can_frame, data), offsetof(canfd_frame, data));
}

TEST(KernelFrame, ClassicStandardAndExtended) {
  canfd_frame k;
  ASSERT_EQ(to_kernel(make(0x123, 3), k), CAN_MTU);
  EXPECT_EQ(k.can_id, 0x123u);
  EXPECT_EQ(k.len, 3);
  EXPECT_EQ(k.data[0], 0xC0);
  EXPECT_EQ(k.data[2], 0xC2);
  EXPECT_EQ(k.data[3], 0);  // cleared, nothing leaks
  ASSERT_EQ(to_kernel(make(0x1ABCDEF, 8, true), k), CAN_MTU);
  EXPECT_EQ(k.can_id, 0x1ABCDEFu | CAN_EFF_FLAG);
  // Through struct can_frame, as the kernel reads the first 16 bytes.
  can_frame c;
  std::memcpy(&c, &k, sizeof c);
  EXPECT_EQ(c.can_id, 0x1ABCDEFu | CAN_EFF_FLAG);
  EXPECT_EQ(c.len, 8);
  EXPECT_EQ(c.data[7], 0xC7);
}

TEST(KernelFrame, RemoteRequestCarriesLengthNotData) {
  CanFrame f = make(0x7FF, 0);
  f.rtr = true;
  f.len = 6;
  f.data[0] = 0xEE;  // must not be sent
  canfd_frame k;
  ASSERT_EQ(to_kernel(f, k), CAN_MTU);
  EXPECT_EQ(k.can_id, 0x7FFu | CAN_RTR_FLAG);
  EXPECT_EQ(k.len, 6);
  EXPECT_EQ(k.data[0], 0);
  CanFrame back;
  ASSERT_EQ(from_kernel(k, CAN_MTU, back), Status::kOk);
  EXPECT_TRUE(back.rtr);
  EXPECT_EQ(back.len, 6);
  EXPECT_EQ(back, f);
}

TEST(KernelFrame, FdFlags) {
  CanFrame f = make(0x321, 64);
  f.fd = true;
  f.brs = true;
  canfd_frame k;
  ASSERT_EQ(to_kernel(f, k), CANFD_MTU);
  EXPECT_EQ(k.flags, CANFD_FDF | CANFD_BRS);
  EXPECT_EQ(k.len, 64);
  EXPECT_EQ(k.data[63], static_cast<std::uint8_t>(0xC0 + 63));
  f.brs = false;
  f.esi = true;
  ASSERT_EQ(to_kernel(f, k), CANFD_MTU);
  EXPECT_EQ(k.flags, CANFD_FDF | CANFD_ESI);
}

TEST(KernelFrame, RefusesWhatCannotBeSent) {
  canfd_frame k;
  std::memset(&k, 0x5A, sizeof k);
  CanFrame err = make(CAN_ERR_BUSOFF, 8);
  err.error = true;
  EXPECT_EQ(to_kernel(err, k), 0u);
  EXPECT_EQ(to_kernel(make(0x800, 1), k), 0u);  // 12-bit standard id
  CanFrame nine = make(0x1, 8);
  nine.len = 9;
  EXPECT_EQ(to_kernel(nine, k), 0u);
  CanFrame fd_rtr = make(0x1, 0);
  fd_rtr.fd = fd_rtr.rtr = true;
  EXPECT_EQ(to_kernel(fd_rtr, k), 0u);
  EXPECT_EQ(k.can_id, 0x5A5A5A5Au);  // untouched
}

TEST(KernelFrame, RoundTripsEveryKind) {
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    CanFrame f;
    f.extended = rng() % 2;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? gk::hal::kEffMask : gk::hal::kSffMask);
    f.fd = rng() % 2;
    if (f.fd) {
      f.len = gk::hal::fd_dlc_to_len(static_cast<std::uint8_t>(rng() % 16));
      f.brs = rng() % 2;
      f.esi = rng() % 2;
    } else {
      f.len = static_cast<std::uint8_t>(rng() % 9);
      f.rtr = rng() % 4 == 0;
    }
    if (!f.rtr)
      for (int b = 0; b < f.len; ++b) f.data[b] = static_cast<std::uint8_t>(rng());
    canfd_frame k;
    const std::size_t n = to_kernel(f, k);
    ASSERT_NE(n, 0u);
    EXPECT_EQ(n, f.fd ? CANFD_MTU : CAN_MTU);
    CanFrame back;
    ASSERT_EQ(from_kernel(k, n, back), Status::kOk);
    EXPECT_EQ(back, f) << i;
  }
}

TEST(KernelFrame, FromKernelRejectsBadSizesAndLengths) {
  canfd_frame k{};
  CanFrame out;
  EXPECT_EQ(from_kernel(k, 8, out), Status::kMalformed);
  EXPECT_EQ(from_kernel(k, 0, out), Status::kMalformed);
  k.len = 9;
  EXPECT_EQ(from_kernel(k, CAN_MTU, out), Status::kMalformed);
  k.len = 13;  // not an FD length
  EXPECT_EQ(from_kernel(k, CANFD_MTU, out), Status::kMalformed);
  k.len = 12;
  EXPECT_EQ(from_kernel(k, CANFD_MTU, out), Status::kOk);
  EXPECT_TRUE(out.fd);
}

canfd_frame error_frame(std::uint32_t classes, std::initializer_list<std::pair<int, std::uint8_t>> bytes) {
  canfd_frame k{};
  k.can_id = CAN_ERR_FLAG | classes;
  k.len = CAN_ERR_DLC;
  for (auto [i, v] : bytes) k.data[i] = v;
  return k;
}

ErrorFrameInfo decode(const canfd_frame& k) {
  CanFrame f;
  EXPECT_EQ(from_kernel(k, CAN_MTU, f), Status::kOk);
  EXPECT_TRUE(f.error);
  ErrorFrameInfo info;
  EXPECT_EQ(decode_error_frame(f, info), Status::kOk);
  return info;
}

TEST(ErrorFrame, ConvertsToAnErrorCanFrame) {
  CanFrame f;
  ASSERT_EQ(
      from_kernel(error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, {{1, CAN_ERR_CRTL_TX_WARNING}, {6, 100}, {7, 3}}),
                  CAN_MTU, f),
      Status::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.id, CAN_ERR_CRTL | CAN_ERR_CNT);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[6], 100);
  CanFrame not_error = make(0x1, 0);
  ErrorFrameInfo info;
  EXPECT_EQ(decode_error_frame(not_error, info), Status::kInvalid);
}

TEST(ErrorFrame, BusOff) {
  const ErrorFrameInfo e = decode(error_frame(CAN_ERR_BUSOFF, {}));
  EXPECT_TRUE(e.has_state);
  EXPECT_EQ(e.state, BusErrorState::kBusOff);
  EXPECT_FALSE(e.has_counters);
  // Bus-off wins over a passive controller report in the same frame.
  EXPECT_EQ(decode(error_frame(CAN_ERR_BUSOFF | CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_TX_PASSIVE}})).state,
            BusErrorState::kBusOff);
}

TEST(ErrorFrame, ControllerWarningPassiveActive) {
  EXPECT_EQ(decode(error_frame(CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_RX_WARNING}})).state,
            BusErrorState::kErrorWarning);
  EXPECT_EQ(decode(error_frame(CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_TX_WARNING}})).state,
            BusErrorState::kErrorWarning);
  EXPECT_EQ(decode(error_frame(CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_RX_PASSIVE}})).state,
            BusErrorState::kErrorPassive);
  EXPECT_EQ(decode(error_frame(CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_WARNING}})).state,
            BusErrorState::kErrorPassive);
  EXPECT_EQ(decode(error_frame(CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_ACTIVE}})).state, BusErrorState::kErrorActive);
  EXPECT_EQ(decode(error_frame(CAN_ERR_RESTARTED, {})).state, BusErrorState::kErrorActive);
  const ErrorFrameInfo overflow = decode(error_frame(CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_RX_OVERFLOW}}));
  EXPECT_FALSE(overflow.has_state);  // an overflow says nothing about fault confinement
  EXPECT_EQ(overflow.controller, CAN_ERR_CRTL_RX_OVERFLOW);
}

TEST(ErrorFrame, CountersAndStateFromCounters) {
  ErrorFrameInfo e = decode(error_frame(CAN_ERR_CNT, {{6, 130}, {7, 5}}));
  EXPECT_TRUE(e.has_counters);
  EXPECT_EQ(e.tec, 130);
  EXPECT_EQ(e.rec, 5);
  EXPECT_TRUE(e.has_state);
  EXPECT_EQ(e.state, BusErrorState::kErrorPassive);
  e = decode(error_frame(CAN_ERR_CNT, {{6, 10}, {7, 96}}));
  EXPECT_EQ(e.state, BusErrorState::kErrorWarning);
  e = decode(error_frame(CAN_ERR_CNT | CAN_ERR_CRTL, {{1, CAN_ERR_CRTL_TX_WARNING}, {6, 97}, {7, 0}}));
  EXPECT_EQ(e.state, BusErrorState::kErrorWarning);
  EXPECT_EQ(e.tec, 97);
  // Without CAN_ERR_CNT, bytes 6/7 are not counters.
  e = decode(error_frame(CAN_ERR_PROT, {{2, CAN_ERR_PROT_STUFF}, {3, CAN_ERR_PROT_LOC_DATA}, {6, 200}}));
  EXPECT_FALSE(e.has_counters);
  EXPECT_FALSE(e.has_state);
  EXPECT_EQ(e.protocol_type, CAN_ERR_PROT_STUFF);
  EXPECT_EQ(e.protocol_location, CAN_ERR_PROT_LOC_DATA);
}

// The kernel's CAN_RAW matching rule (net/can/af_can.c), applied to the converted filter.
bool kernel_accepts(const can_filter& k, const CanFrame& f) {
  const canid_t rx = (f.extended ? (f.id | CAN_EFF_FLAG) : f.id) | (f.rtr ? CAN_RTR_FLAG : 0);
  const bool inv = (k.can_id & CAN_INV_FILTER) != 0;
  const canid_t id = k.can_id & ~CAN_INV_FILTER;
  const bool m = (rx & k.can_mask) == (id & k.can_mask);
  return inv ? !m : m;
}

TEST(KernelFilter, MatchesLikeCanFilter) {
  std::mt19937 rng(11);
  for (int i = 0; i < 20000; ++i) {
    CanFilter flt;
    flt.extended = rng() % 2;
    flt.match_extended = rng() % 2;
    flt.invert = rng() % 4 == 0;
    flt.id = static_cast<std::uint32_t>(rng()) & (rng() % 2 ? gk::hal::kSffMask : gk::hal::kEffMask);
    flt.mask = rng() % 3 == 0 ? 0x7FF : (static_cast<std::uint32_t>(rng()) & gk::hal::kEffMask);
    CanFrame f;
    f.extended = rng() % 2;
    f.rtr = rng() % 3 == 0;
    f.id = (rng() % 2 ? flt.id ^ (1u << (rng() % 11)) : static_cast<std::uint32_t>(rng())) &
           (f.extended ? gk::hal::kEffMask : gk::hal::kSffMask);
    EXPECT_EQ(kernel_accepts(to_kernel(flt), f), flt.accepts(f)) << i;
  }
}

TEST(KernelFilter, Encoding) {
  const can_filter k = to_kernel(CanFilter{0x123, 0x7FF, true, true, true});
  EXPECT_EQ(k.can_id, 0x123u | CAN_EFF_FLAG | CAN_INV_FILTER);
  EXPECT_EQ(k.can_mask, 0x7FFu | CAN_EFF_FLAG);
  const can_filter any = to_kernel(CanFilter{});
  EXPECT_EQ(any.can_id, 0u);
  EXPECT_EQ(any.can_mask, 0u);
}

}  // namespace
