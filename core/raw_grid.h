/// @file raw_grid.h
/// @brief A dense grid of voxels in their native type, as a file or generator gives it.
///
/// Loaders (raw, NRRD, built-in generators) produce a RawGrid; normalisation to
/// s ∈ [0, 1] (SPEC §1) happens later, in DenseField, so that the float64 reference
/// path can normalise the very same native values in double precision.
#pragma once

#include "core/huge_page_allocator.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace ibatm {

enum class VoxelType { UInt8, UInt16, Int16, Float32, Float64 };

/// "uint8", "uint16", "int16", "float32", "float64".
const char* voxelTypeName(VoxelType t);
size_t voxelTypeSize(VoxelType t);
/// Parses a SPEC voxel type name; returns false when unknown.
bool parseVoxelType(const std::string& name, VoxelType& out);
/// The SPEC names of every voxel type, for error messages.
std::vector<std::string> voxelTypeNames();

/// The bytes of a grid: owned (on huge pages where large and hugePagesPayOff(): the
/// samplers gather across the whole volume, and with 4 KiB pages most gathers miss the TLB), or a read-only
/// view of memory that a keep-alive owns (a memory-mapped file, a caller's array). Either way at least kSlack readable bytes
/// follow the last one, so that the samplers' 32-bit gathers of x-neighbour pairs of
/// 8-bit voxels may read past the last voxel (and ignore what they read there).
class VoxelBytes {
public:
    static constexpr size_t kSlack = 16;

    VoxelBytes() = default;
    /// A view of `size` bytes at `data`, valid while `keepAlive` lives; `data + size` must
    /// be followed by kSlack readable bytes.
    static VoxelBytes view(std::shared_ptr<const void> keepAlive, const std::byte* data, size_t size)
    {
        VoxelBytes b;
        b.mKeepAlive = std::move(keepAlive);
        b.mView = data;
        b.mSize = size;
        return b;
    }

    const std::byte* data() const { return mView ? mView : mOwned.data(); }
    /// Writable bytes: a view is first copied into owned storage.
    std::byte* data()
    {
        own();
        return mOwned.data();
    }
    size_t size() const { return mSize; }
    bool empty() const { return mSize == 0; }
    /// Whether the bytes are a view (memory-mapped or borrowed), not owned.
    bool isView() const { return mView != nullptr; }

    /// Owned storage of n zero bytes (plus the slack).
    void resize(size_t n) { assign(n, std::byte{0}); }
    /// Owned storage of n bytes left as the allocator gives them, for a reader that
    /// writes every one (in parallel: first touch of fresh memory is the cost); the
    /// slack is zero.
    void resizeUninitialised(size_t n)
    {
        release();
        Owned().swap(mOwned);
        mOwned.resize(n + kSlack);
        std::memset(mOwned.data() + n, 0, kSlack);
        mSize = n;
    }
    void assign(size_t n, std::byte value)
    {
        release();
        mOwned.assign(n + kSlack, std::byte{0});
        std::memset(mOwned.data(), int(value), std::min(n, mOwned.size()));  // min: no bound GCC doubts
        mSize = n;
    }
    void pop_back()
    {
        own();
        mOwned[--mSize] = std::byte{0};
    }
    bool operator==(const VoxelBytes& o) const
    {
        return mSize == o.mSize && (mSize == 0 || std::memcmp(data(), o.data(), mSize) == 0);
    }

private:
    void own()
    {
        if (!mView) return;
        Owned copy(mSize + kSlack, std::byte{0});
        std::memcpy(copy.data(), mView, mSize);
        release();
        mOwned = std::move(copy);
    }
    void release()
    {
        mKeepAlive.reset();
        mView = nullptr;
    }

    using Owned = std::vector<std::byte, HugePageAllocator<std::byte>>;
    Owned mOwned;                            // mSize bytes and the slack, when owned
    std::shared_ptr<const void> mKeepAlive;  // what keeps a view's memory
    const std::byte* mView = nullptr;
    size_t mSize = 0;
};

struct RawGrid {
    std::array<int64_t, 3> dims{0, 0, 0};    ///< voxels along x, y, z
    std::array<double, 3> spacing{1, 1, 1};  ///< world size of a voxel along x, y, z
    std::array<double, 3> origin{0, 0, 0};   ///< world position of voxel (0, 0, 0)'s centre
    VoxelType type = VoxelType::Float32;
    VoxelBytes data;                         ///< x fastest, then y, then z; host byte order

    size_t voxelCount() const { return size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]); }
    size_t linearIndex(int64_t i, int64_t j, int64_t k) const
    {
        return size_t(i) + size_t(dims[0]) * (size_t(j) + size_t(dims[1]) * size_t(k));
    }
    /// The voxel at a linear index, converted to double.
    double at(size_t idx) const
    {
        const std::byte* p = data.data() + idx * voxelTypeSize(type);
        switch (type) {
        case VoxelType::UInt8: return double(*reinterpret_cast<const uint8_t*>(p));
        case VoxelType::UInt16: { uint16_t v; std::memcpy(&v, p, 2); return double(v); }
        case VoxelType::Int16: { int16_t v; std::memcpy(&v, p, 2); return double(v); }
        case VoxelType::Float32: { float v; std::memcpy(&v, p, 4); return double(v); }
        case VoxelType::Float64: { double v; std::memcpy(&v, p, 8); return v; }
        }
        return 0.0;
    }
    double at(int64_t i, int64_t j, int64_t k) const { return at(linearIndex(i, j, k)); }
};

}  // namespace ibatm
