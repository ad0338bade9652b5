#include "experiments/run/run_progress.h"

namespace ibatm {

void Progress::done(const std::string& name, const std::string& what)
{
    std::lock_guard lock(mMutex);
    ++mDone;
    const double elapsed = msSince(mStart) / 1e3;
    const double eta = mDone > 0 ? elapsed / mDone * (mTotal - mDone) : 0;
    if (mBar) {
        constexpr int kWidth = 28;
        const int filled = mTotal > 0 ? kWidth * mDone / mTotal : kWidth;
        mOut << "\r\033[K[" << std::string(size_t(filled), '#') << std::string(size_t(kWidth - filled), '.') << "] "
             << mDone << "/" << mTotal << "  " << name << "  " << what << "  ETA " << formatDuration(eta) << std::flush;
    } else {
        mOut << "[" << mDone << "/" << mTotal << "] " << name << ": " << what << " (elapsed "
             << formatDuration(elapsed) << ", ETA " << formatDuration(eta) << ")\n"
             << std::flush;
    }
}

void Progress::message(const std::string& line)
{
    std::lock_guard lock(mMutex);
    mOut << (mBar ? "\r\033[K" : "") << line << "\n" << std::flush;
}

void Progress::finish()
{
    if (mBar && mTotal > 0) mOut << "\n";
}

}  // namespace ibatm
