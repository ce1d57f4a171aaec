// The console in a real window (Xvfb, Mesa) driven by real input (xdotool) against a real
// rover_server: connect, take the lease, click the map to pick the goal, plan, approve the first
// segment, drive it, E-stop. Each step is checked through the server (the lease holder, the plan
// it received, the approval, the stop) and through screenshots the console saves (the approved
// segment's colour where the plan's waypoints project with the console's camera; the E-stop
// banner).
#include <signal.h>
#include <stb_image.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ground_app/console/mesh_picker.hpp"
#include "ground_app/console/orbit_camera.hpp"
#include "ground_app/link/rover_link.hpp"
#include "ground_app/model/certificates.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/rover_client.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

using nlohmann::json;

bool PollUntil(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return pred();
}

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  std::array<int, 3> At(int x, int y) const {
    const size_t i =
        (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

std::optional<Image> ReadPng(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
  if (data == nullptr) return std::nullopt;
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.assign(data, data + static_cast<size_t>(w) * static_cast<size_t>(h) * 3);
  stbi_image_free(data);
  return img;
}

// Is a pixel within `radius` of (x, y) within `tol` of the colour?
bool ColourNear(const Image& img, double x, double y, std::array<int, 3> colour, int radius,
                int tol) {
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const int px = static_cast<int>(std::lround(x)) + dx,
                py = static_cast<int>(std::lround(y)) + dy;
      if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
      const auto c = img.At(px, py);
      if (std::abs(c[0] - colour[0]) <= tol && std::abs(c[1] - colour[1]) <= tol &&
          std::abs(c[2] - colour[2]) <= tol) {
        return true;
      }
    }
  }
  return false;
}

class ConsoleWindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Both are in the Makefile's DEPS (make deps).
    ASSERT_EQ(
        test::Run({"/bin/sh", "-c", "command -v xvfb-run && command -v xdotool"}, 10).exit_code, 0)
        << "xvfb-run or xdotool is not installed (make deps)";
    dir_ = test::TempDir("ui_window_test");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ / "shots");
    // The console over mTLS as the operator ui-test; the test watches as an observer.
    certs_ = dir_ / "certs";
    ground::CertsInitOptions team;
    team.dir = certs_.string();
    team.operators = {"ui-test"};
    team.observers = {"watcher"};
    auto written = ground::InitCertificates(team);
    ASSERT_TRUE(written.ok()) << written.error().ToString();
    std::string error;
    // The rover refuses new approvals 5 m after its last fix: the console shows why.
    const std::string config = (dir_ / "rover.yaml").string();
    std::ofstream(config) << "health_policy:\n  max_distance_since_fix_m: 5\n";
    address_ = test::StartRoverServer(server_,
                                      {"--seed", "7", "--start-pose", "15,15,69", "--tls-dir",
                                       certs_.string(), "--config", config},
                                      (dir_ / "server.err").string(), &error);
    ASSERT_FALSE(address_.empty()) << error;
    layout_ = (dir_ / "layout.json").string();
    const std::string app = (test::BinDir() / "ground_app").string();
    const std::string script = "echo \"display $DISPLAY\"; echo \"pid $$\"; exec '" + app +
                               "' --server " + address_ + " --layout-json '" + layout_ +
                               "' --shot-dir '" + (dir_ / "shots").string() + "' --tls-dir '" +
                               certs_.string() + "' --identity ui-test";
    ASSERT_TRUE(console_.Start(
        {"/usr/bin/xvfb-run", "-a", "-s", "-screen 0 1600x900x24 -ac", "/bin/sh", "-c", script},
        (dir_ / "console.err").string(), &error))
        << error;
    for (int i = 0; i < 4 && (display_.empty() || pid_ <= 0); ++i) {
      auto line = console_.ReadLine(60.0);
      ASSERT_TRUE(line.has_value()) << test::ReadFile((dir_ / "console.err").string());
      if (line->rfind("display ", 0) == 0) display_ = line->substr(8);
      if (line->rfind("pid ", 0) == 0) pid_ = std::stoi(line->substr(4));
    }
    ASSERT_FALSE(display_.empty());
    auto found = X({"search", "--sync", "--name", "Terramesh console"}, 60.0);
    ASSERT_EQ(found.exit_code, 0) << found.err;
    window_ = found.out.substr(0, found.out.find('\n'));
  }

  void TearDown() override {
    if (pid_ > 0) kill(pid_, SIGTERM);
    if (console_.running()) console_.Wait(20.0);
    if (server_.running()) {
      server_.Signal(SIGTERM);
      server_.Wait(20.0);
    }
  }

  test::RunResult X(std::vector<std::string> args, double timeout_s = 20.0) {
    const std::vector<std::string> prefix = {"/usr/bin/env", "DISPLAY=" + display_, "xdotool"};
    args.insert(args.begin(), prefix.begin(), prefix.end());
    return test::Run(args, timeout_s);
  }

  json Layout() {
    std::ifstream in(layout_);
    if (!in) return json::object();
    try {
      return json::parse(in);
    } catch (const json::exception&) {
      return json::object();
    }
  }

  // Waits for the widget in the layout file; its centre.
  std::optional<std::pair<double, double>> Widget(const std::string& name,
                                                  double timeout_s = 30.0) {
    json widget;
    PollUntil(
        [&] {
          json l = Layout();
          if (!l.contains("widgets") || !l["widgets"].contains(name)) return false;
          widget = l["widgets"][name];
          return true;
        },
        timeout_s);
    if (widget.is_null()) return std::nullopt;
    return std::make_pair(0.5 * (widget[0].get<double>() + widget[2].get<double>()),
                          0.5 * (widget[1].get<double>() + widget[3].get<double>()));
  }

  // Hovers, then clicks (some ImGui items need the mouse over them the frame before the press).
  void Click(double x, double y) {
    auto r = X({"mousemove", "--window", window_, std::to_string(static_cast<int>(x)),
                std::to_string(static_cast<int>(y)), "sleep", "0.3", "click", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  void ClickWidget(const std::string& name) {
    auto c = Widget(name);
    ASSERT_TRUE(c.has_value()) << "no widget " << name << " in " << Layout().dump();
    Click(c->first, c->second);
  }

  // F12: the console saves what it shows; the PNG's path.
  std::string Screenshot() {
    X({"windowfocus", window_});
    auto r = X({"mousemove", "--window", window_, "1000", "300", "key", "F12"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    for (int i = 0; i < 20; ++i) {
      auto line = console_.ReadLine(30.0);
      if (!line) break;
      if (line->rfind("screenshot ", 0) == 0) return line->substr(11);
    }
    return "";
  }

  ground::OrbitCamera Camera(ground::Viewport* vp) {
    json l = Layout();
    ground::OrbitCamera c;
    const json& j = l["camera"];
    c.target_m = Eigen::Vector3d(j["target_m"][0].get<double>(), j["target_m"][1].get<double>(),
                                 j["target_m"][2].get<double>());
    c.yaw_rad = j["yaw_rad"];
    c.pitch_rad = j["pitch_rad"];
    c.distance_m = j["distance_m"];
    c.fov_y_rad = j["fov_y_rad"];
    c.near_m = j["near_m"];
    c.far_m = j["far_m"];
    *vp = {l["view"][0].get<double>(), l["view"][1].get<double>(), l["view"][2].get<double>(),
           l["view"][3].get<double>()};
    return c;
  }

  // The observer's view of the rover (mTLS, certificate "watcher").
  Result<std::unique_ptr<ground::RoverLink>> ObserverLink() const {
    ground::GrpcLinkOptions o;
    o.credentials.tls_dir = certs_.string();
    o.credentials.identity = "watcher";
    return ground::ConnectGrpc(address_, o);
  }
  std::shared_ptr<grpc::ChannelCredentials> ObserverCredentials() const {
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = test::ReadFile((certs_ / "ca.pem").string());
    o.pem_cert_chain = test::ReadFile((certs_ / "watcher.pem").string());
    o.pem_private_key = test::ReadFile((certs_ / "watcher.key").string());
    return grpc::SslCredentials(o);
  }

  std::filesystem::path dir_, certs_;
  test::ChildProcess server_, console_;
  std::string address_, layout_, display_, window_;
  int pid_ = -1;
};

TEST_F(ConsoleWindowTest, OperatorDrivesASegmentAndStopsTheRover) {
  auto link = ObserverLink();
  ASSERT_TRUE(link.ok()) << link.error().ToString();
  test::RoverClient client(address_, ObserverCredentials());

  // Connected at start (--server) and the map drawn: the layout names the map's upload.
  ASSERT_TRUE(PollUntil([&] { return Layout().value("map_generation", 0) >= 1; }, 60.0))
      << Layout().dump();
  EXPECT_EQ(Layout().value("mesh_uploads", 0), 1);

  // Take the lease.
  ClickWidget("lease");
  ASSERT_TRUE(PollUntil(
      [&] {
        auto s = link.value()->GetStatus();
        return s.ok() && s.value().lease_held && s.value().lease_holder == "ui-test";
      },
      30.0));

  // Click the map where the goal (40, 45) appears, at its height on the rover's map.
  auto map = link.value()->GetMesh(0);
  ASSERT_TRUE(map.ok()) << map.error().ToString();
  ground::Ray down;
  down.origin = {40.0, 45.0, 1000.0};
  down.direction = {0, 0, -1};
  auto ground_hit = ground::PickMesh(map.value().mesh, down);
  ASSERT_TRUE(ground_hit.has_value());
  ground::Viewport vp;
  ground::OrbitCamera camera = Camera(&vp);
  const Eigen::Vector3d px = camera.Project(ground_hit->point_m, vp);
  Click(px.x(), px.y());
  ASSERT_TRUE(PollUntil([&] { return Layout().contains("pick_m"); }, 20.0));
  const json pick = Layout()["pick_m"];
  // One pixel spans ~2 d tan(fov / 2) / height metres at the target's depth.
  const double m_per_px = 2.0 * camera.distance_m * std::tan(0.5 * camera.fov_y_rad) / vp.height_px;
  EXPECT_NEAR(pick[0].get<double>(), 40.0, 3.0 * m_per_px);
  EXPECT_NEAR(pick[1].get<double>(), 45.0, 3.0 * m_per_px);

  ClickWidget("set_goal");
  ASSERT_TRUE(PollUntil([&] { return Layout().contains("goal_m"); }, 20.0));
  ClickWidget("plan");

  // The server received the plan to the picked goal.
  v1::Plan plan;
  ASSERT_TRUE(PollUntil(
      [&] {
        grpc::ClientContext ctx;
        v1::GetPlanRequest req;
        return client.planning->GetPlan(&ctx, req, &plan).ok() && plan.plan_id() > 0;
      },
      60.0));
  EXPECT_NEAR(plan.goal_m().x(), pick[0].get<double>(), 0.5);
  EXPECT_NEAR(plan.goal_m().y(), pick[1].get<double>(), 0.5);
  ASSERT_GE(plan.segments_size(), 1);
  const int first = plan.segments(0).index();

  // Approve the first segment: the server has the operator's approval.
  ClickWidget("approve_" + std::to_string(first));
  const auto get_plan = [&] {
    grpc::ClientContext ctx;
    v1::GetPlanRequest req;
    req.set_plan_id(plan.plan_id());
    return client.planning->GetPlan(&ctx, req, &plan).ok();
  };
  ASSERT_TRUE(PollUntil(
      [&] { return get_plan() && plan.segments(0).status() == v1::SEGMENT_STATUS_APPROVED; },
      30.0));
  EXPECT_EQ(plan.segments(0).approval().operator_name(), "ui-test");

  // The screenshot shows the approved segment (cyan) where its waypoints project.
  camera = Camera(&vp);
  {
    const std::string shot = Screenshot();
    auto img = ReadPng(shot);
    ASSERT_TRUE(img.has_value()) << shot;
    int samples = 0, found = 0;
    const auto& wps = plan.segments(0).waypoints();
    for (int i = 0; i + 1 < wps.size(); ++i) {
      for (double f : {0.25, 0.5, 0.75}) {
        const Eigen::Vector3d a(wps[i].x(), wps[i].y(), wps[i].z());
        const Eigen::Vector3d b(wps[i + 1].x(), wps[i + 1].y(), wps[i + 1].z());
        const Eigen::Vector3d p = camera.Project(a + f * (b - a), vp);
        ++samples;
        found += ColourNear(*img, p.x(), p.y(), {0, 220, 255}, 2, 40) ? 1 : 0;
      }
    }
    EXPECT_GE(samples, 3);
    EXPECT_GE(found, samples * 8 / 10) << found << " of " << samples << " in " << shot;
    // And not in the middle of the map away from the path (a control: the test can fail).
    const Eigen::Vector3d off = camera.Project({90.0, 20.0, ground_hit->point_m.z()}, vp);
    EXPECT_FALSE(ColourNear(*img, off.x(), off.y(), {0, 220, 255}, 2, 40));
  }

  // Drive it: the rover reaches the segment's end.
  ClickWidget("execute_" + std::to_string(first));
  ASSERT_TRUE(PollUntil(
      [&] { return get_plan() && plan.segments(0).status() == v1::SEGMENT_STATUS_DONE; }, 60.0))
      << plan.segments(0).status();
  auto status = link.value()->GetStatus();
  ASSERT_TRUE(status.ok());
  EXPECT_GT(status.value().odometer_m, 0.5 * plan.segments(0).length_m());

  // More than 5 m driven since the last fix: the rover refuses new approvals, and the console's
  // status line and the banner over the map say why, in amber.
  EXPECT_FALSE(status.value().localization_ok);
  EXPECT_NE(status.value().localization_reason.find("max_distance_since_fix_m 5.0 m"),
            std::string::npos)
      << status.value().localization_reason;
  ASSERT_TRUE(Widget("localization_banner", 20.0).has_value());
  ASSERT_TRUE(Widget("localization_health", 20.0).has_value());
  {
    const std::string shot = Screenshot();
    auto img = ReadPng(shot);
    ASSERT_TRUE(img.has_value()) << shot;
    const json banner = Layout()["widgets"]["localization_banner"];
    EXPECT_TRUE(ColourNear(*img, banner[0].get<double>() + 4, banner[1].get<double>() + 4,
                           {255, 140, 0}, 1, 10));
  }

  // E-stop on its key: latched on the rover, by the console's operator; the banner shows it.
  X({"windowfocus", window_});
  auto key = X({"mousemove", "--window", window_, "1000", "300", "key", "space"});
  ASSERT_EQ(key.exit_code, 0) << key.err;
  ASSERT_TRUE(PollUntil(
      [&] {
        auto s = link.value()->GetStatus();
        return s.ok() && s.value().estop_latched;
      },
      30.0));
  status = link.value()->GetStatus();
  EXPECT_EQ(status.value().estop_by, "ui-test");
  ASSERT_TRUE(Widget("estop_banner", 20.0).has_value());
  {
    const std::string shot = Screenshot();
    auto img = ReadPng(shot);
    ASSERT_TRUE(img.has_value()) << shot;
    const json banner = Layout()["widgets"]["estop_banner"];
    EXPECT_TRUE(ColourNear(*img, banner[0].get<double>() + 4, banner[1].get<double>() + 4,
                           {230, 0, 0}, 1, 10));
  }

  // The lease holder clears the latch from the console: the rover leaves E_STOPPED and the
  // banner goes.
  ClickWidget("clear_estop");
  ASSERT_TRUE(PollUntil(
      [&] {
        auto s = link.value()->GetStatus();
        return s.ok() && !s.value().estop_latched;
      },
      30.0));
  EXPECT_TRUE(PollUntil(
      [&] {
        json l = Layout();
        return l.contains("widgets") && !l["widgets"].contains("estop_banner");
      },
      20.0));
}

}  // namespace
}  // namespace terramesh
