/// @file volume.h
/// @brief What the renderer samples: a normalised scalar field, dense or OpenVDB.
///
/// SPEC §1–2 in data structures. Both kinds share VolumeGeometry: a box of voxel
/// centres in index space, [0, dims-1] relative to `indexMin`, mapped to world space by
/// world = origin + (indexMin + local) × spacing. Rays are marched in this local index
/// space, so the kernel never needs to know which kind it samples.
#pragma once

#include "core/huge_page_allocator.h"
#include "core/raw_grid.h"
#include "core/voxel_passes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ibatm {

class VdbField;
class ParamDict;
class MacroGrid;

struct VolumeGeometry {
    std::array<int64_t, 3> dims{1, 1, 1};      ///< voxel centres per axis of the box
    std::array<int64_t, 3> indexMin{0, 0, 0};  ///< index of the box's first voxel (VDB bbox min)
    std::array<double, 3> spacing{1, 1, 1};
    std::array<double, 3> origin{0, 0, 0};     ///< world position of index (0, 0, 0)

    /// L of SPEC §2: the diagonal of the voxel-centre box in world units.
    double diagonal() const
    {
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
            const double e = double(dims[a] - 1) * spacing[a];
            d2 += e * e;
        }
        return std::sqrt(d2);
    }
    double minSpacing() const { return std::min({spacing[0], spacing[1], spacing[2]}); }
    /// World position of the box-local index coordinate p.
    std::array<double, 3> toWorld(const std::array<double, 3>& local) const
    {
        return {origin[0] + (double(indexMin[0]) + local[0]) * spacing[0],
                origin[1] + (double(indexMin[1]) + local[1]) * spacing[1],
                origin[2] + (double(indexMin[2]) + local[2]) * spacing[2]};
    }
};

/// The value window and what loading found (SPEC §1).
struct VolumeStats {
    double windowLo = 0, windowHi = 1;  ///< the [lo, hi] in use
    bool windowFromData = true;         ///< false when the config gave `window`
    double dataMin = 0, dataMax = 0;    ///< over finite voxels (VDB: active voxels + background)
    size_t nonFinite = 0;               ///< NaN and ±Inf voxels
    size_t voxels = 0;                  ///< dense: dims product; VDB: active voxels
    std::string source;                 ///< "file.nrrd", "generator marschner_lobb 64", ...
    std::string checksum;               ///< hex digest of the source file(s) (empty for generators)
};

/// Normalises one voxel value (SPEC §1): NaN → 0, +Inf → 1, −Inf → 0, hi == lo → 0.
inline double normaliseValue(double v, double lo, double hi)
{
    if (std::isnan(v)) return 0.0;
    if (std::isinf(v)) return v > 0 ? 1.0 : 0.0;
    if (!(hi > lo)) return 0.0;
    const double s = (v - lo) / (hi - lo);
    return s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
}

/// Record strides {x, y, z} of the packed {s, ∇s/G} layout for a grid of `dims` voxels.
/// Rows of 64 voxels or more are padded to an odd number of cache lines, and slabs of
/// 64 KiB or more to 8 lines past a multiple of 64: unpadded, a 256-wide row is 4 KiB,
/// so every row a packet of rays reads maps to the same L1 set (and every slab to the
/// same L2 set), and the sets thrash (results/bench/README.md, "Packed-layout padding").
std::array<int64_t, 3> packedStridesFor(const std::array<int64_t, 3>& dims);

/// The voxels the fast path samples for s: a grid of native voxels (never Float64) and
/// the value window as floats. s = (clamp(v, lo, hi) − lo) / range, NaN as lo.
struct SampledVoxels {
    const void* data = nullptr;
    VoxelType type = VoxelType::Float32;
    float lo = 0, hi = 1;
    float range = 1;  ///< hi − lo; 1 when hi == lo (every s is then 0)
};

/// Where a dense volume's ∇s/G comes from (SPEC §2's gradient either way).
enum class GradientLayout {
    Packed,   ///< precomputed {s, ∇s/G} records, 16 bytes a voxel: the fast path
    Stencil,  ///< central differences of the native voxels at sample time: no storage
};
const char* gradientLayoutName(GradientLayout layout);  ///< "packed", "stencil"

