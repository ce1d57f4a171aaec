#include "ground_app/model/mission_file.hpp"

#include <yaml-cpp/yaml.h>

#include "common/core/text.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace terramesh::ground {
namespace {

// yaml-cpp's exceptions stay in this file: every accessor returns a Result naming the line.
class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  Error At(const YAML::Node& node, const std::string& field, const std::string& problem) const {
    const int line = node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
    std::ostringstream message;
    message << name_;
    if (line > 0) message << ":" << line;
    message << ": " << field << ": " << problem;
    return InvalidArgument(message.str());
  }
  static int Line(const YAML::Node& node) { return node.Mark().line + 1; }

  Status Map(const YAML::Node& node, const std::string& field,
             const std::set<std::string>& allowed) const {
    if (!node.IsMap()) return At(node, field, "expected a mapping of keys to values");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        return At(kv.first, field.empty() ? key : field + "." + key,
                  "given twice (a second value would be silently ignored)");
      }
      if (allowed.count(key) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        return At(kv.first, field.empty() ? key : field + "." + key,
                  "unknown key (expected one of " + list + ")");
      }
    }
    return Status::Ok();
  }

  Result<std::string> Text(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) return At(node, field, "expected a text value");
    return node.Scalar();
  }

  Result<double> Number(const YAML::Node& node, const std::string& field, double min,
                        double max) const {
    if (!node.IsScalar()) return At(node, field, "expected a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      return At(node, field, "'" + node.Scalar() + "' is not a number");
    }
    if (!std::isfinite(v)) return At(node, field, "'" + node.Scalar() + "' is not finite");
    if (v < min || v > max) {
      std::ostringstream range;
      range << "[" << min << ", " << max << "]";
      return At(node, field, node.Scalar() + " is outside " + range.str());
    }
    return v;
  }

  Result<int64_t> Integer(const YAML::Node& node, const std::string& field, int64_t min,
                          int64_t max) const {
    if (!node.IsScalar()) return At(node, field, "expected a whole number");
    int64_t v = 0;
    try {
      v = node.as<int64_t>();
    } catch (const YAML::Exception&) {
      return At(node, field, "'" + node.Scalar() + "' is not a whole number");
    }
    if (v < min || v > max) {
      return At(
          node, field,
          node.Scalar() + " is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    return v;
  }

  Result<bool> Bool(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) return At(node, field, "expected true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      return At(node, field, "'" + node.Scalar() + "' is not true or false");
    }
  }

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

// Assigns `out` from `node[key]` when present (`read` returns a Result).
template <class T, class F>
Status Optional(const YAML::Node& map, const char* key, T& out, F&& read) {
  const YAML::Node node = map[key];
  if (!node.IsDefined() || node.IsNull()) return Status::Ok();
  auto v = read(node);
  if (!v.ok()) return v.error();
  out = static_cast<T>(*v);
  return Status::Ok();
}

Status ParseGoals(const Reader& r, const YAML::Node& root, MissionSpec& m) {
  const YAML::Node goals = root["goals"];
  if (!goals.IsDefined()) return r.At(root, "goals", "missing: at least one goal is needed");
  if (!goals.IsSequence() || goals.size() == 0) {
    return r.At(goals, "goals", "expected a list of at least one {x_m, y_m} goal");
  }
  for (size_t i = 0; i < goals.size(); ++i) {
    const YAML::Node g = goals[i];
    const std::string field = "goals[" + std::to_string(i) + "]";
    TM_RETURN_IF_ERROR(r.Map(g, field, {"x_m", "y_m", "tolerance_m"}));
    GoalSpec goal;
    goal.line = Reader::Line(g);
    for (const char* key : {"x_m", "y_m"}) {
      if (!g[key].IsDefined()) return r.At(g, field + "." + key, "missing");
      auto v = r.Number(g[key], field + "." + key, -1e6, 1e6);
      if (!v.ok()) return v.error();
      (std::string(key) == "x_m" ? goal.x_m : goal.y_m) = *v;
    }
    TM_RETURN_IF_ERROR(Optional(g, "tolerance_m", goal.tolerance_m, [&](const YAML::Node& n) {
      return r.Number(n, field + ".tolerance_m", 0.05, 100.0);
    }));
    m.goals.push_back(goal);
  }
  return Status::Ok();
}

Status ParseApproval(const Reader& r, const YAML::Node& root, MissionSpec& m) {
  const YAML::Node a = root["approval"];
  if (!a.IsDefined()) return Status::Ok();
  TM_RETURN_IF_ERROR(
      r.Map(a, "approval",
            {"policy", "operator", "max_slope_deg", "max_length_m", "valid_for_s", "wait_s"}));
  if (const YAML::Node p = a["policy"]; p.IsDefined()) {
    auto text = r.Text(p, "approval.policy");
    if (!text.ok()) return text.error();
    if (*text == "auto") {
      m.approval.policy = ApprovalPolicy::kAuto;
    } else if (*text == "ask") {
      m.approval.policy = ApprovalPolicy::kAsk;
    } else if (*text == "reject") {
      m.approval.policy = ApprovalPolicy::kReject;
    } else if (*text == "second_operator") {
      m.approval.policy = ApprovalPolicy::kSecondOperator;
    } else {
      return r.At(p, "approval.policy",
                  "'" + *text + "' is not one of auto, ask, reject, second_operator");
    }
  }
  TM_RETURN_IF_ERROR(Optional(a, "operator", m.approval.operator_name,
                              [&](const YAML::Node& n) { return r.Text(n, "approval.operator"); }));
  if (a["operator"].IsDefined()) {
    if (m.approval.operator_name.empty()) {
      return r.At(a["operator"], "approval.operator", "must not be empty");
    }
    if (Status s = CheckText("approval.operator", m.approval.operator_name, kNameLimit); !s.ok()) {
      return r.At(a["operator"], "approval.operator", s.error().message);
    }
  }
  TM_RETURN_IF_ERROR(Optional(a, "wait_s", m.approval.wait_s, [&](const auto& n) {
    return r.Number(n, "approval.wait_s", 1.0, 86400.0);
  }));
  TM_RETURN_IF_ERROR(Optional(a, "max_slope_deg", m.approval.max_slope_deg, [&](const auto& n) {
    return r.Number(n, "approval.max_slope_deg", 0.0, 90.0);
  }));
  TM_RETURN_IF_ERROR(Optional(a, "max_length_m", m.approval.max_length_m, [&](const auto& n) {
    return r.Number(n, "approval.max_length_m", 0.1, 1000.0);
  }));
  TM_RETURN_IF_ERROR(Optional(a, "valid_for_s", m.approval.valid_for_s, [&](const auto& n) {
    return r.Number(n, "approval.valid_for_s", 1.0, 86400.0);
  }));
  return Status::Ok();
}

Status ParseLimits(const Reader& r, const YAML::Node& root, MissionSpec& m) {
  const YAML::Node l = root["limits"];
  if (!l.IsDefined()) return Status::Ok();
  TM_RETURN_IF_ERROR(
      r.Map(l, "limits",
            {"max_segments", "max_time_s", "max_replans", "max_link_retries", "link_retry_s"}));
  MissionLimits& x = m.limits;
  TM_RETURN_IF_ERROR(Optional(l, "max_segments", x.max_segments, [&](const auto& n) {
    return r.Integer(n, "limits.max_segments", 1, 10000);
  }));
  TM_RETURN_IF_ERROR(Optional(l, "max_time_s", x.max_time_s, [&](const auto& n) {
    return r.Number(n, "limits.max_time_s", 1.0, 7 * 86400.0);
  }));
  TM_RETURN_IF_ERROR(Optional(l, "max_replans", x.max_replans, [&](const auto& n) {
    return r.Integer(n, "limits.max_replans", 1, 100000);
  }));
  TM_RETURN_IF_ERROR(Optional(l, "max_link_retries", x.max_link_retries, [&](const auto& n) {
    return r.Integer(n, "limits.max_link_retries", 0, 100000);
  }));
  TM_RETURN_IF_ERROR(Optional(l, "link_retry_s", x.link_retry_s, [&](const auto& n) {
    return r.Number(n, "limits.link_retry_s", 0.01, 600.0);
  }));
  return Status::Ok();
}

Status ParseCost(const Reader& r, const YAML::Node& root, MissionSpec& m) {
  if (const YAML::Node f = root["cost_function"]; f.IsDefined()) {
    auto text = r.Text(f, "cost_function");
    if (!text.ok()) return text.error();
    if (text->empty()) return r.At(f, "cost_function", "must not be empty");
    m.cost_function = *text;
    m.cost_function_line = Reader::Line(f);
  }
  const YAML::Node p = root["cost_parameters"];
  if (!p.IsDefined() || p.IsNull()) return Status::Ok();
  if (!p.IsMap()) return r.At(p, "cost_parameters", "expected a mapping of name: value");
  std::set<std::string> seen;
  for (const auto& kv : p) {
    const std::string name = kv.first.Scalar();
    if (!seen.insert(name).second) {
      return r.At(kv.first, "cost_parameters." + name, "given twice");
    }
    auto v = r.Number(kv.second, "cost_parameters." + name, -1e12, 1e12);
    if (!v.ok()) return v.error();
    m.cost_parameters.push_back({name, *v, Reader::Line(kv.first)});
  }
  return Status::Ok();
}

Status ParseSegments(const Reader& r, const YAML::Node& root, MissionSpec& m) {
  const YAML::Node s = root["segment_length_m"];
  if (!s.IsDefined()) return Status::Ok();
  TM_RETURN_IF_ERROR(r.Map(s, "segment_length_m", {"min", "max"}));
  TM_RETURN_IF_ERROR(Optional(s, "min", m.segment_min_length_m, [&](const auto& n) {
    return r.Number(n, "segment_length_m.min", 1.0, 500.0);
  }));
  TM_RETURN_IF_ERROR(Optional(s, "max", m.segment_max_length_m, [&](const auto& n) {
    return r.Number(n, "segment_length_m.max", 1.0, 500.0);
  }));
  if (m.segment_max_length_m < m.segment_min_length_m) {
    return r.At(s, "segment_length_m", "max is below min");
  }
  return Status::Ok();
}

}  // namespace

