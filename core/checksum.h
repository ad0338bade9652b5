/// @file checksum.h
/// @brief Digests that tell two inputs apart in provenance and result caches (not
/// cryptographic): FNV-1a 64 of texts ("fnv1a64:<16 hex digits>") and XXH3 64 of files'
/// bytes ("xxh3:<16 hex digits>"), which runs at memory speed on a volume.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ibatm {

std::string fnv1a64(const std::string& text);

/// The files' bytes, one after another. @throw IoError when one cannot be read.
std::string checksumFiles(const std::vector<std::string>& files);

/// checksumFiles({path}) of a file whose last `size` bytes are in memory at `tail`
/// already (a raw volume just read): only the bytes before them are read again.
/// @throw IoError when the file cannot be read or is shorter than `size`.
std::string checksumFileWithTail(const std::string& path, const std::byte* tail, uint64_t size);

}  // namespace ibatm
