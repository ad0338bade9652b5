/// @file hangup_watch.h
/// @brief Stops a render whose client has gone: a thread watches the request's socket.
///
/// cpp-httplib 0.11 does not tell a handler that its client disconnected, so the watch
/// finds the request's own socket (the one whose two ends are the request's local and
/// remote address) and polls it for a hang-up while the handler renders. On a hang-up
/// it raises `stop`, the render's CancelFlag, and the render ends before its next tile.
/// A client that half-closes its side after the request (shutdown(SHUT_WR)) counts as
/// gone: browsers and the usual HTTP clients do not. The destructor wakes the thread
/// through an eventfd, so ending a watch costs no poll interval (it held every frame's
/// answer up to 10 ms).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

namespace ibatm {

class HangupWatch {
public:
    /// Watches the connection from remoteAddr:remotePort to localPort until destroyed;
    /// does nothing when that socket cannot be found.
    HangupWatch(const std::string& remoteAddr, int remotePort, int localPort, std::atomic<uint64_t>& stop);
    ~HangupWatch();
    HangupWatch(const HangupWatch&) = delete;
    HangupWatch& operator=(const HangupWatch&) = delete;

private:
    int mWake = -1;  ///< eventfd the destructor signals
    std::thread mThread;
};

}  // namespace ibatm
