#include "core/macro_grid.h"

#include "core/voxel_passes.h"

// The VDB constructor needs OpenVDB, which the ibatm executable does not link: this file
// is compiled a second time, with IBATM_VDB_MODULE, into libibatm_vdb.so (modules/vdb).
#ifdef IBATM_VDB_MODULE
#include "core/openvdb_field.h"
#endif

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ibatm {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kWiden = 4e-6f;  // a few float ulps, relative

MacroGrid::Range emptyRange() { return {kInf, -kInf, 0.0f}; }

std::array<int64_t, 3> cellCounts(const std::array<int64_t, 3>& dims)
{
    std::array<int64_t, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = std::max<int64_t>(1, (dims[a] - 1 + MacroGrid::kCell - 1) / MacroGrid::kCell);
    return c;
}

}  // namespace

void MacroGrid::finish(std::vector<Range>& raw)
{
    mRanges[0] = std::move(raw);
    for (int level = 1; level < kLevels; ++level) {
        const auto& below = mCells[size_t(level - 1)];
        auto& cells = mCells[size_t(level)];
        for (int a = 0; a < 3; ++a) cells[a] = (below[a] + 1) / 2;
        std::vector<Range> up(size_t(cells[0] * cells[1] * cells[2]), emptyRange());
        const std::vector<Range>& from = mRanges[size_t(level - 1)];
        for (int64_t z = 0; z < below[2]; ++z)
            for (int64_t y = 0; y < below[1]; ++y)
                for (int64_t x = 0; x < below[0]; ++x) {
                    const Range& r = from[size_t(x + below[0] * (y + below[1] * z))];
                    Range& u = up[size_t(x / 2 + cells[0] * (y / 2 + cells[1] * (z / 2)))];
                    u.sMin = std::min(u.sMin, r.sMin);
                    u.sMax = std::max(u.sMax, r.sMax);
                    u.gMax = std::max(u.gMax, r.gMax);
                }
        mRanges[size_t(level)] = std::move(up);
    }
    mGlobal = emptyRange();
    for (const Range& r : mRanges[kLevels - 1]) {
        mGlobal.sMin = std::min(mGlobal.sMin, r.sMin);
        mGlobal.sMax = std::max(mGlobal.sMax, r.sMax);
        mGlobal.gMax = std::max(mGlobal.gMax, r.gMax);
    }
}

MacroGrid::Range MacroGrid::widened(Range r)
{
    // Keep exact zeros: 0 interpolates to exactly 0.
    if (!(r.sMin == 0.0f && r.sMax == 0.0f)) {
        r.sMin -= kWiden * std::max(1.0f, std::abs(r.sMin));
        r.sMax += kWiden * std::max(1.0f, std::abs(r.sMax));
    }
    if (r.gMax != 0.0f) r.gMax += kWiden * std::max(1.0f, r.gMax);
    return r;
}

MacroGrid::MacroGrid(const DenseField& field)
{
    mCells[0] = cellCounts(field.geometry().dims);
    const VolumeStats& st = field.stats();
    // The packing pass gave the cells already; otherwise (values only, or the stencil
    // layout) one pass over the voxels makes them.
    const bool packed = field.hasGradients() && !field.gradientCells().empty();
    std::vector<CellRange> computed;
    if (!packed)
        computed = cellRanges(field.raw(), st.windowLo, st.windowHi,
                              field.hasGradients() ? std::optional<double>(field.gradientMax()) : std::nullopt, kCell);
    const std::vector<CellRange>& fine = packed ? field.gradientCells() : computed;
    std::vector<Range> raw(fine.size());
    std::transform(fine.begin(), fine.end(), raw.begin(), [](const CellRange& c) { return Range{c.sMin, c.sMax, c.gMax}; });
    finish(raw);
}

#ifdef IBATM_VDB_MODULE
namespace {

void include(MacroGrid::Range& r, float s, float g)
{
    r.sMin = std::min(r.sMin, s);
    r.sMax = std::max(r.sMax, s);
    r.gMax = std::max(r.gMax, g);
}

}  // namespace

MacroGrid::MacroGrid(const OpenVdbField& field)
{
    const VolumeGeometry& geom = field.geometry();
    const auto d = geom.dims;
    const auto cells = mCells[0] = cellCounts(d);
    const VolumeStats& st = field.stats();
    const openvdb::FloatGrid& grid = field.floatGrid();
    const float background = float(normaliseValue(double(grid.background()), st.windowLo, st.windowHi));
    const openvdb::Vec3fGrid* gradient = field.gradientGrid();
    // Every cell starts as pure background (inside the box, inactive voxels read as the
    // background, whose gradient is 0 away from active voxels); leaf voxels and active
    // tiles then widen the cells their apron reaches. Work follows the tree, not the box.
    std::vector<Range> raw(size_t(cells[0] * cells[1] * cells[2]), Range{background, background, 0.0f});
    // Cell c covers sample positions [8c, 8c + 8] and bounds voxels [8c − 1, 8c + 9], so
    // voxel x is in the bounds of cells ⌊(x − 2)/8⌋ … ⌊(x + 1)/8⌋.
    auto floorDiv = [](int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
    auto touch = [&](const openvdb::Coord& from, const openvdb::Coord& to, float s, float g) {
        int64_t lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            const int64_t l0 = int64_t(from[a]) - geom.indexMin[a], l1 = int64_t(to[a]) - geom.indexMin[a];
            lo[a] = std::max<int64_t>(floorDiv(l0 - 2, kCell), 0);
            hi[a] = std::min<int64_t>(floorDiv(l1 + 1, kCell), cells[a] - 1);
            if (lo[a] > hi[a]) return;  // outside the box and its apron
        }
        for (int64_t cz = lo[2]; cz <= hi[2]; ++cz)
            for (int64_t cy = lo[1]; cy <= hi[1]; ++cy)
                for (int64_t cx = lo[0]; cx <= hi[0]; ++cx)
                    include(raw[size_t(cx + cells[0] * (cy + cells[1] * cz))], s, g);
    };
    auto gradientAt = [&](const openvdb::Coord& ijk, openvdb::Vec3fGrid::ConstAccessor& acc) {
        return gradient ? float(acc.getValue(ijk).length()) : kInf;
    };
    openvdb::Vec3fGrid::ConstAccessor gacc = gradient ? gradient->getConstAccessor()
                                                      : openvdb::Vec3fGrid::create()->getConstAccessor();
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf)
        for (auto v = leaf->cbeginValueAll(); v; ++v)
            touch(v.getCoord(), v.getCoord(), float(normaliseValue(double(*v), st.windowLo, st.windowHi)),
                  gradientAt(v.getCoord(), gacc));
    // Active tiles above the leaves: constant over their extent.
    for (auto t = grid.tree().cbeginValueOn(); t; ++t) {
        if (t.isVoxelValue()) continue;
        const openvdb::CoordBBox box = t.getBoundingBox();
        const float s = float(normaliseValue(double(*t), st.windowLo, st.windowHi));
        touch(box.min(), box.max(), s, s == background ? 0.0f : kInf);
    }
    if (gradient) {
        // The gradient grid's own leaves reach one voxel past the active ones.
        for (auto leaf = gradient->tree().cbeginLeaf(); leaf; ++leaf)
            for (auto v = leaf->cbeginValueOn(); v; ++v)
                touch(v.getCoord(), v.getCoord(), background, float(v->length()));
    } else {
        for (Range& r : raw) r.gMax = kInf;
    }
    finish(raw);
}
#endif  // IBATM_VDB_MODULE

}  // namespace ibatm
