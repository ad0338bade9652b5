#include "images.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace py = pybind11;

namespace ibatm::python {

namespace {

constexpr const char* kImageCapsule = "ibatm.Image";

}  // namespace

py::array_t<float> toArray(Image&& image)
{
    auto* owned = new Image(std::move(image));
    py::capsule owner(owned, kImageCapsule, [](PyObject* capsule) {
        delete static_cast<Image*>(PyCapsule_GetPointer(capsule, kImageCapsule));
    });
    return py::array_t<float>({py::ssize_t(owned->height), py::ssize_t(owned->width), py::ssize_t(owned->channels)},
                              owned->pixels.data(), owner);
}

const Image* imageBehind(const py::array& array)
{
    const py::object base = array.base();
    if (!PyCapsule_IsValid(base.ptr(), kImageCapsule)) return nullptr;
    const auto* image = static_cast<const Image*>(PyCapsule_GetPointer(base.ptr(), kImageCapsule));
    const bool whole = array.data() == image->pixels.data() && array.ndim() == 3 &&
                       array.shape(0) == image->height && array.shape(1) == image->width &&
                       array.shape(2) == image->channels && (array.flags() & py::array::c_style) &&
                       array.dtype().is(py::dtype::of<float>());
    return whole ? image : nullptr;
}

py::array_t<uint8_t> toDisplayBytes(const Image& display)
{
    py::array_t<uint8_t> out({py::ssize_t(display.height), py::ssize_t(display.width), py::ssize_t(display.channels)});
    uint8_t* o = out.mutable_data();
    for (size_t i = 0; i < display.pixels.size(); ++i) {
        const float v = display.pixels[i];
        o[i] = std::isnan(v) ? 0 : uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
    }
    return out;
}

Image fromArray(const py::array& array, const char* what)
{
    if (array.ndim() != 2 && array.ndim() != 3)
        throw ValueError(std::string(what) + ": an image is an H x W or H x W x C array; got " +
                         std::to_string(array.ndim()) + " dimensions");
    const int channels = array.ndim() == 3 ? int(array.shape(2)) : 1;
    if (channels < 1 || channels > 4) throw ValueError(std::string(what) + ": expected 1 to 4 channels");
    Image img(int(array.shape(1)), int(array.shape(0)), channels);
    const char kind = array.dtype().kind();
    const auto size = array.dtype().itemsize();
    const auto fill = [&](auto tag, double scale) {
        using T = decltype(tag);
        const auto c = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array);
        if (!c) throw py::type_error(std::string(what) + ": cannot read the array");
        const T* p = c.data();
        for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(p[i]) * float(scale);
    };
    if (kind == 'u' && size == 1) fill(uint8_t(), 1.0 / 255.0);
    else if (kind == 'u' && size == 2) fill(uint16_t(), 1.0 / 65535.0);
    else if (kind == 'f') fill(float(), 1.0);
    else
        throw ValueError(std::string(what) + ": images are float, uint8 or uint16 arrays; got " +
                         py::str(array.dtype()).cast<std::string>());
    return img;
}

}  // namespace ibatm::python
