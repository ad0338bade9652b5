/// @file mapped_file.cpp
#include "core/mapped_file.h"

#include "core/errors.h"

#include <cerrno>
#include <cstring>
#include <memory>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace ibatm {

VoxelBytes mapFileBytes(const std::string& path, uint64_t offset, uint64_t size)
{
    const uint64_t page = uint64_t(::sysconf(_SC_PAGESIZE));
    const uint64_t start = offset / page * page, lead = offset - start;
    const uint64_t fileSpan = (lead + size + page - 1) / page * page;
    // The file's pages, then at least one anonymous page of zeros: the slack past the
    // data is readable even where the data ends on a page boundary.
    const uint64_t total = fileSpan + (VoxelBytes::kSlack + page - 1) / page * page;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(path, std::string("cannot open for reading: ") + std::strerror(errno));
    void* base = ::mmap(nullptr, size_t(total), PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    void* file = base == MAP_FAILED ? MAP_FAILED
                                    : ::mmap(base, size_t(fileSpan), PROT_READ, MAP_PRIVATE | MAP_FIXED, fd, off_t(start));
    const int err = errno;
    ::close(fd);
    if (file == MAP_FAILED) {
        if (base != MAP_FAILED) ::munmap(base, size_t(total));
        throw IoError(path, std::string("cannot map into memory: ") + std::strerror(err));
    }
    // The samplers read the voxels in no order the kernel could guess; read ahead anyway,
    // as the first passes over a volume stream through all of it.
    ::madvise(base, size_t(fileSpan), MADV_WILLNEED);
    std::shared_ptr<const void> keepAlive(base, [total](const void* p) { ::munmap(const_cast<void*>(p), size_t(total)); });
    return VoxelBytes::view(std::move(keepAlive), static_cast<const std::byte*>(base) + lead, size_t(size));
}

}  // namespace ibatm
