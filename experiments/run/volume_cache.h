/// @file volume_cache.h
/// @brief The volumes of a run, loaded once per volume section and freed after the
///        last render that uses them, with the measures bound to them.
#pragma once

#include "core/volume.h"
#include "experiments/bound_measures.h"
#include "experiments/run/run_plan.h"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ibatm {

class VolumeCache {
public:
    struct Slot {
        std::mutex mutex;
        bool loaded = false;
        bool needGradients = false;
        int users = 0;
        Volume volume;
        std::string volumeYaml;  ///< "volume:\n  ..." resolved, for config.resolved.yaml
        double loadMs = 0, gradientMs = 0;
        BoundMeasures bound;     ///< the renders' measures bound to this volume, each once
    };

    /// Announces one future user (before any acquire), so the slot knows when it is done.
    void expect(const std::string& key, bool needGradients);

    /// The loaded volume of `p` (loading it on first use). @throw what loading throws.
    std::shared_ptr<Slot> acquire(const PlannedRender& p, const std::string& baseDir);

    /// One user is done; the last one frees the volume.
    void release(const std::string& key);

    struct Load {
        VolumeStats stats;
        VolumeGeometry geometry;
        double loadMs, gradientMs;
    };
    std::vector<Load> loads() const;

private:
    mutable std::mutex mMutex;
    std::map<std::string, std::shared_ptr<Slot>> mSlots;
    std::vector<Load> mLoads;
};

}  // namespace ibatm
