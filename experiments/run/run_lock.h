/// @file run_lock.h
/// @brief One `ibatm run` at a time per results folder, and the temporaries a killed run left.
#pragma once

#include <string>

namespace ibatm {

/// Holds an exclusive lock on `dir/.lock` for its lifetime.
class RunLock {
public:
    /// @throw IoError when the lock file cannot be made or another run holds it.
    explicit RunLock(const std::string& dir);
    ~RunLock();
    RunLock(const RunLock&) = delete;
    RunLock& operator=(const RunLock&) = delete;

private:
    int mFd = -1;
};

/// Removes temporaries a killed run left behind (hidden `.NAME.tmp.PID` files) under `dir`.
void removeStaleTemporaries(const std::string& dir);

}  // namespace ibatm
