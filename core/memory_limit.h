/// @file memory_limit.h
/// @brief How much memory one process may use, for refusing a config whose images or
///        volume cannot fit before anything is allocated.
#pragma once

#include <cstdint>
#include <string>

namespace ibatm {

/// The smaller of the machine's physical memory and the process's address-space limit
/// (RLIMIT_AS); the environment variable IBATM_MEMORY_LIMIT (bytes, or with a K, M or G
/// suffix) replaces it, e.g. to plan for a smaller machine.
uint64_t memoryLimitBytes();

/// "3.2 GiB", for messages.
std::string formatBytes(double bytes);

}  // namespace ibatm
