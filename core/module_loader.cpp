#include "core/module_loader.h"

#include "core/errors.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>

namespace ibatm {

namespace fs = std::filesystem;

std::vector<std::string> moduleFolders()
{
    std::vector<std::string> folders;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        folders.push_back(exe.parent_path().string());
        folders.push_back((exe.parent_path().parent_path() / "lib" / "ibatm").string());
    }
#ifdef IBATM_MODULE_BUILD_DIR
    folders.push_back(IBATM_MODULE_BUILD_DIR);
#endif
    return folders;
}

void* moduleSymbol(const std::string& fileName, const char* symbol, const std::string& purpose)
{
    static std::mutex mutex;
    static std::map<std::string, void*> loaded;
    const std::lock_guard<std::mutex> lock(mutex);

    void*& handle = loaded[fileName];
    std::string tried, reasons;
    const std::vector<std::string> folders = handle ? std::vector<std::string>() : moduleFolders();
    for (const std::string& folder : folders) {
        const std::string path = (fs::path(folder) / fileName).string();
        tried += (tried.empty() ? "" : ", ") + folder;
        std::error_code ec;
        if (!fs::exists(path, ec)) continue;
        // RTLD_LOCAL: the module's libraries stay out of the global namespace.
        handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (handle) break;
        const char* why = ::dlerror();
        reasons += std::string("; ") + (why ? why : "dlopen failed");
    }
    if (!handle)
        throw Error(purpose + " needs the module " + fileName + ", which was not found or could not be loaded" +
                    " (looked in " + tried + reasons + "); reinstall ibatm or rebuild it");
    void* address = ::dlsym(handle, symbol);
    if (!address)
        throw Error("the module " + fileName + " does not export " + symbol +
                    "; it belongs to another ibatm build, reinstall ibatm or rebuild it");
    return address;
}

}  // namespace ibatm
