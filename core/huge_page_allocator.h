/// @file huge_page_allocator.h
/// @brief An allocator for large voxel arrays that asks the kernel for huge pages.
///
/// Allocations of 2 MiB or more are aligned to 2 MiB and, where hugePagesPayOff() says
/// so, marked MADV_HUGEPAGE (which Linux honours when transparent huge pages are in
/// `madvise` or `always` mode; where it does not, the memory is ordinary and only the
/// alignment differs). Huge pages make a first touch cheaper (one fault per 2 MiB
/// instead of 512) except on some virtual machines (below), and the render loop faster
/// on large volumes: a ray crosses a slab of a 512³ volume's packed records every 4 MiB,
/// and with 4 KiB pages its render took 1.8× as long (results/bench/first_image.md).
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

/// Whether large blocks should ask for huge pages: yes, unless this process renders once
/// (expectOneRender()) on a virtual machine whose balloon reports free memory to the host
/// (virtio-balloon free page reporting). There the host takes back freed 2 MiB blocks,
/// and a huge page built from one costs 10–20× what 4 KiB pages cost to touch: more
/// than a single render gains from it. `IBATM_HUGE_PAGES=on|off` overrides the rule.
bool hugePagesPayOff();
/// The rule of hugePagesPayOff(): `setting` is IBATM_HUGE_PAGES (null when unset; what is
/// neither "on" nor "off" is ignored).
bool hugePagesPayOff(const char* setting, bool rendersOnce, bool hostReclaimsFreePages);
/// Says that this process renders one image and exits (`ibatm render`); call it before
/// the first large allocation.
void expectOneRender();

/// Returns the pages of [p, p + bytes) to the kernel on two threads, for blocks too large
/// for one to release quickly (with 4 KiB pages, unmapping 264 MiB takes 40–45 ms on one
/// core and 23 ms on two); a no-op for smaller blocks. The contents are lost.
void releasePagesInParallel(void* p, size_t bytes) noexcept;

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
        if (hugePagesPayOff()) ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: failure leaves ordinary pages
        return static_cast<T*>(p);
    }
    void deallocate(T* p, size_t n) noexcept
    {
        releasePagesInParallel(p, n * sizeof(T));
        std::free(p);
    }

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
