/// @file render_gate.h
/// @brief One frame at a time, the newest first: a newer request supersedes the older.
///
/// Each request takes a ticket (the gate's generation after counting itself) and
/// renders under the gate's lock with a CancelFlag on its ticket: a newer ticket
/// raises the flag, the older render stops before its next tile (tile_scheduler.h)
/// and its request answers "superseded" instead of a frame. A request whose ticket is
/// no longer the newest when the lock is free does not render at all.
#pragma once

#include "core/render_settings.h"

#include <atomic>
#include <cstdint>
#include <mutex>

namespace ibatm {

class RenderGate {
public:
    /// A new request: every older ticket is superseded from now on.
    uint64_t ticket() { return ++mGeneration; }
    bool current(uint64_t ticket) const { return mGeneration.load() == ticket; }
    CancelFlag flag(uint64_t ticket) const { return {&mGeneration, ticket}; }
    /// Held while rendering: the session's volume and bound measures are shared.
    std::mutex& lock() { return mLock; }

private:
    std::atomic<uint64_t> mGeneration{0};
    std::mutex mLock;
};

}  // namespace ibatm
