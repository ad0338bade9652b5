/// @file module_loader.h
/// @brief ibatm's own shared modules (libibatm_*.so), loaded on first use.
///
/// Libraries that only some commands need, and that cost much to load, live in
/// modules that the ibatm executable does not link: a module is dlopen()ed by the
/// first call that needs it, so every other command starts without it (README.md,
/// "Libraries"). A module is looked for, in this order, in the folder of the running
/// executable, in `../lib/ibatm` beside that folder (the installed layout) and in the
/// build tree that compiled this ibatm.
#pragma once

#include <string>
#include <vector>

namespace ibatm {

/// The folders a module is looked for in, in order.
std::vector<std::string> moduleFolders();

/// The address of @a symbol in the module file @a fileName (e.g. "libibatm_oiio.so"),
/// loading the module the first time. Thread-safe; a module stays loaded.
/// @param purpose what the module is for, for the error message ("reading TIFF files").
/// @throw Error naming the module, the folders searched and dlopen's reason if it is
///        missing, cannot be loaded or lacks the symbol.
void* moduleSymbol(const std::string& fileName, const char* symbol, const std::string& purpose);

}  // namespace ibatm
