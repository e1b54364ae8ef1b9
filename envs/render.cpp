#include "envs/render.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <mujoco/mujoco.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/fs.h"
#include "core/rng.h"

namespace dgrl {
namespace {

// ---------------------------------------------------------------------------------------------
// The process's GL library, loaded with dlopen (see render.h for why nothing is linked).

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

// The process's backend: chosen on the first call (MUJOCO_GL or egl-then-osmesa), then fixed.
GlBackend choose_backend() {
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

// MuJoCo's default error handler waits for a key press and exits; while a guard lives, a
// MuJoCo error throws dgrl::Error instead (MuJoCo's code is unwound through, which GCC's
// unwind tables allow). The handler is process-wide, so guards are counted: the first one in
// installs it, the last one out restores the previous handler, and another thread's MuJoCo error
// in that window throws too.
void throw_mujoco_error(const char* msg) { throw Error(std::string("MuJoCo renderer: ") + msg); }
std::mutex mj_error_mu;
int mj_error_guards = 0;
void (*mj_error_saved)(const char*) = nullptr;
struct MujocoErrorGuard {
  MujocoErrorGuard() {
    std::lock_guard<std::mutex> lock(mj_error_mu);
    if (mj_error_guards++ == 0) {
      mj_error_saved = mju_user_error;
      mju_user_error = throw_mujoco_error;
    }
  }
  ~MujocoErrorGuard() {
    std::lock_guard<std::mutex> lock(mj_error_mu);
    if (--mj_error_guards == 0) mju_user_error = mj_error_saved;
  }
  MujocoErrorGuard(const MujocoErrorGuard&) = delete;
  MujocoErrorGuard& operator=(const MujocoErrorGuard&) = delete;
};

bool valid_camera(const std::string& c) { return c == "top" || c == "track"; }

void check_size(const std::string& who, int w, int h) {
  if (w < 1 || h < 1 || w > 4096 || h > 4096) {
    throw Error(who + ": frame size " + std::to_string(w) + "x" + std::to_string(h) +
                " is out of range (width and height must be 1..4096)");
  }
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

// ---------------------------------------------------------------------------------------------
// Renderer

struct Renderer::Impl {
  GlBackend backend = GlBackend::kEgl;
  std::thread::id owner = std::this_thread::get_id();
  EGLContext egl_ctx = EGL_NO_CONTEXT;
  OSMesaContext os_ctx = nullptr;
  std::vector<unsigned char> os_buffer;  // OSMesa's default framebuffer (MuJoCo draws into an FBO)
  int width = 0, height = 0;

  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  bool have_scene = false, have_con = false;
  // the model the GL resources were made for
  const mjModel* model = nullptr;
  int model_ngeom = -1, model_nbody = -1, model_nmesh = -1, model_ntex = -1;
  // top view fitted to the model's static geoms
  double top_lookat[3] = {0, 0, 0};
  double top_distance = 10;
  // track view: the auto distance is measured once per tracked body
  int sized_body = -1;
  double auto_track_distance = 4;
  std::vector<unsigned char> raw;  // GL rows, bottom-up

  Impl() {
    mjv_defaultScene(&scn);
    mjv_defaultCamera(&cam);
    mjv_defaultOption(&opt);
    mjr_defaultContext(&con);
  }

  bool on_owner() const { return std::this_thread::get_id() == owner; }

  void create_context() {
    GlLibrary& g = gl();
    if (backend == GlBackend::kEgl) {
      g.egl_bind_api(EGL_OPENGL_API);  // per thread
      egl_ctx = g.egl_create_context(g.egl_display, g.egl_config, EGL_NO_CONTEXT, nullptr);
      if (egl_ctx == EGL_NO_CONTEXT)
        throw Error("headless rendering: eglCreateContext failed (" + hex(g.egl_get_error()) + ")");
    } else {
      os_ctx = g.os_create(OSMESA_RGBA, 24, 8, 0, nullptr);
      if (!os_ctx) throw Error("headless rendering: OSMesaCreateContextExt failed");
      os_buffer.assign(static_cast<size_t>(width) * height * 4, 0);
    }
  }

  void make_current() {
    GlLibrary& g = gl();
    if (backend == GlBackend::kEgl) {
      if (g.egl_get_current_context() == egl_ctx) return;
      if (!g.egl_make_current(g.egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_ctx))
        throw Error("headless rendering: eglMakeCurrent failed (" + hex(g.egl_get_error()) + ")");
    } else {
      if (g.os_get_current() == os_ctx) return;
      if (!g.os_make_current(os_ctx, os_buffer.data(), GL_UNSIGNED_BYTE, width, height))
        throw Error("headless rendering: OSMesaMakeCurrent failed");
    }
  }

  void release_current() {
    GlLibrary& g = gl();
    if (backend == GlBackend::kEgl) {
      if (egl_ctx != EGL_NO_CONTEXT && g.egl_get_current_context() == egl_ctx)
        g.egl_make_current(g.egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    } else if (os_ctx && g.os_get_current() == os_ctx) {
      g.os_make_current(nullptr, nullptr, 0, 0, 0);
    }
  }

  ~Impl() {
    GlLibrary& g = gl();
    if (have_scene) mjv_freeScene(&scn);
    if (on_owner()) {
      try {
        if (have_con) {
          make_current();
          mjr_freeContext(&con);
        }
      } catch (const std::exception&) {
        // the context is destroyed below, which frees its GL objects anyway
      }
      release_current();
      if (egl_ctx != EGL_NO_CONTEXT) g.egl_destroy_context(g.egl_display, egl_ctx);
      if (os_ctx) g.os_destroy(os_ctx);
    } else if (egl_ctx != EGL_NO_CONTEXT) {
      // EGL defers the deletion while the owner thread still has it current. An OSMesa context
      // current in another thread is left alone (leaked) rather than freed under that thread.
      g.egl_destroy_context(g.egl_display, egl_ctx);
    }
  }

  bool same_model(const mjModel* m) const {
    return m == model && m->ngeom == model_ngeom && m->nbody == model_nbody &&
           m->nmesh == model_nmesh && m->ntex == model_ntex;
  }

  // Scene and GL context for model m, with the offscreen buffer of the frame's size and the
  // shadow map and multisampling as the settings say.
  void rebuild(const mjModel* m, const RenderSettings& s) {
    MujocoErrorGuard guard;
    if (have_con) {
      mjr_freeContext(&con);
      have_con = false;
    }
    if (have_scene) {
      mjv_freeScene(&scn);
      have_scene = false;
    }
    mjv_makeScene(m, &scn, m->ngeom + 1000);
    have_scene = true;
    mjModel* vis = mj_copyModel(nullptr, m);
    if (!vis) throw Error("headless rendering: could not copy the MuJoCo model");
    vis->vis.global.offwidth = s.width;
    vis->vis.global.offheight = s.height;
    vis->vis.quality.offsamples = s.multisample ? 4 : 0;
    if (!s.shadows) vis->vis.quality.shadowsize = 0;
    // MuJoCo draws a finite plane as a grid of quads its third size value apart (0.1 m for the
    // generated mazes' floors: 160,000 quads for antmaze's 40 m floor, about 5x the frame time in
    // software GL). Their light is directional, so a coarse grid looks the same (measured: top
    // frames identical, track frames within 5/255).
    if (s.plane_grid > 0) {
      for (int g = 0; g < vis->ngeom; ++g) {
        mjtNum* sz = vis->geom_size + 3 * g;
        if (vis->geom_type[g] != mjGEOM_PLANE || sz[0] <= 0 || sz[1] <= 0) continue;
        sz[2] = std::max(sz[2], 2 * std::max(sz[0], sz[1]) / s.plane_grid);
      }
    }
    try {
      mjr_makeContext(vis, &con, mjFONTSCALE_100);
    } catch (...) {
      mj_deleteModel(vis);
      throw;
    }
    mj_deleteModel(vis);
    have_con = true;
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    if (con.currentBuffer != mjFB_OFFSCREEN || con.offWidth < s.width || con.offHeight < s.height) {
      throw Error("headless rendering: MuJoCo could not make a " + std::to_string(s.width) + "x" +
                  std::to_string(s.height) + " offscreen buffer with " + to_string(backend));
    }
    model = m;
    model_ngeom = m->ngeom;
    model_nbody = m->nbody;
    model_nmesh = m->nmesh;
    model_ntex = m->ntex;
    sized_body = -1;
    fit_top_view(m, s);
  }

  // Bounds of the world body's planes and boxes (the floor and the walls, axis-aligned in the
  // generated mazes); the camera looks straight down at their centre from where the rectangle at
  // the height of the highest wall top just fills the frame.
  void fit_top_view(const mjModel* m, const RenderSettings& s) {
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    double floor_z = 1e300, top_z = -1e300;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != 0) continue;
      const mjtNum* p = m->geom_pos + 3 * g;
      const mjtNum* sz = m->geom_size + 3 * g;
      const int type = m->geom_type[g];
      if (type == mjGEOM_PLANE && sz[0] > 0 && sz[1] > 0) {
        floor_z = std::min(floor_z, p[2]);
        top_z = std::max(top_z, p[2]);
      } else if (type == mjGEOM_BOX) {
        top_z = std::max(top_z, p[2] + sz[2]);
        floor_z = std::min(floor_z, p[2] - sz[2]);
      } else {
        continue;
      }
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], p[k] - sz[k]);
        hi[k] = std::max(hi[k], p[k] + sz[k]);
      }
    }
    if (lo[0] > hi[0]) {  // nothing static: the model's own centre and extent
      for (int k = 0; k < 2; ++k) {
        lo[k] = m->stat.center[k] - m->stat.extent;
        hi[k] = m->stat.center[k] + m->stat.extent;
      }
      floor_z = m->stat.center[2];
      top_z = floor_z;
    }
    const double aspect = static_cast<double>(s.width) / s.height;
    const double half = 1.02 * std::max(0.5 * (hi[1] - lo[1]), 0.5 * (hi[0] - lo[0]) / aspect);
    const double tan_half = std::tan(0.5 * m->vis.global.fovy * M_PI / 180.0);
    top_lookat[0] = 0.5 * (lo[0] + hi[0]);
    top_lookat[1] = 0.5 * (lo[1] + hi[1]);
    top_lookat[2] = floor_z;
    top_distance = half / tan_half + (top_z - floor_z);
  }

