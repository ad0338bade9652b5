#include "core/huge_page_allocator.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <thread>

#include <sys/mman.h>
#include <unistd.h>

namespace ibatm {

namespace {

/// Whether some virtio balloon offers free page reporting: the device's `features` file
/// lists its feature bits as '0'/'1' characters, bit 5 is VIRTIO_BALLOON_F_REPORTING.
bool hostReclaimsFreePages()
{
    constexpr size_t kReportingBit = 5;
    std::error_code ec;
    const std::filesystem::path driver = "/sys/bus/virtio/drivers/virtio_balloon";
    for (const auto& entry : std::filesystem::directory_iterator(driver, ec)) {
        if (entry.path().filename().string().rfind("virtio", 0) != 0) continue;
        std::ifstream in(entry.path() / "features");
        std::string bits;
        if (in >> bits && bits.size() > kReportingBit && bits[kReportingBit] == '1') return true;
    }
    return false;
}

std::atomic<bool> gRendersOnce{false};

}  // namespace

bool hugePagesPayOff(const char* setting, bool rendersOnce, bool hostReclaimsFreePages)
{
    if (setting && std::strcmp(setting, "on") == 0) return true;
    if (setting && std::strcmp(setting, "off") == 0) return false;
    return !(rendersOnce && hostReclaimsFreePages);
}

bool hugePagesPayOff()
{
    static const char* const setting = std::getenv("IBATM_HUGE_PAGES");
    static const bool reclaims = hostReclaimsFreePages();
    return hugePagesPayOff(setting, gRendersOnce.load(std::memory_order_relaxed), reclaims);
}

void expectOneRender() { gRendersOnce.store(true, std::memory_order_relaxed); }

void releasePagesInParallel(void* p, size_t bytes) noexcept
{
    constexpr size_t kParallelBytes = size_t(64) << 20;
    if (bytes < kParallelBytes) return;
    // Whole pages only: the ends of the block may share a page with other allocations.
    const auto page = uintptr_t(::sysconf(_SC_PAGESIZE));
    const uintptr_t begin = (uintptr_t(p) + page - 1) / page * page, end = (uintptr_t(p) + bytes) / page * page;
    const uintptr_t middle = begin + (end - begin) / 2 / page * page;
    auto release = [](uintptr_t from, uintptr_t to) { ::madvise(reinterpret_cast<void*>(from), to - from, MADV_DONTNEED); };
    try {
        const std::jthread other(release, begin, middle);  // joined as it goes out of scope
        release(middle, end);
    } catch (const std::system_error&) {  // no thread to be had: free() releases them all
    }
}

}  // namespace ibatm
