/* render/glapi.h -- the GL entry points the renderer uses, loaded at run time.
 *
 * Why a table: the two backends hand out GL through different libraries
 * (libOSMesa exports its own gl* symbols; EGL goes through libglvnd).  Linking
 * both and calling gl* directly binds every call to whichever library comes
 * first, and a glGetString then returns NULL (docs/RENDERING.md, 'The GL
 * context').  So nothing links libGL/libOpenGL and every call goes through
 * pointers fetched with the backend's own GetProcAddress.  Internal to render/.
 */
#ifndef GW_RENDER_GLAPI_H
#define GW_RENDER_GLAPI_H

#include <GL/glcorearb.h>

#include "gw_core.h"

/* X(type, member, "symbol") for every function used. */
#define GW_GL_FUNCS(X)                                                                             \
  X(PFNGLGETSTRINGPROC, GetString, "glGetString")                                                  \
  X(PFNGLGETERRORPROC, GetError, "glGetError")                                                     \
  X(PFNGLGETINTEGERVPROC, GetIntegerv, "glGetIntegerv")                                            \
  X(PFNGLVIEWPORTPROC, Viewport, "glViewport")                                                     \
  X(PFNGLCLEARCOLORPROC, ClearColor, "glClearColor")                                               \
  X(PFNGLCLEARDEPTHPROC, ClearDepth, "glClearDepth")                                               \
  X(PFNGLCLEARPROC, Clear, "glClear")                                                              \
  X(PFNGLENABLEPROC, Enable, "glEnable")                                                           \
  X(PFNGLDISABLEPROC, Disable, "glDisable")                                                        \
  X(PFNGLDEPTHFUNCPROC, DepthFunc, "glDepthFunc")                                                  \
  X(PFNGLDEPTHMASKPROC, DepthMask, "glDepthMask")                                                  \
  X(PFNGLFINISHPROC, Finish, "glFinish")                                                           \
  X(PFNGLPIXELSTOREIPROC, PixelStorei, "glPixelStorei")                                            \
  X(PFNGLREADPIXELSPROC, ReadPixels, "glReadPixels")                                               \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers, "glGenFramebuffers")                                \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer, "glBindFramebuffer")                                \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D, "glFramebufferTexture2D")                 \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus, "glCheckFramebufferStatus")           \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers, "glDeleteFramebuffers")                       \
  X(PFNGLGENTEXTURESPROC, GenTextures, "glGenTextures")                                            \
  X(PFNGLBINDTEXTUREPROC, BindTexture, "glBindTexture")                                            \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D, "glTexImage2D")                                               \
  X(PFNGLTEXIMAGE2DMULTISAMPLEPROC, TexImage2DMultisample, "glTexImage2DMultisample")              \
  X(PFNGLGETMULTISAMPLEFVPROC, GetMultisamplefv, "glGetMultisamplefv")                             \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri, "glTexParameteri")                                      \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures, "glDeleteTextures")                                   \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture, "glActiveTexture")                                      \
  X(PFNGLCREATESHADERPROC, CreateShader, "glCreateShader")                                         \
  X(PFNGLSHADERSOURCEPROC, ShaderSource, "glShaderSource")                                         \
  X(PFNGLCOMPILESHADERPROC, CompileShader, "glCompileShader")                                      \
  X(PFNGLGETSHADERIVPROC, GetShaderiv, "glGetShaderiv")                                            \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog, "glGetShaderInfoLog")                             \
  X(PFNGLDELETESHADERPROC, DeleteShader, "glDeleteShader")                                         \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram, "glCreateProgram")                                      \
  X(PFNGLATTACHSHADERPROC, AttachShader, "glAttachShader")                                         \
  X(PFNGLLINKPROGRAMPROC, LinkProgram, "glLinkProgram")                                            \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv, "glGetProgramiv")                                         \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog, "glGetProgramInfoLog")                          \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram, "glDeleteProgram")                                      \
  X(PFNGLUSEPROGRAMPROC, UseProgram, "glUseProgram")                                               \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation, "glGetUniformLocation")                       \
  X(PFNGLUNIFORM1IPROC, Uniform1i, "glUniform1i")                                                  \
  X(PFNGLUNIFORM1FPROC, Uniform1f, "glUniform1f")                                                  \
  X(PFNGLUNIFORM2FPROC, Uniform2f, "glUniform2f")                                                  \
  X(PFNGLUNIFORM2FVPROC, Uniform2fv, "glUniform2fv")                                               \
  X(PFNGLUNIFORM3FPROC, Uniform3f, "glUniform3f")                                                  \
  X(PFNGLUNIFORM4FPROC, Uniform4f, "glUniform4f")                                                  \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv, "glUniformMatrix4fv")                             \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays, "glGenVertexArrays")                                \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray, "glBindVertexArray")                                \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays, "glDeleteVertexArrays")                       \
  X(PFNGLGENBUFFERSPROC, GenBuffers, "glGenBuffers")                                               \
  X(PFNGLBINDBUFFERPROC, BindBuffer, "glBindBuffer")                                               \
  X(PFNGLBUFFERDATAPROC, BufferData, "glBufferData")                                               \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers, "glDeleteBuffers")                                      \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray, "glEnableVertexAttribArray")        \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer, "glVertexAttribPointer")                    \
  X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor, "glVertexAttribDivisor")                    \
  X(PFNGLDRAWARRAYSPROC, DrawArrays, "glDrawArrays")                                               \
  X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced, "glDrawArraysInstanced")

/* The loaded entry points; valid while a renderer's context is current. */
typedef struct gw_glapi {
#define GW_GL_MEMBER(type, member, sym) type member;
  GW_GL_FUNCS(GW_GL_MEMBER)
#undef GW_GL_MEMBER
} gw_glapi;

extern gw_glapi gw_gl;

/* A backend's GetProcAddress. */
typedef void *(*gw_gl_getproc)(const char *name);

/* Fill gw_gl through getproc; an error names the first missing symbol. */
gw_status gw_gl_load(gw_gl_getproc getproc);

#endif /* GW_RENDER_GLAPI_H */
