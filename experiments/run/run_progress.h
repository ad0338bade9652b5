/// @file run_progress.h
/// @brief Progress of `ibatm run`: a bar with ETA on a terminal, one line per render otherwise.
#pragma once

#include "experiments/run/run_text.h"

#include <mutex>
#include <ostream>
#include <string>

namespace ibatm {

class Progress {
public:
    Progress(std::ostream& out, int total, bool bar) : mOut(out), mTotal(total), mBar(bar), mStart(RunClock::now()) {}

    /// One render (or copy) finished; `what` says how.
    void done(const std::string& name, const std::string& what);
    /// A line that must not be overwritten by the bar.
    void message(const std::string& line);
    void finish();

private:
    std::ostream& mOut;
    int mTotal, mDone = 0;
    bool mBar;
    RunClock::time_point mStart;
    std::mutex mMutex;
};

}  // namespace ibatm
