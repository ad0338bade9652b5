#include "experiments/run/run_lock.h"

#include "core/errors.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

namespace ibatm {

namespace fs = std::filesystem;

RunLock::RunLock(const std::string& dir)
{
    const std::string path = (fs::path(dir) / ".lock").string();
    mFd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (mFd < 0) throw IoError(path, "cannot create the lock file");
    if (::flock(mFd, LOCK_EX | LOCK_NB) != 0) {
        ::close(mFd);
        throw IoError(dir, "another `ibatm run` is writing this experiment");
    }
}

RunLock::~RunLock() { ::close(mFd); }

void removeStaleTemporaries(const std::string& dir)
{
    std::error_code ec;
    std::vector<fs::path> stale;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
        const std::string n = it->path().filename().string();
        if (it->is_regular_file() && n.size() > 1 && n[0] == '.' && n.find(".tmp.") != std::string::npos)
            stale.push_back(it->path());
    }
    for (const auto& p : stale) fs::remove(p, ec);
}

}  // namespace ibatm
