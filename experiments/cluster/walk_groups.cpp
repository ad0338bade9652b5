#include "experiments/cluster/walk_groups.h"

#include <map>

namespace ibatm {

std::vector<size_t> walkGroups(const std::vector<WalkCandidate>& renders,
                               const std::function<bool(const RenderSettings&, const RenderSettings&)>& shares)
{
    std::vector<size_t> group(renders.size());
    std::map<std::string, std::vector<size_t>> firsts;  // volume key → the groups' first renders
    for (size_t i = 0; i < renders.size(); ++i) {
        auto& candidates = firsts[*renders[i].volumeKey];
        group[i] = i;
        for (const size_t f : candidates)
            if (shares(*renders[f].settings, *renders[i].settings)) {
                group[i] = f;
                break;
            }
        if (group[i] == i) candidates.push_back(i);
    }
    return group;
}

}  // namespace ibatm
