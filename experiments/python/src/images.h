/// @file images.h
/// @brief core's Image to and from numpy arrays (height × width × channels, row 0 on top).
#pragma once

#include "core/image.h"

#include <pybind11/numpy.h>

namespace ibatm::python {

/// The image as a float32 array that owns the pixels (moved, not copied): the array's
/// base is a capsule holding the Image.
pybind11::array_t<float> toArray(Image&& image);

/// The Image whose pixels a toArray array is (its whole buffer, unchanged in shape), or
/// nullptr for any other array. Valid while the array lives.
const Image* imageBehind(const pybind11::array& array);

/// The display image as the PNG holds it: uint8, round(clamp(v, 0, 1) · 255) (core/image_io.h).
pybind11::array_t<uint8_t> toDisplayBytes(const Image& display);

/// An array of H × W or H × W × C (C ≤ 4) as an Image: floats as they are, uint8 as
/// value / 255 and uint16 as value / 65535 (as readImage reads 8- and 16-bit files).
/// @throw ValueError for another shape or dtype.
Image fromArray(const pybind11::array& array, const char* what);

}  // namespace ibatm::python
