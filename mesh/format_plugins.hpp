#pragma once
// The gmsh and Exodus II formats live in two plugins, libhexshape_gmsh.so and
// libhexshape_exodus.so, loaded the first time a .msh or an Exodus file is read or written:
// libgmsh brings OpenCASCADE, FLTK and X11 and libexoIIv2c netCDF and HDF5, about 130 shared
// libraries that would otherwise load (and relocate) at every start of hexshape — ~0.2 s of CPU,
// more than optimizing a 3 000-hex mesh takes. read_gmsh/write_gmsh (gmsh_msh.hpp) and
// read_exodus/write_exodus (exodus.hpp) forward to them.
//
// A plugin is looked for in ../lib beside the executable or module that runs this code, then in
// the build's lib folder (HEXSHAPE_PLUGIN_DIR); when neither has it, the call throws an
// InputError naming the file and saying which plugin is missing.

// The plugins' entry points are the only symbols they export.
#define HEXSHAPE_PLUGIN_EXPORT __attribute__((visibility("default")))
