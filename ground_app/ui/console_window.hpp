// The operator console's window (docs/operator-guide.md, "The console"): GLFW + OpenGL 3.3
// core + Dear ImGui drawing a ConsoleModel's snapshot each frame and calling its commands. Drawing
// only: no gRPC, SQLite or algorithm code here (the model runs those off this thread).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "ground_app/console/console_model.hpp"

namespace terramesh::ground {

struct ConsoleWindowOptions {
  std::string server;   // connect at start ("" : type it in)
  std::string archive;  // open at start
  // Render `frames` frames (counted once the map is in, or after ready_timeout_s), write the
  // window's pixels to this PNG and exit.
  std::string screenshot_path;
  int frames = 0;
  double ready_timeout_s = 20.0;
  // For tests and docs: a JSON file of the widgets' pixel rectangles, the 3-D view's rectangle
  // and its camera, rewritten when any of them changes; F12 saves a PNG into shot_dir.
  std::string layout_json;
  std::string shot_dir;
  std::string frame_stats_json;  // frame-time distribution and upload counts, written at exit
  int width_px = 1600, height_px = 900;  // fixed: the layout is deterministic
  std::string tab = "rover";             // the left panel's tab at start: "rover" or "archive"
  bool vsync = true;
  double spin_rad_per_frame = 0.0;  // benchmarks: turn the camera every frame (the worst case)
  std::string title = "Terramesh console";
};

struct FrameStats {
  std::vector<double> frame_ms;  // wall time between successive frame starts
  int64_t mesh_uploads = 0;      // map vertex buffer uploads (once per map change)
  int64_t colour_uploads = 0;    // colour buffer uploads (map change or shading change)
  int64_t map_renders = 0;       // offscreen map renders (mesh, colour or camera change)
  // The coarse copy drawn while the camera moves (MapView::preview_mesh): uploaded with the mesh
  // (once per map change; 0 when the map is small enough to be its own preview).
  int64_t preview_uploads = 0;
  int64_t preview_colour_uploads = 0;
  int64_t preview_renders = 0;   // of map_renders, those that drew the preview
  int64_t preview_faces = 0;     // of the last preview uploaded
  double preview_make_ms = 0.0;  // the model's time to make the last preview (worker thread)
  int64_t frames = 0;
  int64_t max_faces = 0;  // the largest map drawn
};

// Opens the window and runs the frame loop until it is closed (or the screenshot is written).
Result<FrameStats> RunConsoleWindow(const ConsoleWindowOptions& options, ConsoleModel& model);

// p in [0, 100] of the values (nearest rank); 0 when empty.
double Percentile(std::vector<double> values, double p);

}  // namespace terramesh::ground
