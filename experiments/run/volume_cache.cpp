#include "experiments/run/volume_cache.h"

#include "core/render_config.h"
#include "experiments/run/run_text.h"

namespace ibatm {

void VolumeCache::expect(const std::string& key, bool needGradients)
{
    std::lock_guard lock(mMutex);
    auto& s = mSlots[key];
    if (!s) s = std::make_shared<Slot>();
    ++s->users;
    s->needGradients |= needGradients;
}

std::shared_ptr<VolumeCache::Slot> VolumeCache::acquire(const PlannedRender& p, const std::string& baseDir)
{
    std::shared_ptr<Slot> s;
    {
        std::lock_guard lock(mMutex);
        s = mSlots.at(p.volumeKey);
    }
    std::lock_guard lock(s->mutex);
    if (!s->loaded) {
        const auto start = RunClock::now();
        ParamDict vd(p.volumeNode, p.origin, "volume");
        Volume v = loadVolume(vd, baseDir);
        vd.checkUnused();
        s->loadMs = msSince(start);
        // Gradients once for every render that reads g, before any of them renders:
        // render() would otherwise compute them while another thread samples.
        if (s->needGradients) {
            const auto g = RunClock::now();
            v.computeGradients();
            s->gradientMs = msSince(g);
        }
        YAML::Node doc(YAML::NodeType::Map);
        doc["volume"] = vd.resolved();
        s->volumeYaml = emitYaml(doc);
        s->volume = std::move(v);
        s->loaded = true;
        std::lock_guard mapLock(mMutex);
        mLoads.push_back({s->volume.stats(), s->volume.geometry(), s->loadMs, s->gradientMs});
    }
    return s;
}

void VolumeCache::release(const std::string& key)
{
    std::lock_guard lock(mMutex);
    auto it = mSlots.find(key);
    if (it != mSlots.end() && --it->second->users == 0) mSlots.erase(it);
}

std::vector<VolumeCache::Load> VolumeCache::loads() const
{
    std::lock_guard lock(mMutex);
    return mLoads;
}

}  // namespace ibatm
