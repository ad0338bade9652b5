/// @file openvdb_field.cpp
/// @brief OpenVdbField: geometry, window, sparse gradients and per-thread sampling.
#include "core/openvdb_field.h"

#include "core/errors.h"
#include "core/macro_grid.h"

#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ibatm {

namespace {

/// Min/max over finite active values (tiles count once per voxel they cover) and the
/// number of non-finite active voxels.
template <class GridT>
void scanValues(const GridT& grid, double& lo, double& hi, size_t& nonFinite)
{
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const double v = double(*it);
        if (!std::isfinite(v)) {
            nonFinite += size_t(it.getVoxelCount());
            continue;
        }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
}

}  // namespace

OpenVdbField::OpenVdbField(openvdb::GridBase::Ptr grid, const std::string& path,
                           std::optional<std::array<double, 2>> window)
    : mGrid(std::move(grid))
{
    if (!mGrid) throw IoError(path, "no grid given");
    mGridName = mGrid->getName();
    const std::string what = "grid \"" + mGridName + "\"";

    // --- value type: keep a float copy for the fast path ------------------------------
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, background = 0;
    size_t nonFinite = 0;
    if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(mGrid)) {
        mFloat = fg;
        scanValues(*fg, lo, hi, nonFinite);
        background = double(fg->background());
    } else if (auto dg = openvdb::gridPtrCast<openvdb::DoubleGrid>(mGrid)) {
        // Tree's converting copy keeps the topology and casts every value.
        mFloat = openvdb::FloatGrid::create(std::make_shared<openvdb::FloatTree>(dg->tree()));
        mFloat->setTransform(dg->transform().copy());
        scanValues(*dg, lo, hi, nonFinite);
        background = dg->background();
    } else {
        throw IoError(path, what + " has value type " + mGrid->valueType() +
                                "; ibatm needs a scalar float or double grid");
    }
    if (std::isfinite(background)) {
        lo = std::min(lo, background);
        hi = std::max(hi, background);
    }
    if (!(lo <= hi)) lo = hi = 0;  // nothing finite at all

    // --- transform: axis-aligned scale and translation only --------------------------
    const openvdb::math::Transform& xf = mGrid->transform();
    if (!xf.isLinear()) throw IoError(path, what + " has a non-linear (e.g. frustum) transform; ibatm needs scale + translation");
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            if (r != c && std::abs(m(r, c)) > 1e-9 * std::abs(m(c, c)))
                throw IoError(path, what + " has a rotated or sheared transform; ibatm needs an axis-aligned scale + translation");
        }
        if (!(m(r, r) > 0)) throw IoError(path, what + " has a non-positive scale on axis " + std::to_string(r) + "; mirrored grids are not supported");
        mGeom.spacing[r] = m(r, r);
    }
    const openvdb::Vec3d t = m.getTranslation();
    mGeom.origin = {t[0], t[1], t[2]};

    // --- box of voxel centres: the active-voxel bounding box -------------------------
    const openvdb::CoordBBox box = mGrid->evalActiveVoxelBoundingBox();
    if (box.empty()) throw IoError(path, what + " has no active voxels");
    for (int a = 0; a < 3; ++a) {
        mGeom.indexMin[a] = box.min()[a];
        mGeom.dims[a] = int64_t(box.max()[a]) - int64_t(box.min()[a]) + 1;
    }

    mStats.dataMin = lo;
    mStats.dataMax = hi;
    mStats.nonFinite = nonFinite;
    mStats.voxels = size_t(mGrid->activeVoxelCount());
    if (window) {
        const auto [wlo, whi] = *window;
        if (!(std::isfinite(wlo) && std::isfinite(whi) && wlo < whi))
            throw ValueError("VdbField: window must be finite with lo < hi");
        mStats.windowLo = wlo;
        mStats.windowHi = whi;
        mStats.windowFromData = false;
    } else {
        mStats.windowLo = lo;
        mStats.windowHi = hi;
    }
    mStats.source = path + " grid " + mGridName;
}

