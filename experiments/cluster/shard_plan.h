/// @file shard_plan.h
/// @brief `ibatm run --shard I/N` on the run's plan: the renders outside the shard are
///        not selected (experiments/run/run_plan.h).
#pragma once

#include "experiments/cluster/shard.h"
#include "experiments/run/run_plan.h"

namespace ibatm {

/// Deselects (selected = false, Action::NotSelected) every render of `plan` outside
/// shard `shard` (selectShard). Call after planRun() and before checkUpToDate(): the
/// split depends only on the plan, never on the records on disk.
void keepShard(RunPlan& plan, const ShardSpec& shard);

}  // namespace ibatm
