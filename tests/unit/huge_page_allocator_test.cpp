// HugePageAllocator's page policy and its parallel release of large blocks
// (core/huge_page_allocator.h).
#include "core/huge_page_allocator.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include <sys/mman.h>
#include <unistd.h>

namespace ibatm {
namespace {

TEST(HugePagePolicy, SmallPagesOnlyForOneRenderOnAHostThatReclaimsFreeMemory)
{
    for (const bool once : {false, true})
        for (const bool reclaims : {false, true}) {
            EXPECT_EQ(hugePagesPayOff(nullptr, once, reclaims), !(once && reclaims));
            EXPECT_EQ(hugePagesPayOff("", once, reclaims), !(once && reclaims));
            EXPECT_EQ(hugePagesPayOff("yes", once, reclaims), !(once && reclaims));  // not a setting
            EXPECT_TRUE(hugePagesPayOff("on", once, reclaims));
            EXPECT_FALSE(hugePagesPayOff("off", once, reclaims));
        }
}

size_t residentBytes()
{
    std::ifstream statm("/proc/self/statm");
    size_t size = 0, resident = 0;
    statm >> size >> resident;
    return resident * size_t(::sysconf(_SC_PAGESIZE));
}

/// An anonymous mapping of `bytes`, every byte set to `fill`.
struct Mapping {
    explicit Mapping(size_t n, unsigned char fill) : bytes(n)
    {
        data = static_cast<unsigned char*>(::mmap(nullptr, n, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
        if (data == MAP_FAILED) data = nullptr;
        if (data) std::memset(data, fill, n);
    }
    ~Mapping()
    {
        if (data) ::munmap(data, bytes);
    }
    size_t bytes;
    unsigned char* data = nullptr;
};

TEST(ReleasePagesInParallel, ALargeBlockGoesBackToTheKernelButForItsPartPages)
{
    const size_t page = size_t(::sysconf(_SC_PAGESIZE));
    const Mapping m(size_t(80) << 20, 0x5a);
    ASSERT_NE(m.data, nullptr);
    // From a byte into its first page to a byte before the end of its last: those two
    // partial pages may hold other data and must stay.
    unsigned char* from = m.data + 100;
    const size_t bytes = m.bytes - 200;
    const size_t before = residentBytes();
    releasePagesInParallel(from, bytes);
    const size_t after = residentBytes();
    // All but the two partial pages, less what the helper thread's stack takes meanwhile.
    EXPECT_GE(before - after, m.bytes - (size_t(1) << 20)) << "resident " << before << " -> " << after;
    EXPECT_EQ(m.data[0], 0x5a);
    EXPECT_EQ(m.data[page - 1], 0x5a);
    EXPECT_EQ(m.data[m.bytes - page], 0x5a);
    EXPECT_EQ(m.data[m.bytes - 1], 0x5a);
    // Released pages read as zeros, both halves.
    for (size_t at = page; at + page <= m.bytes - page; at += 997 * page) EXPECT_EQ(m.data[at], 0) << at;
    EXPECT_EQ(m.data[m.bytes / 2], 0);
    EXPECT_EQ(m.data[m.bytes - page - 1], 0);
}

TEST(ReleasePagesInParallel, ASmallBlockKeepsItsBytes)
{
    const Mapping m(size_t(8) << 20, 0x33);
    ASSERT_NE(m.data, nullptr);
    releasePagesInParallel(m.data, m.bytes);
    for (size_t at = 0; at < m.bytes; at += 4096) ASSERT_EQ(m.data[at], 0x33) << at;
}

TEST(HugePageAllocator, ALargeVectorIsUsableAfterAnotherIsFreed)
{
    using Floats = std::vector<float, HugePageAllocator<float>>;
    {
        Floats a(size_t(20) << 20, 1.0f);
        EXPECT_EQ(a[a.size() - 1], 1.0f);
    }
    Floats b(size_t(20) << 20, 2.0f);
    EXPECT_EQ(b[0], 2.0f);
    EXPECT_EQ(b[b.size() / 2], 2.0f);
}

}  // namespace
}  // namespace ibatm
