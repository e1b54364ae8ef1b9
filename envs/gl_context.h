#pragma once
// Offscreen GL contexts for headless rendering (the renderer, envs/renderer.h, draws in them).
//
// GL backends. MuJoCo 2.2.2 links no GL library; it fetches every GL function once per process
// (on the first mjr_makeContext) through whichever of eglGetProcAddress, OSMesaGetProcAddress or
// glXGetProcAddressARB it finds first among the loaded symbols. So dgrl links neither library:
// gl_context.cpp dlopen()s the chosen one at run time, and one process renders with one backend.
//   egl     libEGL.so.1 on EGL_PLATFORM_SURFACELESS_MESA (no X or Wayland display needed; plain
//           eglGetDisplay(EGL_DEFAULT_DISPLAY) fails headless), a context without a surface.
//   osmesa  libOSMesa.so.8 (libosmesa6), Mesa's off-screen library.
// The backend is chosen when the first Renderer of the process is made: MUJOCO_GL=egl|osmesa
// names one (any other value is a dgrl::Error); unset or empty tries egl, then osmesa. A later
// Renderer asking for the other backend through MUJOCO_GL is a dgrl::Error. Both draw with Mesa's
// llvmpipe here (software GL; LP_NUM_THREADS sets its threads, default: all cores).
// No EGL or OSMesa header is included here: only gl_context.cpp needs them.
#include <string>
#include <thread>
#include <vector>

namespace dgrl {

enum class GlBackend { kEgl, kOsmesa };
std::string to_string(GlBackend b);  // "egl" | "osmesa"

// MUJOCO_GL as a backend: false (auto) when unset or empty; throws dgrl::Error naming the
// variable and its valid values for anything else.
bool requested_gl_backend(GlBackend* out);
// The process's backend once a Renderer was made, else an empty string.
std::string active_gl_backend();

// The process's backend: chosen on the first call (MUJOCO_GL, or egl then osmesa), then fixed.
// Throws dgrl::Error when no backend works here, or when MUJOCO_GL names another backend than
// the one chosen before.
GlBackend choose_gl_backend();

// One GL context of `backend` (the process's, from choose_gl_backend) without a window: EGL
// without a surface, or OSMesa with a width x height RGBA buffer (MuJoCo draws into its own
// framebuffer object either way). It belongs to the thread that made it. Destroyed in that
// thread, it is released and freed; from another thread, EGL deletes it once no thread has it
// current, and an OSMesa context is leaked rather than freed under its thread.
class GlContext {
 public:
  // Throws dgrl::Error if the context cannot be made.
  GlContext(GlBackend backend, int width, int height);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes the context current in this thread (nothing when it is already); throws dgrl::Error.
  void make_current();
  // Makes no context current in this thread if this one is.
  void release_current();
  GlBackend backend() const { return backend_; }

 private:
  GlBackend backend_;
  int width_, height_;
  std::thread::id owner_ = std::this_thread::get_id();
  void* egl_ctx_ = nullptr;               // EGLContext
  void* os_ctx_ = nullptr;                // OSMesaContext
  std::vector<unsigned char> os_buffer_;  // OSMesa's default framebuffer
};

}  // namespace dgrl
