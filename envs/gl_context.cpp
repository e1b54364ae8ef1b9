#include "envs/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "core/error.h"

namespace dgrl {
namespace {

// ---------------------------------------------------------------------------------------------
// The process's GL library, loaded with dlopen (see gl_context.h for why nothing is linked).

using OSMesaCreateContextExtFn = OSMesaContext (*)(GLenum, GLint, GLint, GLint, OSMesaContext);
using OSMesaMakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using OSMesaDestroyContextFn = void (*)(OSMesaContext);
using OSMesaGetCurrentContextFn = OSMesaContext (*)();

struct GlLibrary {
  std::mutex mu;
  bool chosen = false;
  GlBackend backend = GlBackend::kEgl;
  // EGL
  PFNEGLGETPROCADDRESSPROC egl_get_proc = nullptr;
  PFNEGLGETERRORPROC egl_get_error = nullptr;
  PFNEGLINITIALIZEPROC egl_initialize = nullptr;
  PFNEGLCHOOSECONFIGPROC egl_choose_config = nullptr;
  PFNEGLBINDAPIPROC egl_bind_api = nullptr;
  PFNEGLCREATECONTEXTPROC egl_create_context = nullptr;
  PFNEGLDESTROYCONTEXTPROC egl_destroy_context = nullptr;
  PFNEGLMAKECURRENTPROC egl_make_current = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC egl_get_current_context = nullptr;
  PFNEGLQUERYSTRINGPROC egl_query_string = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC egl_get_platform_display = nullptr;
  EGLDisplay egl_display = EGL_NO_DISPLAY;  // initialised once, kept until exit
  EGLConfig egl_config = nullptr;
  // OSMesa
  OSMesaCreateContextExtFn os_create = nullptr;
  OSMesaMakeCurrentFn os_make_current = nullptr;
  OSMesaDestroyContextFn os_destroy = nullptr;
  OSMesaGetCurrentContextFn os_get_current = nullptr;
};

GlLibrary& gl() {
  static GlLibrary lib;
  return lib;
}

std::string hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof(b), "0x%04x", v);
  return b;
}

template <class F>
bool load_sym(void* handle, const char* name, F* out, std::string* why) {
  *out = reinterpret_cast<F>(dlsym(handle, name));
  if (!*out) *why = std::string("the library has no ") + name;
  return *out != nullptr;
}

