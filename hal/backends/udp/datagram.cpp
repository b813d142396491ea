// python-can 4.1 udp_multicast datagrams: a checked msgpack subset codec over fixed buffers.
#include "hal/backends/udp/datagram.hpp"

#include <bit>
#include <cstring>
#include <string_view>

namespace gk::hal::udp {
namespace {

// ---- encoder ---------------------------------------------------------------------------------------

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  bool ok() const { return ok_; }
  std::size_t size() const { return pos_; }

  void byte(std::uint8_t b) {
    if (pos_ >= out_.size()) {
      ok_ = false;
      return;
    }
    out_[pos_++] = b;
  }
  void bytes(const std::uint8_t* p, std::size_t n) {
    if (out_.size() - pos_ < n) {
      ok_ = false;
      return;
    }
    if (n > 0) std::memcpy(out_.data() + pos_, p, n);
    pos_ += n;
  }
  void be(std::uint64_t v, int width) {
    for (int i = width - 1; i >= 0; --i) byte(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void fixstr(std::string_view s) {  // keys are all < 32 characters
    byte(static_cast<std::uint8_t>(0xA0u | s.size()));
    bytes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  }
  void boolean(bool v) { byte(v ? 0xC3 : 0xC2); }
  // Smallest unsigned encoding, as python-msgpack chooses it.
  void uint(std::uint64_t v) {
    if (v < 0x80) {
      byte(static_cast<std::uint8_t>(v));
    } else if (v <= 0xFF) {
      byte(0xCC);
      be(v, 1);
    } else if (v <= 0xFFFF) {
      byte(0xCD);
      be(v, 2);
    } else if (v <= 0xFFFFFFFFu) {
      byte(0xCE);
      be(v, 4);
    } else {
      byte(0xCF);
      be(v, 8);
    }
  }
  void float64(double v) {
    byte(0xCB);
    be(std::bit_cast<std::uint64_t>(v), 8);
  }

 private:
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// ---- decoder ---------------------------------------------------------------------------------------

enum class Kind : std::uint8_t { kNil, kBool, kInt, kFloat, kStr, kBin, kArray, kMap };

struct Value {
  Kind kind = Kind::kNil;
  bool boolean = false;
  bool negative = false;              // kInt: true when the value is negative (then it is in sint)
  std::uint64_t uint = 0;             // kInt, non-negative value
  std::int64_t sint = 0;              // kInt, negative value
  double real = 0.0;                  // kFloat
  const std::uint8_t* ptr = nullptr;  // kStr, kBin: payload
  std::uint32_t count = 0;            // kStr/kBin: bytes; kArray: elements; kMap: pairs
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  bool at_end() const { return pos_ == in_.size(); }

  bool be(int width, std::uint64_t& v) {
    if (in_.size() - pos_ < static_cast<std::size_t>(width)) return false;
    v = 0;
    for (int i = 0; i < width; ++i) v = (v << 8) | in_[pos_++];
    return true;
  }

  // Reads one value header; str/bin payloads are consumed (pointer kept), arrays and maps are not.
  // Returns false on truncation or a type outside the subset (ext, reserved 0xC1).
  bool value(Value& v) {
    if (pos_ >= in_.size()) return false;
    const std::uint8_t t = in_[pos_++];
    std::uint64_t x = 0;
    v = Value{};
    if (t <= 0x7F) return set_uint(v, t);
    if (t >= 0xE0) return set_sint(v, static_cast<std::int8_t>(t));
    if ((t & 0xF0) == 0x80) return set_container(v, Kind::kMap, t & 0x0Fu);
    if ((t & 0xF0) == 0x90) return set_container(v, Kind::kArray, t & 0x0Fu);
    if ((t & 0xE0) == 0xA0) return payload(v, Kind::kStr, t & 0x1Fu);
    switch (t) {
      case 0xC0:
        v.kind = Kind::kNil;
        return true;
      case 0xC2:
        v.kind = Kind::kBool;
        v.boolean = false;
        return true;
      case 0xC3:
        v.kind = Kind::kBool;
        v.boolean = true;
        return true;
      case 0xC4:
        return be(1, x) && payload(v, Kind::kBin, x);
      case 0xC5:
        return be(2, x) && payload(v, Kind::kBin, x);
      case 0xC6:
        return be(4, x) && payload(v, Kind::kBin, x);
      case 0xCA: {
        if (!be(4, x)) return false;
        v.kind = Kind::kFloat;
        v.real = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(x)));
        return true;
      }
      case 0xCB: {
        if (!be(8, x)) return false;
        v.kind = Kind::kFloat;
        v.real = std::bit_cast<double>(x);
        return true;
      }
      case 0xCC:
        return be(1, x) && set_uint(v, x);
      case 0xCD:
        return be(2, x) && set_uint(v, x);
      case 0xCE:
        return be(4, x) && set_uint(v, x);
      case 0xCF:
        return be(8, x) && set_uint(v, x);
      case 0xD0:
        return be(1, x) && set_sint(v, static_cast<std::int8_t>(x));
      case 0xD1:
        return be(2, x) && set_sint(v, static_cast<std::int16_t>(x));
      case 0xD2:
        return be(4, x) && set_sint(v, static_cast<std::int32_t>(x));
      case 0xD3:
        return be(8, x) && set_sint(v, static_cast<std::int64_t>(x));
      case 0xD9:
        return be(1, x) && payload(v, Kind::kStr, x);
      case 0xDA:
        return be(2, x) && payload(v, Kind::kStr, x);
      case 0xDB:
        return be(4, x) && payload(v, Kind::kStr, x);
      case 0xDC:
        return be(2, x) && set_container(v, Kind::kArray, x);
      case 0xDD:
        return be(4, x) && set_container(v, Kind::kArray, x);
      case 0xDE:
        return be(2, x) && set_container(v, Kind::kMap, x);
      case 0xDF:
        return be(4, x) && set_container(v, Kind::kMap, x);
      default:
        return false;  // 0xC1 (never used), ext types 0xC7-0xC9, 0xD4-0xD8
    }
  }

 private:
  static bool set_uint(Value& v, std::uint64_t x) {
    v.kind = Kind::kInt;
    v.uint = x;
    return true;
  }
  static bool set_sint(Value& v, std::int64_t x) {
    v.kind = Kind::kInt;
    if (x >= 0) {
      v.uint = static_cast<std::uint64_t>(x);
    } else {
      v.negative = true;
      v.sint = x;
    }
    return true;
  }
  static bool set_container(Value& v, Kind k, std::uint64_t n) {
    v.kind = k;
    v.count = static_cast<std::uint32_t>(n);
    return true;
  }
  bool payload(Value& v, Kind k, std::uint64_t n) {
    if (in_.size() - pos_ < n) return false;
    v.kind = k;
    v.ptr = in_.data() + pos_;
    v.count = static_cast<std::uint32_t>(n);
    pos_ += static_cast<std::size_t>(n);
    return true;
  }

  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

enum Key : std::uint8_t {
  kTimestamp,
  kArbitrationId,
  kIsExtendedId,
  kIsRemoteFrame,
  kIsErrorFrame,
  kChannel,
  kDlc,
  kData,
  kIsFd,
  kBitrateSwitch,
  kErrorStateIndicator,
  kIsRx,
  kKeyCount
};

// python-can's order; is_rx is accepted on input only.
constexpr std::string_view kKeyNames[kKeyCount] = {
    "timestamp", "arbitration_id", "is_extended_id", "is_remote_frame", "is_error_frame",        "channel",
    "dlc",       "data",           "is_fd",          "bitrate_switch",  "error_state_indicator", "is_rx"};

int key_index(const Value& v) {
  const std::string_view s(reinterpret_cast<const char*>(v.ptr), v.count);
  for (int i = 0; i < kKeyCount; ++i) {
    if (kKeyNames[i] == s) return i;
  }
  return -1;
}

Status fail(DecodeError* error, const char* reason) {
  if (error != nullptr) error->reason = reason;
  return Status::kMalformed;
}

// Strict UTF-8 (no overlong forms, no surrogates, <= U+10FFFF), as python-msgpack's raw=False decodes str.
bool is_utf8(const std::uint8_t* p, std::uint32_t n) {
  std::uint32_t i = 0;
  while (i < n) {
    const std::uint8_t c = p[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::uint32_t extra = 0;
    std::uint32_t cp = 0;
    if (c >= 0xC2 && c <= 0xDF) {
      extra = 1;
      cp = c & 0x1Fu;
    } else if (c >= 0xE0 && c <= 0xEF) {
      extra = 2;
      cp = c & 0x0Fu;
    } else if (c >= 0xF0 && c <= 0xF4) {
      extra = 3;
      cp = c & 0x07u;
    } else {
      return false;
    }
    if (n - i <= extra) return false;
    for (std::uint32_t k = 1; k <= extra; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[i + k] & 0x3Fu);
    }
    if ((extra == 2 && cp < 0x800) || (extra == 3 && (cp < 0x10000 || cp > 0x10FFFF))) return false;
    if (cp >= 0xD800 && cp <= 0xDFFF) return false;
    i += extra + 1;
  }
  return true;
}

bool as_bool(const Value& v, bool& out) {
  if (v.kind == Kind::kBool) {
    out = v.boolean;
    return true;
  }
  if (v.kind == Kind::kInt && !v.negative && v.uint <= 1) {
    out = v.uint == 1;
    return true;
  }
  return false;
}

}  // namespace

bool is_encodable(const CanFrame& f) {
  if (!is_well_formed(f)) return false;
  if (f.id > (f.extended ? kEffMask : kSffMask)) return false;  // python-can checks error frames too
  if (f.rtr && (f.error || f.fd)) return false;
  return true;
}

Expected<std::size_t> encode_datagram(const CanFrame& f, std::span<std::uint8_t> out) {
  if (!is_encodable(f)) return Status::kInvalid;
  Writer w(out);
  w.byte(0x8B);  // fixmap, 11 pairs
  w.fixstr(kKeyNames[kTimestamp]);
  // Whole seconds plus fraction: the nearest double to sec.nsec (a single ns * 1e-9 can be one ulp off).
  const TimeNs t = f.timestamp_ns > 0 ? f.timestamp_ns : 0;
  w.float64(static_cast<double>(t / kNsPerS) + static_cast<double>(t % kNsPerS) * 1e-9);
  w.fixstr(kKeyNames[kArbitrationId]);
  w.uint(f.id);
  w.fixstr(kKeyNames[kIsExtendedId]);
  w.boolean(f.extended);
  w.fixstr(kKeyNames[kIsRemoteFrame]);
  w.boolean(f.rtr);
  w.fixstr(kKeyNames[kIsErrorFrame]);
  w.boolean(f.error);
  w.fixstr(kKeyNames[kChannel]);
  w.byte(0xC0);
  w.fixstr(kKeyNames[kDlc]);
  w.uint(f.len);
  w.fixstr(kKeyNames[kData]);
  const std::uint8_t data_len = f.rtr ? 0 : f.len;
  w.byte(0xC4);
  w.byte(data_len);
  w.bytes(f.data.data(), data_len);
  w.fixstr(kKeyNames[kIsFd]);
  w.boolean(f.fd);
  w.fixstr(kKeyNames[kBitrateSwitch]);
  w.boolean(f.brs);
  w.fixstr(kKeyNames[kErrorStateIndicator]);
  w.boolean(f.esi);
  if (!w.ok()) return Status::kFull;
  return w.size();
}

Status decode_datagram(std::span<const std::uint8_t> datagram, CanFrame& out, DecodeError* error) {
  Reader r(datagram);
  Value v;
  if (!r.value(v)) return fail(error, "truncated or unsupported msgpack type");
  if (v.kind != Kind::kMap) return fail(error, "datagram is not a msgpack map");
  if (v.count > kKeyCount) return fail(error, "map has more entries than python-can keys");
  const std::uint32_t pairs = v.count;

  // Python-can defaults (Message.__init__).
  bool extended = true, rtr = false, err = false, fd = false, brs = false, esi = false;
  std::uint64_t id = 0;
  bool have_dlc = false;
  std::uint64_t dlc = 0;
  std::uint8_t data[kFdMaxLen] = {};
  std::size_t data_len = 0;
  std::uint32_t seen = 0;

  for (std::uint32_t i = 0; i < pairs; ++i) {
    if (!r.value(v)) return fail(error, "truncated key or unsupported msgpack type");
    if (v.kind != Kind::kStr) return fail(error, "map key is not a string");
    const int key = key_index(v);
    if (key < 0) return fail(error, "unknown key (python-can rejects it)");
    if ((seen & (1u << key)) != 0) return fail(error, "duplicate key");
    seen |= 1u << key;
    if (!r.value(v)) return fail(error, "truncated value or unsupported msgpack type (ext)");
    switch (key) {
      case kTimestamp:
        if (v.kind != Kind::kFloat && v.kind != Kind::kInt && v.kind != Kind::kNil)
          return fail(error, "timestamp is not a number");
        break;  // ignored: receive time is authoritative
      case kArbitrationId:
        if (v.kind != Kind::kInt) return fail(error, "arbitration_id is not an integer");
        if (v.negative) return fail(error, "arbitration_id is negative");
        id = v.uint;
        break;
      case kChannel:
        if (v.kind != Kind::kNil && v.kind != Kind::kStr && v.kind != Kind::kInt)
          return fail(error, "channel is not nil, a string or an integer");
        if (v.kind == Kind::kStr && !is_utf8(v.ptr, v.count)) return fail(error, "channel is not UTF-8");
        break;  // ignored
      case kDlc:
        if (v.kind == Kind::kNil) break;
        if (v.kind != Kind::kInt) return fail(error, "dlc is not an integer");
        if (v.negative) return fail(error, "dlc is negative");
        have_dlc = true;
        dlc = v.uint;
        break;
      case kData:
        if (v.kind == Kind::kNil) {
          data_len = 0;
        } else if (v.kind == Kind::kBin) {
          if (v.count > kFdMaxLen) return fail(error, "data longer than 64 bytes");
          std::memcpy(data, v.ptr, v.count);
          data_len = v.count;
        } else if (v.kind == Kind::kArray) {
          if (v.count > kFdMaxLen) return fail(error, "data longer than 64 bytes");
          const std::uint32_t n = v.count;
          for (std::uint32_t k = 0; k < n; ++k) {
            if (!r.value(v)) return fail(error, "truncated data array");
            if (v.kind != Kind::kInt || v.negative || v.uint > 0xFF)
              return fail(error, "data array element is not a byte");
            data[k] = static_cast<std::uint8_t>(v.uint);
          }
          data_len = n;
        } else {
          return fail(error, "data is not bin or an array of bytes");
        }
        break;
      default: {  // boolean keys
        bool b = false;
        if (!as_bool(v, b)) return fail(error, "flag is not a boolean");
        if (key == kIsExtendedId) extended = b;
        if (key == kIsRemoteFrame) rtr = b;
        if (key == kIsErrorFrame) err = b;
        if (key == kIsFd) fd = b;
        if (key == kBitrateSwitch) brs = b;
        if (key == kErrorStateIndicator) esi = b;
        break;  // is_rx ignored
      }
    }
  }
  if (!r.at_end()) return fail(error, "trailing bytes after the map");

  // python-can: "if data is None or is_remote_frame: data = bytearray()", then dlc defaults to len(data).
  if (rtr) data_len = 0;
  if (!have_dlc) dlc = data_len;

  // Message._check()
  if (rtr && err) return fail(error, "frame is both remote and error");
  if (rtr && fd) return fail(error, "CAN FD frame is remote");
  if (id >= (extended ? 0x20000000u : 0x800u))
    return fail(error, "arbitration_id too large for its id width");
  if (dlc > (fd ? kFdMaxLen : kClassicMaxLen)) return fail(error, "dlc too large for the frame kind");
  if (!rtr && dlc != data_len) return fail(error, "dlc does not match the data length");
  if (!fd && (brs || esi)) return fail(error, "bitrate_switch or error_state_indicator without is_fd");

  CanFrame f;
  f.id = static_cast<std::uint32_t>(id);
  // Error frames have no identifier format (SocketCAN sets no EFF flag on them), but python-can's
  // default is_extended_id=True marks them extended; the class bits fit 11 bits, so call them standard.
  f.extended = extended && !(err && id <= kSffMask);
  f.rtr = rtr;
  f.error = err;
  f.fd = fd;
  f.brs = brs;
  f.esi = esi;
  f.len = static_cast<std::uint8_t>(dlc);
  if (fd) f.len = fd_dlc_to_len(len_to_fd_dlc(f.len));  // pad to a DLC length; data[] is zeroed
  std::memcpy(f.data.data(), data, data_len);
  out = f;
  return Status::kOk;
}

}  // namespace gk::hal::udp
