/// @file nrrd_reader.h
/// @brief Reads 3-D NRRD volumes (NRRD0001–NRRD0005), attached or detached.
///
/// The subset that volume data sets actually use: the five SPEC voxel types under
/// all their NRRD spellings; `raw`, `gzip` and `ascii` encodings; `spacings` or
/// `space directions`; `space origin`; `endian`, `byte skip`, `line skip`; `data
/// file` naming one file or a `LIST`. Everything else that NRRD defines but ibatm
/// cannot honour is refused with the header's file and line, rather than guessed.
/// gzip is decoded with zlib directly, so no extra dependency is needed.
#pragma once

#include "core/mapped_file.h"
#include "core/raw_grid.h"

#include <string>
#include <vector>

namespace ibatm {

struct NrrdVolume {
    RawGrid grid;                    ///< host byte order; spacing 1 / origin 0 when absent
    bool hasSpacing = false;         ///< the header gave spacings or space directions
    bool hasOrigin = false;          ///< the header gave a space origin
    std::vector<std::string> files;  ///< the header, then every data file read (for checksums)
    std::string note;                ///< what was approximated (e.g. rotated axes), or ""
};

/// Reads `path` (.nrrd with attached data, or .nhdr with `data file:`).
/// @throw IoError naming the file (and `file:line` for a bad header field) when the
///        header is malformed or unsupported, or the data does not match it exactly.
/// With FileAccess::Map, raw-encoded data in one file, in host byte order and aligned to
/// its voxel size in the file, is that file's mapped pages (no copy); gzip, ASCII, other-endian and LIST data are decoded.
NrrdVolume readNrrd(const std::string& path, FileAccess access = FileAccess::Map);

}  // namespace ibatm
