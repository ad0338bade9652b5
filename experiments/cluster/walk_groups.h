/// @file walk_groups.h
/// @brief Which renders of a plan can share one walk of the rays (core/batch_render.h):
///        the batches a shard keeps together (ShardItem::batch).
///
/// Computed from the whole plan, before any record is read, so that every shard sees
/// the same groups (the executor's own batches depend on what is left to render).
#pragma once

#include "core/batch_render.h"

#include <functional>
#include <string>
#include <vector>

namespace ibatm {

struct WalkCandidate {
    const std::string* volumeKey;  ///< renders share a walk only over one volume
    const RenderSettings* settings;
};

/// For each render, the index of the first render of its group: the first earlier
/// render over the same volume that `shares` it (sharesWalk), else itself.
std::vector<size_t> walkGroups(const std::vector<WalkCandidate>& renders,
                               const std::function<bool(const RenderSettings&, const RenderSettings&)>& shares = sharesWalk);

}  // namespace ibatm