  // 8x the radius of the tracked body's subtree around its origin, at least 4 m.
  void size_track_view(const mjModel* m, const mjData* d, int body) {
    double r = 0;
    for (int g = 0; g < m->ngeom; ++g) {
      int b = m->geom_bodyid[g];
      while (b > 0 && b != body) b = m->body_parentid[b];
      if (b != body) continue;
      double dist = 0;
      for (int k = 0; k < 3; ++k) {
        const double e = d->geom_xpos[3 * g + k] - d->xpos[3 * body + k];
        dist += e * e;
      }
      r = std::max(r, std::sqrt(dist) + m->geom_rbound[g]);
    }
    auto_track_distance = std::max(4.0, 8.0 * r);
    sized_body = body;
  }
};

Renderer::Renderer(RenderSettings settings) : settings_(std::move(settings)) {
  check_size("render settings", settings_.width, settings_.height);
  if (!valid_camera(settings_.camera)) {
    throw Error("render settings: camera '" + settings_.camera +
                "' is unknown (valid: top, track)");
  }
  if (!(settings_.track_distance >= 0) || !std::isfinite(settings_.track_elevation) ||
      settings_.plane_grid < 0)
    throw Error(
        "render settings: track_distance and plane_grid must be >= 0, track_elevation finite");
  impl_ = std::make_unique<Impl>();
  impl_->backend = choose_backend();
  impl_->width = settings_.width;
  impl_->height = settings_.height;
  impl_->create_context();
}

