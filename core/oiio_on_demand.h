/// @file oiio_on_demand.h
/// @brief OpenImageIO's functions that ibatm uses, from libibatm_oiio.so loaded on the
///        first call (core/module_loader.h): reading other image formats, and text and
///        resizing for montages. EXR and PNG never come here (core/image_io.h).
#pragma once

#include "core/image.h"

#include <string>

namespace ibatm {

/// Reads the first subimage of any file OpenImageIO reads, as float, values as stored.
/// @throw IoError naming @a path; Error if the module is missing.
Image readImageWithOiio(const std::string& path);

/// Text on an RGB float image in a TrueType font file ("" = OpenImageIO's search).
enum class TextAlign { Left = 0, Right = 1, Centre = 2 };

/// The width in pixels of @a text, or -1 if the font cannot be loaded.
int oiioTextWidth(const std::string& text, int size, const std::string& font);

/// Draws @a text with its baseline at @a baseline. @return "" or why nothing was drawn.
/// @pre @a page has 3 channels.
std::string oiioDrawText(Image& page, int x, int baseline, const std::string& text, int size,
                         const std::string& font, const float* colour, TextAlign align);

/// @a src (3 channels) resized to @a width × @a height with OpenImageIO's default filter.
/// @throw Error if OpenImageIO fails.
Image oiioResize(const Image& src, int width, int height);

}  // namespace ibatm
