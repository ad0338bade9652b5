#include "core/memory_limit.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace ibatm {

namespace {

/// IBATM_MEMORY_LIMIT in bytes, 0 when unset or malformed.
uint64_t fromEnvironment()
{
    const char* env = std::getenv("IBATM_MEMORY_LIMIT");
    if (!env || !*env) return 0;
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (!(v > 0) || end == env) return 0;
    double scale = 1;
    if (*end == 'K' || *end == 'k') scale = 1024.0, ++end;
    else if (*end == 'M' || *end == 'm') scale = 1024.0 * 1024, ++end;
    else if (*end == 'G' || *end == 'g') scale = 1024.0 * 1024 * 1024, ++end;
    if (*end != '\0') return 0;
    return uint64_t(std::min(v * scale, 1.8e19));
}

}  // namespace

uint64_t memoryLimitBytes()
{
    if (const uint64_t env = fromEnvironment()) return env;
    uint64_t limit = std::numeric_limits<uint64_t>::max();
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && pageSize > 0) limit = uint64_t(pages) * uint64_t(pageSize);
    struct rlimit rl {};
    if (::getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) limit = std::min<uint64_t>(limit, rl.rlim_cur);
    return limit;
}

uint64_t defaultMemoryBudget()
{
    const uint64_t limit = memoryLimitBytes();
    // No limit known at all: assume a small machine.
    return limit == std::numeric_limits<uint64_t>::max() ? uint64_t(8) << 30 : limit / 2;
}

std::string formatBytes(double bytes)
{
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    while (bytes >= 1024 && u < 6) bytes /= 1024, ++u;
    char buf[32];
    std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
    return buf;
}

}  // namespace ibatm
