// Shard selection (experiments/cluster/shard.h): every render in exactly one shard,
// balanced by planned cost, deterministic whatever the input order, identical renders
// and small batches kept together, references where their variants are; --shard parsing.
#include "core/errors.h"
#include "experiments/cluster/render_cost.h"
#include "experiments/cluster/shard.h"
#include "experiments/cluster/walk_groups.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

namespace ibatm {
namespace {

std::vector<ShardItem> randomItems(std::mt19937& rng, int n, bool withKeys)
{
    std::vector<ShardItem> items;
    std::uniform_int_distribution<int64_t> cost(1, 1000);
    std::uniform_int_distribution<int> key(0, n / 3 + 1);
    for (int i = 0; i < n; ++i) {
        ShardItem it{"v" + std::to_string(i), cost(rng), "", ""};
        if (withKeys && key(rng) == 0) it.together = "h" + std::to_string(key(rng) % 4);
        if (withKeys && key(rng) < 2) it.batch = "b" + std::to_string(key(rng) % 3);
        items.push_back(it);
    }
    return items;
}

std::vector<int64_t> loads(const std::vector<ShardItem>& items, const std::vector<int>& shard, int count)
{
    std::vector<int64_t> l(size_t(count), 0);
    for (size_t i = 0; i < items.size(); ++i) l[size_t(shard[i])] += items[i].cost;
    return l;
}

TEST(AssignShards, EveryItemInOneShardWithinTheGreedyBound)
{
    std::mt19937 rng(7);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 1 + int(rng() % 60), count = 1 + int(rng() % 9);
        const auto items = randomItems(rng, n, false);
        const auto shard = assignShards(items, count);
        ASSERT_EQ(shard.size(), items.size());
        for (int s : shard) ASSERT_TRUE(s >= 0 && s < count);
        // Longest first, each to the least loaded: no shard exceeds the mean by more than
        // the largest item (and none is idle while another holds two, for n >= count).
        int64_t total = 0, largest = 0;
        for (const auto& it : items) total += it.cost, largest = std::max(largest, it.cost);
        const auto l = loads(items, shard, count);
        EXPECT_LE(*std::max_element(l.begin(), l.end()), total / count + largest) << "trial " << trial;
        if (n >= count) {
            EXPECT_GT(*std::min_element(l.begin(), l.end()), 0) << "trial " << trial;
        }
    }
}

TEST(AssignShards, BalancesByCostNotByCount)
{
    // Eight cheap renders and two that cost as much as all of them: a split by count
    // (5 + 5) would give one shard both big ones; by cost each shard gets one.
    std::vector<ShardItem> items;
    for (int i = 0; i < 8; ++i) items.push_back({"small" + std::to_string(i), 100, "", ""});
    items.push_back({"big0", 800, "", ""});
    items.push_back({"big1", 800, "", ""});
    const auto shard = assignShards(items, 2);
    EXPECT_NE(shard[8], shard[9]);
    const auto l = loads(items, shard, 2);
    EXPECT_EQ(l[0], 1200);
    EXPECT_EQ(l[1], 1200);
}

TEST(AssignShards, DeterministicWhateverTheInputOrder)
{
    std::mt19937 rng(11);
    for (int trial = 0; trial < 50; ++trial) {
        auto items = randomItems(rng, 40, true);
        const auto first = assignShards(items, 4);
        std::map<std::string, int> byId;
        for (size_t i = 0; i < items.size(); ++i) byId[items[i].id] = first[i];
        std::shuffle(items.begin(), items.end(), rng);
        const auto again = assignShards(items, 4);
        for (size_t i = 0; i < items.size(); ++i) ASSERT_EQ(again[i], byId.at(items[i].id)) << items[i].id;
    }
}

TEST(AssignShards, IdenticalRendersShareAShard)
{
    std::mt19937 rng(3);
    for (int trial = 0; trial < 50; ++trial) {
        const auto items = randomItems(rng, 30, true);
        const auto shard = assignShards(items, 5);
        std::map<std::string, int> of;
        for (size_t i = 0; i < items.size(); ++i) {
            if (items[i].together.empty()) continue;
            const auto [it, fresh] = of.emplace(items[i].together, shard[i]);
            EXPECT_EQ(it->second, shard[i]) << items[i].id << " with " << items[i].together;
        }
    }
}

TEST(AssignShards, SmallBatchesStayWholeAndBigOnesAreCutIntoShares)
{
    std::vector<ShardItem> items;
    for (int i = 0; i < 6; ++i) items.push_back({"a" + std::to_string(i), 10, "", "small"});  // 60: fits a share
    for (int i = 0; i < 30; ++i) items.push_back({"b" + std::to_string(10 + i), 10, "", "big"});  // 300
    for (int i = 0; i < 6; ++i) items.push_back({"c" + std::to_string(i), 10, "", ""});
    const int count = 4;  // share = ceil(420 / 4) = 105
    const auto shard = assignShards(items, count);
    for (int i = 1; i < 6; ++i) EXPECT_EQ(shard[size_t(i)], shard[0]);
    std::map<int, int64_t> bigPerShard;
    for (size_t i = 6; i < 36; ++i) bigPerShard[shard[i]] += items[i].cost;
    EXPECT_GE(bigPerShard.size(), 3u);  // the big batch is spread...
    // ...in consecutive pieces of at most a share each: each shard's part is one run of names.
    for (const auto& [s, c] : bigPerShard) EXPECT_LE(c, 105 * 2) << "shard " << s;
    int changes = 0;
    for (size_t i = 7; i < 36; ++i) changes += shard[i] != shard[i - 1];
    EXPECT_LE(changes, 3);
    const auto l = loads(items, shard, count);
    EXPECT_LE(*std::max_element(l.begin(), l.end()) - *std::min_element(l.begin(), l.end()), 100);
}

TEST(SelectShard, SharesCoverTheSelectionOnceAndCarryTheirReferences)
{
    // r0 and r1 are references; v2..v21 compare with r0 or r1; v22, v23 not selected.
    std::vector<ShardRender> renders;
    for (int i = 0; i < 24; ++i) {
        ShardRender r;
        r.item = {"n" + std::to_string(100 + i), 50 + 13 * (i % 5), "", ""};
        r.reference = i < 2 ? -1 : i % 2;
        r.selected = i < 22;
        renders.push_back(r);
    }
    const int count = 3;
    std::vector<int> times(renders.size(), 0);
    for (int s = 0; s < count; ++s) {
        const auto mine = selectShard(renders, {s, count});
        for (size_t i = 0; i < renders.size(); ++i) {
            if (!mine[i]) continue;
            ++times[i];
            if (renders[i].reference >= 0) {
                EXPECT_TRUE(mine[size_t(renders[i].reference)]) << "shard " << s << " render " << i;
            }
        }
    }
    for (size_t i = 2; i < 22; ++i) EXPECT_EQ(times[i], 1) << i;
    for (size_t i = 0; i < 2; ++i) EXPECT_GE(times[i], 1);
    EXPECT_EQ(times[22] + times[23], 0);
}

TEST(ParseShard, TakesIOverNAndRefusesWhatIsNotAShard)
{
    EXPECT_EQ(parseShard("0/1"), (ShardSpec{0, 1}));
    EXPECT_EQ(parseShard("3/4"), (ShardSpec{3, 4}));
    for (const char* bad : {"4/4", "1/0", "-1/3", "a/3", "1/b", "2", "", "1/2/3", " 1/2"})
        EXPECT_THROW(parseShard(bad), UsageError) << bad;
}

TEST(ParseShard, SlurmReadsTheArrayTaskFromItsFirstIndex)
{
    std::map<std::string, std::string> env;
    const auto getenv = [&](const char* name) -> const char* {
        const auto it = env.find(name);
        return it == env.end() ? nullptr : it->second.c_str();
    };
    env = {{"SLURM_ARRAY_TASK_ID", "7"}, {"SLURM_ARRAY_TASK_MIN", "5"}, {"SLURM_ARRAY_TASK_COUNT", "4"}};
    EXPECT_EQ(parseShard("slurm", getenv), (ShardSpec{2, 4}));
    env["SLURM_ARRAY_TASK_ID"] = "5";
    EXPECT_EQ(parseShard("slurm", getenv), (ShardSpec{0, 4}));
    env.erase("SLURM_ARRAY_TASK_MIN");  // an older Slurm: arrays from 0
    env["SLURM_ARRAY_TASK_ID"] = "3";
    EXPECT_EQ(parseShard("slurm", getenv), (ShardSpec{3, 4}));
    env["SLURM_ARRAY_TASK_ID"] = "9";  // an array with gaps (--array=0,9)
    EXPECT_THROW(parseShard("slurm", getenv), UsageError);
    env.erase("SLURM_ARRAY_TASK_ID");
    try {
        parseShard("slurm", getenv);
        FAIL() << "no task id accepted";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("SLURM_ARRAY_TASK_ID"), std::string::npos) << e.what();
    }
}

