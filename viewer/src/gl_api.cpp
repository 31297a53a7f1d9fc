#include "gl_api.h"

#include <GLFW/glfw3.h>

namespace sphview::gl {

#define SPHVIEW_DEFINE(type, name) type name = nullptr;
SPHVIEW_GL_FUNCTIONS(SPHVIEW_DEFINE)
#undef SPHVIEW_DEFINE

std::string loadGl()
{
    std::string missing;
#define SPHVIEW_LOAD(type, name)                                                  \
    name = reinterpret_cast<type>(glfwGetProcAddress(#name));                     \
    if (!name) missing += std::string(missing.empty() ? "" : ", ") + #name;
    SPHVIEW_GL_FUNCTIONS(SPHVIEW_LOAD)
#undef SPHVIEW_LOAD
    return missing;
}

} // namespace sphview::gl
