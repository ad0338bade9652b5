/// @file batch_render.cpp
/// @brief renderBatch(): for now, one render() per settings (the shared walk comes next).
#include "core/batch_render.h"

namespace ibatm {

bool sharesWalk(const RenderSettings&, const RenderSettings&) { return false; }

std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings)
{
    std::vector<RenderResult> out;
    out.reserve(settings.size());
    for (const auto& s : settings) out.push_back(render(volume, s));
    return out;
}

}  // namespace ibatm
