#include "experiments/explorer/hangup_watch.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace ibatm {

namespace {

/// The address and port of a socket's end as text and number ("" when not IP).
bool endpoint(const sockaddr_storage& a, std::string& addr, int& port)
{
    char buf[INET6_ADDRSTRLEN] = {};
    if (a.ss_family == AF_INET) {
        const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
        inet_ntop(AF_INET, &v4->sin_addr, buf, sizeof buf);
        port = ntohs(v4->sin_port);
    } else if (a.ss_family == AF_INET6) {
        const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
        inet_ntop(AF_INET6, &v6->sin6_addr, buf, sizeof buf);
        port = ntohs(v6->sin6_port);
    } else {
        return false;
    }
    addr = buf;
    return true;
}

/// The descriptor of this process's TCP socket with these ends, or -1.
int findSocket(const std::string& remoteAddr, int remotePort, int localPort)
{
    DIR* dir = ::opendir("/proc/self/fd");
    if (!dir) return -1;
    int found = -1;
    while (const dirent* e = ::readdir(dir)) {
        char* end = nullptr;
        const long fd = std::strtol(e->d_name, &end, 10);
        if (end == e->d_name || *end != '\0') continue;
        sockaddr_storage peer {}, local {};
        socklen_t pl = sizeof peer, ll = sizeof local;
        if (::getpeername(int(fd), reinterpret_cast<sockaddr*>(&peer), &pl) != 0) continue;
        if (::getsockname(int(fd), reinterpret_cast<sockaddr*>(&local), &ll) != 0) continue;
        std::string pa, la;
        int pp = 0, lp = 0;
        if (endpoint(peer, pa, pp) && endpoint(local, la, lp) && pa == remoteAddr && pp == remotePort &&
            lp == localPort) {
            found = int(fd);
            break;
        }
    }
    ::closedir(dir);
    return found;
}

}  // namespace

HangupWatch::HangupWatch(const std::string& remoteAddr, int remotePort, int localPort, std::atomic<uint64_t>& stop)
{
    const int fd = findSocket(remoteAddr, remotePort, localPort);
    if (fd < 0) return;
    mWake = ::eventfd(0, EFD_CLOEXEC);
    if (mWake < 0) return;
    // The handler owns the socket until it returns, and this thread ends before that.
    mThread = std::thread([this, fd, &stop] {
        pollfd p[2] = {{fd, POLLRDHUP, 0}, {mWake, POLLIN, 0}};
        while (::poll(p, 2, -1) < 0 && errno == EINTR) {
        }
        if (p[0].revents & (POLLRDHUP | POLLHUP | POLLERR | POLLNVAL)) stop.fetch_add(1);
    });
}

HangupWatch::~HangupWatch()
{
    if (mThread.joinable()) {
        const uint64_t one = 1;
        while (::write(mWake, &one, sizeof one) < 0 && errno == EINTR) {
        }
        mThread.join();
    }
    if (mWake >= 0) ::close(mWake);
}

}  // namespace ibatm
