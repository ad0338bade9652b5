// libibatm_oiio.so: OpenImageIO behind the C table of oiio_module_abi.h.
#include "modules/oiio/oiio_module_abi.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <exception>
#include <string>

namespace {

int fail(char* error, int errorSize, const std::string& why)
{
    if (error && errorSize > 0) std::snprintf(error, std::size_t(errorSize), "%s", why.c_str());
    return 1;
}

int readImage(const char* path, IbatmAllocImage alloc, void* context, char* error, int errorSize)
try {
    // PNG stores unassociated alpha; keep the file's values rather than premultiplying.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        const std::string why = OIIO::geterror();
        return fail(error, errorSize, "cannot read image" + (why.empty() ? std::string() : ": " + why));
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1)
        return fail(error, errorSize, "not a 2D image with at least one channel");
    float* pixels = alloc(context, spec.width, spec.height, spec.nchannels);
    if (!pixels) return fail(error, errorSize, "image too large");
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels))
        return fail(error, errorSize, "cannot decode image: " + in->geterror());
    in->close();
    return 0;
} catch (const std::exception& e) {
    return fail(error, errorSize, std::string("cannot read image: ") + e.what());
}

int textWidth(const char* text, int size, const char* font)
try {
    const OIIO::ROI r = OIIO::ImageBufAlgo::text_size(text, size, font);
    return r.defined() ? r.width() : -1;
} catch (const std::exception&) {
    return -1;
}

/// An ImageBuf over the caller's RGB float pixels (no copy).
OIIO::ImageBuf wrapRgb(float* rgb, int width, int height)
{
    return OIIO::ImageBuf(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT), rgb);
}

int drawText(float* rgb, int width, int height, int x, int baseline, const char* text, int size, const char* font,
             const float* colour, int align, char* error, int errorSize)
try {
    OIIO::ImageBuf page = wrapRgb(rgb, width, height);
    using Align = OIIO::ImageBufAlgo::TextAlignX;
    const Align alignX = align == 1 ? Align::Right : align == 2 ? Align::Center : Align::Left;
    if (!OIIO::ImageBufAlgo::render_text(page, x, baseline, text, size, font, OIIO::cspan<float>(colour, 3), alignX))
        return fail(error, errorSize, page.geterror());
    return 0;
} catch (const std::exception& e) {
    return fail(error, errorSize, e.what());
}

int resize(const float* src, int srcWidth, int srcHeight, float* dst, int dstWidth, int dstHeight, char* error,
           int errorSize)
try {
    const OIIO::ImageBuf from = wrapRgb(const_cast<float*>(src), srcWidth, srcHeight);
    OIIO::ImageBuf to = wrapRgb(dst, dstWidth, dstHeight);
    // One thread: a montage's panels are scaled by several callers at once, and each
    // pixel is the same whatever the threads (OpenImageIO's pool only added waits).
    if (!OIIO::ImageBufAlgo::resize(to, from, "", 0.0f, OIIO::ROI(), 1)) return fail(error, errorSize, to.geterror());
    return 0;
} catch (const std::exception& e) {
    return fail(error, errorSize, e.what());
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const IbatmOiioModule* ibatm_oiio_module(void)
{
    static const IbatmOiioModule kModule = {IBATM_OIIO_MODULE_ABI, readImage, textWidth, drawText, resize};
    return &kModule;
}