Renderer::~Renderer() = default;

GlBackend Renderer::backend() const { return impl_->backend; }

std::vector<uint8_t> Renderer::render(const mjModel_* model, mjData_* data,
                                      const std::vector<Marker>& markers, int track_body) {
  Impl& r = *impl_;
  if (!r.on_owner()) {
    throw Error(
        "Renderer::render: called from a thread other than the one that made the Renderer (a GL "
        "context is current in one thread; make one Renderer per thread)");
  }
  if (!model || !data) throw Error("Renderer::render: null model or data");
  r.make_current();
  if (!r.same_model(model)) r.rebuild(model, settings_);
  const RenderSettings& s = settings_;
  if (s.camera == "top") {
    r.cam.type = mjCAMERA_FREE;
    for (int k = 0; k < 3; ++k) r.cam.lookat[k] = r.top_lookat[k];
    r.cam.distance = r.top_distance;
    r.cam.azimuth = 90;  // image up = +y, right = +x
    r.cam.elevation = -90;
  } else {
    const int body = track_body >= 0 && track_body < model->nbody ? track_body
                     : model->nbody > 1                           ? 1
                                                                  : 0;
    if (r.sized_body != body) r.size_track_view(model, data, body);
    // A free camera aimed at the body's centre of mass rather than mjCAMERA_TRACKING, which
    // moves its lookat a fraction of the way per update: the frame then depends on the state
    // only, not on the frames rendered before it.
    r.cam.type = mjCAMERA_FREE;
    for (int k = 0; k < 3; ++k) r.cam.lookat[k] = data->subtree_com[3 * body + k];
    r.cam.distance = s.track_distance > 0 ? s.track_distance : r.auto_track_distance;
    r.cam.azimuth = 90;
    r.cam.elevation = s.track_elevation;
  }
  MujocoErrorGuard guard;
  mjv_updateScene(model, data, &r.opt, nullptr, &r.cam, mjCAT_ALL, &r.scn);
  r.scn.flags[mjRND_SHADOW] = s.shadows ? 1 : 0;
  r.scn.flags[mjRND_REFLECTION] = 0;
  r.scn.flags[mjRND_SKYBOX] = 0;
  for (const Marker& mk : markers) {
    if (r.scn.ngeom >= r.scn.maxgeom) break;
    mjvGeom* g = r.scn.geoms + r.scn.ngeom;
    const mjtNum size[3] = {mk.radius, mk.radius, mk.radius};
    const mjtNum pos[3] = {mk.pos[0], mk.pos[1], mk.pos[2]};
    mjv_initGeom(g, mjGEOM_SPHERE, size, pos, nullptr, mk.rgba.data());
    g->category = mjCAT_DECOR;
    g->objtype = mjOBJ_UNKNOWN;
    g->objid = -1;
    g->emission = 0.3f;
    g->transparent = mk.rgba[3] < 1.0f;
    ++r.scn.ngeom;
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &r.con);
  const mjrRect viewport = {0, 0, s.width, s.height};
  mjr_render(viewport, &r.scn, &r.con);
  const size_t row = static_cast<size_t>(s.width) * 3;
  r.raw.resize(row * s.height);
  mjr_readPixels(r.raw.data(), nullptr, viewport, &r.con);
  std::vector<uint8_t> out(r.raw.size());
  for (int y = 0; y < s.height; ++y)
    std::memcpy(out.data() + row * y, r.raw.data() + row * (s.height - 1 - y), row);
  return out;
}

