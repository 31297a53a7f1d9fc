#pragma once
// A GLFW window with an OpenGL 3.3 core context: visible for interactive use, or invisible for
// headless screenshots (under Xvfb with Mesa on a machine without a display or GPU).
#include <memory>
#include <string>

#include "sphmap/status.h"

struct GLFWwindow;

namespace sphview {

class GlContext {
public:
    /// Opens the window and makes its context current; loads the GL functions. The message says
    /// what is missing (no display, no GL 3.3) and what to do.
    static sphmap::Result<std::unique_ptr<GlContext>> create(bool visible, int width, int height,
                                                             const std::string& title);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    GLFWwindow* window() const { return window_; }
    /// "llvmpipe (LLVM 15...) | 4.5 (Core Profile) Mesa 22.3.6"
    std::string rendererString() const;

private:
    GlContext() = default;
    GLFWwindow* window_ = nullptr;
};

} // namespace sphview
