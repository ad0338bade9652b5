/// @file consumed_slabs.h
/// @brief Gives a pass's input back to the kernel while the pass runs.
///
/// A gradient pass reads input slab k for output slabs k − 1, k and k + 1. When the
/// input is not needed after the pass (`ibatm render` renders its volume once, from the
/// packed records), each 2 MiB chunk of it is returned with MADV_DONTNEED as soon as
/// every slab it overlaps has been read for the last time. So the native voxels and the
/// packed records never take their full size together: a float32 volume with packed
/// gradients peaks at the records' 16.25 B a voxel plus a little, not 20.25.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace ibatm {

class ConsumedSlabs {
public:
    /// `slabs` slabs of `slabBytes` each from `data` (owned memory, exclusively the
    /// pass's input; read as zeros once returned).
    ConsumedSlabs(std::byte* data, size_t slabBytes, int64_t slabs);

    /// Output slab k is written: input slabs k − 1 … k + 1 lose one reader. Thread-safe.
    void outputDone(int64_t k);

    /// Bytes returned so far.
    size_t releasedBytes() const { return mReleased.load(std::memory_order_relaxed); }

    static constexpr size_t kChunk = size_t(2) << 20;  // a huge page

private:
    void slabFree(int64_t i);

    std::byte* mData;
    size_t mOffset;  // from mData to its first 2 MiB boundary, where chunk 0 starts
    size_t mSlabBytes;
    int64_t mSlabs;
    size_t mChunks;  // whole chunks inside the slabs' bytes; a tail stays until the end
    std::unique_ptr<std::atomic<int>[]> mReaders;     // per input slab: output slabs still to write
    std::unique_ptr<std::atomic<int64_t>[]> mPending; // per chunk: overlapping slabs still read
    std::atomic<size_t> mReleased{0};
};

}  // namespace ibatm
