#include "nadine/cli/mesh_lock.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>

namespace nadine::cli {

namespace {

socklen_t abstract_address(int domain, const std::string& service, sockaddr_un& address) {
  std::memset(&address, 0, sizeof(address));
  address.sun_family = AF_UNIX;
  std::string name = "nadine-up-domain-" + std::to_string(domain) + "-" + service;
  if (name.size() > sizeof(address.sun_path) - 1) name.resize(sizeof(address.sun_path) - 1);
  // sun_path[0] == '\0': the abstract namespace; the length, not a terminator, ends the name.
  std::memcpy(address.sun_path + 1, name.data(), name.size());
  return static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
}

}  // namespace

std::optional<MeshLock> MeshLock::acquire(int domain, const std::string& service, Holder& holder) {
  sockaddr_un address;
  const socklen_t length = abstract_address(domain, service, address);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::nullopt;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), length) == 0 && ::listen(fd, 4) == 0) return MeshLock(fd);
  ::close(fd);
  // Taken: ask the holder who it is (a pending connection is enough for SO_PEERCRED).
  holder = {};
  const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);  // a full backlog must not block
  if (probe >= 0) {
    if (::connect(probe, reinterpret_cast<sockaddr*>(&address), length) == 0) {
      ucred credentials{};
      socklen_t size = sizeof(credentials);
      if (::getsockopt(probe, SOL_SOCKET, SO_PEERCRED, &credentials, &size) == 0) holder.pid = credentials.pid;
    }
    ::close(probe);
  }
  return std::nullopt;
}

MeshLock::~MeshLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace nadine::cli
