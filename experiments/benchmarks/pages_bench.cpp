// What fresh memory costs on this machine, for the page policy of core/huge_page_allocator.h:
//
//   build/ibatm_bench_pages
//
// `touch/huge:H` maps 264 MiB (the packed records of a 256³ volume), asks for huge pages
// or not, and writes one byte a page on 2 threads, as the packing pass first touches its
// records. `release/parallel:P` returns 264 MiB of touched 4 KiB pages to the kernel:
// with munmap alone, or releasePagesInParallel() first. Each iteration maps anew; only
// the touch or the release is timed. On a VM whose host reclaims free memory, a huge-page
// touch costs far more after another process has freed memory a few seconds before
// (results/bench/first_image.md): a benchmark in a loop mostly sees recycled pages.
#include "core/huge_page_allocator.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstddef>
#include <thread>

#include <sys/mman.h>

namespace ibatm {
namespace {

constexpr size_t kBytes = size_t(264) << 20, kPage = 4096;

char* mapFresh(bool huge)
{
    void* p = ::mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) return nullptr;
    ::madvise(p, kBytes, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
    return static_cast<char*>(p);
}

void touchOnTwoThreads(char* p)
{
    auto touch = [p](size_t from, size_t to) {
        for (size_t i = from; i < to; i += kPage) p[i] = 1;
    };
    std::jthread other(touch, size_t(0), kBytes / 2);
    touch(kBytes / 2, kBytes);
}

void touch(benchmark::State& state)
{
    for (auto _ : state) {
        char* p = mapFresh(state.range(0) != 0);
        if (!p) return state.SkipWithError("mmap failed");
        const auto start = std::chrono::steady_clock::now();
        touchOnTwoThreads(p);
        state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        ::munmap(p, kBytes);
    }
    state.counters["MB/s"] = benchmark::Counter(double(kBytes) / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(touch)->ArgName("huge")->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMillisecond)->Repetitions(5);

void release(benchmark::State& state)
{
    for (auto _ : state) {
        char* p = mapFresh(false);
        if (!p) return state.SkipWithError("mmap failed");
        touchOnTwoThreads(p);
        const auto start = std::chrono::steady_clock::now();
        if (state.range(0)) releasePagesInParallel(p, kBytes);
        ::munmap(p, kBytes);
        state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
}
BENCHMARK(release)->ArgName("parallel")->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMillisecond)->Repetitions(5);

}  // namespace
}  // namespace ibatm

BENCHMARK_MAIN();
