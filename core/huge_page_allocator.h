/// @file huge_page_allocator.h
/// @brief An allocator for large voxel arrays that asks the kernel for huge pages.
///
/// A ray crosses a z-slice of a 256³ float volume every 256 KiB (1 MiB for the packed
/// value+gradient layout), so with 4 KiB pages nearly every sample misses the TLB.
/// Allocations of 2 MiB or more are aligned to 2 MiB and marked MADV_HUGEPAGE, which
/// Linux honours when transparent huge pages are in `madvise` or `always` mode; where
/// it does not, the memory is ordinary and only the alignment differs.
///
/// Elements a container adds without a value (`VoxelArray(n)`, `resize(n)`) are left
/// uninitialised: the passes that fill a volume write every element, and a serial
/// zero-fill first would cost as much as the pass (first touch of fresh memory is the
/// expensive part, and the filling pass touches it in parallel).
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include <sys/mman.h>

namespace ibatm {

template <class T>
struct HugePageAllocator {
    using value_type = T;
    static constexpr size_t kHugePage = size_t(2) << 20;

    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) noexcept
    {
    }

    T* allocate(size_t n)
    {
        const size_t bytes = n * sizeof(T);
        if (bytes < kHugePage) {
            if (void* p = std::malloc(bytes ? bytes : 1)) return static_cast<T*>(p);
            throw std::bad_alloc();
        }
        const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        void* p = std::aligned_alloc(kHugePage, rounded);
        if (!p) throw std::bad_alloc();
        ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: failure leaves ordinary pages
        return static_cast<T*>(p);
    }
    void deallocate(T* p, size_t) noexcept { std::free(p); }

    /// Default-initialises (leaves trivial types uninitialised) instead of zeroing.
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>)
    {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args)
    {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

    template <class U>
    bool operator==(const HugePageAllocator<U>&) const noexcept
    {
        return true;
    }
};

/// The voxel arrays of a DenseField (`VoxelArray(n)` is uninitialised, see above).
using VoxelArray = std::vector<float, HugePageAllocator<float>>;

}  // namespace ibatm
