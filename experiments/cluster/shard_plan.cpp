#include "experiments/cluster/shard_plan.h"

#include "experiments/cluster/render_cost.h"
#include "experiments/cluster/walk_groups.h"

#include <string>
#include <vector>

namespace ibatm {

void keepShard(RunPlan& plan, const ShardSpec& shard)
{
    std::vector<WalkCandidate> walks;
    for (const PlannedRender& p : plan.renders) walks.push_back({&p.volumeKey, &p.settings});
    const std::vector<size_t> walk = walkGroups(walks);
    std::vector<ShardRender> renders;
    for (size_t i = 0; i < plan.renders.size(); ++i) {
        const PlannedRender& p = plan.renders[i];
        const std::string& ref = p.variant->reference;
        renders.push_back({{p.name(), plannedRenderCost(p.settings, p.volumeNode), p.hash, "walk " + std::to_string(walk[i])},
                           ref.empty() ? -1 : int(plan.byName.at(ref)),
                           p.selected});
    }
    const std::vector<bool> keep = selectShard(renders, shard);
    for (size_t i = 0; i < plan.renders.size(); ++i) {
        if (keep[i]) continue;
        plan.renders[i].selected = false;
        plan.renders[i].action = PlannedRender::Action::NotSelected;
    }
}

}  // namespace ibatm