std::string_view ToString(ApprovalPolicy policy) {
  switch (policy) {
    case ApprovalPolicy::kAuto:
      return "auto";
    case ApprovalPolicy::kAsk:
      return "ask";
    case ApprovalPolicy::kReject:
      return "reject";
    case ApprovalPolicy::kSecondOperator:
      return "second_operator";
  }
  return "auto";
}

std::string Fnv1aHex(std::string_view bytes) {
  uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, h >>= 4) out[static_cast<size_t>(i)] = kHex[h & 0xF];
  return out;
}

Result<MissionSpec> ParseMission(const std::string& text, const std::string& name) {
  Reader r(name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return InvalidArgument(name + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(name + ": not YAML: " + e.what());
  }
  if (!root.IsDefined() || root.IsNull()) return InvalidArgument(name + ": empty mission file");
  try {
    TM_RETURN_IF_ERROR(
        r.Map(root, "",
              {"name", "server", "archive", "picture", "goals", "cost_function", "cost_parameters",
               "segment_length_m", "approval", "limits", "noise_seed", "localize"}));
    MissionSpec m;
    m.path = name;
    m.text = text;
    m.hash = Fnv1aHex(text);
    if (!root["name"].IsDefined()) return r.At(root, "name", "missing");
    auto mission_name = r.Text(root["name"], "name");
    if (!mission_name.ok()) return mission_name.error();
    if (mission_name->empty()) return r.At(root["name"], "name", "must not be empty");
    m.name = *mission_name;
    for (auto [key, out] : {std::pair{"server", &m.server}, std::pair{"archive", &m.archive},
                            std::pair{"picture", &m.picture}}) {
      TM_RETURN_IF_ERROR(
          Optional(root, key, *out, [&](const YAML::Node& n) { return r.Text(n, key); }));
    }
    if (!m.server.empty() && m.server.rfind(':') == std::string::npos) {
      return r.At(root["server"], "server", "'" + m.server + "' is not HOST:PORT");
    }
    TM_RETURN_IF_ERROR(ParseGoals(r, root, m));
    TM_RETURN_IF_ERROR(ParseCost(r, root, m));
    TM_RETURN_IF_ERROR(ParseSegments(r, root, m));
    TM_RETURN_IF_ERROR(ParseApproval(r, root, m));
    TM_RETURN_IF_ERROR(ParseLimits(r, root, m));
    TM_RETURN_IF_ERROR(Optional(root, "noise_seed", m.noise_seed, [&](const YAML::Node& n) {
      return r.Integer(n, "noise_seed", 0, std::numeric_limits<int64_t>::max());
    }));
    TM_RETURN_IF_ERROR(Optional(root, "localize", m.localize,
                                [&](const YAML::Node& n) { return r.Bool(n, "localize"); }));
    return m;
  } catch (const YAML::Exception& e) {
    return InvalidArgument(name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Result<MissionSpec> LoadMissionFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFound("mission file " + path.string() + ": no such file");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    return InvalidArgument("mission file " + path.string() + ": not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgument("mission file " + path.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseMission(text.str(), path.string());
}

}  // namespace terramesh::ground
