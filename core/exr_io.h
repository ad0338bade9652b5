/// @file exr_io.h
/// @brief EXR files through OpenEXR itself (no OpenImageIO): what image_io.h writes
///        and reads for `.exr`.
#pragma once

#include "core/image.h"

#include <string>
#include <vector>

namespace ibatm {

/// The bytes of an EXR file holding @a img: one part, scan lines top to bottom, ZIP
/// compression (zlib level 1), 32-bit float channels named Y, Y A, R G B or R G B A by count (a fifth
/// and later channel: channel4, channel5, ...), the standard header attributes only.
/// Encoded in memory so that every byte reaches the file through one checked write.
/// @throw IoError naming @a path if OpenEXR fails.
std::vector<char> encodeExr(const Image& img, const std::string& path);

/// True if @a bytes start with EXR's magic number.
bool hasExrSignature(const unsigned char* bytes, std::size_t n);

/// Reads the EXR file @a path (scan-line or tiled, any pixel type) as float: the data
/// window's pixels, channels ordered R, G, B, Y, A first (those present), then the
/// rest in the file's order.
/// @throw IoError naming @a path if it cannot be read or has subsampled channels.
Image decodeExr(const std::string& path);

}  // namespace ibatm