std::vector<uint8_t> Renderer::render(GoalEnv& env, const std::vector<Marker>& markers) {
  auto* mj = dynamic_cast<MujocoEnv*>(&env);
  if (!mj) {
    throw Error("Renderer: env '" + env.spec().name +
                "' is not MuJoCo-based (rendering needs a MujocoEnv)");
  }
  const mjModel* m = mj->model();
  return render(m, mj->data(), markers, mj_name2id(m, mjOBJ_BODY, mj->agent_body().c_str()));
}

Marker goal_marker(const GoalEnv& env, const Vec& goal, const std::array<float, 4>& rgba,
                   bool subgoal) {
  Marker mk;
  mk.rgba = rgba;
  for (size_t k = 0; k < std::min<size_t>(3, goal.size()); ++k) mk.pos[k] = goal[k];
  if (goal.size() < 3) {
    if (const auto* mj = dynamic_cast<const MujocoEnv*>(&env)) {
      const mjModel* m = mj->model();
      const mjData* d = mj->data();
      const int b = mj_name2id(m, mjOBJ_BODY, mj->agent_body().c_str());
      if (b >= 0) mk.pos[2] = d->xpos[3 * b + 2];
    }
  }
  const MazeSpec* maze = env.maze();
  mk.radius = maze ? 0.12 * maze->cell_size : 0.3;
  if (subgoal) mk.radius *= 0.75;
  return mk;
}

// ---------------------------------------------------------------------------------------------
// StateSnapshot

