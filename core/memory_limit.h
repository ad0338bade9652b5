/// @file memory_limit.h
/// @brief How much memory one process may use: the limit against which configs whose
///        images or volume cannot fit are refused before anything is allocated, and the
///        default memory budget that picks a dense volume's gradient layout.
#pragma once

#include <cstdint>
#include <string>

namespace ibatm {

/// The smaller of the machine's physical memory and the process's address-space limit
/// (RLIMIT_AS); the environment variable IBATM_MEMORY_LIMIT (bytes, or with a K, M or G
/// suffix) replaces it, e.g. to plan for a smaller machine.
uint64_t memoryLimitBytes();

/// The default of `volume.memory_budget` (`--memory-budget`), against which a dense
/// volume's gradient layout is chosen (DenseField::chooseGradientLayout): half of
/// memoryLimitBytes(), leaving the rest to the page cache, the images and whatever else
/// runs. A budget given as a percentage is a share of memoryLimitBytes() too.
uint64_t defaultMemoryBudget();

/// "3.2 GiB", for messages.
std::string formatBytes(double bytes);

}  // namespace ibatm
