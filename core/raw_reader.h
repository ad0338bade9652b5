/// @file raw_reader.h
/// @brief Reads a headerless raw volume file (SPEC §8: `dims`, `type`, `endian`).
///
/// A raw file carries no description of itself, so the only check possible is its
/// size: it must be exactly header_bytes + voxels × type size. Anything else
/// (truncated download, wrong dims, wrong type) is refused instead of rendering
/// garbage. The byte-count and byte-order helpers are shared with the NRRD reader.
#pragma once

#include "core/mapped_file.h"
#include "core/raw_grid.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ibatm {

/// What the config says about a raw file.
struct RawLayout {
    std::array<int64_t, 3> dims{0, 0, 0};
    VoxelType type = VoxelType::UInt8;
    bool bigEndian = false;   ///< byte order of multi-byte voxels in the file
    uint64_t headerBytes = 0; ///< bytes to skip before the first voxel
};

/// The largest volume accepted, in voxels: 2^36 (64 Gi) is far beyond any memory
/// this runs on, and keeps every byte count well inside 64 bits.
constexpr uint64_t kMaxVoxels = uint64_t(1) << 36;

/// Reads the file into a RawGrid in host byte order (spacing 1, origin 0). With
/// FileAccess::Map, voxels already in host order and aligned to their size in the file
/// (header_bytes a multiple of it) are the file's mapped pages (no copy); others are read.
/// @throw IoError naming `path` when it cannot be read, its size is not exactly
///        header + data (the message gives expected and actual bytes), or dims are bad.
RawGrid readRawFile(const std::string& path, const RawLayout& layout, FileAccess access = FileAccess::Map);

/// dims product × type size, computed without overflow.
/// @throw IoError naming `path` when a dim is ≤ 0 or the product exceeds kMaxVoxels.
uint64_t rawDataBytes(const std::string& path, const std::array<int64_t, 3>& dims, VoxelType type);

/// Reads bytes [offset, offset + size) of the file into dst[0, size) in chunks, on every
/// core (one pread per chunk): reading into fresh memory costs its first touch more than
/// the copy, and pages fault in parallel about three times as fast as on one thread.
/// @throw IoError naming `path` when it cannot be opened or read, or ends before offset + size.
void readFileRange(const std::string& path, uint64_t offset, uint64_t size, std::byte* dst);

/// Whether elements of `elemSize` bytes stored in the given byte order are in host order.
bool isHostOrder(size_t elemSize, bool bigEndian);

/// Converts elements of `elemSize` bytes stored in the given byte order to host order.
void toHostOrder(VoxelBytes& data, size_t elemSize, bool bigEndian);

}  // namespace ibatm
