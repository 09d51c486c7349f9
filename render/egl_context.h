#pragma once
// A headless OpenGL context through EGL: no window, no X server.
//
// Display choice, in order: the EGL device named by CROWDBENCH_EGL_DEVICE (index), the first
// hardware EGL device (a GPU), Mesa's surfaceless platform (llvmpipe on the CPU), then the
// default display. The context is desktop OpenGL (MuJoCo 2.2.2 uses the fixed pipeline) and is
// made current without a surface; MuJoCo renders into its own offscreen framebuffer.

#include <memory>
#include <string>

namespace crowdbench::render {

class EglContext {
 public:
  /// Creates the context and makes it current on this thread.
  /// @throws Error "no EGL display: …" when no platform gives one.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Which display was taken and the GL renderer string, e.g. "surfaceless: llvmpipe (LLVM 15…)".
  const std::string& description() const { return description_; }

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string description_;
};

}  // namespace crowdbench::render
