#include "experiments/cluster/shard_report.h"

#include "experiments/stats_file.h"

#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

/// The scheduler's names for the task, where it set them.
constexpr const char* kJobVariables[] = {"SLURM_JOB_ID",        "SLURM_ARRAY_JOB_ID", "SLURM_ARRAY_TASK_ID",
                                         "SLURM_JOB_PARTITION", "SLURM_CLUSTER_NAME", "JOB_COMPLETION_INDEX"};

/// The report's numbers; the rest (times, job ids) are text.
const std::set<std::string> kCounts = {"pid", "assigned", "rendered", "copied", "skipped", "failed"};

fs::path reportPath(const std::string& outDir, const std::string& shardText)
{
    std::string name = shardText;
    name.replace(name.find('/'), 1, "-of-");
    return fs::path(outDir) / "shards" / (name + ".json");
}

}  // namespace

std::string hostName()
{
    char buf[256] = {};
    if (::gethostname(buf, sizeof buf - 1) != 0) return "";
    return buf;
}

void writeShardReport(const std::string& outDir, const ShardSpec& shard, const ShardRunCounts& counts,
                      const std::string& started, const std::string& finished)
{
    JsonWriter j;
    j.beginObject();
    j.field("shard", shard.text()).field("host", hostName()).field("pid", int(::getpid()));
    j.field("started", started).field("finished", finished);
    j.field("assigned", counts.assigned).field("rendered", counts.rendered).field("copied", counts.copied);
    j.field("skipped", counts.skipped).field("failed", counts.failed);
    for (const char* v : kJobVariables)
        if (const char* value = std::getenv(v); value && *value) j.field(v, std::string(value));
    j.endObject();
    const fs::path path = reportPath(outDir, shard.text());
    fs::create_directories(path.parent_path());
    writeTextAtomic(path.string(), j.str() + "\n");
}

void writeShardListing(JsonWriter& json, const std::string& outDir, const std::vector<RecordOrigin>& records)
{
    std::map<std::string, int> hosts;
    std::map<std::string, std::map<std::string, int>> shards;  // shard → host → records
    for (const auto& r : records) {
        ++hosts[r.host];
        if (!r.shard.empty()) ++shards[r.shard][r.host];
    }
    json.key("hosts").beginObject();
    for (const auto& [host, n] : hosts) json.field(host.empty() ? "unknown" : host, n);
    json.endObject();
    json.key("shards").beginObject();
    for (const auto& [shard, byHost] : shards) {
        json.key(shard).beginObject();
        int n = 0;
        for (const auto& h : byHost) n += h.second;
        json.field("records", n);
        json.key("hosts").beginObject();
        for (const auto& [host, k] : byHost) json.field(host.empty() ? "unknown" : host, k);
        json.endObject();
        // The shard's last run, as its report says (it may have run more than once).
        try {
            const YAML::Node rep = YAML::LoadFile(reportPath(outDir, shard).string());
            json.key("last_run").beginObject();
            for (const auto& kv : rep)
                if (kv.second.IsScalar() && kv.first.Scalar() != "shard") {
                    const std::string& k = kv.first.Scalar();
                    if (kCounts.count(k)) json.field(k, kv.second.as<int>());
                    else json.field(k, kv.second.Scalar());
                }
            json.endObject();
        } catch (const YAML::Exception&) {
            // No report (deleted, or a shard killed before it wrote one): the records say enough.
        }
        json.endObject();
    }
    json.endObject();
}

}  // namespace ibatm
