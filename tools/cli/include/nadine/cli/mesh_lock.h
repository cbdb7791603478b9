#pragma once
// One copy of each service per DDS domain: `nadine up` holds a lock per service it launches, named
// after the domain and the service, for as long as it runs. A second `nadine up` that would launch
// a service already running on that domain is refused and told the pid of the first; one that
// launches other services (`--only`, the rest of a mesh) is not.
//
// A lock is a listening Unix socket in the abstract namespace ("\0nadine-up-domain-N-SERVICE"): the
// kernel releases it when the process ends however it ends (SIGKILL included), so there is no
// stale lock file to clean up, and nothing is written to disk. Abstract sockets belong to the
// network namespace, which is exactly the reach of the loopback-only DDS defaults: two meshes in
// two namespaces (parallel tests) do not collide, two in one namespace do. The holder's pid is
// read with SO_PEERCRED by connecting to it.
#include <sys/types.h>

#include <optional>
#include <string>

namespace nadine::cli {

class MeshLock {
 public:
  struct Holder {
    pid_t pid = 0;  // 0 when the kernel did not say
  };
  // Takes the lock of `service` on `domain`, or says who holds it.
  static std::optional<MeshLock> acquire(int domain, const std::string& service, Holder& holder);
  MeshLock(MeshLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  MeshLock& operator=(MeshLock&&) = delete;
  MeshLock(const MeshLock&) = delete;
  ~MeshLock();

 private:
  explicit MeshLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace nadine::cli
