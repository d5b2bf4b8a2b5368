#include "hal/posix/unix_can_bus.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "hal/posix/posix_clock.hpp"
#include "hal/posix/throw_errno.hpp"

namespace visforce::hal::posix {
namespace {

std::atomic<unsigned> g_node_counter{0};

std::string octal_mode(mode_t m) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
  return buf;
}

// Creates `dir` (mode 0700 whatever the umask) if needed and checks that it is a private
// directory of this user: not a symlink, owned by us, no access for group or others, full
// access for us. An existing directory with looser permissions is refused, not repaired: someone
// else may already have a socket in it.
void ensure_private_dir(const std::string& dir) {
  if (::mkdir(dir.c_str(), 0700) == 0) {
    // The umask may have taken bits away (never added any): set exactly 0700 on what we created.
    if (::chmod(dir.c_str(), 0700) != 0) throw_errno("cannot set mode 0700 on bus directory " + dir);
  } else if (errno != EEXIST) {
    throw_errno("cannot create bus directory " + dir);
  }
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) throw_errno("cannot inspect bus directory " + dir);
  if (!S_ISDIR(st.st_mode)) throw std::runtime_error("bus directory " + dir + " is not a directory (a symlink?)");
  if (st.st_uid != ::getuid()) throw std::runtime_error("bus directory " + dir + " belongs to another user");
  if ((st.st_mode & 077) != 0) {
    throw std::runtime_error("bus directory " + dir + " is accessible to other users (mode " + octal_mode(st.st_mode) +
                             "); expected 0700: remove it or chmod 0700 it after checking its contents");
  }
  if ((st.st_mode & 0700) != 0700) {
    throw std::runtime_error("bus directory " + dir + " has mode " + octal_mode(st.st_mode) + "; expected 0700");
  }
}

sockaddr_un address_of(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path) throw std::invalid_argument("socket path too long: " + path);
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  return a;
}

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

}  // namespace

std::string UnixCanPort::default_root() {
  const char* xdg = std::getenv("XDG_RUNTIME_DIR");
  if (xdg != nullptr && *xdg != '\0') return std::string(xdg) + "/visforce-vcan";
  return "/tmp/visforce-vcan-" + std::to_string(::getuid());
}

bool UnixCanPort::valid_bus_name(const std::string& bus) {
  if (bus.empty() || bus.size() > 32 || bus == "." || bus == "..") return false;
  return std::all_of(bus.begin(), bus.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
  });
}

UnixCanPort::UnixCanPort(const std::string& bus, UnixCanOptions options)
    : bus_(bus), options_(std::move(options)), rng_(options_.seed), local_(64) {
  if (!valid_bus_name(bus)) {
    throw std::invalid_argument("bad bus name '" + bus + "': use 1-32 letters, digits, '-', '_' or '.'");
  }
  const std::string root = options_.root.empty() ? default_root() : options_.root;
  ensure_private_dir(root);
  dir_ = root + "/" + bus;
  ensure_private_dir(dir_);
  path_ = dir_ + "/" + std::to_string(::getpid()) + "-" + std::to_string(g_node_counter.fetch_add(1)) + ".sock";
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw_errno("socket(AF_UNIX, SOCK_DGRAM)");
  ::unlink(path_.c_str());
  const sockaddr_un a = address_of(path_);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd_);
    errno = e;
    throw_errno("cannot bind " + path_);
  }
  if (::chmod(path_.c_str(), 0600) != 0) {
    const int e = errno;
    ::close(fd_);
    ::unlink(path_.c_str());
    errno = e;
    throw_errno("cannot set mode 0600 on " + path_);
  }
  delayed_.reserve(options_.delay_capacity);
  refresh_peers(true);
}

UnixCanPort::~UnixCanPort() {
  for (auto& [path, peer] : peers_) ::close(peer.fd);
  if (fd_ >= 0) ::close(fd_);
  ::unlink(path_.c_str());
}

void UnixCanPort::drop_peer(const std::string& path, bool unlink_socket) {
  auto it = peers_.find(path);
  if (it == peers_.end()) return;
  ::close(it->second.fd);
  peers_.erase(it);
  if (unlink_socket) ::unlink(path.c_str());  // nobody is bound to it: a node that died
}

void UnixCanPort::refresh_peers(bool force) {
  const TimeUs now = monotonic_now_us();
  struct stat st {};
  if (::stat(dir_.c_str(), &st) != 0) return;
  const std::int64_t mtime = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  // The directory's mtime changes when a node joins or leaves; a periodic re-list covers file
  // systems with coarse time stamps.
  if (!force && mtime == dir_mtime_ns_ && now - last_refresh_us_ < 500'000) return;
  dir_mtime_ns_ = mtime;
  last_refresh_us_ = now;
  DIR* d = ::opendir(dir_.c_str());
  if (d == nullptr) return;
  std::vector<std::string> present;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (!ends_with(name, ".sock")) continue;
    const std::string path = dir_ + "/" + name;
    if (path == path_) continue;
    present.push_back(path);
  }
  ::closedir(d);
  for (auto it = peers_.begin(); it != peers_.end();) {
    if (std::find(present.begin(), present.end(), it->first) == present.end()) {
      ::close(it->second.fd);
      it = peers_.erase(it);
    } else {
      ++it;
    }
  }
  for (const std::string& path : present) {
    if (peers_.count(path) != 0u) continue;
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) continue;
    const sockaddr_un a = address_of(path);
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const bool dead = errno == ECONNREFUSED;
      ::close(fd);
      if (dead) ::unlink(path.c_str());
      continue;
    }
    peers_[path] = Peer{fd};
  }
}

std::size_t UnixCanPort::peer_count() {
  refresh_peers(true);
  return peers_.size();
}

