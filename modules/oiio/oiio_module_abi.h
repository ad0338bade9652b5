/// @file oiio_module_abi.h
/// @brief The C interface of libibatm_oiio.so, the module that holds OpenImageIO.
///
/// OpenImageIO pulls in some 260 shared libraries (codecs, OpenCV, FFmpeg, ...) whose
/// loading costs most of a second, so the ibatm executable does not link it: the few
/// commands that need it (reading a format other than EXR and PNG, text in montages)
/// dlopen() this module on first use (core/oiio_on_demand.h). Plain C types only, no
/// exceptions across the boundary: the module links OpenImageIO and nothing of ibatm.
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

/// Bumped whenever the table below changes; the loader refuses another version.
#define IBATM_OIIO_MODULE_ABI 1

/// Gives the buffer for a width × height × channels float image; null if it cannot.
typedef float* (*IbatmAllocImage)(void* context, int width, int height, int channels);

struct IbatmOiioModule {
    int abi;  ///< IBATM_OIIO_MODULE_ABI
    /// Reads the first subimage of any format OpenImageIO reads as float, values as
    /// stored (alpha unassociated). @return 0, or 1 with a message in @a error.
    int (*readImage)(const char* path, IbatmAllocImage alloc, void* context, char* error, int errorSize);
    /// The width in pixels of @a text at @a size in @a font ("" = OIIO's search), or -1
    /// if no font could be loaded.
    int (*textWidth)(const char* text, int size, const char* font);
    /// Draws @a text into the RGB float image @a rgb at (x, baseline); align: 0 left,
    /// 1 right, 2 centre. @return 0, or 1 with a message in @a error.
    int (*drawText)(float* rgb, int width, int height, int x, int baseline, const char* text, int size,
                    const char* font, const float* colour, int align, char* error, int errorSize);
    /// Resizes the RGB float image @a src into @a dst with OpenImageIO's default filter.
    /// @return 0, or 1 with a message in @a error.
    int (*resize)(const float* src, int srcWidth, int srcHeight, float* dst, int dstWidth, int dstHeight,
                  char* error, int errorSize);
};

/// The module's one exported symbol.
const struct IbatmOiioModule* ibatm_oiio_module(void);

#ifdef __cplusplus
}
#endif
