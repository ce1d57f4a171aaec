#include "ground_app/ui/console_window.hpp"

#define GLFW_INCLUDE_NONE
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <stb_image_write.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include "ground_app/console/shading.hpp"

namespace terramesh::ground {
namespace {

constexpr float kLeftW = 430.0f;
constexpr float kBottomH = 270.0f;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

ImU32 SegmentColour(const std::string& state) {
  if (state == "approved") return IM_COL32(0, 220, 255, 255);
  if (state == "executing") return IM_COL32(255, 230, 0, 255);
  if (state == "done") return IM_COL32(0, 200, 60, 255);
  if (state == "rejected") return IM_COL32(200, 30, 30, 255);
  if (state == "stopped") return IM_COL32(255, 120, 0, 255);
  return IM_COL32(255, 0, 255, 255);  // proposed: magenta
}

// Shared vertices + an index buffer; each face's colour from a buffer texture indexed by
// gl_PrimitiveID, its flat normal from the screen-space derivatives of the position (one normal
// per face, as the planner sees the mesh, without duplicating vertices).
const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 mvp;
out vec3 v_position;
void main() {
  gl_Position = mvp * vec4(position, 1.0);
  v_position = position;
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec3 v_position;
uniform samplerBuffer face_colours;
out vec4 frag;
void main() {
  vec3 n = normalize(cross(dFdx(v_position), dFdy(v_position)));
  vec3 l = normalize(vec3(0.4, 0.3, 0.85));
  float d = abs(dot(n, l));
  vec3 c = texelFetch(face_colours, gl_PrimitiveID).rgb;
  frag = vec4(c * (0.35 + 0.65 * d), 1.0);
}
)";

GLuint Compile(GLenum type, const char* source, std::string* log) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buffer[1024];
    glGetShaderInfoLog(s, sizeof buffer, nullptr, buffer);
    *log += buffer;
  }
  return s;
}

// The map on the GPU: vertices + faces (uploaded once per map change) and face colours (uploaded
// on a map or shading change), drawn with one glDrawElements.
class MeshRenderer {
 public:
  Status Init() {
    std::string log;
    const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader, &log);
    const GLuint fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader, &log);
    program_ = glCreateProgram();
    glAttachShader(program_, vs);
    glAttachShader(program_, fs);
    glLinkProgram(program_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) return Internal("console: the map shader does not build: " + log);
    mvp_location_ = glGetUniformLocation(program_, "mvp");
    colours_location_ = glGetUniformLocation(program_, "face_colours");
    glGenVertexArrays(1, &vao_);
    glGenBuffers(1, &vertices_buffer_);
    glGenBuffers(1, &indices_);
    glGenBuffers(1, &colours_);
    glGenTextures(1, &colour_texture_);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vertices_buffer_);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    glEnableVertexAttribArray(0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indices_);
    glBindVertexArray(0);
    return Status::Ok();
  }
  void Shutdown() {
    glDeleteBuffers(1, &vertices_buffer_);
    glDeleteBuffers(1, &indices_);
    glDeleteBuffers(1, &colours_);
    glDeleteTextures(1, &colour_texture_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteProgram(program_);
  }

  // Vertices relative to `origin_m` (float precision near the map).
  void UploadMesh(const TriangleMesh& mesh, const Eigen::Vector3d& origin_m) {
    faces_ = static_cast<int64_t>(mesh.face_count());
    std::vector<float> v;
    v.reserve(mesh.vertices.size() * 3);
    for (const auto& p : mesh.vertices) {
      for (int i = 0; i < 3; ++i) v.push_back(static_cast<float>(p[i] - origin_m[i]));
    }
    std::vector<uint32_t> f;
    f.reserve(mesh.faces.size() * 3);
    for (const Face& face : mesh.faces) {
      for (int k = 0; k < 3; ++k) f.push_back(static_cast<uint32_t>(face[static_cast<size_t>(k)]));
    }
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vertices_buffer_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                 GL_STATIC_DRAW);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(f.size() * sizeof(uint32_t)),
                 f.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    indices_count_ = static_cast<GLsizei>(f.size());
    ++mesh_uploads;
  }
  void UploadColours(const std::vector<Rgb>& face_colours) {
    std::vector<unsigned char> data;
    data.reserve(face_colours.size() * 4);
    for (const Rgb& c : face_colours) {
      for (float x : c) data.push_back(static_cast<unsigned char>(std::lround(255.0f * x)));
      data.push_back(255);
    }
    glBindBuffer(GL_TEXTURE_BUFFER, colours_);
    glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(data.size()), data.data(),
                 GL_STATIC_DRAW);
    glBindTexture(GL_TEXTURE_BUFFER, colour_texture_);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA8, colours_);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    ++colour_uploads;
  }
  void Draw(const Eigen::Matrix4f& mvp) const {
    if (indices_count_ == 0) return;
    glUseProgram(program_);
    glUniformMatrix4fv(mvp_location_, 1, GL_FALSE, mvp.data());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_BUFFER, colour_texture_);
    glUniform1i(colours_location_, 0);
    glBindVertexArray(vao_);
    glDrawElements(GL_TRIANGLES, indices_count_, GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
  }

  int64_t faces() const { return faces_; }
  int64_t mesh_uploads = 0, colour_uploads = 0;

 private:
  int64_t faces_ = 0;
  GLuint program_ = 0, vao_ = 0, vertices_buffer_ = 0, indices_ = 0, colours_ = 0;
  GLuint colour_texture_ = 0;
  GLint mvp_location_ = -1, colours_location_ = -1;
  GLsizei indices_count_ = 0;
};

Status WritePng(const std::string& path, int width, int height) {
  std::vector<unsigned char> pixels(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  std::vector<unsigned char> flipped(pixels.size());
  const size_t row = static_cast<size_t>(width) * 3;
  for (int y = 0; y < height; ++y) {
    std::copy_n(pixels.data() + static_cast<size_t>(height - 1 - y) * row, row,
                flipped.data() + static_cast<size_t>(y) * row);
  }
  if (stbi_write_png(path.c_str(), width, height, 3, flipped.data(), static_cast<int>(row)) == 0) {
    return Unavailable("console: cannot write the screenshot " + path);
  }
  return Status::Ok();
}

std::string FormatTime(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%d:%02d", static_cast<int>(s) / 60,
                static_cast<int>(s) % 60);
  return buffer;
}

