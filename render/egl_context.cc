#include "render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <cstring>
#include <string>
#include <vector>

#include "common/error.h"

namespace crowdbench::render {
namespace {

// EGL displays are shared per platform: eglTerminate on one would end every context on it, so
// the last EglContext of a display terminates it.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_users;

void ReleaseUnusedDisplay(EGLDisplay dpy) {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  if (g_display_users.count(dpy) == 0) eglTerminate(dpy);
}

bool HasExtension(const char* list, const char* name) {
  return list != nullptr && std::strstr(list, name) != nullptr;
}

}  // namespace

EglContext::EglContext() {
  EGLDisplay dpy = EGL_NO_DISPLAY;
  std::string how;
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));

  auto try_display = [&](EGLDisplay d, const std::string& name) {
    if (d == EGL_NO_DISPLAY) return false;
    EGLint major = 0, minor = 0;
    if (!eglInitialize(d, &major, &minor)) return false;
    dpy = d;
    how = name;
    return true;
  };

  if (get_platform_display && query_devices && HasExtension(client_ext, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (query_devices(16, devices, &count) && count > 0) {
      const char* wanted = std::getenv("CROWDBENCH_EGL_DEVICE");
      for (EGLint i = 0; i < count && dpy == EGL_NO_DISPLAY; ++i) {
        const char* dev_ext = query_device_string ? query_device_string(devices[i], EGL_EXTENSIONS)
                                                  : nullptr;
        const bool software = HasExtension(dev_ext, "EGL_MESA_device_software");
        const bool chosen = wanted ? std::atoi(wanted) == i : !software;
        if (!chosen) continue;
        try_display(get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr),
                    "EGL device " + std::to_string(i));
      }
    }
  }
  if (dpy == EGL_NO_DISPLAY && get_platform_display &&
      HasExtension(client_ext, "EGL_MESA_platform_surfaceless")) {
    try_display(get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                "surfaceless");
  }
  if (dpy == EGL_NO_DISPLAY) try_display(eglGetDisplay(EGL_DEFAULT_DISPLAY), "default display");
  CB_CHECK(dpy != EGL_NO_DISPLAY,
           "no EGL display: tried EGL devices, Mesa surfaceless and the default display "
           "(install libegl-mesa0 and libgl1-mesa-dri, or set CROWDBENCH_EGL_DEVICE)");

  const EGLint config_attribs[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                                   EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8,
                                   EGL_COLOR_BUFFER_TYPE, EGL_RGB_BUFFER, EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config;
  EGLint n_configs = 0;
  if (!eglChooseConfig(dpy, config_attribs, &config, 1, &n_configs) || n_configs < 1) {
    ReleaseUnusedDisplay(dpy);
    CB_FAIL("no EGL display: " << how << " offers no RGBA8/depth-24 OpenGL config");
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    ReleaseUnusedDisplay(dpy);
    CB_FAIL("no EGL display: " << how << " does not support desktop OpenGL");
  }
  EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, nullptr);
  if (ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    ReleaseUnusedDisplay(dpy);
    CB_FAIL("no EGL display: cannot make an OpenGL context current on " << how
                                                                        << " (error 0x" << std::hex
                                                                        << eglGetError() << ")");
  }
  display_ = dpy;
  context_ = ctx;
  {
    std::lock_guard<std::mutex> lock(g_display_mutex);
    ++g_display_users[dpy];
  }
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  description_ = how + ": " + (renderer ? renderer : "unknown renderer");
}

EglContext::~EglContext() {
  if (display_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_) eglDestroyContext(display_, context_);
    std::lock_guard<std::mutex> lock(g_display_mutex);
    if (--g_display_users[display_] == 0) {
      g_display_users.erase(display_);
      eglTerminate(display_);
    }
  }
}

}  // namespace crowdbench::render
