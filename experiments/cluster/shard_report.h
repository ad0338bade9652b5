/// @file shard_report.h
/// @brief Who rendered what: each shard's report file and provenance's list of the
///        shards and hosts behind an experiment's records.
///
/// A shard run writes results/<experiment>/shards/I-of-N.json (host, process, times,
/// counts, the scheduler's job ids) instead of the experiment's tables; every record
/// (metrics.json) it writes carries its host and shard. The plain run that collects
/// lists, in provenance.json, the shards and hosts of the records in its table.
#pragma once

#include "experiments/cluster/shard.h"
#include "experiments/json_writer.h"
#include "experiments/run/run_record.h"  // RecordOrigin

#include <string>
#include <vector>

namespace ibatm {

/// This machine's name (gethostname), "" where unknown.
std::string hostName();

struct ShardRunCounts {
    int assigned = 0, rendered = 0, copied = 0, skipped = 0, failed = 0;
};

/// Writes shards/I-of-N.json under `outDir` (atomically).
void writeShardReport(const std::string& outDir, const ShardSpec& shard, const ShardRunCounts& counts,
                      const std::string& started, const std::string& finished);

/// Writes "hosts" (records per host) and "shards" (per shard of the records: its
/// records, hosts and, where its report exists, the report) into an open JSON object.
void writeShardListing(JsonWriter& json, const std::string& outDir, const std::vector<RecordOrigin>& records);

}  // namespace ibatm
