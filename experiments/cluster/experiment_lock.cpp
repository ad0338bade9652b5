#include "experiments/cluster/experiment_lock.h"

#include "core/errors.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <set>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

constexpr const char* kShardLockPrefix = ".lock.shard-";

int openLockFile(const fs::path& path)
{
    const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(path.string(), "cannot create the lock file");
    return fd;
}

/// The shards whose lock is held now ("1/4", ...), for the message of a refused run.
std::set<std::string> runningShards(const fs::path& dir)
{
    std::set<std::string> running;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string n = e.path().filename().string();
        if (n.rfind(kShardLockPrefix, 0) != 0) continue;
        const int fd = ::open(e.path().c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) continue;
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
            std::string s = n.substr(std::string(kShardLockPrefix).size());  // I-of-N
            const size_t of = s.find("-of-");
            running.insert(of == std::string::npos ? s : s.substr(0, of) + "/" + s.substr(of + 4));
        }
        ::close(fd);
    }
    return running;
}

}  // namespace

ExperimentLock::ExperimentLock(const std::string& dir, const std::optional<ShardSpec>& shard)
{
    const fs::path d(dir);
    if (shard) {
        const fs::path own = d / (kShardLockPrefix + std::to_string(shard->index) + "-of-" + std::to_string(shard->count));
        mShard = openLockFile(own);
        if (::flock(mShard, LOCK_EX | LOCK_NB) != 0) {
            ::close(mShard);
            throw IoError(dir, "shard " + shard->text() + " of this experiment is already running");
        }
    }
    mShared = openLockFile(d / ".lock");
    if (::flock(mShared, (shard ? LOCK_SH : LOCK_EX) | LOCK_NB) == 0) return;
    ::close(mShared);
    if (shard) {
        ::close(mShard);
        throw IoError(dir, "a plain `ibatm run` of this experiment is writing it; run the shards after it");
    }
    std::string list;
    for (const auto& s : runningShards(d)) list += (list.empty() ? "" : ", ") + s;
    throw IoError(dir, list.empty() ? "another `ibatm run` is writing this experiment"
                                    : "shards " + list + " of this experiment are running; collect after they end");
}

ExperimentLock::~ExperimentLock()
{
    if (mShared >= 0) ::close(mShared);
    if (mShard >= 0) ::close(mShard);
}

}  // namespace ibatm
