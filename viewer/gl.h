#pragma once
// OpenGL 3.3 core declarations. Linux's libGL (glvnd) exports every core entry
// point, so the viewer calls them directly instead of using a loader.
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
