#include "core/oiio_on_demand.h"

#include "core/errors.h"
#include "core/module_loader.h"
#include "modules/oiio/oiio_module_abi.h"

#include <limits>

namespace ibatm {

namespace {

constexpr int kErrorSize = 1024;

const IbatmOiioModule& oiio(const std::string& purpose)
{
    using Entry = const IbatmOiioModule* (*)();
    auto entry = reinterpret_cast<Entry>(moduleSymbol("libibatm_oiio.so", "ibatm_oiio_module", purpose));
    const IbatmOiioModule* module = entry();
    if (!module || module->abi != IBATM_OIIO_MODULE_ABI)
        throw Error("the module libibatm_oiio.so belongs to another ibatm build (ABI " +
                    std::to_string(module ? module->abi : 0) + ", expected " +
                    std::to_string(IBATM_OIIO_MODULE_ABI) + "); reinstall ibatm or rebuild it");
    return *module;
}

float* allocate(void* context, int width, int height, int channels)
{
    const double n = double(width) * height * channels;
    if (width <= 0 || height <= 0 || channels <= 0 || n > double(std::numeric_limits<int>::max())) return nullptr;
    auto* img = static_cast<Image*>(context);
    *img = Image(width, height, channels);
    return img->pixels.data();
}

}  // namespace

Image readImageWithOiio(const std::string& path)
{
    const IbatmOiioModule& module = oiio("reading image formats other than EXR and PNG");
    Image img;
    char error[kErrorSize] = "";
    if (module.readImage(path.c_str(), allocate, &img, error, kErrorSize) != 0) throw IoError(path, error);
    return img;
}

int oiioTextWidth(const std::string& text, int size, const std::string& font)
{
    return oiio("text in montages").textWidth(text.c_str(), size, font.c_str());
}

std::string oiioDrawText(Image& page, int x, int baseline, const std::string& text, int size,
                         const std::string& font, const float* colour, TextAlign align)
{
    char error[kErrorSize] = "";
    if (oiio("text in montages")
            .drawText(page.pixels.data(), page.width, page.height, x, baseline, text.c_str(), size, font.c_str(),
                      colour, int(align), error, kErrorSize) != 0)
        return error[0] ? error : "render_text failed";
    return "";
}

Image oiioResize(const Image& src, int width, int height)
{
    Image dst(width, height, 3);
    char error[kErrorSize] = "";
    if (oiio("resizing montage panels")
            .resize(src.pixels.data(), src.width, src.height, dst.pixels.data(), width, height, error, kErrorSize) != 0)
        throw Error(std::string("cannot resize a montage panel: ") + error);
    return dst;
}

}  // namespace ibatm