void UnixCanPort::push_local(const CanFrame& f) {
  if (!local_.push_back(f)) ++stats_.rx_overruns;
}

void UnixCanPort::update_bus_off(TimeUs now) {
  if (bus_off_ && now >= bus_off_until_us_) {
    bus_off_ = false;
    bus_off_ended_us_ = bus_off_until_us_;
    CanFrame e;
    e.can_id = kCanErrFlag | kCanErrRestarted;
    e.len = 8;
    e.timestamp_us = now;
    push_local(e);
  }
}

void UnixCanPort::force_bus_off(TimeUs duration_us) {
  const TimeUs now = monotonic_now_us();
  bus_off_ = true;
  bus_off_until_us_ = now + duration_us;
  ++stats_.bus_off_events;
  CanFrame e;
  e.can_id = kCanErrFlag | kCanErrBusOff;
  e.len = 8;
  e.timestamp_us = now;
  push_local(e);
}

CanBusState UnixCanPort::state() const { return bus_off_ ? CanBusState::bus_off : CanBusState::error_active; }

HalStatus UnixCanPort::set_filters(const CanFilter* filters, std::size_t count) {
  filters_.assign(filters, filters + count);
  return HalStatus::ok;
}

HalStatus UnixCanPort::send(const CanFrame& frame, TimeUs deadline_us) {
  if (!is_valid_frame(frame)) return HalStatus::invalid_argument;
  const TimeUs now = monotonic_now_us();
  update_bus_off(now);
  if (bus_off_) return HalStatus::bus_off;
  if (now > deadline_us) {
    ++stats_.tx_deadline_missed;
    return HalStatus::deadline_missed;
  }
  refresh_peers(false);
  CanFrame wire = frame;
  wire.timestamp_us = now;
  bool missed = false;
  std::vector<std::string> dead;
  for (auto& [path, peer] : peers_) {
    for (;;) {
      const ssize_t n = ::send(peer.fd, &wire, sizeof wire, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n == static_cast<ssize_t>(sizeof wire)) break;
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        // The peer's queue is full: wait for room, but not past the deadline.
        const TimeUs left = deadline_us - monotonic_now_us();
        if (left <= 0) {
          missed = true;
          break;
        }
        pollfd p{peer.fd, POLLOUT, 0};
        ::poll(&p, 1, static_cast<int>(std::min<TimeUs>((left + 999) / 1000, 1000)));
        continue;
      }
      if (n < 0 && (errno == ECONNREFUSED || errno == ENOTCONN || errno == ENOENT)) dead.push_back(path);
      break;
    }
  }
  for (const auto& path : dead) drop_peer(path, true);
  if (missed) {
    ++stats_.tx_deadline_missed;
    return HalStatus::deadline_missed;
  }
  ++stats_.tx_frames;
  return HalStatus::ok;
}

HalStatus UnixCanPort::receive(CanFrame& out) {
  const TimeUs now = monotonic_now_us();
  update_bus_off(now);
  if (!local_.empty()) {
    out = local_.front();
    local_.pop_front();
    ++stats_.error_frames;
    return HalStatus::ok;
  }
  if (!delayed_.empty() && delayed_.front().due_us <= now) {
    out = delayed_.front().frame;
    delayed_.erase(delayed_.begin());
    if (out.is_error()) {
      ++stats_.error_frames;
    } else {
      ++stats_.rx_frames;
    }
    return HalStatus::ok;
  }
  for (;;) {
    CanFrame f;
    const ssize_t n = ::recv(fd_, &f, sizeof f, MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EINTR) continue;
      return HalStatus::empty;
    }
    if (n != static_cast<ssize_t>(sizeof f) || !is_valid_frame(f)) {
      ++stats_.bus_errors;  // not a visforce frame datagram
      continue;
    }
    if (bus_off_ || f.timestamp_us < bus_off_ended_us_) continue;  // a bus-off node hears nothing
    if (!filter_accepts(filters_.data(), filters_.size(), f)) continue;
    switch (rng_.fate(options_.faults, f)) {
      case FrameFate::drop: continue;
      case FrameFate::corrupt:
        ++stats_.bus_errors;
        out = crc_error_frame(f.timestamp_us, 0, 0);
        ++stats_.error_frames;
        return HalStatus::ok;
      case FrameFate::delay: {
        if (delayed_.size() >= options_.delay_capacity) {
          ++stats_.rx_overruns;
          continue;
        }
        Held h{f.timestamp_us + options_.faults.delay_us, f};
        h.frame.timestamp_us = h.due_us;
        auto it = std::upper_bound(delayed_.begin(), delayed_.end(), h.due_us,
                                   [](TimeUs t, const Held& x) { return t < x.due_us; });
        delayed_.insert(it, h);
        continue;
      }
      case FrameFate::wrong_id:  // only the in-process bus's rules re-address frames
      case FrameFate::deliver: break;
    }
    out = f;
    if (f.is_error()) {
      ++stats_.error_frames;
    } else {
      ++stats_.rx_frames;
    }
    return HalStatus::ok;
  }
}

bool UnixCanPort::wait_readable(TimeUs timeout_us) {
  const TimeUs now = monotonic_now_us();
  if (!local_.empty()) return true;
  TimeUs wait = timeout_us;
  if (!delayed_.empty()) {
    if (delayed_.front().due_us <= now) return true;
    wait = std::min(wait, delayed_.front().due_us - now);
  }
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>(std::max<TimeUs>(0, (wait + 999) / 1000));
  const int r = ::poll(&p, 1, ms);
  if (r > 0) return true;
  return !delayed_.empty() && delayed_.front().due_us <= monotonic_now_us();
}

}  // namespace visforce::hal::posix
