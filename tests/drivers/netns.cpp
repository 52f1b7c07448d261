#include "netns.hpp"

#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rangesift::testing {

bool enter_private_netns() {
  if (unshare(CLONE_NEWNET) != 0) {
    std::fprintf(stderr, "unshare(CLONE_NEWNET): %s: GigE tests skipped\n", std::strerror(errno));
    return false;
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  bool ok = ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP | IFF_RUNNING);
  ok = ok && ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  close(fd);
  if (!ok) {
    std::fprintf(stderr, "cannot bring lo up in the private namespace: %s\n", std::strerror(errno));
    return false;
  }
  // Refuse to go on if anything but lo is visible.
  struct if_nameindex* names = if_nameindex();
  bool only_lo = names != nullptr;
  for (struct if_nameindex* n = names; n && n->if_index != 0; ++n)
    only_lo = only_lo && std::strcmp(n->if_name, "lo") == 0;
  if (names) if_freenameindex(names);
  if (!only_lo) std::fprintf(stderr, "private network namespace shows more than lo\n");
  return only_lo;
}

}  // namespace rangesift::testing
