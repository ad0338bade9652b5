// `ibatm run --shard` in-process: the shards' records make the table a single run
// makes, the collecting run renders nothing, provenance names shards and hosts; and
// the locks let shards run together while the same shard twice, or a plain run during
// shards, refuses.
#include "core/errors.h"
#include "experiments/cluster/experiment_lock.h"
#include "experiments/cluster/shard_report.h"
#include "experiments/experiment_runner.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace ibatm {
namespace {

namespace fs = std::filesystem;

/// 2 × 4 points in three variants (24 renders, one reference), 32² on a 20³ sphere;
/// mip_again sets the default offset, so its renders are mip's (copied, and only
/// possible when each copy is in its source's shard).
const char* kExperiment = R"(experiment: shards
base:
  volume: {generator: sphere, size: 20}
  camera: {type: orbit, width: 32, height: 32}
  compositing: {weights: {}}
variants:
  atm: {set: {compositing.mode: ibatm}}
  mip: {set: {compositing.mode: mip}}
  mip_again: {set: {compositing.mode: mip, sampling.offset: 0.5}}
sweep:
  grid:
    compositing.weights.max_intensity: [0, 1]
    sampling.step: [0.5, 1, 1.5, 2]
reference: atm+max_intensity=0,step=0.5
metrics: [psnr, mean_brightness]
)";

class ShardRun : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("ibatm_shard_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
        std::ofstream(mDir / "shards.yaml") << kExperiment;
    }
    void TearDown() override { fs::remove_all(mDir); }

    RunSummary run(const std::string& out, std::optional<ShardSpec> shard)
    {
        RunOptions o;
        o.experimentFile = (mDir / "shards.yaml").string();
        o.outRoot = (mDir / out).string();
        o.dataRoot = (mDir / "no_data").string();
        o.plots = false;
        o.shard = shard;
        o.out = &mLog;
        return runExperiment(o);
    }
    /// metrics.csv without the columns of times and of the batch of the run that rendered
    /// it (its id and size: a walk larger than a shard's share is cut between shards).
    std::vector<std::string> table(const std::string& out) const
    {
        std::ifstream in(mDir / out / "shards" / "metrics.csv");
        std::vector<std::string> lines;
        std::vector<size_t> dropped;  // column indices, descending
        for (std::string l; std::getline(in, l);) {
            std::vector<std::string> f(1);
            bool quoted = false;
            for (const char c : l) {  // CSV: commas inside quotes belong to the field
                if (c == '"') quoted = !quoted;
                if (c == ',' && !quoted) f.emplace_back();
                else f.back() += c;
            }
            if (lines.empty())
                for (size_t c = f.size(); c-- > 0;)
                    if (f[c] == "render_ms" || f[c] == "batch" || f[c] == "batch_size" || f[c] == "batch_ms") dropped.push_back(c);
            for (const size_t c : dropped)
                if (c < f.size()) f.erase(f.begin() + std::ptrdiff_t(c));
            std::string row;
            for (const auto& c : f) row += c + ",";
            lines.push_back(row);
        }
        return lines;
    }

    fs::path mDir;
    std::ostringstream mLog;
};