bool load_egl(GlLibrary& g, std::string* why) {
  // Loaded RTLD_LOCAL first, so that a failed probe leaves nothing in the global scope where
  // MuJoCo's loader would find eglGetProcAddress before OSMesaGetProcAddress.
  void* h = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = dlerror();
    *why = std::string("cannot load libEGL.so.1 (") + (e ? e : "?") +
           "; apt-get install libegl1 libgl1-mesa-dri)";
    return false;
  }
  if (!load_sym(h, "eglGetProcAddress", &g.egl_get_proc, why) ||
      !load_sym(h, "eglGetError", &g.egl_get_error, why) ||
      !load_sym(h, "eglInitialize", &g.egl_initialize, why) ||
      !load_sym(h, "eglChooseConfig", &g.egl_choose_config, why) ||
      !load_sym(h, "eglBindAPI", &g.egl_bind_api, why) ||
      !load_sym(h, "eglCreateContext", &g.egl_create_context, why) ||
      !load_sym(h, "eglDestroyContext", &g.egl_destroy_context, why) ||
      !load_sym(h, "eglMakeCurrent", &g.egl_make_current, why) ||
      !load_sym(h, "eglGetCurrentContext", &g.egl_get_current_context, why) ||
      !load_sym(h, "eglQueryString", &g.egl_query_string, why))
    return false;
  const char* ext = g.egl_query_string(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!ext || !std::strstr(ext, "EGL_MESA_platform_surfaceless")) {
    *why = "EGL lacks EGL_MESA_platform_surfaceless (not Mesa's EGL? apt-get install libegl-mesa0)";
    return false;
  }
  g.egl_get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(g.egl_get_proc("eglGetPlatformDisplayEXT"));
  if (!g.egl_get_platform_display) {
    *why = "EGL has no eglGetPlatformDisplayEXT";
    return false;
  }
  EGLDisplay dpy =
      g.egl_get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (dpy == EGL_NO_DISPLAY || !g.egl_initialize(dpy, &major, &minor)) {
    *why = "eglInitialize on the surfaceless Mesa platform failed (" + hex(g.egl_get_error()) +
           "; is libgl1-mesa-dri installed?)";
    return false;
  }
  const EGLint attribs[] = {EGL_RED_SIZE,
                            8,
                            EGL_GREEN_SIZE,
                            8,
                            EGL_BLUE_SIZE,
                            8,
                            EGL_ALPHA_SIZE,
                            8,
                            EGL_DEPTH_SIZE,
                            24,
                            EGL_STENCIL_SIZE,
                            8,
                            EGL_SURFACE_TYPE,
                            EGL_PBUFFER_BIT,
                            EGL_RENDERABLE_TYPE,
                            EGL_OPENGL_BIT,
                            EGL_NONE};
  EGLint n = 0;
  if (!g.egl_choose_config(dpy, attribs, &g.egl_config, 1, &n) || n < 1) {
    *why = "no EGL config with RGBA8, depth 24, stencil 8 and desktop OpenGL";
    return false;
  }
  g.egl_display = dpy;
  // a context must be creatable, or the backend does not work here
  g.egl_bind_api(EGL_OPENGL_API);
  EGLContext probe = g.egl_create_context(dpy, g.egl_config, EGL_NO_CONTEXT, nullptr);
  if (probe == EGL_NO_CONTEXT) {
    *why = "eglCreateContext failed (" + hex(g.egl_get_error()) + ")";
    return false;
  }
  g.egl_destroy_context(dpy, probe);
  // Chosen: now make eglGetProcAddress global, where MuJoCo's loader looks first.
  dlopen("libEGL.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
  return true;
}

bool load_osmesa(GlLibrary& g, std::string* why) {
  if (dlsym(RTLD_DEFAULT, "eglGetProcAddress")) {
    *why =
        "libEGL is loaded into this process, so MuJoCo 2.2 would take its GL functions from EGL "
        "(use MUJOCO_GL=egl)";
    return false;
  }
  void* h = nullptr;
  for (const char* name : {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
    h = dlopen(name, RTLD_NOW | RTLD_GLOBAL);
    if (h) break;
  }
  if (!h) {
    *why = "cannot load libOSMesa.so.8 (apt-get install libosmesa6)";
    return false;
  }
  if (!load_sym(h, "OSMesaCreateContextExt", &g.os_create, why) ||
      !load_sym(h, "OSMesaMakeCurrent", &g.os_make_current, why) ||
      !load_sym(h, "OSMesaDestroyContext", &g.os_destroy, why) ||
      !load_sym(h, "OSMesaGetCurrentContext", &g.os_get_current, why))
    return false;
  OSMesaContext probe = g.os_create(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!probe) {
    *why = "OSMesaCreateContextExt failed";
    return false;
  }
  unsigned char pixel[4];
  const bool ok = g.os_make_current(probe, pixel, GL_UNSIGNED_BYTE, 1, 1);
  g.os_make_current(nullptr, nullptr, 0, 0, 0);
  g.os_destroy(probe);
  if (!ok) *why = "OSMesaMakeCurrent failed";
  return ok;
}

}  // namespace

std::string to_string(GlBackend b) { return b == GlBackend::kEgl ? "egl" : "osmesa"; }

bool requested_gl_backend(GlBackend* out) {
  const char* v = std::getenv("MUJOCO_GL");
  if (!v || !*v) return false;
  const std::string s = v;
  if (s == "egl") {
    *out = GlBackend::kEgl;
  } else if (s == "osmesa") {
    *out = GlBackend::kOsmesa;
  } else {
    throw Error("MUJOCO_GL='" + one_line(s) +
                "' is not a headless backend dgrl supports (valid values: egl, osmesa; unset: "
                "egl, falling back to osmesa)");
  }
  return true;
}

std::string active_gl_backend() {
  GlLibrary& g = gl();
  std::lock_guard<std::mutex> lock(g.mu);
  return g.chosen ? to_string(g.backend) : std::string();
}

