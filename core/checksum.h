/// @file checksum.h
/// @brief FNV-1a (64-bit) digests of texts and files, as "fnv1a64:<16 hex digits>":
/// cheap, dependency-free, and enough to tell two inputs apart in provenance and result
/// caches (not a cryptographic digest).
#pragma once

#include <string>
#include <vector>

namespace ibatm {

std::string fnv1a64(const std::string& text);

/// The files' bytes, one after another. @throw IoError when one cannot be read.
std::string checksumFiles(const std::vector<std::string>& files);

}  // namespace ibatm
