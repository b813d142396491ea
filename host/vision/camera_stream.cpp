#include "host/vision/camera_stream.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

namespace gk::host {
namespace {

struct Header {
  std::uint32_t magic;
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint32_t payload_bytes;
  std::uint64_t index;
  std::int64_t capture_mono_ns;
  std::int64_t plant_time_ns;
  std::uint32_t width;
  std::uint32_t height;
};
static_assert(sizeof(Header) == 48);

constexpr std::uint32_t kMaxPixels = 4096u * 4096u;

bool make_address(const std::string& path, sockaddr_un* a, std::string* error) {
  std::memset(a, 0, sizeof *a);
  a->sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof a->sun_path) {
    if (error) *error = "camera socket path '" + path + "': empty or too long";
    return false;
  }
  std::memcpy(a->sun_path, path.c_str(), path.size());
  return true;
}

// Writes all of `n` bytes; waits at most timeout_ms in total for the socket to drain.
bool write_all(int fd, const void* data, std::size_t n, int timeout_ms) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (w > 0) {
      p += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd q{fd, POLLOUT, 0};
      if (::poll(&q, 1, timeout_ms) <= 0) return false;
      continue;
    }
    return false;
  }
  return true;
}

int read_all(int fd, void* data, std::size_t n, int timeout_ms) {
  auto* p = static_cast<std::uint8_t*>(data);
  bool started = false;
  while (n > 0) {
    pollfd q{fd, POLLIN, 0};
    const int pr = ::poll(&q, 1, started ? 2000 : timeout_ms);
    if (pr < 0 && errno == EINTR) return started ? -1 : 0;
    if (pr == 0) return started ? -1 : 0;
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return -1;
    started = true;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return 1;
}

}  // namespace

std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

CameraStreamServer::~CameraStreamServer() {
  close_client();
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    ::unlink(path_.c_str());
  }
}

bool CameraStreamServer::listen(const std::string& path, std::string* error) {
  sockaddr_un a{};
  if (!make_address(path, &a, error)) return false;
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) {
    if (error) *error = std::string("camera socket: ") + std::strerror(errno);
    return false;
  }
  // Only a stale socket is removed; any other file at the path is left alone and refused.
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      if (error) *error = "camera socket " + path + ": exists and is not a socket (not removed)";
      ::close(listen_fd_);
      listen_fd_ = -1;
      return false;
    }
    ::unlink(path.c_str());
  }
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 ||
      ::listen(listen_fd_, 1) != 0) {
    if (error) *error = "camera socket " + path + ": " + std::strerror(errno);
    ::close(listen_fd_);
    listen_fd_ = -1;
    return false;
  }
  path_ = path;
  return true;
}

void CameraStreamServer::close_client() {
  if (client_ >= 0) ::close(client_);
  client_ = -1;
}

bool CameraStreamServer::send(const StreamFrame& f) {
  if (client_ < 0 && listen_fd_ >= 0)
    client_ = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (client_ < 0 || f.left.type() != CV_8UC3 || f.right.size() != f.left.size() ||
      f.right.type() != CV_8UC3) {
    ++dropped_;
    return false;
  }
  // Skip the frame when the client has not drained the previous one (the socket is not writable).
  pollfd q{client_, POLLOUT, 0};
  if (::poll(&q, 1, 0) <= 0 || (q.revents & (POLLERR | POLLHUP))) {
    if (q.revents & (POLLERR | POLLHUP)) close_client();
    ++dropped_;
    return false;
  }
  const std::size_t image = static_cast<std::size_t>(f.left.cols) * static_cast<std::size_t>(f.left.rows) * 3;
  Header h{kCameraStreamMagic,
           kCameraStreamVersion,
           sizeof(Header),
           static_cast<std::uint32_t>(2 * image),
           f.index,
           f.capture_mono_ns,
           f.plant_time_ns,
           static_cast<std::uint32_t>(f.left.cols),
           static_cast<std::uint32_t>(f.left.rows)};
  const cv::Mat l = f.left.isContinuous() ? f.left : f.left.clone();
  const cv::Mat r = f.right.isContinuous() ? f.right : f.right.clone();
  if (!write_all(client_, &h, sizeof h, 200) || !write_all(client_, l.data, image, 200) ||
      !write_all(client_, r.data, image, 200)) {
    close_client();  // a partial frame: the stream cannot resynchronise
    ++dropped_;
    return false;
  }
  ++sent_;
  return true;
}

CameraStreamClient::~CameraStreamClient() {
  if (fd_ >= 0) ::close(fd_);
}

bool CameraStreamClient::connect(const std::string& path, std::string* error) {
  sockaddr_un a{};
  if (!make_address(path, &a, error)) return false;
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0 || ::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    if (error) *error = "camera socket " + path + ": " + std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return false;
  }
  return true;
}

int CameraStreamClient::read(StreamFrame* f, int timeout_ms, std::string* error) {
  if (fd_ < 0) {
    if (error) *error = "camera stream closed";
    return -1;
  }
  Header h{};
  const int got = read_all(fd_, &h, sizeof h, timeout_ms);
  if (got == 0) return 0;
  auto corrupt = [&](const char* why) {
    if (error) *error = std::string("camera stream: ") + why;
    ::close(fd_);
    fd_ = -1;
    return -1;
  };
  if (got < 0) return corrupt("closed by the sender");
  if (h.magic != kCameraStreamMagic) return corrupt("bad magic");
  if (h.version != kCameraStreamVersion || h.header_bytes != sizeof(Header))
    return corrupt("unsupported version");
  const std::uint64_t pixels = static_cast<std::uint64_t>(h.width) * h.height;
  if (h.width == 0 || h.height == 0 || pixels > kMaxPixels || h.payload_bytes != 2 * pixels * 3) {
    return corrupt("bad image size");
  }
  f->index = h.index;
  f->capture_mono_ns = h.capture_mono_ns;
  f->plant_time_ns = h.plant_time_ns;
  f->left.create(static_cast<int>(h.height), static_cast<int>(h.width), CV_8UC3);
  f->right.create(static_cast<int>(h.height), static_cast<int>(h.width), CV_8UC3);
  if (read_all(fd_, f->left.data, pixels * 3, 2000) != 1 ||
      read_all(fd_, f->right.data, pixels * 3, 2000) != 1) {
    return corrupt("truncated frame");
  }
  return 1;
}

}  // namespace gk::host
