/// @file shard.h
/// @brief `ibatm run --shard I/N`: which renders of an experiment shard I of N does.
///
/// Every shard computes the same assignment from the same plan, so N processes on N
/// machines split an experiment without talking to each other. The assignment depends
/// only on the planned renders (names, planned costs, config hashes, batches), never
/// on which records are already up to date: a shard that starts after another has
/// finished still sees the same split, and a resubmitted shard resumes its own share.
///
/// Balance is by planned cost (nominal samples: pixels × samples per ray), not by
/// count, with the longest-first greedy rule (each unit to the least loaded shard):
/// no shard gets more than the ideal share plus the largest unit.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ibatm {

/// Shard `index` (0-based) of `count`.
struct ShardSpec {
    int index = 0;
    int count = 1;
    std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
    bool operator==(const ShardSpec&) const = default;
};

/// One planned render, as the assignment sees it.
struct ShardItem {
    std::string id;        ///< unique (the variant name); ties are broken by it
    int64_t cost = 1;      ///< planned cost, e.g. nominal samples; ≥ 1 is assumed
    std::string together;  ///< items with the same non-empty key always share a shard
                           ///< (the config hash: identical renders are done once, copied)
    std::string batch;     ///< items of one non-empty batch (a shared ray walk) share a
                           ///< shard unless the batch alone is more than a shard's share;
                           ///< then it is cut into consecutive pieces of at most a share
};

/// The shard (0..count-1) of every item, in the items' order. Deterministic, and
/// independent of the order the items are given in. @throw UsageError if count < 1.
std::vector<int> assignShards(const std::vector<ShardItem>& items, int count);

/// One render of the plan, for selectShard.
struct ShardRender {
    ShardItem item;
    int reference = -1;     ///< the render it compares with (its index), -1 = none
    bool selected = true;   ///< this run does it at all (--only)
};

/// Which renders shard `s` does: its assigned share of the selected ones, plus the
/// references that share compares with. A reference is needed where its variants are
/// rendered, so each shard that compares with it renders it when it finds it missing
/// (the same bits everywhere; files are replaced atomically) instead of waiting for
/// the one shard it is assigned to.
std::vector<bool> selectShard(const std::vector<ShardRender>& renders, const ShardSpec& s);

/// Parses `--shard`: "I/N" (0 ≤ I < N) or "slurm", which reads the array task:
/// I = SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN, N = SLURM_ARRAY_TASK_COUNT.
/// `getenv` is the environment (tests pass their own). @throw UsageError naming the
/// value or the variable that is wrong.
ShardSpec parseShard(const std::string& text,
                     const std::function<const char*(const char*)>& getenv = nullptr);

}  // namespace ibatm
