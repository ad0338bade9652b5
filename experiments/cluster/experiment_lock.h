/// @file experiment_lock.h
/// @brief Which runs of one experiment folder may write at the same time.
///
/// - A plain `ibatm run` holds results/<experiment>/.lock exclusively: it rewrites
///   metrics.csv, the montage and the reports from every record, so it refuses while
///   any other run of the experiment, plain or shard, is writing records.
/// - `ibatm run --shard I/N` holds .lock shared, so the shards of an array run together
///   (and a plain run waits for them to end), and .lock.shard-I-of-N exclusively, so a
///   shard started twice (a resubmission while the first still runs) refuses.
///
/// flock(2) locks are released by the kernel when a process dies, so a killed run
/// never leaves a stale lock; on NFS they are byte-range locks seen by every client.
#pragma once

#include "experiments/cluster/shard.h"

#include <optional>
#include <string>

namespace ibatm {

class ExperimentLock {
public:
    /// @throw IoError naming the folder and what holds it.
    ExperimentLock(const std::string& dir, const std::optional<ShardSpec>& shard);
    ~ExperimentLock();
    ExperimentLock(const ExperimentLock&) = delete;
    ExperimentLock& operator=(const ExperimentLock&) = delete;

private:
    int mShared = -1, mShard = -1;
};

}  // namespace ibatm