TEST(PlannedRenderCost, IsPixelsTimesSamplesPerRay)
{
    RenderSettings s;
    s.camera.type = CameraSettings::Type::Orbit;
    s.camera.width = 32;
    s.camera.height = 16;
    s.sampling.step = 1;
    const YAML::Node gen = YAML::Load("{generator: sphere, size: 20}");
    const int64_t base = plannedRenderCost(s, gen);
    EXPECT_NEAR(double(base), 32 * 16 * std::sqrt(3.0) * 20, 1.0);
    s.sampling.step = 0.5;
    EXPECT_NEAR(double(plannedRenderCost(s, gen)), 2.0 * double(base), 1.0);
    s.sampling.step = 1;
    s.camera.width = 64;
    EXPECT_NEAR(double(plannedRenderCost(s, gen)), 2.0 * double(base), 1.0);
    // An axis camera's image is the volume's face; raw dims are read from the section.
    s.camera.type = CameraSettings::Type::Axis;
    s.camera.axis = 2;
    EXPECT_EQ(plannedRenderCost(s, YAML::Load("{path: a.raw, dims: [10, 20, 30]}")), 10 * 20 * 30);
    EXPECT_EQ(plannedRenderCost(s, YAML::Load("{path: a.nhdr}")), 256 * 256 * 256);
}

TEST(WalkGroups, RendersOfOneVolumeThatShareAWalkGoTogether)
{
    // A stand-in rule (same mode) for sharesWalk, which decides what batches exist.
    const auto sameMode = [](const RenderSettings& a, const RenderSettings& b) {
        return a.compositing.mode == b.compositing.mode;
    };
    const std::string head = "head", knee = "knee";
    std::vector<RenderSettings> s(6);
    const Mode modes[] = {Mode::Ibatm, Mode::Mip, Mode::Ibatm, Mode::Ibatm, Mode::Mip, Mode::Dvr};
    const std::string* volumes[] = {&head, &head, &head, &knee, &head, &knee};
    std::vector<WalkCandidate> c;
    for (size_t i = 0; i < s.size(); ++i) {
        s[i].compositing.mode = modes[i];
        c.push_back({volumes[i], &s[i]});
    }
    EXPECT_EQ(walkGroups(c, sameMode), (std::vector<size_t>{0, 1, 0, 3, 1, 5}));
    EXPECT_EQ(walkGroups(c, [](const RenderSettings&, const RenderSettings&) { return false; }),
              (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
}

}  // namespace
}  // namespace ibatm
