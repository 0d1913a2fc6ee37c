// The GL side of a snapshot: a 3.3 core program, one vertex buffer per frame, a multisample
// framebuffer object resolved into a single-sample one with glBlitFramebuffer, then
// glReadPixels, a row flip into PNG order and the text blended on.

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <mutex>
#include <string>
#include <utility>

#include "funnelras/render.h"
#include "gl_context.h"
#include "gl_functions.h"
#include "font.h"
#include "scene.h"

namespace funnelras::render {
namespace {

using internal::GlContext;
using internal::GlFunctions;
using internal::Vertex;

// Lit passes read a world position and light it (a zero normal means unlit); screen passes
// take clip coordinates as they are.
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec4 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 color;
uniform mat4 view_projection;
uniform vec3 light;
uniform int lit;
out vec4 shade;
void main() {
  if (lit == 1) {
    gl_Position = view_projection * vec4(position.xyz, 1.0);
    float n = length(normal);
    float k = n > 0.5 ? 0.4 + 0.6 * abs(dot(normal / n, light)) : 1.0;
    shade = vec4(color.rgb * k, color.a);
  } else {
    gl_Position = position;
    shade = color;
  }
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec4 shade;
out vec4 fragment;
void main() { fragment = shade; }
)";

// Pixel samples above this many use two samples per pixel rather than four: a 4096 × 4096
// snapshot then needs about 270 MB of multisample buffers instead of 540.
constexpr long kFourSampleLimit = 4096L * 2048L;

// Framebuffers up to this many pixels (full HD) are kept for the next snapshot of that size;
// larger ones are freed after their snapshot.
constexpr long kKeptPixels = 1920L * 1080L;

// ExpectedDuration: a fixed part, and a cautious time per pixel before the first draw (with
// llvmpipe on two busy cores a first 1024 × 768 draw of a long result took up to 0.65 s).
constexpr double kFixedMs = 20.0;
constexpr double kFirstNanosecondsPerPixel = 800.0;

// Makes the context current for a scope and releases it after, so any thread may render.
class CurrentScope {
 public:
  explicit CurrentScope(GlContext& context) : context_(context) { context_.MakeCurrent(); }
  ~CurrentScope() { context_.Release(); }
  CurrentScope(const CurrentScope&) = delete;
  CurrentScope& operator=(const CurrentScope&) = delete;

 private:
  GlContext& context_;
};

}  // namespace

struct Renderer::Impl {
  GlBackend backend = GlBackend::kAuto;
  std::unique_ptr<GlContext> context;
  GlFunctions gl;
  std::string description;
  int max_samples = 0;
  int max_size = 0;
  GLuint program = 0;
  GLint view_projection = -1, light = -1, lit = -1;
  GLuint vertex_array = 0, buffer = 0;
  // Framebuffers of the last size drawn, kept for the next snapshot of that size.
  GLuint multisample_fbo = 0, resolve_fbo = 0;
  GLuint color_ms = 0, depth_ms = 0, color_resolved = 0;
  int fbo_width = 0, fbo_height = 0, fbo_samples = -1;
  std::timed_mutex mutex;
  std::atomic<double> nanoseconds_per_pixel{kFirstNanosecondsPerPixel};

  // Learns from a draw of `pixels` that took `ms`: up at once, down by a quarter of the gap.
  void Learn(double ms, double pixels) {
    const double observed = std::max(0.0, ms - kFixedMs) * 1e6 / std::max(1.0, pixels);
    const double now = nanoseconds_per_pixel.load();
    nanoseconds_per_pixel.store(observed > now ? observed : now + 0.25 * (observed - now));
  }

  // The context owns every buffer, program and framebuffer made in it (none is shared), so
  // destroying it frees them all; making it current again here would be wasted work.
  ~Impl() = default;