struct StateSnapshot::Impl {
  const mjModel* source = nullptr;  // the env's model the copy was made from
  mjModel* model = nullptr;
  mjData* data = nullptr;
  std::string agent_body;
  std::vector<Marker> markers;
  ~Impl() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
};

StateSnapshot::StateSnapshot() : impl_(std::make_unique<Impl>()) {}
StateSnapshot::~StateSnapshot() = default;

bool StateSnapshot::empty() const { return impl_->data == nullptr; }

void StateSnapshot::capture(const GoalEnv& env, std::vector<Marker> markers) {
  const auto* mj = dynamic_cast<const MujocoEnv*>(&env);
  if (!mj) {
    throw Error("StateSnapshot: env '" + env.spec().name +
                "' is not MuJoCo-based (rendering needs a MujocoEnv)");
  }
  Impl& s = *impl_;
  const mjModel* m = mj->model();
  const mjData* d = mj->data();
  if (m != s.source) {
    if (s.data) mj_deleteData(s.data);
    if (s.model) mj_deleteModel(s.model);
    s.data = nullptr;
    s.model = mj_copyModel(nullptr, m);
    if (!s.model) throw Error("StateSnapshot: could not copy the MuJoCo model");
    s.data = mj_makeData(s.model);
    s.source = m;
  }
  std::memcpy(s.data->qpos, d->qpos, sizeof(mjtNum) * m->nq);
  std::memcpy(s.data->mocap_pos, d->mocap_pos, sizeof(mjtNum) * 3 * m->nmocap);
  std::memcpy(s.data->mocap_quat, d->mocap_quat, sizeof(mjtNum) * 4 * m->nmocap);
  s.data->time = d->time;
  s.agent_body = mj->agent_body();
  s.markers = std::move(markers);
}

std::vector<uint8_t> StateSnapshot::render(Renderer& renderer) {
  Impl& s = *impl_;
  if (!s.data) throw Error("StateSnapshot::render: nothing captured yet");
  mj_forward(s.model, s.data);
  return renderer.render(s.model, s.data, s.markers,
                         mj_name2id(s.model, mjOBJ_BODY, s.agent_body.c_str()));
}

// ---------------------------------------------------------------------------------------------

double measure_render_fps(GoalEnv& env, const std::string& camera, int width, int height,
                          int frames) {
  if (frames <= 0) throw Error("measure_render_fps: frames must be > 0");
  RenderSettings s;
  s.width = width;
  s.height = height;
  s.camera = camera;
  Renderer renderer(s);
  Rng rng(0);
  Vec action(static_cast<size_t>(env.spec().act_dim));
  env.reset(0, ResetMode::kEval);
  auto advance = [&] {
    for (auto& a : action) a = rng.uniform(-1.0, 1.0);
    StepResult r = env.step(action);
    if (r.terminated || r.truncated) env.reset(ResetMode::kEval);
  };
  for (int i = 0; i < 5; ++i) {
    advance();
    renderer.render(env);
  }
  double seconds = 0;
  for (int i = 0; i < frames; ++i) {
    advance();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<uint8_t> frame = renderer.render(env);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return frames / seconds;
}

// ---------------------------------------------------------------------------------------------
// PNG (libpng's simplified API: no setjmp)

void write_png(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height) {
  check_size(path, width, height);
  if (rgb.size() != static_cast<size_t>(width) * height * 3) {
    throw Error(path + ": write_png got " + std::to_string(rgb.size()) + " bytes for a " +
                std::to_string(width) + "x" + std::to_string(height) + " RGB image (expected " +
                std::to_string(static_cast<size_t>(width) * height * 3) + ")");
  }
  png_image img;
  std::memset(&img, 0, sizeof(img));
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(width);
  img.height = static_cast<png_uint_32>(height);
  img.format = PNG_FORMAT_RGB;
  // encoded in memory first, then written atomically: an interrupted write leaves no cut PNG
  png_alloc_size_t bytes = 0;
  std::string buf;
  bool ok = png_image_write_to_memory(&img, nullptr, &bytes, 0, rgb.data(), width * 3, nullptr);
  if (ok) {
    buf.resize(bytes);
    ok = png_image_write_to_memory(&img, buf.data(), &bytes, 0, rgb.data(), width * 3, nullptr);
    buf.resize(bytes);
  }
  if (!ok) {
    const std::string msg = img.message;
    png_image_free(&img);
    throw Error(path + ": cannot encode the PNG (" + msg + ")");
  }
  write_file_atomic(path, buf);
}

std::vector<uint8_t> read_png(const std::string& path, int* width, int* height) {
  png_image img;
  std::memset(&img, 0, sizeof(img));
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) {
    throw Error(path + ": cannot read the PNG (" + std::string(img.message) + ")");
  }
  img.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> rgb(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, rgb.data(), 0, nullptr)) {
    const std::string msg = img.message;
    png_image_free(&img);
    throw Error(path + ": cannot decode the PNG (" + msg + ")");
  }
  *width = static_cast<int>(img.width);
  *height = static_cast<int>(img.height);
  return rgb;
}

