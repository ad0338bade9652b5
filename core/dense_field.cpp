/// @file dense_field.cpp
/// @brief DenseField: value normalisation (SPEC §1) and voxel gradients (SPEC §2).
#include "core/consumed_slabs.h"
#include "core/errors.h"
#include "core/macro_grid.h"
#include "core/memory_limit.h"
#include "core/volume.h"
#include "core/voxel_passes.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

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

    // --- what the fast path samples ------------------------------------------------------
    // The kernel shifts each voxel by the window's float lo; a window that float cannot
    // hold exactly (a user's [-1000.3, 500]) would shift it by the rounding, up to 1e-5 of
    // s on narrow windows of large values, so such volumes are normalised at load instead.
    const bool floatWindow = double(float(mStats.windowLo)) == mStats.windowLo &&
                             double(float(mStats.windowHi)) == mStats.windowHi;
    if (mRaw->type == VoxelType::Float64 || !floatWindow) {
        mConverted = normalisedValues();
        mSampled = {mConverted.data(), VoxelType::Float32, 0.0f, 1.0f, 1.0f};
    } else {
        const float flo = float(mStats.windowLo), fhi = float(mStats.windowHi);
        mSampled = {mRaw->data.data(), mRaw->type, flo, fhi, fhi > flo ? fhi - flo : 1.0f};
    }
}

VoxelArray DenseField::normalisedValues() const
{
    VoxelArray values(raw().voxelCount());
    normaliseValues(raw(), mStats.windowLo, mStats.windowHi, values.data());
    return values;
}

const char* gradientLayoutName(GradientLayout layout)
{
    return layout == GradientLayout::Stencil ? "stencil" : "packed";
}

uint64_t DenseField::packedBytesFor(const std::array<int64_t, 3>& d)
{
    return uint64_t(16) * uint64_t(packedRecordCount(d, packedStridesFor(d)));
}

uint64_t DenseField::volumeBytes() const
{
    const uint64_t native = mRaw ? uint64_t(mRaw->data.size()) : 0;
    return native + uint64_t(mConverted.size() + mValueGradients.size()) * sizeof(float);
}

GradientLayout DenseField::chooseGradientLayout() const
{
    switch (mPolicy.choice) {
    case GradientPolicy::Choice::Packed: return GradientLayout::Packed;
    case GradientPolicy::Choice::Stencil: return GradientLayout::Stencil;
    case GradientPolicy::Choice::Auto: break;
    }
    const uint64_t budget = mPolicy.budgetBytes ? mPolicy.budgetBytes : defaultMemoryBudget();
    const uint64_t packed = mValueGradients.empty() ? packedBytesFor(mGeom.dims) : 0;
    if (mPolicy.rendersOnce && packed > kOneRenderPackedBytes) return GradientLayout::Stencil;
    return volumeBytes() + packed <= budget ? GradientLayout::Packed : GradientLayout::Stencil;
}

float DenseField::stencilGradientComponent(int64_t i, int64_t j, int64_t k, int c) const
{
    // packValueGradients' arithmetic (voxel_passes.cpp): numpy.gradient in double on s
    // normalised in double, stored as float, then scaled by 1/G.
    const int64_t n = mGeom.dims[size_t(c)];
    if (n == 1) return 0.0f;
    const double h = mGeom.spacing[size_t(c)], lo = mStats.windowLo, hi = mStats.windowHi;
    const int64_t at[3] = {i, j, k};
    auto s = [&](int64_t o) {
        int64_t p[3] = {at[0], at[1], at[2]};
        p[c] += o;
        return normaliseValue(mRaw->at(p[0], p[1], p[2]), lo, hi);
    };
    const int64_t x = at[c];
    const double g = x == 0 ? (s(1) - s(0)) / h : x == n - 1 ? (s(0) - s(-1)) / h : (s(1) - s(-1)) / (2.0 * h);
    const double inv = mGradientMax > 0 ? 1.0 / mGradientMax : 0.0;
    return float(double(float(g)) * inv);
}

void DenseField::computeGradients(NativeVoxels after)
{
    if (hasGradients()) return;
    const double lo = mStats.windowLo, hi = mStats.windowHi;
    const double gMax = ibatm::gradientMax(*mRaw, lo, hi);
    mLayout = chooseGradientLayout();
    if (mLayout == GradientLayout::Stencil) {
        mGradientMax = gMax;
        mHasGradients = true;
        return;
    }
    const std::array<int64_t, 3> pitch = packedStridesFor(mGeom.dims);
    // Uninitialised: the pass writes every record (zeros between rows and slabs), so
    // the layout's pages are first touched there, on every core, not by a serial fill.
    VoxelArray packed(size_t(4 * packedRecordCount(mGeom.dims, pitch)));
    std::optional<ConsumedSlabs> consumed;
    if (after == NativeVoxels::Release && mRaw.use_count() == 1 && !mRaw->data.isView()) {
        // Exclusively ours (no Python array, no other field shares it): its pages may go.
        const size_t slab = size_t(mGeom.dims[0] * mGeom.dims[1]) * voxelTypeSize(mRaw->type);
        consumed.emplace(const_cast<std::byte*>(mRaw->data.data()), slab, mGeom.dims[2]);
    }
    packValueGradients(*mRaw, lo, hi, gMax, pitch, packed.data(), &mGradientCells, MacroGrid::kCell,
                       consumed ? &*consumed : nullptr);
    mGradientMax = gMax;
    mPackedStrides = pitch;
    mValueGradients = std::move(packed);
    mHasGradients = true;
    if (consumed) {
        mRaw.reset();
        VoxelArray().swap(mConverted);
        mSampled.data = nullptr;
    }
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