  void Check(const char* what) {
    const GLenum error = gl.GetError();
    if (error == GL_NO_ERROR) return;
    std::string name = error == GL_OUT_OF_MEMORY ? "out of memory" : "GL error " + std::to_string(error);
    throw RenderError(std::string("GL: ") + what + ": " + name);
  }

  GLuint Compile(GLenum kind, const char* source) {
    const GLuint shader = gl.CreateShader(kind);
    gl.ShaderSource(shader, 1, &source, nullptr);
    gl.CompileShader(shader);
    GLint ok = 0;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[1024] = {};
      gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
      gl.DeleteShader(shader);
      throw RenderError(std::string("GL: shader does not compile: ") + log);
    }
    return shader;
  }

  // Everything that lives as long as the context. The context is current.
  void Initialise() {
    gl.Load(*context);
    const auto* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
    const auto* renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    description = std::string(version != nullptr ? version : "?") + ", " +
                  (renderer != nullptr ? renderer : "?");
    gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);

    const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = gl.CreateProgram();
    gl.AttachShader(program, vs);
    gl.AttachShader(program, fs);
    gl.LinkProgram(program);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[1024] = {};
      gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
      throw RenderError(std::string("GL: program does not link: ") + log);
    }
    view_projection = gl.GetUniformLocation(program, "view_projection");
    light = gl.GetUniformLocation(program, "light");
    lit = gl.GetUniformLocation(program, "lit");

    gl.GenVertexArrays(1, &vertex_array);
    gl.GenBuffers(1, &buffer);
    gl.BindVertexArray(vertex_array);
    gl.BindBuffer(GL_ARRAY_BUFFER, buffer);
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    gl.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(offsetof(Vertex, position)));
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(offsetof(Vertex, normal)));
    gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(offsetof(Vertex, color)));
    gl.EnableVertexAttribArray(0);
    gl.EnableVertexAttribArray(1);
    gl.EnableVertexAttribArray(2);
    gl.BindVertexArray(0);
    Check("setting up");
  }

  int Samples(int width, int height) const {
    const long pixels = static_cast<long>(width) * height;
    const int wanted = pixels <= kFourSampleLimit ? 4 : 2;
    return std::max(0, std::min(wanted, max_samples));
  }

  void DeleteFramebuffers() {
    if (multisample_fbo != 0) gl.DeleteFramebuffers(1, &multisample_fbo);
    if (resolve_fbo != 0) gl.DeleteFramebuffers(1, &resolve_fbo);
    const GLuint buffers[] = {color_ms, depth_ms, color_resolved};
    for (GLuint b : buffers) {
      if (b != 0) gl.DeleteRenderbuffers(1, &b);
    }
    multisample_fbo = resolve_fbo = color_ms = depth_ms = color_resolved = 0;
    fbo_width = fbo_height = 0;
    fbo_samples = -1;
  }

  void Framebuffers(int width, int height) {
    const int samples = Samples(width, height);
    if (width == fbo_width && height == fbo_height && samples == fbo_samples) return;
    DeleteFramebuffers();
    if (width > max_size || height > max_size) {
      throw RenderError("GL: " + std::to_string(width) + " × " + std::to_string(height) +
                        " is larger than this context's renderbuffers (" +
                        std::to_string(max_size) + ")");
    }
    gl.GenRenderbuffers(1, &color_ms);
    gl.BindRenderbuffer(GL_RENDERBUFFER, color_ms);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
    gl.GenRenderbuffers(1, &depth_ms);
    gl.BindRenderbuffer(GL_RENDERBUFFER, depth_ms);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width,
                                      height);
    gl.GenFramebuffers(1, &multisample_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, multisample_fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_ms);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_ms);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      DeleteFramebuffers();
      throw RenderError("GL: the multisample framebuffer is incomplete");
    }
    gl.GenRenderbuffers(1, &color_resolved);
    gl.BindRenderbuffer(GL_RENDERBUFFER, color_resolved);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    gl.GenFramebuffers(1, &resolve_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               color_resolved);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      DeleteFramebuffers();
      throw RenderError("GL: the resolve framebuffer is incomplete");
    }
    const GLenum error = gl.GetError();
    if (error != GL_NO_ERROR) {
      DeleteFramebuffers();
      throw RenderError(error == GL_OUT_OF_MEMORY
                            ? "GL: out of memory for a " + std::to_string(width) + " × " +
                                  std::to_string(height) + " framebuffer"
                            : "GL: creating the framebuffers: GL error " + std::to_string(error));
    }
    fbo_width = width;
    fbo_height = height;
    fbo_samples = samples;
  }

  // Gives back what a large snapshot took: its framebuffers (270 MB for 4096 × 4096), the
  // vertex storage, and the heap pages the GL library freed (glibc keeps freed memory in
  // its arenas until trimmed: one 4096² snapshot left the server at 710 MB).
  void Shrink() {
    DeleteFramebuffers();
    gl.BindBuffer(GL_ARRAY_BUFFER, buffer);
    gl.BufferData(GL_ARRAY_BUFFER, 0, nullptr, GL_STREAM_DRAW);
    // The rasterizer holds the last framebuffer's storage until it draws into another: a
    // clear of the context's own 1-pixel buffer lets go of it.
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Finish();
    malloc_trim(0);
  }

  Image Draw(const internal::SceneGeometry& scene, int width, int height) {
    Framebuffers(width, height);
    // One buffer for every pass, each pass a range of it.
    const std::vector<Vertex>* passes[] = {&scene.lit_opaque, &scene.screen_opaque,
                                           &scene.lit_translucent, &scene.screen_translucent,
                                           &scene.overlay};
    std::size_t total = 0;
    for (const auto* pass : passes) total += pass->size();
    std::vector<Vertex> vertices;
    vertices.reserve(total);
    GLint first[5] = {};
    for (std::size_t k = 0; k < 5; ++k) {
      first[k] = static_cast<GLint>(vertices.size());
      vertices.insert(vertices.end(), passes[k]->begin(), passes[k]->end());
    }
    gl.BindVertexArray(vertex_array);
    gl.BindBuffer(GL_ARRAY_BUFFER, buffer);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                  vertices.data(), GL_STREAM_DRAW);

    gl.BindFramebuffer(GL_FRAMEBUFFER, multisample_fbo);
    const GLenum draw_buffer = GL_COLOR_ATTACHMENT0;
    gl.DrawBuffers(1, &draw_buffer);
    gl.Viewport(0, 0, width, height);
    gl.ClearColor(scene.background[0], scene.background[1], scene.background[2],
                  scene.background[3]);
    gl.DepthMask(GL_TRUE);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.Disable(GL_CULL_FACE);
    gl.Enable(GL_MULTISAMPLE);

    gl.UseProgram(program);
    Eigen::Matrix4f matrix = scene.camera.view_projection.cast<float>();
    gl.UniformMatrix4fv(view_projection, 1, GL_FALSE, matrix.data());
    const Eigen::Vector3f l = scene.camera.light_direction.cast<float>();
    gl.Uniform3f(light, l.x(), l.y(), l.z());

    auto draw = [&](std::size_t pass, bool lit_pass) {
      const auto count = static_cast<GLsizei>(passes[pass]->size());
      if (count == 0) return;
      gl.Uniform1i(lit, lit_pass ? 1 : 0);
      gl.DrawArrays(GL_TRIANGLES, first[pass], count);
    };
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LEQUAL);
    gl.Disable(GL_BLEND);
    draw(0, true);
    draw(1, false);
    // Translucent surfaces: blended, depth-tested against the opaque scene, never hiding
    // each other. The alpha channel accumulates to one so the PNG is opaque.
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.DepthMask(GL_FALSE);
    draw(2, true);
    draw(3, false);
    gl.Disable(GL_DEPTH_TEST);
    draw(4, false);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
    gl.BindVertexArray(0);
    Check("drawing");

    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, multisample_fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo);
    gl.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(height));
    gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    Check("reading the pixels");

    // GL's first row is the bottom one; PNG's is the top.
    Image image;
    image.width = width;
    image.height = height;
    image.rgba.resize(bottom_up.size());
    for (int y = 0; y < height; ++y) {
      std::memcpy(image.rgba.data() + static_cast<std::size_t>(y) * row,
                  bottom_up.data() + static_cast<std::size_t>(height - 1 - y) * row, row);
    }
    // Text last, over everything: FreeType's coverage blended onto the pixels.
    for (const auto& text : scene.text) internal::Composite(text, width, height, image.rgba.data());
    return image;
  }
};

