#include "sim/lockstep/bus_log.hpp"

#include <cerrno>
#include <cstring>

#include "hal/protocol/candump.hpp"

namespace gk::sim {

BusLogWriter::~BusLogWriter() {
  close();
}

bool BusLogWriter::open(const std::string& path, std::string& error) {
  close();
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    error = "cannot create log '" + path + "': " + std::strerror(errno);
    return false;
  }
  path_ = path;
  return true;
}

void BusLogWriter::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

void BusLogWriter::write_line(std::string_view line) {
  for (const char c : line) hash_ = (hash_ ^ static_cast<std::uint8_t>(c)) * 0x100000001B3ull;
  hash_ = (hash_ ^ static_cast<std::uint8_t>('\n')) * 0x100000001B3ull;
  ++lines_;
  if (file_ != nullptr) {
    std::fwrite(line.data(), 1, line.size(), file_);
    std::fputc('\n', file_);
  }
}

void BusLogWriter::write_frame(const hal::CanFrame& frame, std::string_view iface) {
  char buf[proto::kMaxLogLine];
  const std::size_t n = proto::format_log_line(frame, iface, buf, sizeof buf);
  if (n == 0) {
    ++format_failures_;
    return;
  }
  write_line(std::string_view(buf, n));
}

}  // namespace gk::sim
