// ground_app: the ground side. With a subcommand, the headless mode (docs/operator-guide.md);
// with none, the operator console (ground_app/ui, docs/operator-guide.md "The console").
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include <CLI/CLI.hpp>

#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/link_options.hpp"
#ifdef TERRAMESH_HAS_GUI
#include "ground_app/link/rover_link.hpp"
#include "ground_app/ui/console_window.hpp"
#endif

int main(int argc, char** argv) {
  using terramesh::ground::ExitCode;
  CLI::App app{"Terramesh ground app: the operator console (no subcommand) or headless commands"};
  app.require_subcommand(0, 1);
#ifdef TERRAMESH_HAS_GUI
  terramesh::ground::ConsoleWindowOptions console;
  app.add_option("--server", console.server, "console: connect to this rover server (HOST:PORT)");
  app.add_option("--archive", console.archive, "console: open this archive (FILE.db)");
  app.add_option("--screenshot", console.screenshot_path,
                 "console: render --frames frames (once the map is in), write this PNG, exit");
  app.add_option("--frames", console.frames, "console: frames to render before --screenshot");
  app.add_option("--layout-json", console.layout_json,
                 "console (tests, docs): keep the widgets' pixel rectangles and the camera here");
  app.add_option("--shot-dir", console.shot_dir, "console: F12 saves shot-N.png here");
  app.add_option("--frame-stats", console.frame_stats_json,
                 "console: write the frame-time distribution (JSON) here at exit");
  app.add_option("--tab", console.tab, "console: the left panel's tab at start")
      ->check(CLI::IsMember({"rover", "archive"}));
  app.add_flag("!--no-vsync", console.vsync, "console: do not wait for the display's refresh");
  terramesh::ground::LinkCredentialFlags link_flags;
  terramesh::ground::AddLinkCredentialOptions(&app, link_flags);
#endif
  terramesh::ground::CommandContext ctx;
  ctx.out = &std::cout;
  ctx.err = &std::cerr;
  ctx.err_is_terminal = isatty(STDERR_FILENO) == 1;
  terramesh::ground::AddAllCommands(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(ExitCode::kBadInput);
  }
  if (app.get_subcommands().empty()) {
#ifdef TERRAMESH_HAS_GUI
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((display == nullptr || *display == '\0') && (wayland == nullptr || *wayland == '\0')) {
      std::cerr << "ground_app: the operator console needs a display (DISPLAY is "
                   "unset; under CI use xvfb-run -a); or use a subcommand.\n\n"
                << app.help();
      return static_cast<int>(ExitCode::kBadInput);
    }
    auto credentials = terramesh::ground::ResolveLinkCredentials(link_flags);
    if (!credentials.ok()) {
      std::cerr << "ground_app: " << credentials.error().message << "\n";
      return static_cast<int>(ExitCode::kBadInput);
    }
    terramesh::ground::GrpcLinkOptions link_options;
    link_options.credentials = *credentials;
    terramesh::ground::ConsoleConfig config;
    terramesh::ground::ConsoleModel model(config, [link_options](const std::string& address) {
      return terramesh::ground::ConnectGrpc(address, link_options);
    });
    auto ran = terramesh::ground::RunConsoleWindow(console, model);
    if (!ran.ok()) {
      std::cerr << "ground_app: " << ran.error().ToString() << "\n";
      return static_cast<int>(ExitCode::kFailure);
    }
    return 0;
#else
    std::cerr << "ground_app: built without the console (TERRAMESH_BUILD_GUI=OFF); use a "
                 "subcommand.\n\n"
              << app.help();
    return static_cast<int>(ExitCode::kBadInput);
#endif
  }
  return static_cast<int>(ctx.exit_code);
}
