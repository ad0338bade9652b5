/// @file consumed_slabs.cpp
#include "core/consumed_slabs.h"

#include <sys/mman.h>

#include <algorithm>

namespace ibatm {

namespace {

size_t toBoundary(const std::byte* p, size_t a)
{
    return (a - reinterpret_cast<uintptr_t>(p) % a) % a;
}

}  // namespace

ConsumedSlabs::ConsumedSlabs(std::byte* data, size_t slabBytes, int64_t slabs)
    : mData(data), mOffset(toBoundary(data, kChunk)), mSlabBytes(slabBytes), mSlabs(slabs)
{
    const size_t total = slabBytes * size_t(slabs);
    mChunks = mOffset < total ? (total - mOffset) / kChunk : 0;
    mReaders = std::make_unique<std::atomic<int>[]>(size_t(slabs));
    for (int64_t i = 0; i < slabs; ++i)
        mReaders[size_t(i)].store(1 + (i > 0) + (i + 1 < slabs), std::memory_order_relaxed);
    mPending = std::make_unique<std::atomic<int64_t>[]>(mChunks);
    for (size_t c = 0; c < mChunks; ++c) {
        const size_t begin = mOffset + c * kChunk, end = begin + kChunk;
        const int64_t s0 = int64_t(begin / slabBytes), s1 = int64_t((end - 1) / slabBytes);
        mPending[c].store(s1 - s0 + 1, std::memory_order_relaxed);
    }
}

void ConsumedSlabs::outputDone(int64_t k)
{
    for (int64_t i = std::max<int64_t>(0, k - 1); i <= std::min(mSlabs - 1, k + 1); ++i)
        if (mReaders[size_t(i)].fetch_sub(1, std::memory_order_acq_rel) == 1) slabFree(i);
}

void ConsumedSlabs::slabFree(int64_t i)
{
    const size_t begin = size_t(i) * mSlabBytes, end = begin + mSlabBytes;
    // The chunks this slab overlaps: those whose bytes [mOffset + c·kChunk, … + kChunk) meet [begin, end).
    const size_t c0 = begin <= mOffset ? 0 : (begin - mOffset) / kChunk;
    for (size_t c = c0; c < mChunks && mOffset + c * kChunk < end; ++c) {
        if (mPending[c].fetch_sub(1, std::memory_order_acq_rel) != 1) continue;
        ::madvise(mData + mOffset + c * kChunk, kChunk, MADV_DONTNEED);  // a hint: failure keeps the pages
        mReleased.fetch_add(kChunk, std::memory_order_relaxed);
    }
}

}  // namespace ibatm
