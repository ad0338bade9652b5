/// @file render_gate.h
/// @brief One frame at a time, the newest first: a newer request supersedes the older.
///
/// Each request takes a ticket (the gate's generation after counting itself) and renders
/// under the render lock with a CancelFlag on a stop counter of its own, registered with
/// the gate while it renders (Active). A newer ticket raises the registered counter: the
/// older render stops before its next tile (tile_scheduler.h) and its request answers
/// "superseded" instead of a frame. A request whose ticket is no longer the newest when
/// the lock is free does not render at all. The counter is the request's own so that
/// other causes can stop it too (a client that hung up: hangup_watch.h).
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>

namespace ibatm {

class RenderGate {
public:
    /// A new request: every older ticket is superseded from now on.
    uint64_t ticket()
    {
        const uint64_t t = ++mGeneration;  // before the active render is stopped (see Active)
        const std::lock_guard lock(mActiveLock);
        if (mActive) mActive->fetch_add(1);
        return t;
    }
    bool current(uint64_t ticket) const { return mGeneration.load() == ticket; }

    /// Registers a render's stop counter while it renders. Register first, then check
    /// current(): a ticket taken after the check then finds the counter registered.
    class Active {
    public:
        Active(RenderGate& gate, std::atomic<uint64_t>& stop) : mGate(gate) { set(&stop); }
        ~Active() { set(nullptr); }
        Active(const Active&) = delete;
        Active& operator=(const Active&) = delete;

    private:
        void set(std::atomic<uint64_t>* stop)
        {
            const std::lock_guard lock(mGate.mActiveLock);
            mGate.mActive = stop;
        }
        RenderGate& mGate;
    };

private:
    std::atomic<uint64_t> mGeneration{0};
    std::mutex mActiveLock;
    std::atomic<uint64_t>* mActive = nullptr;
};

}  // namespace ibatm