void OpenVdbField::setWorld(const std::array<double, 3>& spacing, const std::array<double, 3>& origin)
{
    mGeom.spacing = spacing;
    mGeom.origin = origin;
}

void OpenVdbField::setSource(const std::string& source, const std::string& checksum)
{
    mStats.source = source;
    mStats.checksum = checksum;
}

// ---------------------------------------------------------------------------------------
// Sampler

struct OpenVdbField::Accessors final : VdbField::SamplerImpl {
    explicit Accessors(const OpenVdbField& f)
        : field(&f)
        , values(f.mFloat->tree())
        , lo(f.mStats.windowLo)
        , hi(f.mStats.windowHi)
        , indexMin(int(f.mGeom.indexMin[0]), int(f.mGeom.indexMin[1]), int(f.mGeom.indexMin[2]))
    {
        if (f.mGradient) gradients.emplace(f.mGradient->tree());
        if (auto dg = openvdb::gridConstPtrCast<openvdb::DoubleGrid>(f.mGrid)) doubles.emplace(dg->tree());
    }

    /// The native value at a global index, in double (from the double grid if any).
    double nativeAt(const openvdb::Coord& c) const
    {
        return doubles ? doubles->getValue(c) : double(values.getValue(c));
    }
    /// Normalised value at a box-local index, in double.
    double sLocal(int64_t i, int64_t j, int64_t k) const
    {
        return normaliseValue(nativeAt(indexMin.offsetBy(int(i), int(j), int(k))), lo, hi);
    }