GlBackend choose_gl_backend() {
  GlBackend want = GlBackend::kEgl;
  const bool named = requested_gl_backend(&want);
  GlLibrary& g = gl();
  std::lock_guard<std::mutex> lock(g.mu);
  if (g.chosen) {
    if (named && want != g.backend) {
      throw Error("MUJOCO_GL=" + to_string(want) + ": this process already renders with " +
                  to_string(g.backend) +
                  " (MuJoCo 2.2 binds its GL functions once per process); set MUJOCO_GL before "
                  "the first render, or run another process");
    }
    return g.backend;
  }
  std::vector<GlBackend> order;
  if (named) {
    order = {want};
  } else {
    order = {GlBackend::kEgl, GlBackend::kOsmesa};
  }
  std::string whys;
  for (GlBackend b : order) {
    std::string why;
    const bool ok = b == GlBackend::kEgl ? load_egl(g, &why) : load_osmesa(g, &why);
    if (ok) {
      g.chosen = true;
      g.backend = b;
      return b;
    }
    whys += (whys.empty() ? "" : "; ") + to_string(b) + ": " + why;
  }
  throw Error("headless rendering: no GL backend works here (" + whys + ")" +
              (named ? " (MUJOCO_GL=" + to_string(want) + "; unset it to try both)" : ""));
}

// ---------------------------------------------------------------------------------------------
// GlContext

GlContext::GlContext(GlBackend backend, int width, int height)
    : backend_(backend), width_(width), height_(height) {
  GlLibrary& g = gl();
  if (backend_ == GlBackend::kEgl) {
    g.egl_bind_api(EGL_OPENGL_API);  // per thread
    EGLContext ctx = g.egl_create_context(g.egl_display, g.egl_config, EGL_NO_CONTEXT, nullptr);
    if (ctx == EGL_NO_CONTEXT)
      throw Error("headless rendering: eglCreateContext failed (" + hex(g.egl_get_error()) + ")");
    egl_ctx_ = ctx;
  } else {
    OSMesaContext ctx = g.os_create(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!ctx) throw Error("headless rendering: OSMesaCreateContextExt failed");
    os_ctx_ = ctx;
    os_buffer_.assign(static_cast<size_t>(width_) * height_ * 4, 0);
  }
}

GlContext::~GlContext() {
  GlLibrary& g = gl();
  if (std::this_thread::get_id() == owner_) {
    release_current();
    if (egl_ctx_) g.egl_destroy_context(g.egl_display, static_cast<EGLContext>(egl_ctx_));
    if (os_ctx_) g.os_destroy(static_cast<OSMesaContext>(os_ctx_));
  } else if (egl_ctx_) {
    // EGL defers the deletion while the owner thread still has it current. An OSMesa context
    // current in another thread is left alone (leaked) rather than freed under that thread.
    g.egl_destroy_context(g.egl_display, static_cast<EGLContext>(egl_ctx_));
  }
}

void GlContext::make_current() {
  GlLibrary& g = gl();
  if (backend_ == GlBackend::kEgl) {
    if (g.egl_get_current_context() == egl_ctx_) return;
    if (!g.egl_make_current(g.egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE,
                            static_cast<EGLContext>(egl_ctx_)))
      throw Error("headless rendering: eglMakeCurrent failed (" + hex(g.egl_get_error()) + ")");
  } else {
    if (g.os_get_current() == os_ctx_) return;
    if (!g.os_make_current(static_cast<OSMesaContext>(os_ctx_), os_buffer_.data(), GL_UNSIGNED_BYTE,
                           width_, height_))
      throw Error("headless rendering: OSMesaMakeCurrent failed");
  }
}

void GlContext::release_current() {
  GlLibrary& g = gl();
  if (backend_ == GlBackend::kEgl) {
    if (egl_ctx_ && g.egl_get_current_context() == egl_ctx_)
      g.egl_make_current(g.egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  } else if (os_ctx_ && g.os_get_current() == os_ctx_) {
    g.os_make_current(nullptr, nullptr, 0, 0, 0);
  }
}

}  // namespace dgrl
