/// @file raw_reader.cpp
#include "core/raw_reader.h"

#include "core/errors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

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
    const size_t n = data.size() / elemSize;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t(1) << 18), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) std::reverse(p + i * elemSize, p + (i + 1) * elemSize);
    });
}

void readFileRange(const std::string& path, uint64_t offset, uint64_t size, std::byte* dst)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(path, std::string("cannot open for reading: ") + std::strerror(errno));
    // 4 MiB chunks: two huge pages of an aligned destination, few enough syscalls.
    constexpr uint64_t kChunk = uint64_t(4) << 20;
    std::mutex failMutex;
    std::string failure;
    std::atomic<bool> failed{false};
    tbb::parallel_for(tbb::blocked_range<uint64_t>(0, (size + kChunk - 1) / kChunk, 1),
                      [&](const tbb::blocked_range<uint64_t>& r) {
                          for (uint64_t c = r.begin(); c < r.end() && !failed; ++c) {
                              uint64_t done = c * kChunk;
                              const uint64_t end = std::min(size, done + kChunk);
                              while (done < end) {
                                  const ssize_t got = ::pread(fd, dst + done, size_t(end - done), off_t(offset + done));
                                  if (got > 0) {
                                      done += uint64_t(got);
                                      continue;
                                  }
                                  if (got < 0 && errno == EINTR) continue;
                                  const std::lock_guard<std::mutex> lock(failMutex);
                                  failure = got < 0 ? std::string("read failed: ") + std::strerror(errno)
                                                    : "read failed: the file ends at byte " +
                                                          std::to_string(offset + done) + ", before byte " +
                                                          std::to_string(offset + size);
                                  failed = true;
                                  break;
                              }
                          }
                      });
    ::close(fd);
    if (failed) throw IoError(path, failure);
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
    grid.data.resizeUninitialised(size_t(dataBytes));
    readFileRange(path, layout.headerBytes, dataBytes, grid.data.data());
    toHostOrder(grid.data, voxelTypeSize(layout.type), layout.bigEndian);
    return grid;
}

}  // namespace ibatm