// A strip chart on the window's draw list: the series against console time over the window.
void StripChart(const char* label, const std::vector<TelemetrySample>& samples, double t0,
                double t1, const std::vector<std::pair<ImU32, double TelemetrySample::*>>& series,
                ImVec2 size) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 p1(p0.x + size.x, p0.y + size.y);
  dl->AddRectFilled(p0, p1, IM_COL32(25, 25, 30, 255));
  dl->AddRect(p0, p1, IM_COL32(90, 90, 100, 255));
  double lo = 1e300, hi = -1e300;
  for (const auto& s : samples) {
    for (const auto& [colour, member] : series) {
      lo = std::min(lo, s.*member);
      hi = std::max(hi, s.*member);
    }
  }
  if (!(hi >= lo)) lo = hi = 0.0;
  if (hi - lo < 1e-6) {
    lo -= 0.5;
    hi += 0.5;
  }
  for (const auto& [colour, member] : series) {
    std::vector<ImVec2> points;
    // At most one point per pixel column (the last sample of the column).
    float last_x = -1.0f;
    for (const auto& s : samples) {
      const float x = p0.x + static_cast<float>((s.t_s - t0) / (t1 - t0)) * size.x;
      const float y = p1.y - static_cast<float>((s.*member - lo) / (hi - lo)) * (size.y - 4) - 2;
      if (!points.empty() && x - last_x < 1.0f) {
        points.back() = ImVec2(x, y);
        continue;
      }
      points.emplace_back(x, y);
      last_x = x;
    }
    if (points.size() >= 2) {
      dl->AddPolyline(points.data(), static_cast<int>(points.size()), colour, 0, 1.5f);
    }
  }
  char text[128];
  std::snprintf(text, sizeof text, "%s  [%.3g, %.3g]", label, lo, hi);
  dl->AddText(ImVec2(p0.x + 4, p0.y + 2), IM_COL32(220, 220, 220, 255), text);
  ImGui::Dummy(size);
}

void Section(const char* title) {
  ImGui::Spacing();
  ImGui::Separator();
  ImGui::TextDisabled("%s", title);
}

class ConsoleWindow {
 public:
  ConsoleWindow(const ConsoleWindowOptions& options, ConsoleModel& model)
      : options_(options), model_(model) {
    std::snprintf(address_, sizeof address_, "%s", options.server.c_str());
    std::snprintf(archive_path_, sizeof archive_path_, "%s", options.archive.c_str());
    std::snprintf(reject_reason_, sizeof reject_reason_, "%s", "operator: not safe");
  }

