/// @file mapped_file.h
/// @brief A read-only memory map of part of a file, as the bytes of a RawGrid.
///
/// A raw or NRRD-raw volume whose byte order is the host's can be used where it lies in
/// the page cache instead of being copied: the grid's pages are the file's, shared with
/// the cache and dropped by the kernel under memory pressure (they are re-read on use).
/// The file must not be truncated while mapped (reads past a shortened file fault).
/// loadVolume() reads instead (FileAccess::Read): page-cache pages are 4 KiB, and the
/// samplers' gathers across the volume then miss the TLB (a 512³ uint16 dvr rendered
/// 2.5× slower mapped than read); either way the process holds the voxels once.
#pragma once

#include "core/raw_grid.h"

#include <cstdint>
#include <string>

namespace ibatm {

/// How a reader gets a file's voxels.
enum class FileAccess {
    Map,   ///< memory-map them where they can be used as they are (host byte order, no encoding)
    Read,  ///< always read them into owned memory
};

/// A view of bytes [offset, offset + size) of the file (callers map voxels whose offset
/// is a multiple of their size, so that they are aligned in memory too), followed by VoxelBytes::kSlack
/// readable bytes (zeros past the data's page, or the file's own bytes).
/// @throw IoError naming `path` when it cannot be opened or mapped.
VoxelBytes mapFileBytes(const std::string& path, uint64_t offset, uint64_t size);

}  // namespace ibatm