    /// ∇s at a box-local voxel (SPEC §2 stencil, box faces one-sided), in double; 0
    /// outside the box, as the gradient grid has no values there.
    void voxelGradient(int64_t i, int64_t j, int64_t k, double out[3]) const
    {
        const auto& g = field->mGeom;
        const int64_t c[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
            if (c[a] < 0 || c[a] >= g.dims[a]) {
                out[0] = out[1] = out[2] = 0;
                return;
            }
        for (int a = 0; a < 3; ++a) {
            const int64_t len = g.dims[a];
            auto at = [&](int64_t o) {
                int64_t p[3] = {i, j, k};
                p[a] += o;
                return sLocal(p[0], p[1], p[2]);
            };
            if (len == 1) out[a] = 0;
            else if (c[a] == 0) out[a] = (at(1) - at(0)) / g.spacing[a];
            else if (c[a] == len - 1) out[a] = (at(0) - at(-1)) / g.spacing[a];
            else out[a] = (at(1) - at(-1)) / (2.0 * g.spacing[a]);
        }
    }

    std::unique_ptr<SamplerImpl> clone() const override { return std::make_unique<Accessors>(*field); }
    float value(float x, float y, float z) const override;
    void gradient(float x, float y, float z, float out[3]) const override;
    double valueDouble(double x, double y, double z) const override;
    void gradientDouble(double x, double y, double z, double out[3]) const override;
    double voxelDouble(int64_t i, int64_t j, int64_t k) const override { return sLocal(i, j, k); }

    const OpenVdbField* field;
    openvdb::FloatGrid::ConstAccessor values;
    std::optional<openvdb::Vec3fGrid::ConstAccessor> gradients;
    std::optional<openvdb::DoubleGrid::ConstAccessor> doubles;
    double lo, hi;
    openvdb::Coord indexMin;
};

std::unique_ptr<VdbField::SamplerImpl> OpenVdbField::newSampler() const { return std::make_unique<Accessors>(*this); }

std::shared_ptr<const MacroGrid> OpenVdbField::macroGrid() const { return std::make_shared<const MacroGrid>(*this); }

namespace {

/// Splits a box-local coordinate, clamped to [0, len - 1] as DenseSampler does, into the
/// lower corner (global index) and the weight of the upper one.
template <class Real>
inline int cell(Real x, int64_t len, int indexMin, Real& frac)
{
    const Real q = std::clamp(x, Real(0), Real(len - 1));
    const Real f = std::floor(q);
    frac = q - f;
    return int(f) + indexMin;
}

}  // namespace

float OpenVdbField::Accessors::value(float x, float y, float z) const
{
    const Accessors& m = *this;
    const auto& d = m.field->mGeom.dims;
    float fx, fy, fz;
    const openvdb::Coord c0(cell(x, d[0], m.indexMin[0], fx), cell(y, d[1], m.indexMin[1], fy),
                            cell(z, d[2], m.indexMin[2], fz));
    // Normalise each corner before interpolating (MODEL §1), like the dense path.
    auto s = [&](int di, int dj, int dk) {
        return float(normaliseValue(double(m.values.getValue(c0.offsetBy(di, dj, dk))), m.lo, m.hi));
    };
    // (1−f)·a + f·b, as DenseSampler: exact at both ends, so voxel centres give voxel values.
    const float gx = 1.0f - fx, gy = 1.0f - fy, gz = 1.0f - fz;
    const float c00 = gx * s(0, 0, 0) + fx * s(1, 0, 0);
    const float c10 = gx * s(0, 1, 0) + fx * s(1, 1, 0);
    const float c01 = gx * s(0, 0, 1) + fx * s(1, 0, 1);
    const float c11 = gx * s(0, 1, 1) + fx * s(1, 1, 1);
    return gz * (gy * c00 + fy * c10) + fz * (gy * c01 + fy * c11);
}

void OpenVdbField::Accessors::gradient(float x, float y, float z, float out[3]) const
{
    const Accessors& m = *this;
    IBATM_DCHECK(m.gradients);
    if (!m.gradients) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    const auto& d = m.field->mGeom.dims;
    float fx, fy, fz;
    const openvdb::Coord c0(cell(x, d[0], m.indexMin[0], fx), cell(y, d[1], m.indexMin[1], fy),
                            cell(z, d[2], m.indexMin[2], fz));
    const float gx = 1.0f - fx, gy = 1.0f - fy, gz = 1.0f - fz;
    openvdb::Vec3f corner[8];
    for (int n = 0; n < 8; ++n) corner[n] = m.gradients->getValue(c0.offsetBy(n & 1, (n >> 1) & 1, n >> 2));
    for (int a = 0; a < 3; ++a) {
        const float c00 = gx * corner[0][a] + fx * corner[1][a];
        const float c10 = gx * corner[2][a] + fx * corner[3][a];
        const float c01 = gx * corner[4][a] + fx * corner[5][a];
        const float c11 = gx * corner[6][a] + fx * corner[7][a];
        out[a] = gz * (gy * c00 + fy * c10) + fz * (gy * c01 + fy * c11);
    }
}

double OpenVdbField::Accessors::valueDouble(double x, double y, double z) const
{
    const Accessors& m = *this;
    const auto& d = m.field->mGeom.dims;
    double fx, fy, fz;
    const openvdb::Coord c0(cell(x, d[0], m.indexMin[0], fx), cell(y, d[1], m.indexMin[1], fy),
                            cell(z, d[2], m.indexMin[2], fz));
    auto s = [&](int di, int dj, int dk) { return normaliseValue(m.nativeAt(c0.offsetBy(di, dj, dk)), m.lo, m.hi); };
    const double x00 = s(0, 0, 0) * (1 - fx) + s(1, 0, 0) * fx;
    const double x10 = s(0, 1, 0) * (1 - fx) + s(1, 1, 0) * fx;
    const double x01 = s(0, 0, 1) * (1 - fx) + s(1, 0, 1) * fx;
    const double x11 = s(0, 1, 1) * (1 - fx) + s(1, 1, 1) * fx;
    return (x00 * (1 - fy) + x10 * fy) * (1 - fz) + (x01 * (1 - fy) + x11 * fy) * fz;
}

void OpenVdbField::Accessors::gradientDouble(double x, double y, double z, double out[3]) const
{
    const Accessors& m = *this;
    const double gMax = m.field->mGradientMax;
    out[0] = out[1] = out[2] = 0;
    if (!(gMax > 0)) return;
    const auto& d = m.field->mGeom.dims;
    double fx, fy, fz;
    const int64_t i0 = cell(x, d[0], 0, fx), j0 = cell(y, d[1], 0, fy), k0 = cell(z, d[2], 0, fz);
    for (int dk = 0; dk < 2; ++dk)
        for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di) {
                const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
                if (w == 0) continue;
                double g[3];
                m.voxelGradient(i0 + di, j0 + dj, k0 + dk, g);
                for (int a = 0; a < 3; ++a) out[a] += w * g[a] / gMax;
            }
}