  Result<FrameStats> Run() {
    if (!glfwInit()) return Unavailable("console: cannot initialise GLFW (is DISPLAY set?)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    window_ = glfwCreateWindow(options_.width_px, options_.height_px, options_.title.c_str(),
                               nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      return Unavailable("console: cannot open a " + std::to_string(options_.width_px) + "x" +
                         std::to_string(options_.height_px) + " OpenGL 3.3 core window");
    }
    glfwMakeContextCurrent(window_);
    // Key presses are latched here: a press and its release within one poll would be lost to
    // ImGui 1.86's polled key state. ImGui's backend chains to this callback.
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
      if (action != GLFW_PRESS) return;
      auto* self = static_cast<ConsoleWindow*>(glfwGetWindowUserPointer(w));
      if (key == GLFW_KEY_SPACE || key == GLFW_KEY_ESCAPE) self->estop_key_ = true;
      if (key == GLFW_KEY_F12) self->shot_requested_ = true;
    });
    glfwSwapInterval(options_.vsync ? 1 : 0);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // a fixed layout, nothing remembered
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    Status init = renderer_.Init();
    if (!init.ok()) return init.error();
    init = preview_renderer_.Init();
    if (!init.ok()) return init.error();
    if (!options_.server.empty()) model_.Connect(options_.server);
    if (!options_.archive.empty()) model_.OpenArchive(options_.archive);
    std::cout << "console window " << options_.width_px << "x" << options_.height_px << std::endl;

    FrameStats stats;
    auto last = std::chrono::steady_clock::now();
    const auto started = last;
    int counted = 0;
    Status result = Status::Ok();
    while (!glfwWindowShouldClose(window_)) {
      glfwPollEvents();
      const auto now = std::chrono::steady_clock::now();
      if (stats.frames > 0) {
        stats.frame_ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
      }
      last = now;
      ++stats.frames;
      Frame();
      stats.max_faces = std::max<int64_t>(stats.max_faces, faces_);
      if (!options_.screenshot_path.empty()) {
        const bool ready =
            (options_.server.empty() ||
             (snap_.map.mesh && snap_.map.preview_generation == snap_.map.generation &&
              !snap_.cost_functions.empty())) ||
            std::chrono::duration<double>(now - started).count() > options_.ready_timeout_s;
        if (ready && ++counted >= std::max(1, options_.frames)) {
          result = WritePng(options_.screenshot_path, options_.width_px, options_.height_px);
          if (result.ok()) std::cout << "screenshot " << options_.screenshot_path << std::endl;
          glfwSwapBuffers(window_);
          break;
        }
      }
      if (shot_requested_ && !options_.shot_dir.empty()) {
        shot_requested_ = false;
        const std::string path = (std::filesystem::path(options_.shot_dir) /
                                  ("shot-" + std::to_string(++shots_) + ".png"))
                                     .string();
        if (WritePng(path, options_.width_px, options_.height_px).ok()) {
          std::cout << "screenshot " << path << std::endl;
        }
      }
      glfwSwapBuffers(window_);
    }
    stats.mesh_uploads = renderer_.mesh_uploads;
    stats.preview_uploads = preview_renderer_.mesh_uploads;
    stats.map_renders = map_renders_;
    stats.preview_renders = preview_renders_;
    stats.preview_faces = preview_renderer_.faces();
    stats.preview_make_ms = snap_.map.preview_make_ms;
    glDeleteFramebuffers(1, &fbo_);
    glDeleteTextures(1, &fbo_colour_);
    glDeleteRenderbuffers(1, &fbo_depth_);
    stats.colour_uploads = renderer_.colour_uploads;
    stats.preview_colour_uploads = preview_renderer_.colour_uploads;
    renderer_.Shutdown();
    preview_renderer_.Shutdown();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window_);
    glfwTerminate();
    if (!result.ok()) return result.error();
    return stats;
  }

 private:
  Viewport View() const {
    return {kLeftW, 0.0, static_cast<double>(options_.width_px) - kLeftW,
            static_cast<double>(options_.height_px) - kBottomH};
  }

  void Record(const std::string& name) {
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    rects_[name] = {a.x, a.y, b.x, b.y};
  }

  void Frame() {
    snap_ = model_.Snapshot();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    // The cursor position whether or not the window has the focus (Xvfb has no window manager).
    ImGuiIO& io = ImGui::GetIO();
    double cx = 0, cy = 0;
    glfwGetCursorPos(window_, &cx, &cy);
    io.MousePos = ImVec2(static_cast<float>(cx), static_cast<float>(cy));
    ImGui::NewFrame();

    // The E-stop key, unless the operator is typing into a field.
    if (estop_key_ && !io.WantTextInput) model_.EmergencyStop("operator: E-stop key");
    estop_key_ = false;

    UpdateMapBuffers();
    HandleViewInput();
    camera_.yaw_rad += options_.spin_rad_per_frame;
    DrawMap();
    DrawLeftPanel();
    DrawBottomPanel();
    DrawOverlay();

    ImGui::Render();
    glViewport(0, 0, options_.width_px, options_.height_px);
    glClearColor(0.08f, 0.09f, 0.11f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    WriteLayout();
  }

  void UpdateMapBuffers() {
    if (!snap_.map.mesh) return;
    if (snap_.map.generation != uploaded_generation_) {
      if (uploaded_generation_ == 0 || snap_.map.origin != uploaded_origin_) {
        camera_.Fit(snap_.map.min_m, snap_.map.max_m);
      }
      origin_m_ = 0.5 * (snap_.map.min_m + snap_.map.max_m);
      renderer_.UploadMesh(*snap_.map.mesh, origin_m_);
      has_preview_ = false;
      uploaded_generation_ = snap_.map.generation;
      uploaded_origin_ = snap_.map.origin;
      faces_ = static_cast<int64_t>(snap_.map.mesh->face_count());
      shaded_key_.clear();
    }
    // The coarse copy for camera motion, once the model has made it for this mesh.
    if (!has_preview_ && snap_.map.preview_generation == uploaded_generation_ &&
        snap_.map.preview_mesh) {
      has_preview_ = snap_.map.preview_mesh != snap_.map.mesh;
      if (has_preview_) {
        preview_renderer_.UploadMesh(*snap_.map.preview_mesh, origin_m_);
        preview_shaded_key_.clear();
      }
    }
    std::ostringstream key;
    key << uploaded_generation_ << "|" << shade_mode_ << "|" << snap_.cost_function;
    for (const auto& [k, v] : snap_.parameters) key << "|" << k << "=" << v;
    if (key.str() != shaded_key_) {
      shading_ = ShadeFaces(*snap_.map.mesh, static_cast<ShadeMode>(shade_mode_),
                            snap_.cost_function, snap_.parameters);
      renderer_.UploadColours(shading_.colours);
      shaded_key_ = key.str();
    }
    if (has_preview_ && key.str() != preview_shaded_key_) {
      // Its own faces' colours (slope, altitude, cost, face_source of the coarse faces).
      preview_renderer_.UploadColours(ShadeFaces(*snap_.map.preview_mesh,
                                                 static_cast<ShadeMode>(shade_mode_),
                                                 snap_.cost_function, snap_.parameters)
                                          .colours);
      preview_shaded_key_ = key.str();
    }
  }

  void HandleViewInput() {
    ImGuiIO& io = ImGui::GetIO();
    const Viewport vp = View();
    const auto inside = [&](ImVec2 p) {
      return p.x >= vp.x_px && p.x < vp.x_px + vp.width_px && p.y >= vp.y_px &&
             p.y < vp.y_px + vp.height_px;
    };
    if (options_.spin_rad_per_frame != 0.0) last_motion_ = std::chrono::steady_clock::now();
    if (io.WantCaptureMouse) return;
    for (int b = 0; b < 3; ++b) {
      if (ImGui::IsMouseClicked(b)) drag_started_in_view_[b] = inside(io.MousePos);
    }
    bool moved = false;
    if (drag_started_in_view_[0] && ImGui::IsMouseDragging(0, 3.0f)) {
      camera_.Orbit(io.MouseDelta.x, io.MouseDelta.y);
      moved = true;
    }
    if (drag_started_in_view_[2] && ImGui::IsMouseDragging(2, 1.0f)) {
      camera_.Pan(io.MouseDelta.x, io.MouseDelta.y, vp);
      moved = true;
    }
    if (drag_started_in_view_[1] && ImGui::IsMouseDragging(1, 1.0f)) {
      camera_.Pan(io.MouseDelta.x, io.MouseDelta.y, vp);
      moved = true;
    }
    if (io.MouseWheel != 0.0f && inside(io.MousePos)) {
      camera_.Zoom(io.MouseWheel);
      moved = true;
    }
    if (moved) last_motion_ = std::chrono::steady_clock::now();
    if (ImGui::IsMouseReleased(0) && drag_started_in_view_[0] &&
        io.MouseDragMaxDistanceSqr[0] < 9.0f) {
      const ImVec2 at = io.MouseClickedPos[0];
      model_.Pick(camera_.Unproject(at.x, at.y, vp));
      snap_ = model_.Snapshot();
    }
  }

  Eigen::Matrix4f Mvp() const {
    const Viewport vp = View();
    Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
    model.block<3, 1>(0, 3) = origin_m_;
    const Eigen::Matrix4d m =
        camera_.Projection(vp.width_px / vp.height_px) * camera_.View() * model;
    return m.cast<float>();
  }

  // The map is rendered into an offscreen target only when what it shows changes (the mesh, its
  // colours or the camera); every frame shows that image under the overlays (paths, rover, ...),
  // so live telemetry costs no mesh rasterisation. While the camera moves (a drag, a wheel or the
  // benchmark's spin within the last kRestS) the coarse preview is drawn; once it rests, the full
  // mesh is drawn once.
  void DrawMap() {
    const bool coarse =
        has_preview_ &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_motion_).count() <
            kRestS;
    const Viewport vp = View();
    const GLsizei w = static_cast<GLsizei>(vp.width_px), h = static_cast<GLsizei>(vp.height_px);
    if (fbo_ == 0) {
      glGenFramebuffers(1, &fbo_);
      glGenTextures(1, &fbo_colour_);
      glBindTexture(GL_TEXTURE_2D, fbo_colour_);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glBindTexture(GL_TEXTURE_2D, 0);
      glGenRenderbuffers(1, &fbo_depth_);
      glBindRenderbuffer(GL_RENDERBUFFER, fbo_depth_);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
      glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, fbo_colour_, 0);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, fbo_depth_);
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    std::ostringstream key;
    key.precision(17);
    const MeshRenderer& drawn = coarse ? preview_renderer_ : renderer_;
    key << coarse << "|" << drawn.mesh_uploads << "|" << drawn.colour_uploads << "|"
        << camera_.target_m.transpose() << "|" << camera_.yaw_rad << "|" << camera_.pitch_rad << "|"
        << camera_.distance_m;
    if (key.str() != rendered_key_) {
      rendered_key_ = key.str();
      glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
      glViewport(0, 0, w, h);
      glClearColor(0.08f, 0.09f, 0.11f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      glEnable(GL_DEPTH_TEST);
      (coarse ? preview_renderer_ : renderer_).Draw(Mvp());
      if (coarse) ++preview_renders_;
      glDisable(GL_DEPTH_TEST);
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, options_.width_px, options_.height_px);
      ++map_renders_;
    }
    const ImVec2 p0(static_cast<float>(vp.x_px), static_cast<float>(vp.y_px));
    const ImVec2 p1(p0.x + static_cast<float>(w), p0.y + static_cast<float>(h));
    ImGui::GetBackgroundDrawList()->AddImage(
        reinterpret_cast<ImTextureID>(static_cast<intptr_t>(fbo_colour_)), p0, p1, ImVec2(0, 1),
        ImVec2(1, 0));
  }

  bool ToScreen(const Eigen::Vector3d& p, ImVec2* out) const {
    const Eigen::Vector3d px = camera_.Project(p, View());
    if (px.z() < -1.0 || px.z() > 1.0) return false;
    *out = ImVec2(static_cast<float>(px.x()), static_cast<float>(px.y()));
    return true;
  }

  void Polyline(ImDrawList* dl, const std::vector<Eigen::Vector3d>& points, ImU32 colour,
                float thickness) const {
    std::vector<ImVec2> screen;
    for (const auto& p : points) {
      ImVec2 s;
      if (ToScreen(p, &s)) screen.push_back(s);
    }
    if (screen.size() >= 2) {
      dl->AddPolyline(screen.data(), static_cast<int>(screen.size()), colour, 0, thickness);
    }
  }

  // Paths, rover, goal, picks and scan footprints over the map (screen space, same camera).
  void DrawOverlay() {
    const Viewport vp = View();
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    dl->PushClipRect(ImVec2(static_cast<float>(vp.x_px), static_cast<float>(vp.y_px)),
                     ImVec2(static_cast<float>(vp.x_px + vp.width_px),
                            static_cast<float>(vp.y_px + vp.height_px)),
                     true);
    for (const auto& scan : snap_.map.scans) {
      ImVec2 s;
      if (ToScreen(scan.T_map_scanner.translation(), &s)) {
        dl->AddRect(ImVec2(s.x - 4, s.y - 4), ImVec2(s.x + 4, s.y + 4),
                    IM_COL32(255, 255, 255, 200));
      }
    }
    // Earlier plans, faint and thinner, under the current one (compare).
    for (const auto& old : snap_.previous_plans) {
      for (const auto& seg : old.segments) {
        Polyline(dl, seg.waypoints_map, IM_COL32(200, 200, 200, 110), 2.0f);
      }
    }
    if (snap_.plan) {
      for (const auto& seg : snap_.plan->segments) {
        Polyline(dl, seg.waypoints_map, SegmentColour(seg.state), 4.0f);
      }
    }
    Polyline(dl, snap_.driven_path_m, IM_COL32(255, 255, 255, 255), 2.0f);
    if (replay_index_ >= 0 && !snap_.archive.replay_path.empty()) {
      const size_t n =
          std::min(snap_.archive.replay_path.size(), static_cast<size_t>(replay_index_) + 1);
      std::vector<Eigen::Vector3d> part(snap_.archive.replay_path.begin(),
                                        snap_.archive.replay_path.begin() + static_cast<long>(n));
      Polyline(dl, part, IM_COL32(255, 160, 255, 255), 2.0f);
      ImVec2 s;
      if (ToScreen(part.back(), &s)) dl->AddCircleFilled(s, 6.0f, IM_COL32(255, 160, 255, 255));
    }
    if (snap_.status) {
      const Pose3& T = snap_.status->T_map_base_estimated;
      const Eigen::Vector3d c = T.translation();
      const Eigen::Vector3d f = T.rotation() * Eigen::Vector3d(2.0, 0, 0);
      const Eigen::Vector3d l = T.rotation() * Eigen::Vector3d(0, 1.0, 0);
      ImVec2 a, b, d;
      if (ToScreen(c + f, &a) && ToScreen(c - 0.6 * f + l, &b) && ToScreen(c - 0.6 * f - l, &d)) {
        dl->AddTriangleFilled(a, b, d, IM_COL32(255, 140, 0, 255));
        dl->AddTriangle(a, b, d, IM_COL32(0, 0, 0, 255), 1.5f);
      }
    }
    if (snap_.goal_m && snap_.map.mesh) {
      ImVec2 s;
      const double z = snap_.pick ? snap_.pick->point_m.z() : snap_.map.max_m.z();
      if (ToScreen({snap_.goal_m->x(), snap_.goal_m->y(), z}, &s)) {
        dl->AddCircle(s, 9.0f, IM_COL32(255, 255, 0, 255), 0, 3.0f);
      }
    }
    for (const auto* pick : {&snap_.previous_pick, &snap_.pick}) {
      ImVec2 s;
      if (*pick && ToScreen((*pick)->point_m, &s)) {
        dl->AddLine(ImVec2(s.x - 6, s.y), ImVec2(s.x + 6, s.y), IM_COL32(255, 255, 255, 255), 2);
        dl->AddLine(ImVec2(s.x, s.y - 6), ImVec2(s.x, s.y + 6), IM_COL32(255, 255, 255, 255), 2);
      }
    }
    // The E-stop banner.
    const bool latched = snap_.status && snap_.status->estop_latched;
    const ImVec2 b0(static_cast<float>(vp.x_px), static_cast<float>(vp.y_px));
    if (latched) {
      dl->AddRectFilled(b0, ImVec2(b0.x + static_cast<float>(vp.width_px), b0.y + 36),
                        IM_COL32(230, 0, 0, 255));
      const std::string text =
          "E-STOP LATCHED by " + snap_.status->estop_by + ": " + snap_.status->estop_reason;
      dl->AddText(ImVec2(b0.x + 12, b0.y + 10), IM_COL32(255, 255, 255, 255), text.c_str());
      rects_["estop_banner"] = {b0.x, b0.y, b0.x + static_cast<float>(vp.width_px), b0.y + 36};
    } else {
      rects_.erase("estop_banner");
    }
    // The localisation banner: the rover refuses new approvals until it localises again.
    if (!latched && snap_.status && !snap_.status->localization_ok) {
      dl->AddRectFilled(b0, ImVec2(b0.x + static_cast<float>(vp.width_px), b0.y + 30),
                        IM_COL32(255, 140, 0, 255));
      const std::string text =
          "LOCALISATION: new approvals refused: " + snap_.status->localization_reason;
      dl->AddText(ImVec2(b0.x + 12, b0.y + 8), IM_COL32(0, 0, 0, 255), text.c_str());
      rects_["localization_banner"] = {b0.x, b0.y, b0.x + static_cast<float>(vp.width_px),
                                       b0.y + 30};
    } else {
      rects_.erase("localization_banner");
    }
    if (!snap_.map.mesh) {
      dl->AddText(ImVec2(b0.x + 20, b0.y + 50), IM_COL32(200, 200, 200, 255),
                  "no map yet: connect to a rover or load a mesh from an archive");
    } else {
      char legend[160];
      std::snprintf(legend, sizeof legend, "%s: %.3g .. %.3g%s  (%lld faces, %s)",
                    ToString(static_cast<ShadeMode>(shade_mode_)), shading_.min_value,
                    shading_.max_value, shade_mode_ == 0 ? " rad" : (shade_mode_ == 1 ? " m" : ""),
                    static_cast<long long>(faces_), snap_.map.origin.c_str());
      dl->AddText(ImVec2(b0.x + 10, b0.y + static_cast<float>(vp.height_px) - 22),
                  IM_COL32(230, 230, 230, 255), legend);
    }
    dl->PopClipRect();
  }

  // The current plan beside the earlier ones (grey in the 3-D view): cost profile, length, cost,
  // steepest face, driving time at the nominal speed.
  void DrawPlanComparison() {
    if (snap_.previous_plans.empty() || !snap_.plan) return;
    if (!ImGui::BeginTable("compare", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg)) return;
    ImGui::TableSetupColumn("plan");
    ImGui::TableSetupColumn("m");
    ImGui::TableSetupColumn("cost");
    ImGui::TableSetupColumn("slope");
    ImGui::TableSetupColumn("min");
    ImGui::TableHeadersRow();
    auto row = [](const PlanView& p, bool current) {
      double minutes = 0.0;
      for (const auto& s : p.segments) minutes += s.est_time_s / 60.0;
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      const ImVec4 colour = current ? ImVec4(1, 1, 1, 1) : ImVec4(0.7f, 0.7f, 0.7f, 1);
      ImGui::TextColored(colour, "%s%lld", current ? "> " : "  ",
                         static_cast<long long>(p.plan_id));
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", p.cost_profile.c_str());
      ImGui::TableSetColumnIndex(1);
      ImGui::TextColored(colour, "%.1f", p.length_m);
      ImGui::TableSetColumnIndex(2);
      ImGui::TextColored(colour, "%.1f", p.cost);
      ImGui::TableSetColumnIndex(3);
      ImGui::TextColored(colour, "%.1f", p.max_slope_rad * kRadToDeg);
      ImGui::TableSetColumnIndex(4);
      ImGui::TextColored(colour, "%.1f", minutes);
    };
    row(*snap_.plan, true);
    for (const auto& p : snap_.previous_plans) row(p, false);
    ImGui::EndTable();
  }

  void DrawLeftPanel() {
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(kLeftW, static_cast<float>(options_.height_px)));
    ImGui::Begin("Operate", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoTitleBar);
    // The E-stop, always on screen.
    ImGui::PushStyleColor(ImGuiCol_Button, IM_COL32(200, 0, 0, 255));
    ImGui::PushStyleColor(ImGuiCol_ButtonHovered, IM_COL32(240, 30, 30, 255));
    if (ImGui::Button("E-STOP  (Space / Esc)", ImVec2(-1, 44))) {
      model_.EmergencyStop("operator: E-stop button");
    }
    Record("estop");
    ImGui::PopStyleColor(2);
    if (!snap_.estop_result.empty()) ImGui::TextWrapped("%s", snap_.estop_result.c_str());
    if (snap_.status && snap_.status->estop_latched) {
      // Only the lease holder may clear the latch (the rover refuses others, and says so).
      if (ImGui::Button("Clear E-stop (lease holder)", ImVec2(-1, 0))) model_.ClearEmergencyStop();
      Record("clear_estop");
    }

    if (ImGui::BeginTabBar("tabs")) {
      const bool first = !tab_chosen_;
      tab_chosen_ = true;
      const ImGuiTabItemFlags archive_first =
          first && options_.tab == "archive" ? ImGuiTabItemFlags_SetSelected : 0;
      if (ImGui::BeginTabItem("Rover")) {
        Record("tab_rover");
        DrawRoverTab();
        ImGui::EndTabItem();
      } else {
        Record("tab_rover");
      }
      if (ImGui::BeginTabItem("Archive", nullptr, archive_first)) {
        Record("tab_archive");
        DrawArchiveTab();
        ImGui::EndTabItem();
      } else {
        Record("tab_archive");
      }
      ImGui::EndTabBar();
    }
    ImGui::End();
  }

  void DrawRoverTab() {
    Section("Link");
    ImGui::SetNextItemWidth(220);
    ImGui::InputText("##address", address_, sizeof address_);
    ImGui::SameLine();
    if (ImGui::Button("Connect")) model_.Connect(address_);
    Record("connect");
    ImGui::SameLine();
    if (ImGui::Button("Disconnect")) model_.Disconnect();
    const ImVec4 state_colour = snap_.link_state == LinkState::kConnected
                                    ? ImVec4(0.3f, 0.9f, 0.3f, 1)
                                    : ImVec4(1.0f, 0.5f, 0.2f, 1);
    ImGui::TextColored(state_colour, "%s", ToString(snap_.link_state));
    ImGui::SameLine();
    ImGui::Text("rtt %.1f ms  telemetry age %.2f s", snap_.rtt_ms, snap_.telemetry_age_s);
    if (!snap_.link_error.empty()) ImGui::TextWrapped("%s", snap_.link_error.c_str());
    if (snap_.status) {
      const RoverStatusReport& s = *snap_.status;
      const Eigen::Vector3d p = s.T_map_base_estimated.translation();
      ImGui::Text("state %s%s  map v%lld  plan %lld", std::string(ToString(s.state)).c_str(),
                  s.estop_latched ? " (E-STOP)" : "", static_cast<long long>(s.map_version),
                  static_cast<long long>(s.current_plan_id));
      ImGui::Text("pose (%.2f, %.2f, %.2f) m  sigma %.2f m  odo %.1f m", p.x(), p.y(), p.z(),
                  s.position_sigma_m, s.odometer_m);
      ImGui::Text("lease: %s", s.lease_held ? ("held by " + s.lease_holder).c_str() : "free");
      // Who the rover knows this console as: the name on every approval, stop and lease.
      ImGui::TextColored(
          snap_.transport_secure ? ImVec4(0.6f, 0.9f, 0.6f, 1) : ImVec4(1.0f, 0.6f, 0.2f, 1),
          "you: %s (%s)%s", snap_.identity.c_str(), snap_.identity_role.c_str(),
          snap_.transport_secure ? ", mTLS" : ", NO TLS");
      // Localisation health: what the rover's approval policy says (green) or why it refuses.
      std::string axes;
      for (const std::string& a : s.fix_free_axes) axes += (axes.empty() ? "" : ", ") + a;
      if (s.localization_ok) {
        ImGui::TextColored(ImVec4(0.3f, 0.9f, 0.3f, 1),
                           "localisation ok: %.1f m since fix, %.2f m%s", s.distance_since_fix_m,
                           s.fix_position_sigma_m,
                           axes.empty() ? "" : (" (free: " + axes + ")").c_str());
      } else {
        ImGui::PushTextWrapPos(0.0f);
        ImGui::TextColored(ImVec4(1.0f, 0.55f, 0.0f, 1), "localisation: approvals refused: %s",
                           s.localization_reason.c_str());
        ImGui::PopTextWrapPos();
      }
      Record("localization_health");
    }
    if (!snap_.lease_held) {
      if (ImGui::Button("Take lease")) model_.TakeLease();
    } else {
      if (ImGui::Button("Return lease")) model_.ReturnLease();
    }
    Record("lease");
    if (snap_.lease_held) {
      ImGui::SameLine();
      ImGui::Text("ours: epoch %llu, %lld renewals",
                  static_cast<unsigned long long>(snap_.lease_epoch),
                  static_cast<long long>(snap_.lease_renewals));
    }

    Section("Map and goal");
    ImGui::SetNextItemWidth(160);
    const char* modes[] = {"slope", "altitude", "cost", "source scan"};
    ImGui::Combo("shading", &shade_mode_, modes, kShadeModeCount);
    if (snap_.pick) {
      const RayHit& h = *snap_.pick;
      const double z_min = snap_.map.min_m.z();
      const double rate =
          FaceCostRate(snap_.cost_function, snap_.parameters, h.slope_rad, h.point_m.z() - z_min);
      ImGui::Text("pick (%.2f, %.2f, %.2f) m", h.point_m.x(), h.point_m.y(), h.point_m.z());
      ImGui::Text("slope %.1f deg  cost rate %s  scan %d", h.slope_rad * kRadToDeg,
                  rate < 0 ? "impassable" : std::to_string(rate).substr(0, 5).c_str(), h.source);
      if (snap_.previous_pick) {
        ImGui::Text("distance to previous pick %.2f m (horizontal %.2f m)",
                    (h.point_m - snap_.previous_pick->point_m).norm(),
                    (h.point_m - snap_.previous_pick->point_m).head<2>().norm());
      }
      if (ImGui::Button("Set as goal")) model_.SetGoal(h.point_m.head<2>());
      Record("set_goal");
    } else {
      ImGui::TextDisabled("click the map to pick a point");
      rects_.erase("set_goal");
    }
    if (snap_.goal_m) {
      ImGui::SameLine();
      ImGui::Text("goal (%.2f, %.2f) m", snap_.goal_m->x(), snap_.goal_m->y());
    }

    Section("Cost function");
    ImGui::SetNextItemWidth(200);
    if (ImGui::BeginCombo("function", snap_.cost_function.c_str())) {
      for (const auto& f : snap_.cost_functions) {
        if (ImGui::Selectable(f.name.c_str(), f.name == snap_.cost_function)) {
          model_.SelectCostFunction(f.name);
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", f.description.c_str());
      }
      ImGui::EndCombo();
    }
    const CostFunctionInfo* info = nullptr;
    for (const auto& f : snap_.cost_functions) {
      if (f.name == snap_.cost_function) info = &f;
    }
    for (const auto& [name, value] : snap_.parameters) {
      double v = value;
      std::string unit;
      double lo = 0, hi = 0;
      if (info) {
        for (const auto& p : info->parameters) {
          if (p.name == name) {
            unit = p.unit;
            lo = p.min_value;
            hi = p.max_value;
          }
        }
      }
      const std::string label = name + " [" + unit + "]";
      ImGui::SetNextItemWidth(120);
      if (ImGui::InputDouble(label.c_str(), &v, 0.0, 0.0, "%.3g",
                             ImGuiInputTextFlags_EnterReturnsTrue)) {
        model_.SetParameter(name, hi > lo ? std::clamp(v, lo, hi) : v);
      }
    }
    const bool busy = !snap_.busy.empty();
    if (busy) ImGui::BeginDisabled();
    if (ImGui::Button(busy ? snap_.busy.c_str() : "Plan to goal", ImVec2(200, 0))) {
      model_.RequestPlan();
    }
    Record("plan");
    if (busy) ImGui::EndDisabled();

    if (snap_.plan) {
      const PlanView& p = *snap_.plan;
      ImGui::Text("plan %lld: %.1f m, cost %.1f, max slope %.1f deg, %.2f s",
                  static_cast<long long>(p.plan_id), p.length_m, p.cost,
                  p.max_slope_rad * kRadToDeg, p.compute_s);
      DrawPlanComparison();
      if (ImGui::BeginTable(
              "segments", 6,
              ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY,
              ImVec2(0, 190))) {
        ImGui::TableSetupColumn("#");
        ImGui::TableSetupColumn("state", ImGuiTableColumnFlags_WidthFixed, 70);
        ImGui::TableSetupColumn("m");
        ImGui::TableSetupColumn("slope");
        ImGui::TableSetupColumn("min");
        ImGui::TableSetupColumn("act", ImGuiTableColumnFlags_WidthFixed, 130);
        ImGui::TableHeadersRow();
        const Time now = Now();
        for (const auto& row : p.segments) {
          ImGui::TableNextRow();
          ImGui::PushID(row.index);
          ImGui::TableSetColumnIndex(0);
          ImGui::Text("%d", row.index);
          ImGui::TableSetColumnIndex(1);
          const ImU32 c = SegmentColour(row.state);
          ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(c), "%s", row.state.c_str());
          if (ImGui::IsItemHovered()) {
            const double expires_s = ToSeconds(row.expires_at - now);
            ImGui::SetTooltip("cost %.2f\n%s%s\nexpires in %s\n%s", row.cost,
                              row.decided_by.empty() ? "" : "by ", row.decided_by.c_str(),
                              row.state == "approved" ? FormatTime(expires_s).c_str() : "-",
                              row.outcome.c_str());
          }
          ImGui::TableSetColumnIndex(2);
          if (row.state == "executing") {
            ImGui::Text("%.1f/%.1f", row.progress_m, row.length_m);
          } else {
            ImGui::Text("%.1f", row.length_m);
          }
          ImGui::TableSetColumnIndex(3);
          ImGui::Text("%.1f", row.max_slope_rad * kRadToDeg);
          ImGui::TableSetColumnIndex(4);
          ImGui::Text("%.1f", row.est_time_s / 60.0);
          ImGui::TableSetColumnIndex(5);
          if (ImGui::SmallButton("ok")) model_.Approve(row.index);
          Record("approve_" + std::to_string(row.index));
          ImGui::SameLine();
          if (ImGui::SmallButton("no")) model_.Reject(row.index, reject_reason_);
          Record("reject_" + std::to_string(row.index));
          ImGui::SameLine();
          if (ImGui::SmallButton("drive")) model_.Execute(row.index);
          Record("execute_" + std::to_string(row.index));
          ImGui::PopID();
        }
        ImGui::EndTable();
      }
      ImGui::SetNextItemWidth(250);
      ImGui::InputText("reject reason", reject_reason_, sizeof reject_reason_);
    }
    if (!snap_.refusals.empty()) {
      Section("Refusals");
      const size_t n = snap_.refusals.size();
      for (size_t i = n > 4 ? n - 4 : 0; i < n; ++i) {
        ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s: %s", snap_.refusals[i].action.c_str(),
                           snap_.refusals[i].reason.c_str());
      }
    }
  }

  void DrawArchiveTab() {
    ImGui::SetNextItemWidth(280);
    ImGui::InputText("##archive", archive_path_, sizeof archive_path_);
    ImGui::SameLine();
    if (ImGui::Button("Open")) model_.OpenArchive(archive_path_);
    const ArchiveBrowser& a = snap_.archive;
    if (a.loading) ImGui::TextDisabled("reading...");
    if (!a.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", a.error.c_str());
    if (!a.listing) return;
    const ArchiveListing& l = *a.listing;
    ImGui::Text("schema v%d: %zu scans (%lld points), %zu missions", l.schema_version,
                l.scans.size(), static_cast<long long>(l.total_points), l.missions.size());
    ImGui::Text("%lld meshes, %lld plans, %lld telemetry, %lld events",
                static_cast<long long>(l.meshes), static_cast<long long>(l.plans),
                static_cast<long long>(l.telemetry), static_cast<long long>(l.events));
    Section("Missions");
    for (const auto& m : l.missions) {
      char label[200];
      std::snprintf(label, sizeof label, "%lld %s: %lld scans, %lld plans, %.1f m##m%lld",
                    static_cast<long long>(m.mission.id), m.mission.name.c_str(),
                    static_cast<long long>(m.scans), static_cast<long long>(m.plans),
                    m.distance_driven_m, static_cast<long long>(m.mission.id));
      if (ImGui::Selectable(label, a.mission_id == m.mission.id)) {
        model_.SelectArchiveMission(m.mission.id);
        replay_index_ = -1;
      }
      Record("mission_" + std::to_string(m.mission.id));
    }
    if (a.mission_id < 0) return;
    Section("Meshes");
    for (const auto& m : a.meshes) {
      ImGui::PushID(static_cast<int>(m.record.id));
      ImGui::Text("mesh %lld: %lld faces (%s)", static_cast<long long>(m.record.id),
                  static_cast<long long>(m.faces), m.record.frame.c_str());
      ImGui::SameLine();
      if (ImGui::SmallButton("load")) model_.LoadArchiveMesh(m.record.id);
      Record("load_mesh_" + std::to_string(m.record.id));
      ImGui::PopID();
    }
    Section("Plans and approvals");
    for (const auto& p : a.plans) {
      ImGui::Text("plan %lld: %s, %.1f m, cost %.1f", static_cast<long long>(p.id),
                  p.cost_function.c_str(), p.length_m, p.cost);
    }
    for (const auto& ap : a.approvals) {
      ImGui::Text("  plan %lld seg %d: %s by %s %s", static_cast<long long>(ap.plan_id),
                  ap.segment_index,
                  ap.decision == db::Decision::kApproved ? "approved" : "rejected",
                  ap.operator_name.c_str(), ap.reason.c_str());
    }
    if (!a.replay_path.empty()) {
      Section("Replay");
      if (replay_index_ < 0) replay_index_ = 0;
      ImGui::SetNextItemWidth(300);
      ImGui::SliderInt("sample", &replay_index_, 0, static_cast<int>(a.replay_path.size()) - 1);
      Record("replay");
    }
  }

  void DrawBottomPanel() {
    const float y0 = static_cast<float>(options_.height_px) - kBottomH;
    ImGui::SetNextWindowPos(ImVec2(kLeftW, y0));
    ImGui::SetNextWindowSize(ImVec2(static_cast<float>(options_.width_px) - kLeftW, kBottomH));
    ImGui::Begin("Telemetry", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoTitleBar);
    const float charts_w = 640.0f;
    ImGui::BeginChild("charts", ImVec2(charts_w, 0));
    bool paused = snap_.telemetry_paused;
    if (ImGui::Checkbox("pause", &paused)) model_.SetTelemetryPaused(paused);
    ImGui::SameLine();
    float window = static_cast<float>(snap_.telemetry_window_s);
    ImGui::SetNextItemWidth(160);
    if (ImGui::SliderFloat("window [s]", &window, 5.0f, 600.0f, "%.0f")) {
      model_.SetTelemetryWindow(window);
    }
    ImGui::SameLine();
    ImGui::Text("%zu shown / %zu kept", snap_.telemetry.size(), snap_.telemetry_stored);
    const double t1 =
        snap_.telemetry_paused && !snap_.telemetry.empty() ? snap_.telemetry.back().t_s : snap_.t_s;
    const double t0 = t1 - snap_.telemetry_window_s;
    const ImU32 est = IM_COL32(80, 200, 255, 255), tru = IM_COL32(255, 200, 60, 255);
    std::vector<TelemetrySample> s = snap_.telemetry;
    for (auto& x : s) {
      // Derived series kept in spare members: the estimate's error against the truth.
      x.true_yaw_rad = x.has_truth ? x.true_yaw_rad * kRadToDeg : x.rpy_rad.z() * kRadToDeg;
      x.alpha_rad = x.alpha_rad * kRadToDeg;
    }
    std::vector<TelemetrySample> pos = s;
    for (auto& x : pos) {
      x.v_mps = x.position_m.x();
      x.omega_radps = x.position_m.y();
      x.cross_track_m = x.has_truth ? x.true_position_m.x() : x.position_m.x();
      x.sigma_m = x.has_truth ? x.true_position_m.y() : x.position_m.y();
      x.rover_t_s = x.rpy_rad.z() * kRadToDeg;
    }
    const ImVec2 size(charts_w / 2 - 8, 62);
    StripChart("speed [m/s]", s, t0, t1, {{est, &TelemetrySample::v_mps}}, size);
    ImGui::SameLine();
    StripChart("cross-track [m]", s, t0, t1, {{est, &TelemetrySample::cross_track_m}}, size);
    StripChart("x [m] est/true", pos, t0, t1,
               {{est, &TelemetrySample::v_mps}, {tru, &TelemetrySample::cross_track_m}}, size);
    ImGui::SameLine();
    StripChart("y [m] est/true", pos, t0, t1,
               {{est, &TelemetrySample::omega_radps}, {tru, &TelemetrySample::sigma_m}}, size);
    StripChart("yaw [deg] est/true", pos, t0, t1,
               {{est, &TelemetrySample::rover_t_s}, {tru, &TelemetrySample::true_yaw_rad}}, size);
    ImGui::SameLine();
    StripChart("heading error alpha [deg]", s, t0, t1, {{est, &TelemetrySample::alpha_rad}}, size);
    ImGui::EndChild();
    ImGui::SameLine();
    ImGui::BeginChild("log");
    ImGui::Text("Event log: %lld unacknowledged alarms",
                static_cast<long long>(snap_.unacknowledged_alarms));
    ImGui::SameLine();
    if (ImGui::SmallButton("Acknowledge")) model_.AcknowledgeAlarms();
    Record("acknowledge");
    ImGui::BeginChild("entries", ImVec2(0, 0), true);
    for (const auto& e : snap_.events) {
      ImVec4 c(0.8f, 0.8f, 0.8f, 1);
      if (e.severity == Severity::kWarning) c = ImVec4(1, 0.75f, 0.3f, 1);
      if (e.severity == Severity::kAlarm)
        c = e.acknowledged ? ImVec4(0.9f, 0.5f, 0.5f, 1) : ImVec4(1, 0.15f, 0.15f, 1);
      ImGui::TextColored(c, "%s %s %-7s %s", FormatTime(e.t_s).c_str(),
                         e.severity == Severity::kAlarm && !e.acknowledged ? "!" : " ",
                         e.source.c_str(), e.text.c_str());
    }
    if (snap_.events.size() != shown_events_) {
      ImGui::SetScrollHereY(1.0f);
      shown_events_ = snap_.events.size();
    }
    ImGui::EndChild();
    ImGui::EndChild();
    ImGui::End();
  }

  // The layout file for tests: widgets, view, camera, pick; rewritten when it changes.
  void WriteLayout() {
    if (options_.layout_json.empty()) return;
    std::ostringstream js;
    js.precision(17);
    const Viewport vp = View();
    js << "{\"view\":[" << vp.x_px << "," << vp.y_px << "," << vp.width_px << "," << vp.height_px
       << "],\"camera\":{\"target_m\":[" << camera_.target_m.x() << "," << camera_.target_m.y()
       << "," << camera_.target_m.z() << "],\"yaw_rad\":" << camera_.yaw_rad
       << ",\"pitch_rad\":" << camera_.pitch_rad << ",\"distance_m\":" << camera_.distance_m
       << ",\"fov_y_rad\":" << camera_.fov_y_rad << ",\"near_m\":" << camera_.near_m
       << ",\"far_m\":" << camera_.far_m << "},\"map_generation\":" << uploaded_generation_
       << ",\"mesh_uploads\":" << renderer_.mesh_uploads << ",\"widgets\":{";
    bool first = true;
    for (const auto& [name, r] : rects_) {
      js << (first ? "" : ",") << "\"" << name << "\":[" << r[0] << "," << r[1] << "," << r[2]
         << "," << r[3] << "]";
      first = false;
    }
    js << "}";
    if (snap_.pick) {
      js << ",\"pick_m\":[" << snap_.pick->point_m.x() << "," << snap_.pick->point_m.y() << ","
         << snap_.pick->point_m.z() << "]";
    }
    if (snap_.goal_m) js << ",\"goal_m\":[" << snap_.goal_m->x() << "," << snap_.goal_m->y() << "]";
    js << "}\n";
    if (js.str() == written_layout_) return;
    written_layout_ = js.str();
    const std::string tmp = options_.layout_json + ".tmp";
    {
      std::ofstream out(tmp);
      out << written_layout_;
    }
    std::filesystem::rename(tmp, options_.layout_json);
  }

  const ConsoleWindowOptions& options_;
  ConsoleModel& model_;
  GLFWwindow* window_ = nullptr;
  MeshRenderer renderer_, preview_renderer_;  // the full map; its coarse copy for motion
  bool has_preview_ = false;
  static constexpr double kRestS = 0.15;  // the camera rests after this long without motion
  std::chrono::steady_clock::time_point last_motion_{};
  int64_t preview_renders_ = 0;
  OrbitCamera camera_;
  ConsoleSnapshot snap_;
  Eigen::Vector3d origin_m_ = Eigen::Vector3d::Zero();
  int64_t uploaded_generation_ = 0, faces_ = 0;
  std::string uploaded_origin_, shaded_key_, preview_shaded_key_;
  FaceShading shading_;
  int shade_mode_ = 0;
  bool drag_started_in_view_[3] = {false, false, false};
  char address_[256] = {};
  char archive_path_[512] = {};
  char reject_reason_[256] = {};
  int replay_index_ = -1;
  size_t shown_events_ = 0;
  bool shot_requested_ = false, estop_key_ = false, tab_chosen_ = false;
  GLuint fbo_ = 0, fbo_colour_ = 0, fbo_depth_ = 0;
  std::string rendered_key_;

  int64_t map_renders_ = 0;  // offscreen map renders (on a mesh, colour or camera change)
  int shots_ = 0;
  std::map<std::string, std::array<float, 4>> rects_;
  std::string written_layout_;
};

}  // namespace

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(p / 100.0 * static_cast<double>(values.size()));
  const size_t i = static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(values.size())));
  return values[i - 1];
}

Result<FrameStats> RunConsoleWindow(const ConsoleWindowOptions& options, ConsoleModel& model) {
  ConsoleWindow window(options, model);
  auto stats = window.Run();
  if (stats.ok() && !options.frame_stats_json.empty()) {
    const FrameStats& s = stats.value();
    std::ofstream out(options.frame_stats_json);
    out << "{\"frames\":" << s.frames << ",\"p50_ms\":" << Percentile(s.frame_ms, 50)
        << ",\"p90_ms\":" << Percentile(s.frame_ms, 90)
        << ",\"p99_ms\":" << Percentile(s.frame_ms, 99) << ",\"mesh_uploads\":" << s.mesh_uploads
        << ",\"preview_uploads\":" << s.preview_uploads
        << ",\"preview_renders\":" << s.preview_renders
        << ",\"colour_uploads\":" << s.colour_uploads << ",\"map_renders\":" << s.map_renders
        << ",\"max_faces\":" << s.max_faces << "}\n";
  }
  return stats;
}

}  // namespace terramesh::ground
