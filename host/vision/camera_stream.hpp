#pragma once
// Real-time image transport: stereo frames over a Unix domain stream socket, from gripkit-sim
// (--camera-socket PATH, the server) to gripkit vision (--camera unix:PATH, the client). One client at a
// time.
//
// Wire, one length-prefixed frame (little-endian, as the machine: both ends run on the same host):
//   u32 magic 'GKSF' (0x46534b47) | u32 version 1 | u32 header bytes (48) | u32 payload bytes
//   u64 index | i64 capture_mono_ns (sender's CLOCK_MONOTONIC at exposure) | i64 plant_time_ns
//   u32 width | u32 height                        (then width*height*3 bytes left BGR, the same for right)
// payload bytes = 2 * width * height * 3. A reader refuses a bad magic/version/size (the stream is then
// unusable: it closes).
// The capture time is CLOCK_MONOTONIC so that the vision process can map it to the firmware clock with its
// own receive times of StatusReports (same clock on one machine).
// Server: send() never blocks the caller for long: with no client or a client that has not read the
// previous frame, the frame is dropped (counted). Not real-time code; not thread-safe (one thread per end).

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace gk::host {

inline constexpr std::uint32_t kCameraStreamMagic = 0x46534b47u;  // "GKSF"
inline constexpr std::uint32_t kCameraStreamVersion = 1;

struct StreamFrame {
  std::uint64_t index = 0;
  std::int64_t capture_mono_ns = 0;
  std::int64_t plant_time_ns = 0;
  cv::Mat left, right;  // CV_8UC3
};

// CLOCK_MONOTONIC now, ns.
std::int64_t monotonic_ns();

class CameraStreamServer {
 public:
  CameraStreamServer() = default;
  ~CameraStreamServer();
  CameraStreamServer(const CameraStreamServer&) = delete;
  CameraStreamServer& operator=(const CameraStreamServer&) = delete;

  // Binds and listens at `path` (an existing socket file there is replaced). False with `error`.
  bool listen(const std::string& path, std::string* error);
  // Accepts a waiting client (non-blocking) and sends the frame; false when dropped (no client, client
  // too slow, or it went away).
  bool send(const StreamFrame& frame);
  std::uint64_t sent() const { return sent_; }
  std::uint64_t dropped() const { return dropped_; }
  bool has_client() const { return client_ >= 0; }

 private:
  void close_client();
  int listen_fd_ = -1;
  int client_ = -1;
  std::string path_;
  std::uint64_t sent_ = 0, dropped_ = 0;
};

class CameraStreamClient {
 public:
  CameraStreamClient() = default;
  ~CameraStreamClient();
  CameraStreamClient(const CameraStreamClient&) = delete;
  CameraStreamClient& operator=(const CameraStreamClient&) = delete;

  bool connect(const std::string& path, std::string* error);
  int fd() const { return fd_; }
  // Blocks until a whole frame arrived (or timeout_ms passed with nothing: returns 0). 1: frame read;
  // -1: stream closed or corrupt (`error`).
  int read(StreamFrame* frame, int timeout_ms, std::string* error);

 private:
  int fd_ = -1;
};

}  // namespace gk::host