TEST_F(ShardRun, ShardsThenAPlainRunGiveTheSingleRunsTable)
{
    const RunSummary one = run("one", std::nullopt);
    ASSERT_EQ(one.failed, 0) << mLog.str();
    ASSERT_EQ(one.rendered + one.copied, 24);
    ASSERT_EQ(one.copied, 8);

    int rendered = 0, copied = 0;
    for (int s = 0; s < 3; ++s) {
        const RunSummary r = run("sharded", ShardSpec{s, 3});
        ASSERT_EQ(r.failed, 0) << mLog.str();
        rendered += r.rendered;
        copied += r.copied;
        EXPECT_FALSE(fs::exists(mDir / "sharded" / "shards" / "metrics.csv")) << "a shard wrote the table";
        EXPECT_TRUE(fs::exists(mDir / "sharded" / "shards" / "shards" / (std::to_string(s) + "-of-3.json")));
    }
    // Every render once (the reference may be rendered by each shard that needs it;
    // here the first shard has finished it before the others start).
    EXPECT_EQ(rendered + copied, 24);
    EXPECT_EQ(copied, 8);  // mip_again's, each with its source in its shard

    const RunSummary collect = run("sharded", std::nullopt);
    EXPECT_EQ(collect.rendered + collect.copied, 0);
    EXPECT_EQ(collect.skipped, 24);
    EXPECT_EQ(table("sharded"), table("one"));
    for (const char* f : {"montage.png", "index.html", "provenance.json"})
        EXPECT_TRUE(fs::exists(mDir / "sharded" / "shards" / f)) << f;

    const YAML::Node prov = YAML::LoadFile((mDir / "sharded" / "shards" / "provenance.json").string());
    EXPECT_EQ(prov["hosts"][hostName()].as<int>(), 24);
    int records = 0;
    for (int s = 0; s < 3; ++s) {
        const YAML::Node sh = prov["shards"][std::to_string(s) + "/3"];
        ASSERT_TRUE(sh.IsMap()) << s;
        records += sh["records"].as<int>();
        EXPECT_EQ(sh["last_run"]["host"].as<std::string>(), hostName());
        EXPECT_EQ(sh["last_run"]["failed"].as<int>(), 0);
    }
    EXPECT_EQ(records, 24);
    const YAML::Node rec = YAML::LoadFile((mDir / "sharded" / "shards" / "mip+max_intensity=1,step=1" / "metrics.json").string());
    EXPECT_EQ(rec["host"].as<std::string>(), hostName());
    EXPECT_EQ(rec["shard"].as<std::string>().substr(1), "/3");
}

TEST_F(ShardRun, AResumedShardRendersOnlyWhatItLacks)
{
    run("sharded", ShardSpec{1, 2});
    // A killed shard: one of its records lost.
    std::string victim;
    for (const auto& e : fs::directory_iterator(mDir / "sharded" / "shards")) {
        const fs::path rec = e.path() / "metrics.json";
        if (fs::exists(rec) && YAML::LoadFile(rec.string())["shard"].as<std::string>() == "1/2" &&
            e.path().filename().string().rfind("mip", 0) == 0) {
            victim = e.path().filename().string();
            fs::remove(rec);
            break;
        }
    }
    ASSERT_FALSE(victim.empty());
    const RunSummary again = run("sharded", ShardSpec{1, 2});
    EXPECT_EQ(again.rendered + again.copied, 1) << mLog.str();
    EXPECT_TRUE(fs::exists(mDir / "sharded" / "shards" / victim / "metrics.json"));
}

TEST_F(ShardRun, AShardLeavesThePeersTemporariesAndThePlainRunClearsThem)
{
    run("sharded", ShardSpec{0, 2});
    // A peer's half-written image (another shard, another host) in a shared reference.
    const fs::path tmp = mDir / "sharded" / "shards" / "atm+max_intensity=0,step=0.5" / ".out.png.tmp.999999";
    std::ofstream(tmp) << "partial";
    run("sharded", ShardSpec{1, 2});
    EXPECT_TRUE(fs::exists(tmp)) << "a shard removed a temporary another shard may be writing";
    run("sharded", std::nullopt);
    EXPECT_FALSE(fs::exists(tmp)) << "the plain run holds the experiment alone: stale temporaries go";
}

TEST(ExperimentLock, ShardsRunTogetherButNotTwiceAndNotBesideAPlainRun)
{
    const fs::path dir = fs::temp_directory_path() / ("ibatm_lock_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    {
        const ExperimentLock a(dir.string(), ShardSpec{0, 4});
        const ExperimentLock b(dir.string(), ShardSpec{1, 4});
        EXPECT_THROW(ExperimentLock(dir.string(), ShardSpec{1, 4}), IoError);
        try {
            const ExperimentLock plain(dir.string(), std::nullopt);
            FAIL() << "a plain run beside shards";
        } catch (const IoError& e) {
            EXPECT_NE(std::string(e.what()).find("shards 0/4, 1/4"), std::string::npos) << e.what();
        }
    }
    {
        const ExperimentLock plain(dir.string(), std::nullopt);
        EXPECT_THROW(ExperimentLock(dir.string(), ShardSpec{0, 4}), IoError);
        EXPECT_THROW(ExperimentLock(dir.string(), std::nullopt), IoError);
    }
    const ExperimentLock again(dir.string(), ShardSpec{1, 4});  // all released
    fs::remove_all(dir);
}

}  // namespace
}  // namespace ibatm
