/// @file raw_reader.cpp
#include "core/raw_reader.h"

#include "core/errors.h"

#include <algorithm>
#include <bit>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace ibatm {

uint64_t rawDataBytes(const std::string& path, const std::array<int64_t, 3>& dims, VoxelType type)
{
    uint64_t voxels = 1;
    for (int a = 0; a < 3; ++a) {
        if (dims[a] <= 0)
            throw IoError(path, "dims must be positive, got [" + std::to_string(dims[0]) + ", " +
                                    std::to_string(dims[1]) + ", " + std::to_string(dims[2]) + "]");
        // Dividing first keeps the product from overflowing before it is compared.
        if (uint64_t(dims[a]) > kMaxVoxels / voxels)
            throw IoError(path, "dims [" + std::to_string(dims[0]) + ", " + std::to_string(dims[1]) +
                                    ", " + std::to_string(dims[2]) + "] exceed the limit of " +
                                    std::to_string(kMaxVoxels) + " voxels");
        voxels *= uint64_t(dims[a]);
    }
    return voxels * voxelTypeSize(type);
}

bool isHostOrder(size_t elemSize, bool bigEndian)
{
    return elemSize <= 1 || bigEndian == (std::endian::native == std::endian::big);
}

void toHostOrder(VoxelBytes& data, size_t elemSize, bool bigEndian)
{
    if (isHostOrder(elemSize, bigEndian)) return;
    std::byte* p = data.data();
    for (size_t i = 0; i + elemSize <= data.size(); i += elemSize) std::reverse(p + i, p + i + elemSize);
}

RawGrid readRawFile(const std::string& path, const RawLayout& layout, FileAccess access)
{
    const uint64_t dataBytes = rawDataBytes(path, layout.dims, layout.type);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path, "no such file");
    const uint64_t actual = std::filesystem::file_size(path, ec);
    if (ec) throw IoError(path, "cannot read: " + ec.message());

    // The size check is the raw format's only integrity check, so it is exact.
    const uint64_t expected = layout.headerBytes + dataBytes;
    if (actual != expected) {
        const char* what = actual == 0 ? "file is empty"
                           : actual < expected ? "file is truncated"
                                               : "file is larger than described";
        throw IoError(path, std::string(what) + ": expected " + std::to_string(expected) +
                                " bytes (" + std::to_string(layout.headerBytes) + " header + " +
                                std::to_string(layout.dims[0]) + "x" + std::to_string(layout.dims[1]) +
                                "x" + std::to_string(layout.dims[2]) + " " +
                                voxelTypeName(layout.type) + "), found " + std::to_string(actual));
    }

    RawGrid grid;
    grid.dims = layout.dims;
    grid.type = layout.type;
    if (access == FileAccess::Map && isHostOrder(voxelTypeSize(layout.type), layout.bigEndian) &&
        layout.headerBytes % voxelTypeSize(layout.type) == 0) {
        grid.data = mapFileBytes(path, layout.headerBytes, dataBytes);
        return grid;
    }
    grid.data.resize(size_t(dataBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, "cannot open for reading");
    in.seekg(std::streamoff(layout.headerBytes));
    in.read(reinterpret_cast<char*>(grid.data.data()), std::streamsize(dataBytes));
    if (!in || uint64_t(in.gcount()) != dataBytes) throw IoError(path, "read failed");
    toHostOrder(grid.data, voxelTypeSize(layout.type), layout.bigEndian);
    return grid;
}

}  // namespace ibatm
