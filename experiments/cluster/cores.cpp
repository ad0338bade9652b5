#include "experiments/cluster/cores.h"

#include <sched.h>

#include <algorithm>
#include <thread>

namespace ibatm {

int coresAvailable()
{
    cpu_set_t set;
    CPU_ZERO(&set);
    if (::sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
    return int(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace ibatm
