#include "experiments/bound_measures.h"

#include "core/measure.h"

namespace ibatm {

std::shared_ptr<const Measure> BoundMeasures::boundCopy(const Volume& volume, const std::string& key,
                                                        const std::shared_ptr<const Measure>& measure)
{
    // Bound under the lock: a second render that needs the same copy waits for it
    // instead of computing it again (binding runs in parallel itself).
    std::lock_guard lock(mMutex);
    if (const auto it = mBound.find(key); it != mBound.end()) return it->second;
    auto bound = measure->bind(volume);
    if (!bound) return measure;  // nothing to precompute
    mBound.emplace(key, bound);
    return bound;
}

size_t BoundMeasures::size() const
{
    std::lock_guard lock(mMutex);
    return mBound.size();
}

}  // namespace ibatm
