// Bus URIs -> opened backends.
#include "hal/backends/bus_factory.hpp"

#include <arpa/inet.h>
#include <net/if.h>

#include <charconv>

#include "hal/backends/socketcan/socketcan_bus.hpp"
#include "hal/backends/udp/udp_bus.hpp"

namespace gk::hal {
namespace {

constexpr std::string_view kUdp = "udp://";
constexpr std::string_view kSocketCan = "socketcan://";
constexpr std::string_view kInproc = "inproc:";

bool fail(std::string& error, std::string_view uri, const std::string& why) {
  error = "bad bus URI '" + std::string(uri) + "': " + why;
  return false;
}

bool parse_udp(std::string_view uri, std::string_view rest, BusUri& out, std::string& error) {
  out.kind = BusUri::Kind::kUdp;
  out.group = std::string(udp::kDefaultGroup);
  out.port = udp::kDefaultPort;
  if (rest.find('/') != std::string_view::npos || rest.find('?') != std::string_view::npos)
    return fail(error, uri, "expected udp://GROUP[:PORT], nothing after the port");
  if (!rest.empty() && rest.front() == '[')
    return fail(error, uri, "IPv6 groups are not supported; use an IPv4 group such as 239.74.163.2");
  const std::size_t colon = rest.rfind(':');
  std::string_view host = rest.substr(0, colon);
  if (colon != std::string_view::npos) {
    const std::string_view port = rest.substr(colon + 1);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (port.empty() || ec != std::errc{} || end != port.data() + port.size() || value == 0 || value > 65535)
      return fail(error, uri, "port '" + std::string(port) + "' is not a number 1..65535");
    out.port = static_cast<std::uint16_t>(value);
  }
  if (host.find(':') != std::string_view::npos)
    return fail(error, uri, "IPv6 groups are not supported; use an IPv4 group such as 239.74.163.2");
  if (!host.empty()) {
    in_addr a{};
    const std::string h(host);
    if (::inet_pton(AF_INET, h.c_str(), &a) != 1)
      return fail(error, uri, "group '" + h + "' is not a dotted-quad IPv4 address");
    if ((ntohl(a.s_addr) >> 28) != 0xE)
      return fail(error, uri, "group '" + h + "' is not a multicast address (224.0.0.0/4)");
    out.group = h;
  }
  return true;
}

bool valid_name(std::string_view s, std::size_t max_len) {
  if (s.empty() || s.size() > max_len) return false;
  for (char c : s) {
    if (c <= ' ' || c > '~' || c == '/' || c == ':' || c == '?' || c == '#') return false;
  }
  return true;
}

}  // namespace

bool parse_bus_uri(std::string_view uri, BusUri& out, std::string& error) {
  out = BusUri{};
  if (uri.empty())
    return fail(error, uri, "empty (expected udp://GROUP:PORT, socketcan://IFACE or inproc:NAME)");
  if (uri.starts_with(kUdp)) return parse_udp(uri, uri.substr(kUdp.size()), out, error);
  if (uri.starts_with(kSocketCan)) {
    out.kind = BusUri::Kind::kSocketCan;
    const std::string_view iface = uri.substr(kSocketCan.size());
    if (!valid_name(iface, IFNAMSIZ - 1))
      return fail(error, uri, "interface name must be 1..15 printable characters without / : ? #");
    out.iface = std::string(iface);
    return true;
  }
  if (uri.starts_with(kInproc)) {
    out.kind = BusUri::Kind::kInproc;
    std::string_view name = uri.substr(kInproc.size());
    if (name.starts_with("//")) name.remove_prefix(2);
    if (!valid_name(name, udp::kMaxNameLen))
      return fail(error, uri, "inproc bus name must be 1..31 printable characters without / : ? #");
    out.iface = std::string(name);
    return true;
  }
  const std::size_t sep = uri.find(':');
  if (sep == std::string_view::npos)
    return fail(error, uri, "no scheme (expected udp://GROUP:PORT, socketcan://IFACE or inproc:NAME)");
  return fail(
      error, uri,
      "unknown scheme '" + std::string(uri.substr(0, sep)) + "' (expected udp://, socketcan:// or inproc:)");
}

std::string default_bus_name(const BusUri& uri) {
  switch (uri.kind) {
    case BusUri::Kind::kUdp: {
      const int n = static_cast<int>(uri.port) - static_cast<int>(udp::kDefaultPort);
      return "udp" + std::to_string(n >= 0 && n < 100 ? n : static_cast<int>(uri.port));
    }
    case BusUri::Kind::kSocketCan:
    case BusUri::Kind::kInproc:
      return uri.iface;
  }
  return "can0";
}

OpenedBus open_bus(std::string_view uri, const BusOptions& options) {
  OpenedBus r;
  BusUri parsed;
  if (!parse_bus_uri(uri, parsed, r.error)) {
    r.status = Status::kInvalid;
    return r;
  }
  const std::string name = options.name.empty() ? default_bus_name(parsed) : options.name;
  if (!valid_name(name, udp::kMaxNameLen)) {
    r.status = Status::kInvalid;
    r.error = "bad bus name '" + name + "': must be 1..31 printable characters without / : ? #";
    return r;
  }
  switch (parsed.kind) {
    case BusUri::Kind::kUdp: {
      auto bus = std::make_unique<udp::UdpBus>();
      udp::UdpBusConfig cfg;
      cfg.group = parsed.group;
      cfg.port = parsed.port;
      cfg.name = name;
      r.status = bus->open(cfg);
      if (r.status != Status::kOk) {
        r.error = "cannot open " + std::string(uri) + ": " + bus->error_text();
        return r;
      }
      r.poll_fd = bus->fd();
      r.bus = std::move(bus);
      return r;
    }
    case BusUri::Kind::kSocketCan: {
      auto bus = std::make_unique<socketcan::SocketCanBus>();
      socketcan::SocketCanConfig cfg;
      cfg.iface = parsed.iface;
      cfg.name = name;
      r.status = bus->open(cfg);
      if (r.status != Status::kOk) {
        r.error = "cannot open " + std::string(uri) + ": " + bus->error_text();
        return r;
      }
      r.poll_fd = bus->fd();
      r.bus = std::move(bus);
      return r;
    }
    case BusUri::Kind::kInproc:
      r.status = Status::kUnsupported;
      r.error =
          "cannot open " + std::string(uri) +
          ": inproc buses exist only inside one process (use gripkit run, or a udp:// bus between processes)";
      return r;
  }
  r.status = Status::kInvalid;
  r.error = "unknown bus kind";
  return r;
}

}  // namespace gk::hal
