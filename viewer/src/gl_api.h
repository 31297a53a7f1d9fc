#pragma once
// The OpenGL 3.3 core functions the viewer calls, loaded at run time through GLFW (no loader
// library needed). Call loadGl() once with a current context.
#include <GL/glcorearb.h>

#include <string>

#define SPHVIEW_GL_FUNCTIONS(X)                                                   \
    X(PFNGLGETSTRINGPROC, glGetString)                                            \
    X(PFNGLGETSTRINGIPROC, glGetStringi)                                          \
    X(PFNGLTEXPARAMETERFPROC, glTexParameterf)                                    \
    X(PFNGLGETINTEGERVPROC, glGetIntegerv)                                        \
    X(PFNGLGETFLOATVPROC, glGetFloatv)                                            \
    X(PFNGLGETERRORPROC, glGetError)                                              \
    X(PFNGLVIEWPORTPROC, glViewport)                                              \
    X(PFNGLCLEARCOLORPROC, glClearColor)                                          \
    X(PFNGLCLEARPROC, glClear)                                                    \
    X(PFNGLENABLEPROC, glEnable)                                                  \
    X(PFNGLDISABLEPROC, glDisable)                                                \
    X(PFNGLDEPTHFUNCPROC, glDepthFunc)                                            \
    X(PFNGLDEPTHMASKPROC, glDepthMask)                                            \
    X(PFNGLFINISHPROC, glFinish)                                                  \
    X(PFNGLPIXELSTOREIPROC, glPixelStorei)                                        \
    X(PFNGLREADPIXELSPROC, glReadPixels)                                          \
    X(PFNGLREADBUFFERPROC, glReadBuffer)                                          \
    X(PFNGLDRAWBUFFERPROC, glDrawBuffer)                                          \
    X(PFNGLGENTEXTURESPROC, glGenTextures)                                        \
    X(PFNGLDELETETEXTURESPROC, glDeleteTextures)                                  \
    X(PFNGLBINDTEXTUREPROC, glBindTexture)                                        \
    X(PFNGLACTIVETEXTUREPROC, glActiveTexture)                                    \
    X(PFNGLTEXIMAGE2DPROC, glTexImage2D)                                          \
    X(PFNGLTEXPARAMETERIPROC, glTexParameteri)                                    \
    X(PFNGLGENERATEMIPMAPPROC, glGenerateMipmap)                                  \
    X(PFNGLGENFRAMEBUFFERSPROC, glGenFramebuffers)                                \
    X(PFNGLDELETEFRAMEBUFFERSPROC, glDeleteFramebuffers)                          \
    X(PFNGLBINDFRAMEBUFFERPROC, glBindFramebuffer)                                \
    X(PFNGLFRAMEBUFFERTEXTURE2DPROC, glFramebufferTexture2D)                      \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, glCheckFramebufferStatus)                  \
    X(PFNGLGENRENDERBUFFERSPROC, glGenRenderbuffers)                              \
    X(PFNGLDELETERENDERBUFFERSPROC, glDeleteRenderbuffers)                        \
    X(PFNGLBINDRENDERBUFFERPROC, glBindRenderbuffer)                              \
    X(PFNGLRENDERBUFFERSTORAGEPROC, glRenderbufferStorage)                        \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, glFramebufferRenderbuffer)                \
    X(PFNGLBLITFRAMEBUFFERPROC, glBlitFramebuffer)                                \
    X(PFNGLCREATESHADERPROC, glCreateShader)                                      \
    X(PFNGLSHADERSOURCEPROC, glShaderSource)                                      \
    X(PFNGLCOMPILESHADERPROC, glCompileShader)                                    \
    X(PFNGLGETSHADERIVPROC, glGetShaderiv)                                        \
    X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)                              \
    X(PFNGLDELETESHADERPROC, glDeleteShader)                                      \
    X(PFNGLCREATEPROGRAMPROC, glCreateProgram)                                    \
    X(PFNGLATTACHSHADERPROC, glAttachShader)                                      \
    X(PFNGLBINDATTRIBLOCATIONPROC, glBindAttribLocation)                          \
    X(PFNGLBINDFRAGDATALOCATIONPROC, glBindFragDataLocation)                      \
    X(PFNGLLINKPROGRAMPROC, glLinkProgram)                                        \
    X(PFNGLGETPROGRAMIVPROC, glGetProgramiv)                                      \
    X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)                            \
    X(PFNGLDELETEPROGRAMPROC, glDeleteProgram)                                    \
    X(PFNGLUSEPROGRAMPROC, glUseProgram)                                          \
    X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)                          \
    X(PFNGLUNIFORM1IPROC, glUniform1i)                                            \
    X(PFNGLUNIFORM1FPROC, glUniform1f)                                            \
    X(PFNGLUNIFORM3FPROC, glUniform3f)                                            \
    X(PFNGLUNIFORM4FPROC, glUniform4f)                                            \
    X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv)                              \
    X(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays)                                \
    X(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays)                          \
    X(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray)                                \
    X(PFNGLGENBUFFERSPROC, glGenBuffers)                                          \
    X(PFNGLDELETEBUFFERSPROC, glDeleteBuffers)                                    \
    X(PFNGLBINDBUFFERPROC, glBindBuffer)                                          \
    X(PFNGLBUFFERDATAPROC, glBufferData)                                          \
    X(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer)                        \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray)                \
    X(PFNGLDRAWELEMENTSPROC, glDrawElements)                                      \
    X(PFNGLDRAWARRAYSPROC, glDrawArrays)

namespace sphview::gl {

#define SPHVIEW_DECLARE(type, name) extern type name;
SPHVIEW_GL_FUNCTIONS(SPHVIEW_DECLARE)
#undef SPHVIEW_DECLARE

/// Loads every function above from the current context; returns the names it could not find
/// (empty on success).
std::string loadGl();

} // namespace sphview::gl