// ---------------------------------------------------------------------------------------------
// VideoWriter

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool on_path(const std::string& exe) {
  const char* p = std::getenv("PATH");
  std::stringstream ss(p ? p : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    if (::access((dir + "/" + exe).c_str(), X_OK) == 0) return true;
  }
  return false;
}

bool ffmpeg_has_libx264() {
  static std::once_flag once;
  static bool has = false;
  std::call_once(once, [] {
    std::FILE* f = ::popen("ffmpeg -hide_banner -encoders 2>/dev/null", "r");
    if (!f) return;
    std::string text;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) text.append(buf, n);
    ::pclose(f);
    has = text.find(" libx264 ") != std::string::npos;
  });
  return has;
}

std::string last_line(const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "r");
  if (!f) return "";
  std::string line, last;
  char buf[1024];
  while (std::fgets(buf, sizeof(buf), f)) {
    line = buf;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (!line.empty()) last = line;
  }
  std::fclose(f);
  return last;
}

// SIGPIPE is ignored while any VideoWriter is open, and restored after the last one closes.
std::mutex sigpipe_mu;
int sigpipe_users = 0;
struct sigaction sigpipe_old;

void hold_sigpipe() {
  std::lock_guard<std::mutex> lock(sigpipe_mu);
  if (sigpipe_users++ == 0) {
    struct sigaction ign;
    std::memset(&ign, 0, sizeof(ign));
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &sigpipe_old);
  }
}

void release_sigpipe() {
  std::lock_guard<std::mutex> lock(sigpipe_mu);
  if (--sigpipe_users == 0) sigaction(SIGPIPE, &sigpipe_old, nullptr);
}

}  // namespace

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : path_(path), log_(path + ".ffmpeg.log"), width_(width), height_(height) {
  check_size(path, width, height);
  if (!(fps > 0) || !std::isfinite(fps))
    throw Error(path + ": video frame rate must be > 0 (got " + std::to_string(fps) + ")");
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  struct stat st;
  if (!dir.empty() && (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)))
    throw Error(path + ": directory '" + dir + "' does not exist (create it first)");
  if (!on_path("ffmpeg")) {
    throw Error(path +
                ": writing MP4 needs ffmpeg, which is not on PATH (apt-get install ffmpeg, or "
                "write a .png)");
  }
  codec_ = ffmpeg_has_libx264() ? "libx264" : "mpeg4";
  std::ostringstream cmd;
  char rate[32];
  std::snprintf(rate, sizeof(rate), "%.6g", fps);
  cmd << "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " << width << "x" << height
      << " -r " << rate << " -i - ";
  if (width % 2 || height % 2) cmd << "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' ";
  cmd << "-pix_fmt yuv420p -vcodec " << codec_ << (codec_ == "mpeg4" ? " -q:v 3" : "") << " "
      << shell_quote(path) << " 2> " << shell_quote(log_);
  hold_sigpipe();
  pipe_ = ::popen(cmd.str().c_str(), "w");
  if (!pipe_) {
    release_sigpipe();
    throw Error(path + ": cannot start ffmpeg (" + std::strerror(errno) + ")");
  }
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // dropped, as documented; close() reports it
  }
}