// ---------------------------------------------------------------------------------------
// Gradients

void OpenVdbField::computeGradients()
{
    if (mGradient) return;
    // Topology: every voxel whose stencil touches an active voxel (the active set dilated
    // by one face neighbour), inside the box; elsewhere the gradient of the constant
    // background is 0, which is what an inactive Vec3f voxel reads as.
    auto tree = std::make_shared<openvdb::Vec3fTree>(mFloat->tree(), openvdb::Vec3f(0.0f), openvdb::TopologyCopy());
    openvdb::tools::dilateActiveValues(*tree, 1, openvdb::tools::NN_FACE, openvdb::tools::EXPAND_TILES);
    openvdb::CoordBBox box(openvdb::Coord(int(mGeom.indexMin[0]), int(mGeom.indexMin[1]), int(mGeom.indexMin[2])),
                           openvdb::Coord(int(mGeom.indexMin[0] + mGeom.dims[0] - 1),
                                          int(mGeom.indexMin[1] + mGeom.dims[1] - 1),
                                          int(mGeom.indexMin[2] + mGeom.dims[2] - 1)));
    tree->clip(box);
    tree->voxelizeActiveTiles();

    openvdb::tree::LeafManager<openvdb::Vec3fTree> leaves(*tree);
    const openvdb::Coord mn = box.min();
    // --- ∇s per voxel in double, stored as float; G = max |∇s| -------------------------
    // Each task has its own accessors; G is a max, so the thread count does not matter.
    const double gMax = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, leaves.leafCount()), 0.0,
        [&](const tbb::blocked_range<size_t>& r, double gm) {
            const Accessors impl(*this);
            for (size_t n = r.begin(); n != r.end(); ++n) {
                for (auto it = leaves.leaf(n).beginValueOn(); it; ++it) {
                    const openvdb::Coord c = it.getCoord() - mn;
                    double g[3];
                    impl.voxelGradient(c[0], c[1], c[2], g);
                    it.setValue(openvdb::Vec3f(float(g[0]), float(g[1]), float(g[2])));
                    gm = std::max(gm, std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]));
                }
            }
            return gm;
        },
        [](double a, double b) { return std::max(a, b); });

    // --- divide by G ---------------------------------------------------------------------
    if (gMax > 0) {
        const double inv = 1.0 / gMax;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.leafCount()), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t n = r.begin(); n != r.end(); ++n)
                for (auto it = leaves.leaf(n).beginValueOn(); it; ++it) {
                    const openvdb::Vec3f v = *it;
                    it.setValue(openvdb::Vec3f(float(double(v[0]) * inv), float(double(v[1]) * inv),
                                               float(double(v[2]) * inv)));
                }
        });
    }
    mGradientMax = gMax;
    mGradient = openvdb::Vec3fGrid::create(tree);
    mGradient->setTransform(mFloat->transform().copy());
    mGradient->setName(mGridName + "_gradient");
}

}  // namespace ibatm
