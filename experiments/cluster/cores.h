/// @file cores.h
/// @brief How many cores this process may use: what `ibatm run` divides among its jobs.
#pragma once

namespace ibatm {

/// The CPUs in the process's affinity mask (what a scheduler such as Slurm, a cgroup
/// cpuset or taskset grants it), else std::thread::hardware_concurrency(); at least 1.
int coresAvailable();

}  // namespace ibatm