/// How DenseField::computeGradients() picks the layout: forced, or packed when the volume
/// and its packed records fit in the memory budget (bytes), else stencil; and, for a
/// volume rendered once (renderOnce()), stencil where the records would pass
/// kOneRenderPackedBytes.
struct GradientPolicy {
    enum class Choice { Auto, Packed, Stencil };
    Choice choice = Choice::Auto;
    uint64_t budgetBytes = 0;  ///< 0: defaultMemoryBudget() (core/memory_limit.h)
    bool rendersOnce = false;
};

/// Packed records larger than this do not pay for themselves in one render: writing
/// them into fresh memory costs more than the stencil's dearer samples save (a 384³ or
/// 512³ volume's whole `ibatm render` took half as long with the stencil,
/// results/bench/first_image.md). Every volume of ../shared/data is below it.
inline constexpr uint64_t kOneRenderPackedBytes = uint64_t(512) << 20;

/// Whether DenseField::computeGradients() may free the native voxels once the packed
/// records hold everything a float render samples.
enum class NativeVoxels { Keep, Release };

/// A dense volume: the native grid (the input of the fast path's values and of the
/// float64 reference path) and, once computed, the packed {s, ∇s/G} layout.
class DenseField {
public:
    /// Normalises `raw` with the window (default: finite data range).
    DenseField(std::shared_ptr<const RawGrid> raw, std::optional<std::array<double, 2>> window);

    const VolumeGeometry& geometry() const { return mGeom; }
    const VolumeStats& stats() const { return mStats; }
    /// The native voxels. @throw std::logic_error once computeGradients() released them.
    const RawGrid& raw() const
    {
        if (!mRaw) throw std::logic_error("the volume's native voxels were released after packing");
        return *mRaw;
    }
    /// False once computeGradients(NativeVoxels::Release) freed the native voxels.
    bool holdsNativeVoxels() const { return mRaw != nullptr; }
    /// Sets VolumeStats::source and ::checksum (the loader knows the file, not the grid).
    void setSource(const std::string& source, const std::string& checksum)
    {
        mStats.source = source;
        mStats.checksum = checksum;
    }

    /// What the fast path samples for s: the native grid's voxels, normalised after
    /// interpolation. A float64 grid is converted once, at construction, to float32
    /// normalised values (window [0, 1]; the same bits as float(normaliseValue(v))), as
    /// the samplers have no float64 path; the reference path still reads the float64s.
    const SampledVoxels& sampledVoxels() const { return mSampled; }
    /// float(normaliseValue(v)) of the voxel at a linear index: s of SPEC §1 in float.
    float normalisedValue(size_t index) const
    {
        return float(normaliseValue(raw().at(index), mStats.windowLo, mStats.windowHi));
    }
    /// A float copy of every voxel's s, x fastest (for measures and tests that need the
    /// normalised volume itself; the renderer samples the native voxels instead).
    VoxelArray normalisedValues() const;

    /// Makes ∇s/G available to the sampler (SPEC §2: numpy.gradient with edge_order=1,
    /// divided by the largest |∇s|): computes G, and in the packed layout the records at
    /// every voxel centre. The layout follows the policy (setGradientPolicy). Idempotent;
    /// call before rendering when a measure, threshold, shading or mode needs g. Uses
    /// every core. With NativeVoxels::Release, in the packed layout, native voxels this
    /// field alone owns go back to the kernel as the packing pass reads them for the last
    /// time (ConsumedSlabs), so they and the records never take their full size together;
    /// afterwards only the records may be sampled: for a float render that needs g and is
    /// the volume's last (renderOnce()).
    void computeGradients(NativeVoxels after = NativeVoxels::Keep);
    bool hasGradients() const { return mHasGradients; }
    void setGradientPolicy(const GradientPolicy& policy) { mPolicy = policy; }
    const GradientPolicy& gradientPolicy() const { return mPolicy; }
    /// The layout computeGradients() chose (Packed before it ran).
    GradientLayout gradientLayout() const { return mLayout; }
    /// The layout the policy picks for this volume.
    GradientLayout chooseGradientLayout() const;
    /// Bytes of the voxel arrays this field holds or maps: the native grid, a float64
    /// grid's float32 copy, the packed records.
    uint64_t volumeBytes() const;
    /// Bytes the packed records of a grid of `dims` take.
    static uint64_t packedBytesFor(const std::array<int64_t, 3>& dims);
    /// Records of 4 floats: s and the x, y, z components of ∇s / G, voxel (i, j, k) at
    /// record i + j·packedStrides()[1] + k·packedStrides()[2]; empty until
    /// computeGradients(), and in the stencil layout. Packed so that one sample's value and gradient come from eight
    /// 16-byte loads (DenseSampler). The records between rows and slabs, and one after the
    /// last voxel, are zero.
    const VoxelArray& valueGradients() const { return mValueGradients; }
    /// Record strides of valueGradients() along x, y, z (packedStridesFor()).
    const std::array<int64_t, 3>& packedStrides() const { return mPackedStrides; }
    /// Component c (0 = x) of ∇s/G at voxel (i, j, k), as the packed layout stores it (in
    /// the stencil layout computed from the native voxels, with the same bits).
    float gradientComponent(int64_t i, int64_t j, int64_t k, int c) const
    {
        if (mLayout == GradientLayout::Stencil) return stencilGradientComponent(i, j, k, c);
        return mValueGradients[size_t(4 * (i + j * mPackedStrides[1] + k * mPackedStrides[2]) + 1 + c)];
    }
    /// G of SPEC §2 (0 when the field is constant).
    double gradientMax() const { return mGradientMax; }
    /// MacroGrid's fine cells with gradient bounds (cellRanges() with G), which the packing
    /// pass gives for little more than its records; empty in the stencil layout and
    /// before computeGradients().
    const std::vector<CellRange>& gradientCells() const { return mGradientCells; }