Renderer::Renderer(GlBackend backend) : impl_(std::make_unique<Impl>()) {
  std::vector<GlBackend> order;
  if (backend == GlBackend::kAuto) {
    order = {GlBackend::kOsMesa, GlBackend::kEgl};
  } else {
    order = {backend};
  }
  std::string reasons;
  for (GlBackend candidate : order) {
    std::string why;
    auto context = candidate == GlBackend::kOsMesa ? internal::CreateOsMesaContext(&why)
                                                   : internal::CreateEglContext(&why);
    if (context) {
      auto impl = std::make_unique<Impl>();
      impl->backend = candidate;
      impl->context = std::move(context);
      try {
        CurrentScope current(*impl->context);
        impl->Initialise();
        impl_ = std::move(impl);
        return;
      } catch (const RenderError& e) {
        why = std::string(ToString(candidate)) + ": " + e.what();
      }
    }
    if (!reasons.empty()) reasons += "; ";
    reasons += why;
  }
  throw RenderError("no off-screen OpenGL context (--gl " + std::string(ToString(backend)) +
                    "): " + reasons);
}

Renderer::~Renderer() = default;

GlBackend Renderer::backend() const { return impl_->backend; }

const std::string& Renderer::gl_description() const { return impl_->description; }

int Renderer::SamplesFor(int width, int height) const { return impl_->Samples(width, height); }

