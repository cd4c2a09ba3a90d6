#pragma once
// How the library is consumed (the libigl way):
//  - header-only (the default): the headers of the core types, the similarity
//    measures, the matching, the deformation energy terms, closest points and
//    mesh measures include their implementation (the .cpp beside them) and
//    define it `inline`. Nothing to link: the include folder and Eigen are enough.
//  - static library: with AUTOSCULPT_STATIC_LIBRARY defined, those headers only
//    declare, and the definitions come from libautosculpt.a (which compiles the
//    same .cpp files once). The CMake target autosculpt::autosculpt defines it for
//    its users; the compiled parts (deformation solver, BrushPredictor, frame
//    matcher kernels, sculpting engine, I/O) always need the library.
#ifdef AUTOSCULPT_STATIC_LIBRARY
#define AUTOSCULPT_INLINE
#else
#define AUTOSCULPT_INLINE inline
#endif
