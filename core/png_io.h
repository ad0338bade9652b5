/// @file png_io.h
/// @brief PNG files through libpng itself (no OpenImageIO): what image_io.h writes
///        and reads for `.png`.
#pragma once

#include "core/image.h"

#include <string>
#include <vector>

namespace ibatm {

/// The bytes of an 8-bit PNG holding @a img (1 grey, 2 grey + alpha, 3 RGB or 4 RGBA
/// channels): each sample round(clamp(v, 0, 1) · 255), NaN as 0, alpha unassociated.
/// zlib level 1 and the Up filter on every row: a 512² RGB render encodes in 3–4 ms,
/// 4–6× faster than with libpng's defaults (level 6, adaptive filters), for files
/// 1.2–1.3× larger (results/startup/README.md).
/// @throw IoError naming @a path for more than 4 channels or if libpng fails.
std::vector<unsigned char> encodePng(const Image& img, const std::string& path);

/// True if @a bytes start with PNG's signature.
bool hasPngSignature(const unsigned char* bytes, std::size_t n);

/// Reads the PNG file @a path as float, values as stored: 8-bit samples v · (1/255),
/// 16-bit v · (1/65535) (float products, as OpenImageIO converts); palettes expand to RGB, transparency chunks to an alpha channel,
/// grey below 8 bits to 8 bits; no gamma or colour conversion.
/// @throw IoError naming @a path if it cannot be read or decoded.
Image decodePng(const std::string& path);

}  // namespace ibatm
