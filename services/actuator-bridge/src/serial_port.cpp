#include "nadine/actuator/serial_port.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace nadine::actuator {
namespace {

bool device_gone(int err) { return err == EIO || err == ENXIO || err == ENODEV || err == EBADF || err == EPIPE; }

}  // namespace

unsigned int TermiosSerialPort::speed_constant(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1152000: return B1152000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 2500000: return B2500000;
    case 3000000: return B3000000;
    case 3500000: return B3500000;
    case 4000000: return B4000000;
    default: return 0;
  }
}

Status TermiosSerialPort::open() {
  if (fd_ >= 0) return {};
  const unsigned int speed = speed_constant(baud_);
  if (speed == 0) return make_error(ErrorCode::kInvalidArgument, describe() + ": no termios speed for this baud");
  const int fd = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    return make_error(err == ENOENT ? ErrorCode::kNotFound : ErrorCode::kUnavailable,
                      describe() + ": open: " + std::strerror(err));
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const int err = errno;
    ::close(fd);
    return make_error(ErrorCode::kIo, describe() + ": not a terminal: " + std::strerror(err));
  }
  ::cfmakeraw(&tio);  // 8 data bits, no parity, no echo, no line discipline
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(fd);
    return make_error(ErrorCode::kIo, describe() + ": tcsetattr: " + std::strerror(err));
  }
  ::tcflush(fd, TCIOFLUSH);
  fd_ = fd;
  return {};
}

void TermiosSerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Error TermiosSerialPort::lost(const std::string& what, int err) {
  close();
  return make_error(ErrorCode::kUnavailable, describe() + ": " + what + ": " + std::strerror(err));
}

Status TermiosSerialPort::write_all(ByteView bytes, int timeout_ms) {
  if (fd_ < 0) return make_error(ErrorCode::kUnavailable, describe() + ": not open");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    const int err = n < 0 ? errno : EAGAIN;
    if (err == EINTR) continue;
    if (err != EAGAIN && err != EWOULDBLOCK) return lost("write", err);
    pollfd p{fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r == 0) {
      return make_error(ErrorCode::kTimeout, describe() + ": write timed out with " +
                                                 std::to_string(bytes.size() - done) + " bytes left");
    }
    if (r < 0 && errno != EINTR) return lost("poll", errno);
    if (r > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) return lost("write", EIO);
  }
  return {};
}

Result<std::size_t> TermiosSerialPort::read_some(std::uint8_t* buffer, std::size_t size, int timeout_ms) {
  if (fd_ < 0) return make_error(ErrorCode::kUnavailable, describe() + ": not open");
  while (true) {
    const ssize_t n = ::read(fd_, buffer, size);
    if (n > 0) return static_cast<std::size_t>(n);
    const int err = n < 0 ? errno : EAGAIN;  // 0 from a tty with VMIN 0: nothing there yet
    if (err == EINTR) continue;
    if (err != EAGAIN && err != EWOULDBLOCK) {
      if (device_gone(err)) return lost("read", err);
      return make_error(ErrorCode::kIo, describe() + ": read: " + std::strerror(err));
    }
    if (timeout_ms <= 0) return std::size_t{0};
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r == 0) return std::size_t{0};
    if (r < 0) {
      if (errno == EINTR) continue;
      return lost("poll", errno);
    }
    if ((p.revents & POLLIN) == 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) return lost("read", EIO);
    timeout_ms = 0;  // data is there now; read it without waiting again
  }
}

}  // namespace nadine::actuator