    /// The normalised value at voxel (i, j, k) in double, from the native value.
    double valueDouble(int64_t i, int64_t j, int64_t k) const
    {
        return normaliseValue(raw().at(i, j, k), mStats.windowLo, mStats.windowHi);
    }

private:
    float stencilGradientComponent(int64_t i, int64_t j, int64_t k, int c) const;

    std::shared_ptr<const RawGrid> mRaw;
    VolumeGeometry mGeom;
    VolumeStats mStats;
    VoxelArray mConverted;  // float64 grids only: s as float32, what mSampled points to
    SampledVoxels mSampled;
    VoxelArray mValueGradients;
    std::vector<CellRange> mGradientCells;
    std::array<int64_t, 3> mPackedStrides = {1, 0, 0};
    double mGradientMax = 0;
    bool mHasGradients = false;
    GradientLayout mLayout = GradientLayout::Packed;
    GradientPolicy mPolicy;
};

/// A loaded volume: exactly one of `dense` and `vdb` is set.
struct Volume {
    std::shared_ptr<DenseField> dense;
    std::shared_ptr<VdbField> vdb;
    /// Min–max cells for empty-space skipping, built on demand (buildMacroGrid()).
    std::shared_ptr<const MacroGrid> macro;

    const VolumeGeometry& geometry() const;
    const VolumeStats& stats() const;
    /// Computes gradients for whichever field this is (see DenseField::computeGradients).
    void computeGradients(NativeVoxels after = NativeVoxels::Keep);
    bool hasGradients() const;
    /// (Re)builds `macro` when it is missing, or lacks the gradient bounds it could now have.
    void buildMacroGrid();

private:
    bool mMacroHasGradients = false;
};

/// A memory size as `volume.memory_budget` and `--memory-budget` take it: bytes ("123"),
/// binary units ("512MiB", "8GiB", "8G"), or a percentage of `physical` bytes ("40%";
/// the loader passes memoryLimitBytes()).
/// nullopt when the text is none of these or not at least one byte.
std::optional<uint64_t> parseMemorySize(const std::string& text, uint64_t physical);

/// Whether loadVolume() digests the source files into VolumeStats::checksum: the
/// provenance of `ibatm run` and Python needs it; `ibatm render` records none and skips
/// the read (2 GiB of voxels take ~0.15 s to digest).
enum class SourceChecksum { Compute, Skip };

/// Loads the volume described by the `volume` map of a render config (SPEC §8):
/// a file (`path`: .raw, .nrrd/.nhdr, .vdb) or a built-in `generator`.
/// Relative paths are relative to `baseDir` (the config file's folder).
/// @throw ConfigError for bad keys/values, IoError for files that do not match.
Volume loadVolume(ParamDict& volumeConfig, const std::string& baseDir,
                  SourceChecksum checksum = SourceChecksum::Compute);

}  // namespace ibatm
