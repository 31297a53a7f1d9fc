// Finds and opens libsphmap_io.so (OpenImageIO's side of io.cpp) on first use. See io_module.h.
//
// Where it looks, first hit wins:
//   $SPHMAP_IO_MODULE, when set and not empty (only there: an explicit path is not second-guessed);
//   the running program's folder (/proc/self/exe), where the build puts the module beside
//   build/bin/sphmap and sphmap-view;  then ../lib/ from that folder (an installed layout);
//   then the bare name, which dlopen looks up in the run path of the file holding this code:
//   libsphmap.so's is its own folder (an installed library, and the Python module through it),
//   an installed program's its install's library folder, the build tree's files' build/bin (the
//   tests and benchmarks, which live in other folders of the build); then LD_LIBRARY_PATH and
//   the system's folders. No absolute path is compiled in, so an installed tree can be moved.
// A build with SPHMAP_IO_STATIC (the fuzz build) links the module's code in and opens nothing.
#include "io/io_module.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#ifndef SPHMAP_IO_MODULE_NAME
#define SPHMAP_IO_MODULE_NAME "libsphmap_io.so"
#endif

namespace sphmap::iomod {

namespace {

struct Loaded {
    const Table* table = nullptr;
    void* handle = nullptr;  // never closed: OIIO's threads and static objects live until exit
    std::string error;
};

#ifndef SPHMAP_IO_STATIC
std::string programFolder() {
    std::vector<char> buf(4096);
    const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
    if (n <= 0) return {};
    std::string exe(buf.data(), size_t(n));
    const size_t slash = exe.rfind('/');
    return slash == std::string::npos ? std::string() : exe.substr(0, slash);
}

std::vector<std::string> candidates() {
    if (const char* env = std::getenv("SPHMAP_IO_MODULE"); env && *env) {
        // A bare name would make dlopen search the library path, not the current folder.
        const std::string path = env;
        return {path.find('/') == std::string::npos ? "./" + path : path};
    }
    std::vector<std::string> out;
    if (const std::string dir = programFolder(); !dir.empty()) {
        out.push_back(dir + "/" SPHMAP_IO_MODULE_NAME);
        out.push_back(dir + "/../lib/" SPHMAP_IO_MODULE_NAME);
    }
    out.push_back(SPHMAP_IO_MODULE_NAME);  // dlopen's search (see the top of this file)
    return out;
}

/// Opens one candidate: the table, or a reason naming the path.
Loaded tryOpen(const std::string& path) {
    Loaded l;
    const bool searched = path.find('/') == std::string::npos;  // a bare name: dlopen searches
    if (!searched && ::access(path.c_str(), F_OK) != 0) {
        l.error = path + ": no such file";
        return l;
    }
    ::dlerror();
    void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char* why = ::dlerror();
        const std::string e = why ? why : "dlopen failed";
        l.error = e.rfind(path, 0) == 0 ? e : path + ": " + e;  // glibc's message names the path already
        if (searched) l.error += " (in the run path, LD_LIBRARY_PATH and the system's library folders)";
        return l;
    }
    using Entry = const Table* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(h, SPHMAP_IO_MODULE_ENTRY));
    if (!entry) {
        const char* e = ::dlerror();
        l.error = path + ": not a sphmap I/O module (" + (e ? e : "no " SPHMAP_IO_MODULE_ENTRY) + ")";
        ::dlclose(h);
        return l;
    }
    const Table* t = entry();
    if (!t || t->abiVersion != kAbiVersion || t->tableSize != sizeof(Table)) {
        l.error = path + ": a sphmap I/O module from another build (interface version " +
                  std::to_string(t ? t->abiVersion : -1) + ", this program needs " + std::to_string(kAbiVersion) + ")";
        ::dlclose(h);
        return l;
    }
    l.table = t;
    l.handle = h;
    return l;
}

Loaded load() {
    std::string tried;
    for (const std::string& path : candidates()) {
        Loaded l = tryOpen(path);
        if (l.table) return l;
        tried += (tried.empty() ? "" : "; ") + l.error;
    }
    Loaded fail;
    fail.error = "cannot load the image I/O module " SPHMAP_IO_MODULE_NAME " (OpenImageIO): " +
                 (tried.empty() ? std::string("nowhere to look") : tried) +
                 ". Put it beside the program or set SPHMAP_IO_MODULE to its path";
    return fail;
}
#else
Loaded load() {
    Loaded l;
    l.table = sphmap_io_module_table();
    return l;
}
#endif

} // namespace

const Table* ioModule(std::string* error) {
    static const Loaded loaded = load();  // once, thread-safe (a failure is remembered too)
    if (!loaded.table && error) *error = loaded.error;
    return loaded.table;
}

} // namespace sphmap::iomod
