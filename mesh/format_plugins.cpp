#include "mesh/format_plugins.hpp"

#include "mesh/error.hpp"
#include "mesh/exodus.hpp"
#include "mesh/gmsh_msh.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <string>
#include <system_error>

#ifndef HEXSHAPE_PLUGIN_DIR
#define HEXSHAPE_PLUGIN_DIR ""
#endif

namespace hexshape::mesh {
namespace {

struct Plugin {
  void* handle = nullptr;
  std::string error;  // why it could not be loaded
};

Plugin load(const std::string& name) {
  const std::string file = "libhexshape_" + name + ".so";
  std::string here;  // the folder of the module (or executable) this code is in
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&load), &info) && info.dli_fname) {
    here = info.dli_fname;
    here.erase(here.find_last_of('/') + 1);
  }
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  const std::string exe_dir = error ? std::string() : exe.parent_path().string() + "/";
  Plugin p;
  for (const std::string& dir : {here.empty() ? std::string() : here + "../lib",
                                 exe_dir.empty() ? std::string() : exe_dir + "../lib", std::string(HEXSHAPE_PLUGIN_DIR)}) {
    if (dir.empty()) continue;
    p.handle = dlopen((dir + "/" + file).c_str(), RTLD_NOW | RTLD_LOCAL);
    if (p.handle) return p;
    const char* why = dlerror();
    if (p.error.empty() && why) p.error = why;
  }
  if (p.error.empty()) p.error = file + " not found";
  return p;
}

// Loaded once per process and kept for its life: gmsh's and netCDF's libraries are not made to
// be unloaded.
const Plugin& plugin(const std::string& name) {
  if (name == "gmsh") {
    static const Plugin gmsh = load("gmsh");
    return gmsh;
  }
  static const Plugin exodus = load("exodus");
  return exodus;
}

template <class F>
F* entry(const std::filesystem::path& path, const char* name, const char* symbol) {
  const Plugin& p = plugin(name);
  if (!p.handle)
    throw InputError(path.string() + ": this format needs hexshape's " + name + " plugin (libhexshape_" + name +
                     ".so, built beside hexshape), which did not load: " + p.error);
  void* f = dlsym(p.handle, symbol);
  if (!f) throw InputError(path.string() + ": hexshape's " + name + " plugin has no " + symbol);
  return reinterpret_cast<F*>(f);
}

}  // namespace

MeshFile read_gmsh(const std::filesystem::path& path) {
  MeshFile out;
  entry<void(const std::filesystem::path&, MeshFile&)>(path, "gmsh", "hexshape_read_gmsh")(path, out);
  return out;
}

template <int K>
void write_gmsh(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options) {
  entry<void(const std::filesystem::path&, const CellMesh<K>&, const WriteOptions&)>(
      path, "gmsh", K == 8 ? "hexshape_write_gmsh_hex" : "hexshape_write_gmsh_quad")(path, mesh, options);
}
template void write_gmsh(const std::filesystem::path&, const CellMesh<8>&, const WriteOptions&);
template void write_gmsh(const std::filesystem::path&, const CellMesh<4>&, const WriteOptions&);

MeshFile read_exodus(const std::filesystem::path& path) {
  MeshFile out;
  entry<void(const std::filesystem::path&, MeshFile&)>(path, "exodus", "hexshape_read_exodus")(path, out);
  return out;
}

template <int K>
void write_exodus(const std::filesystem::path& path, const CellMesh<K>& mesh) {
  entry<void(const std::filesystem::path&, const CellMesh<K>&)>(
      path, "exodus", K == 8 ? "hexshape_write_exodus_hex" : "hexshape_write_exodus_quad")(path, mesh);
}
template void write_exodus(const std::filesystem::path&, const CellMesh<8>&);
template void write_exodus(const std::filesystem::path&, const CellMesh<4>&);

}  // namespace hexshape::mesh
