/// @file dense_field.cpp
/// @brief DenseField: value normalisation (SPEC §1) and voxel gradients (SPEC §2).
#include "core/errors.h"
#include "core/volume.h"
#include "core/voxel_passes.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace ibatm {

DenseField::DenseField(std::shared_ptr<const RawGrid> raw, std::optional<std::array<double, 2>> window)
    : mRaw(std::move(raw))
{
    if (!mRaw) throw ValueError("DenseField: no voxel grid given");
    for (int a = 0; a < 3; ++a)
        if (mRaw->dims[a] < 1) throw ValueError("DenseField: dims must be positive");
    const size_t n = mRaw->voxelCount();
    if (mRaw->data.size() != n * voxelTypeSize(mRaw->type))
        throw ValueError("DenseField: the grid holds " + std::to_string(mRaw->data.size()) +
                         " bytes, its dims and type need " + std::to_string(n * voxelTypeSize(mRaw->type)));

    mGeom.dims = mRaw->dims;
    mGeom.spacing = mRaw->spacing;
    mGeom.origin = mRaw->origin;

    // --- data range over finite voxels (SPEC §1) --------------------------------------
    const ValueRange range = scanValueRange(*mRaw);
    const double lo = range.min, hi = range.max;
    const size_t nonFinite = range.nonFinite;
    mStats.dataMin = lo;
    mStats.dataMax = hi;
    mStats.nonFinite = nonFinite;
    mStats.voxels = n;
    if (window) {
        const auto [wlo, whi] = *window;
        if (!(std::isfinite(wlo) && std::isfinite(whi) && wlo < whi))
            throw ValueError("DenseField: window [" + std::to_string(wlo) + ", " + std::to_string(whi) +
                             "] must be finite with lo < hi");
        mStats.windowLo = wlo;
        mStats.windowHi = whi;
        mStats.windowFromData = false;
    } else {
        mStats.windowLo = lo;
        mStats.windowHi = hi;
        mStats.windowFromData = true;
    }

    // --- normalised values -------------------------------------------------------------
    mValues.resize(n);
    normaliseValues(*mRaw, mStats.windowLo, mStats.windowHi, mValues.data());
}

void DenseField::computeGradients()
{
    if (hasGradients()) return;
    const double lo = mStats.windowLo, hi = mStats.windowHi;
    const double gMax = ibatm::gradientMax(*mRaw, lo, hi);
    const auto& d = mGeom.dims;
    const std::array<int64_t, 3> pitch = packedStridesFor(d);
    // One record past the last voxel: the sampler's 8-wide loads read voxel x + 1 even
    // where the x axis has a single voxel (and then ignore it).
    VoxelArray packed(size_t(4 * (pitch[2] * (d[2] - 1) + pitch[1] * (d[1] - 1) + d[0] + 1)), 0.0f);
    packValueGradients(*mRaw, lo, hi, gMax, pitch, packed.data());
    mGradientMax = gMax;
    mPackedStrides = pitch;
    mValueGradients = std::move(packed);
}

std::array<int64_t, 3> packedStridesFor(const std::array<int64_t, 3>& dims)
{
    constexpr int64_t kLine = 4;  // records per 64-byte cache line
    int64_t row = dims[0];
    if (row >= 64) {
        row = (row + kLine - 1) / kLine * kLine;
        if ((row / kLine) % 2 == 0) row += kLine;
    }
    int64_t slab = row * dims[1];
    if (slab * 16 >= (int64_t(64) << 10)) {
        int64_t lines = (slab + kLine - 1) / kLine;
        lines += ((8 - lines % 64) % 64 + 64) % 64;
        slab = lines * kLine;
    }
    return {1, row, slab};
}

}  // namespace ibatm
