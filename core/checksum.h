/// @file checksum.h
/// @brief Digests that tell two inputs apart in provenance and result caches (not
/// cryptographic): FNV-1a 64 of texts ("fnv1a64:<16 hex digits>") and XXH3 64 of files'
/// bytes ("xxh3:<16 hex digits>"), which runs at memory speed on a volume.
#pragma once

#include <string>
#include <vector>

namespace ibatm {

std::string fnv1a64(const std::string& text);

/// The files' bytes, one after another. @throw IoError when one cannot be read.
std::string checksumFiles(const std::vector<std::string>& files);

}  // namespace ibatm
