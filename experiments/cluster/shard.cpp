#include "experiments/cluster/shard.h"

#include "core/errors.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <numeric>

namespace ibatm {

namespace {

/// Union-find over item indices: the units that go to one shard whole.
class Units {
public:
    explicit Units(size_t n) : mParent(n) { std::iota(mParent.begin(), mParent.end(), size_t(0)); }
    size_t find(size_t i)
    {
        while (mParent[i] != i) i = mParent[i] = mParent[mParent[i]];
        return i;
    }
    /// The smaller index stays the root, so a unit is named by its first item.
    void join(size_t a, size_t b)
    {
        a = find(a);
        b = find(b);
        if (a != b) mParent[std::max(a, b)] = std::min(a, b);
    }

private:
    std::vector<size_t> mParent;
};

int parseInt(const std::string& s, const std::string& what)
{
    // Digits only: stoi would also take " 1", "+1" and "1x".
    if (!s.empty() && s.size() <= 7 && s.find_first_not_of("0123456789") == std::string::npos) return std::stoi(s);
    throw UsageError(what + " expects a whole number, got \"" + s + "\"");
}

}  // namespace

std::vector<int> assignShards(const std::vector<ShardItem>& items, int count)
{
    if (count < 1) throw UsageError("a shard count must be at least 1, got " + std::to_string(count));
    // Work in id order, so that the input order cannot change the result.
    std::vector<size_t> order(items.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return items[a].id < items[b].id; });
    std::vector<int64_t> cost(order.size());
    int64_t total = 0;
    for (size_t k = 0; k < order.size(); ++k) total += cost[k] = std::max<int64_t>(1, items[order[k]].cost);
    const int64_t share = (total + count - 1) / count;

    Units units(order.size());
    std::map<std::string, size_t> firstTogether;
    std::map<std::string, std::vector<size_t>> batches;
    for (size_t k = 0; k < order.size(); ++k) {
        const ShardItem& it = items[order[k]];
        if (!it.together.empty()) {
            const auto [pos, fresh] = firstTogether.emplace(it.together, k);
            if (!fresh) units.join(pos->second, k);
        }
        if (!it.batch.empty()) batches[it.batch].push_back(k);
    }
    // A batch stays whole when it fits a share; a bigger one is cut into consecutive
    // pieces of at most a share each (every piece still walks its rays once).
    for (const auto& [name, members] : batches) {
        int64_t piece = 0;
        size_t first = members.front();
        for (const size_t k : members) {
            if (piece > 0 && piece + cost[k] > share) {
                piece = 0;
                first = k;
            }
            units.join(first, k);
            piece += cost[k];
        }
    }

    std::map<size_t, int64_t> unitCost;  // root → cost
    for (size_t k = 0; k < order.size(); ++k) unitCost[units.find(k)] += cost[k];
    std::vector<std::pair<size_t, int64_t>> byCost(unitCost.begin(), unitCost.end());
    std::stable_sort(byCost.begin(), byCost.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    std::vector<int64_t> load(size_t(count), 0);
    std::map<size_t, int> shardOfUnit;
    for (const auto& [root, c] : byCost) {
        const auto least = std::min_element(load.begin(), load.end());  // the first of equals
        *least += c;
        shardOfUnit[root] = int(least - load.begin());
    }
    std::vector<int> shard(items.size());
    for (size_t k = 0; k < order.size(); ++k) shard[order[k]] = shardOfUnit.at(units.find(k));
    return shard;
}

std::vector<bool> selectShard(const std::vector<ShardRender>& renders, const ShardSpec& s)
{
    std::vector<ShardItem> items;
    std::vector<size_t> index;
    for (size_t i = 0; i < renders.size(); ++i)
        if (renders[i].selected) {
            items.push_back(renders[i].item);
            index.push_back(i);
        }
    const std::vector<int> shard = assignShards(items, s.count);
    std::vector<bool> mine(renders.size(), false);
    for (size_t k = 0; k < items.size(); ++k)
        if (shard[k] == s.index) {
            mine[index[k]] = true;
            const int ref = renders[index[k]].reference;
            if (ref >= 0 && size_t(ref) < renders.size()) mine[size_t(ref)] = true;
        }
    return mine;
}

ShardSpec parseShard(const std::string& text, const std::function<const char*(const char*)>& getenv)
{
    ShardSpec s;
    if (text == "slurm") {
        const auto env = [&](const char* name, bool required) -> std::string {
            const char* v = getenv ? getenv(name) : std::getenv(name);
            if ((!v || !*v) && required)
                throw UsageError(std::string("--shard slurm needs ") + name +
                                 " (run it in a job array: sbatch --array=0-N)");
            return v ? v : "";
        };
        const int id = parseInt(env("SLURM_ARRAY_TASK_ID", true), "SLURM_ARRAY_TASK_ID");
        const std::string minText = env("SLURM_ARRAY_TASK_MIN", false);
        const int min = minText.empty() ? 0 : parseInt(minText, "SLURM_ARRAY_TASK_MIN");
        s.count = parseInt(env("SLURM_ARRAY_TASK_COUNT", true), "SLURM_ARRAY_TASK_COUNT");
        s.index = id - min;
        if (s.count < 1 || s.index < 0 || s.index >= s.count)
            throw UsageError("--shard slurm: task " + std::to_string(id) + " of an array from " +
                             std::to_string(min) + " with " + std::to_string(s.count) +
                             " tasks is not shard 0.." + std::to_string(s.count - 1) +
                             " (an array with gaps needs --shard I/N)");
        return s;
    }
    const size_t slash = text.find('/');
    if (slash == std::string::npos)
        throw UsageError("--shard expects I/N (0 <= I < N) or slurm, got \"" + text + "\"");
    s.index = parseInt(text.substr(0, slash), "--shard's I");
    s.count = parseInt(text.substr(slash + 1), "--shard's N");
    if (s.count < 1 || s.index >= s.count)
        throw UsageError("--shard " + text + ": I must be 0.." + (s.count < 1 ? "N-1 and N at least 1" : std::to_string(s.count - 1)));
    return s;
}

}  // namespace ibatm