void VideoWriter::write(const std::vector<uint8_t>& rgb) {
  if (!pipe_) throw Error(path_ + ": VideoWriter::write after close()");
  if (rgb.size() != static_cast<size_t>(width_) * height_ * 3) {
    throw Error(path_ + ": video frame has " + std::to_string(rgb.size()) + " bytes, expected " +
                std::to_string(static_cast<size_t>(width_) * height_ * 3) + " (" +
                std::to_string(width_) + "x" + std::to_string(height_) + " RGB)");
  }
  if (std::fwrite(rgb.data(), 1, rgb.size(), pipe_) != rgb.size()) {
    ::pclose(pipe_);
    pipe_ = nullptr;
    release_sigpipe();
    const std::string why = last_line(log_);
    throw Error(path_ + ": ffmpeg stopped taking frames (" +
                (why.empty() ? std::string("no message") : why) + "; see " + log_ + ")");
  }
  ++frames_;
}

void VideoWriter::close() {
  if (!pipe_) return;
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  release_sigpipe();
  if (status != 0) {
    const std::string why = last_line(log_);
    throw Error(path_ + ": ffmpeg failed (status " + std::to_string(status) + ": " +
                (why.empty() ? std::string("no message") : why) + "; see " + log_ + ")");
  }
  std::remove(log_.c_str());
}

// ---------------------------------------------------------------------------------------------
// ImageObsEnv

ImageObsEnv::ImageObsEnv(std::unique_ptr<GoalEnv> inner, ImageObsSettings settings)
    : inner_(std::move(inner)), mj_(nullptr), settings_(std::move(settings)) {
  if (!inner_) throw Error("ImageObsEnv: the inner env is null");
  mj_ = dynamic_cast<MujocoEnv*>(inner_.get());
  if (!mj_) {
    throw Error("ImageObsEnv: env '" + inner_->spec().name +
                "' is not MuJoCo-based (image observations need a MujocoEnv)");
  }
  check_size("ImageObsEnv " + inner_->spec().name, settings_.width, settings_.height);
  if (!valid_camera(settings_.camera)) {
    throw Error("ImageObsEnv: camera '" + settings_.camera + "' is unknown (valid: top, track)");
  }
  spec_ = inner_->spec();
  const int pixels = settings_.width * settings_.height * 3;
  spec_.obs_scale.resize(static_cast<size_t>(spec_.obs_dim), 1.0);
  spec_.obs_offset.resize(static_cast<size_t>(spec_.obs_dim), 0.0);
  spec_.obs_dim += pixels;
  spec_.obs_scale.resize(static_cast<size_t>(spec_.obs_dim), 0.5);
  spec_.obs_offset.resize(static_cast<size_t>(spec_.obs_dim), 0.5);
  spec_.protocol += "; observation + " + std::to_string(settings_.width) + "x" +
                    std::to_string(settings_.height) + " RGB " + settings_.camera +
                    "-camera frame (byte/255)" +
                    (settings_.draw_goal ? " with the goal drawn" : "");
}

ImageObsEnv::~ImageObsEnv() = default;

void ImageObsEnv::append_frame(Vec* observation) {
  if (!renderer_) {
    RenderSettings rs;
    rs.width = settings_.width;
    rs.height = settings_.height;
    rs.camera = settings_.camera;
    renderer_ = std::make_unique<Renderer>(rs);
  }
  std::vector<Marker> markers;
  if (settings_.draw_goal) markers.push_back(goal_marker(*inner_, mj_->desired_goal(), kGoalRgba));
  frame_ = renderer_->render(*inner_, markers);
  observation->reserve(observation->size() + frame_.size());
  for (uint8_t v : frame_) observation->push_back(v / 255.0);
}

GoalObs ImageObsEnv::reset(uint64_t seed, ResetMode mode) {
  GoalObs o = inner_->reset(seed, mode);
  append_frame(&o.observation);
  return o;
}

GoalObs ImageObsEnv::reset(ResetMode mode) {
  GoalObs o = inner_->reset(mode);
  append_frame(&o.observation);
  return o;
}

StepResult ImageObsEnv::step(const Vec& action) {
  StepResult r = inner_->step(action);
  append_frame(&r.obs.observation);
  return r;
}

void ImageObsEnv::compute_reward(const double* achieved, const double* desired, int n,
                                 double* out) const {
  inner_->compute_reward(achieved, desired, n, out);
}

}  // namespace dgrl