Image Renderer::Render(const Problem& problem, const SynthesisResult& result,
                       const SnapshotOptions& options) {
  return *Render(problem, result, options, StopCondition{});
}

std::optional<Image> Renderer::Render(const Problem& problem, const SynthesisResult& result,
                                      const SnapshotOptions& options, const StopCondition& stop) {
  using Clock = std::chrono::steady_clock;
  const auto errors = CheckOptions(options, problem.scenario(), result);
  if (!errors.empty()) throw ScenarioError(errors);
  const auto building = Clock::now();
  const std::optional<internal::SceneGeometry> scene =
      internal::BuildScene(problem, result, options, stop);
  if (!scene) return std::nullopt;
  const auto built = Clock::now();
  // Another thread's draw may hold the context for seconds.
  std::unique_lock<std::timed_mutex> lock(impl_->mutex, std::defer_lock);
  while (!lock.try_lock_for(std::chrono::milliseconds(2))) {
    if (stop.ShouldStop()) return std::nullopt;
  }
  if (stop.ShouldStop()) return std::nullopt;
  CurrentScope current(*impl_->context);
  const auto drawing = Clock::now();
  Image image = impl_->Draw(*scene, options.width, options.height);
  // The time of the work, the wait for the context left out.
  impl_->Learn(std::chrono::duration<double, std::milli>(built - building + Clock::now() - drawing)
                   .count(),
               static_cast<double>(options.width) * options.height);
  if (static_cast<long>(options.width) * options.height > kKeptPixels) impl_->Shrink();
  return image;
}

std::chrono::milliseconds Renderer::ExpectedDuration(int width, int height) const {
  const double pixels = static_cast<double>(std::max(width, 0)) * std::max(height, 0);
  return std::chrono::milliseconds(static_cast<long>(
      std::ceil(kFixedMs + impl_->nanoseconds_per_pixel.load() * pixels * 1e-6)));
}

}  // namespace funnelras::render
