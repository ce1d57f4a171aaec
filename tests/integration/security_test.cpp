// The trust model against a real rover_server serving mTLS on loopback (docs/api.md, "Trust
// model"): every RPC by every role as the access table says (printed as a table), bad
// credentials refused and audited, and each way a hostile client used to take the rover over:
// a pose moved without the lease, a lease token taken by its request id, a plan planted under a
// running mission's next request id, a reused E-stop id, oversized request ids, segments and
// reasons, unbounded telemetry streams.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <google/protobuf/descriptor.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "db/archive.hpp"
#include "ground_app/model/certificates.hpp"
#include "rover_server/service/access_policy.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/rover_client.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using grpc::StatusCode;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string Read(const fs::path& p) { return test::ReadFile(p.string()); }

const char* CodeName(StatusCode c) {
  static const char* kNames[] = {"OK",
                                 "CANCELLED",
                                 "UNKNOWN",
                                 "INVALID_ARGUMENT",
                                 "DEADLINE_EXCEEDED",
                                 "NOT_FOUND",
                                 "ALREADY_EXISTS",
                                 "PERMISSION_DENIED",
                                 "RESOURCE_EXHAUSTED",
                                 "FAILED_PRECONDITION",
                                 "ABORTED",
                                 "OUT_OF_RANGE",
                                 "UNIMPLEMENTED",
                                 "INTERNAL",
                                 "UNAVAILABLE",
                                 "DATA_LOSS",
                                 "UNAUTHENTICATED"};
  const int i = static_cast<int>(c);
  return i >= 0 && i <= 16 ? kNames[i] : "?";
}

int64_t ProcessStatusField(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stoll(line.substr(field.size() + 1));
  }
  return -1;
}

// A team made with the product's own certificate code, a rover serving it, and clients.
class SecureRover : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::TempDir("security");
    certs_ = dir_ / "certs";
    ground::CertsInitOptions team;
    team.dir = certs_.string();
    team.operators = {"alice", "bob"};
    team.observers = {"olga"};
    team.supervisors = {"sam"};
    auto written = ground::InitCertificates(team);
    ASSERT_TRUE(written.ok()) << written.error().ToString();
    auto token =
        ground::IssueToken("dashboard", api::Role::kObserver, (dir_ / "tokens.yaml").string(),
                           (dir_ / "dash.token").string());
    ASSERT_TRUE(token.ok()) << token.error().ToString();
    token_ = token->token;
  }
  void TearDown() override {
    if (!server_.running()) return;
    server_.Signal(SIGTERM);
    EXPECT_EQ(server_.Wait(30.0), 0) << "stderr: " << Read(dir_ / "server.err");
  }

  void StartServer(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--seed",       "7",
                                     "--start-pose", "15,15,69",
                                     "--tls-dir",    certs_.string(),
                                     "--tokens",     (dir_ / "tokens.yaml").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    std::string error;
    address_ = test::StartRoverServer(server_, args, (dir_ / "server.err").string(), &error);
    ASSERT_FALSE(address_.empty()) << error;
  }

  std::shared_ptr<grpc::ChannelCredentials> Creds(const std::string& name,
                                                  const fs::path& dir = {}) {
    const fs::path d = dir.empty() ? certs_ : dir;
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = Read(certs_ / "ca.pem");  // always our rover's CA
    if (!name.empty()) {
      o.pem_cert_chain = Read(d / (name + ".pem"));
      o.pem_private_key = Read(d / (name + ".key"));
    }
    return grpc::SslCredentials(o);
  }
  std::shared_ptr<grpc::ChannelCredentials> TokenCreds(const std::string& token) {
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = Read(certs_ / "ca.pem");
    return grpc::CompositeChannelCredentials(grpc::SslCredentials(o),
                                             grpc::AccessTokenCredentials(token));
  }
  std::unique_ptr<test::RoverClient> Client(std::shared_ptr<grpc::ChannelCredentials> creds) {
    return std::make_unique<test::RoverClient>(address_, std::move(creds));
  }

  v1::ListAuditResponse Audit(int64_t after = 0) {
    auto sam = Client(Creds("sam"));
    grpc::ClientContext ctx;
    ctx.set_deadline(test::DeadlineIn(10));
    v1::ListAuditRequest req;
    req.set_after_sequence(after);
    req.set_max_records(1000);
    v1::ListAuditResponse resp;
    EXPECT_TRUE(sam->rover->ListAudit(&ctx, req, &resp).ok());
    return resp;
  }

  fs::path dir_, certs_;
  std::string token_;
  test::ChildProcess server_;
  std::string address_;
};

// One call of each RPC with a default request (plus the client's lease, if any).
using RpcCall = std::function<grpc::Status(test::RoverClient&)>;

std::map<std::string, RpcCall> EveryRpc() {
  std::map<std::string, RpcCall> calls;
  auto ctx = [] {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(test::DeadlineIn(5));
    return c;
  };
  auto stream = [](auto reader, auto message) {
    while (reader->Read(&message)) {
    }
    return reader->Finish();
  };
  calls["terramesh.v1.Rover.GetStatus"] = [=](test::RoverClient& c) {
    v1::RoverStatus r;
    return c.rover->GetStatus(ctx().get(), {}, &r);
  };
  calls["terramesh.v1.Rover.StreamTelemetry"] = [=](test::RoverClient& c) {
    grpc::ClientContext x;
    x.set_deadline(test::DeadlineIn(0.3));
    return stream(c.rover->StreamTelemetry(&x, {}), v1::Telemetry());
  };
  calls["terramesh.v1.Rover.EmergencyStop"] = [=](test::RoverClient& c) {
    v1::EmergencyStopResponse r;
    v1::EmergencyStopRequest q;
    q.set_reason("table");
    return c.rover->EmergencyStop(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Rover.ClearEmergencyStop"] = [=](test::RoverClient& c) {
    v1::ClearEmergencyStopRequest q;
    *q.mutable_lease() = c.lease;
    v1::ClearEmergencyStopResponse r;
    return c.rover->ClearEmergencyStop(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Rover.AcquireLease"] = [=](test::RoverClient& c) {
    v1::AcquireLeaseRequest q;
    q.set_request_id("table.lease");
    v1::LeaseResponse r;
    return c.rover->AcquireLease(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Rover.RenewLease"] = [=](test::RoverClient& c) {
    v1::RenewLeaseRequest q;
    *q.mutable_lease() = c.lease;
    v1::LeaseResponse r;
    return c.rover->RenewLease(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Rover.ReturnLease"] = [=](test::RoverClient& c) {
    v1::ReturnLeaseRequest q;
    *q.mutable_lease() = c.lease;
    v1::ReturnLeaseResponse r;
    return c.rover->ReturnLease(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Rover.ListAudit"] = [=](test::RoverClient& c) {
    v1::ListAuditResponse r;
    return c.rover->ListAudit(ctx().get(), {}, &r);
  };
  calls["terramesh.v1.Mapping.AcquireScan"] = [=](test::RoverClient& c) {
    v1::AcquireScanRequest q;
    *q.mutable_lease() = c.lease;
    auto x = ctx();
    return stream(c.mapping->AcquireScan(x.get(), q), v1::AcquireScanResponse());
  };
  calls["terramesh.v1.Mapping.GetScan"] = [=](test::RoverClient& c) {
    v1::GetScanRequest q;
    q.set_scan_id(999);
    auto x = ctx();
    return stream(c.mapping->GetScan(x.get(), q), v1::ScanChunk());
  };
  calls["terramesh.v1.Mapping.BuildMesh"] = [=](test::RoverClient& c) {
    v1::BuildMeshRequest q;
    q.set_scan_id(999);
    *q.mutable_lease() = c.lease;
    auto x = ctx();
    return stream(c.mapping->BuildMesh(x.get(), q), v1::BuildMeshResponse());
  };
  calls["terramesh.v1.Mapping.GetMesh"] = [=](test::RoverClient& c) {
    v1::GetMeshRequest q;
    q.set_scan_id(999);
    auto x = ctx();
    return stream(c.mapping->GetMesh(x.get(), q), v1::MeshChunk());
  };
  calls["terramesh.v1.Mapping.ListScans"] = [=](test::RoverClient& c) {
    v1::ListScansResponse r;
    return c.mapping->ListScans(ctx().get(), {}, &r);
  };
  calls["terramesh.v1.Mapping.GetMap"] = [=](test::RoverClient& c) {
    v1::MapInfo r;
    return c.mapping->GetMap(ctx().get(), {}, &r);
  };
  calls["terramesh.v1.Localization.Localize"] = [=](test::RoverClient& c) {
    v1::LocalizeRequest q;
    q.set_scan_id(999);
    *q.mutable_lease() = c.lease;
    v1::LocalizeResponse r;
    return c.localization->Localize(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Localization.GlobalLocalize"] = [=](test::RoverClient& c) {
    v1::GlobalLocalizeRequest q;
    q.set_scan_id(999);
    *q.mutable_lease() = c.lease;
    v1::LocalizeResponse r;
    return c.localization->GlobalLocalize(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Localization.GetPose"] = [=](test::RoverClient& c) {
    v1::PoseEstimate r;
    return c.localization->GetPose(ctx().get(), {}, &r);
  };
  calls["terramesh.v1.Planning.ListCostFunctions"] = [=](test::RoverClient& c) {
    v1::ListCostFunctionsResponse r;
    return c.planning->ListCostFunctions(ctx().get(), {}, &r);
  };
  calls["terramesh.v1.Planning.PlanPath"] = [=](test::RoverClient& c) {
    v1::PlanPathRequest q;
    q.set_goal_x_m(40.0);
    q.set_goal_y_m(40.0);
    q.set_cost_function("distance");
    *q.mutable_lease() = c.lease;
    v1::Plan r;
    return c.planning->PlanPath(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Planning.GetPlan"] = [=](test::RoverClient& c) {
    v1::Plan r;
    return c.planning->GetPlan(ctx().get(), {}, &r);
  };
  calls["terramesh.v1.Guidance.ApproveSegment"] = [=](test::RoverClient& c) {
    v1::ApproveSegmentRequest q;
    *q.mutable_lease() = c.lease;
    v1::ApproveSegmentResponse r;
    return c.guidance->ApproveSegment(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Guidance.RejectSegment"] = [=](test::RoverClient& c) {
    v1::RejectSegmentRequest q;
    *q.mutable_lease() = c.lease;
    v1::RejectSegmentResponse r;
    return c.guidance->RejectSegment(ctx().get(), q, &r);
  };
  calls["terramesh.v1.Guidance.ExecuteSegment"] = [=](test::RoverClient& c) {
    v1::ExecuteSegmentRequest q;
    *q.mutable_lease() = c.lease;
    auto x = ctx();
    return stream(c.guidance->ExecuteSegment(x.get(), q), v1::ExecuteSegmentResponse());
  };
  calls["terramesh.v1.Guidance.CancelExecution"] = [=](test::RoverClient& c) {
    v1::CancelExecutionResponse r;
    return c.guidance->CancelExecution(ctx().get(), {}, &r);
  };
  return calls;
}

std::vector<std::string> ProtoMethods() {
  std::vector<std::string> out;
  for (const char* service :
       {"terramesh.v1.Rover", "terramesh.v1.Mapping", "terramesh.v1.Localization",
        "terramesh.v1.Planning", "terramesh.v1.Guidance"}) {
    const auto* s = google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(service);
    EXPECT_NE(s, nullptr) << service;
    if (s == nullptr) continue;
    for (int i = 0; i < s->method_count(); ++i) out.push_back(s->method(i)->full_name());
  }
  return out;
}

TEST_F(SecureRover, EveryRpcByEveryRoleIsTreatedAsTheAccessTableSays) {
  StartServer();
  const auto calls = EveryRpc();
  const auto methods = ProtoMethods();
  ASSERT_EQ(calls.size(), methods.size()) << "a call for every RPC of the proto";

  // A certificate from another team's CA, and an expired one from ours.
  const fs::path other = dir_ / "other";
  ground::CertsInitOptions other_team;
  other_team.dir = other.string();
  other_team.team = "intruders";
  other_team.operators = {"eve"};
  other_team.observers = {};
  ASSERT_TRUE(ground::InitCertificates(other_team).ok());
  ground::CertificateSpec expired;
  expired.common_name = "old";
  expired.role = "operator";
  expired.not_before = std::chrono::system_clock::now() - 240h;
  expired.not_after = std::chrono::system_clock::now() - 24h;
  auto old_pair =
      ground::IssueCertificate({Read(certs_ / "ca.pem"), Read(certs_ / "ca.key")}, expired);
  ASSERT_TRUE(old_pair.ok()) << old_pair.error().ToString();
  const fs::path expired_dir = dir_ / "expired";
  fs::create_directories(expired_dir);
  std::ofstream(expired_dir / "old.pem") << old_pair->certificate;
  std::ofstream(expired_dir / "old.key") << old_pair->private_key;

  struct Caller {
    std::string name;
    std::shared_ptr<grpc::ChannelCredentials> creds;
  };
  const std::vector<Caller> callers = {
      {"no certificate", Creds("")},
      {"other CA", Creds("eve", other)},
      {"expired", Creds("old", expired_dir)},
      {"wrong token", TokenCreds("not-a-token")},
      {"observer", Creds("olga")},
      {"token observer", TokenCreds(token_)},
      {"operator", Creds("bob")},
  };
  std::map<std::string, std::map<std::string, StatusCode>> codes;
  std::map<std::string, std::map<std::string, std::string>> messages;
  for (const Caller& who : callers) {
    auto client = Client(who.creds);
    for (const std::string& m : methods) {
      const grpc::Status s = calls.at(m)(*client);
      codes[m][who.name] = s.error_code();
      messages[m][who.name] = s.error_message();
    }
  }
  std::ostringstream table;
  table << std::left << std::setw(40) << "RPC";
  for (const Caller& who : callers) table << std::setw(21) << who.name;
  table << "\n";
  for (const std::string& m : methods) {
    table << std::setw(40) << m.substr(std::string("terramesh.v1.").size());
    for (const Caller& who : callers) table << std::setw(21) << CodeName(codes[m][who.name]);
    table << "\n";
  }
  std::cout << "RPC x caller (operator bob holds no lease):\n" << table.str();

  for (const std::string& m : methods) {
    const rover::MethodPolicy* policy = rover::FindPolicy(m);
    ASSERT_NE(policy, nullptr) << m;
    for (const char* bad : {"no certificate", "other CA", "expired", "wrong token"}) {
      EXPECT_EQ(codes[m][bad], StatusCode::UNAUTHENTICATED) << m << " by " << bad;
    }
    EXPECT_TRUE(Has(messages[m]["other CA"], "unable to get local issuer certificate"))
        << messages[m]["other CA"];
    EXPECT_TRUE(Has(messages[m]["expired"], "certificate has expired")) << messages[m]["expired"];
    for (const char* observer : {"observer", "token observer"}) {
      if (policy->role == api::Role::kObserver) {
        EXPECT_NE(codes[m][observer], StatusCode::PERMISSION_DENIED) << m;
        EXPECT_NE(codes[m][observer], StatusCode::UNAUTHENTICATED) << m;
      } else {
        EXPECT_EQ(codes[m][observer], StatusCode::PERMISSION_DENIED) << m;
        EXPECT_TRUE(Has(messages[m][observer], "needs the role operator")) << messages[m][observer];
      }
    }
    EXPECT_NE(codes[m]["operator"], StatusCode::PERMISSION_DENIED) << m;
    EXPECT_NE(codes[m]["operator"], StatusCode::UNAUTHENTICATED) << m;
    if (policy->lease == rover::LeaseRule::kHolder) {
      // Every call that needs the lease is refused without it, and says so.
      EXPECT_EQ(codes[m]["operator"], StatusCode::FAILED_PRECONDITION) << m;
      EXPECT_TRUE(Has(messages[m]["operator"], "lease")) << m << ": " << messages[m]["operator"];
    }
  }

  // Every refusal of credentials or role is in the audit, with who (or that nobody) asked.
  const v1::ListAuditResponse audit = Audit();
  int unauthenticated = 0, denied = 0;
  bool saw_eve = false;
  for (const auto& r : audit.records()) {
    if (r.code() == "UNAUTHENTICATED") {
      ++unauthenticated;
      EXPECT_FALSE(r.authenticated());
      saw_eve = saw_eve || Has(r.message(), "CN=eve");
    }
    if (r.code() == "PERMISSION_DENIED") {
      ++denied;
      EXPECT_TRUE(r.principal().name() == "olga" || r.principal().name() == "dashboard")
          << r.principal().name();
    }
  }
  EXPECT_EQ(unauthenticated, 4 * static_cast<int>(methods.size()));
  int operator_only = 0;
  for (const std::string& m : methods) {
    operator_only += rover::FindPolicy(m)->role != api::Role::kObserver ? 1 : 0;
  }
  EXPECT_EQ(denied, 2 * operator_only);
  EXPECT_TRUE(saw_eve);
}

TEST_F(SecureRover, TheAccessTableCoversExactlyTheProtosRpcs) {
  const auto methods = ProtoMethods();
  for (const std::string& m : methods) EXPECT_NE(rover::FindPolicy(m), nullptr) << m;
  EXPECT_EQ(rover::AccessPolicyTable().size(), methods.size());
}

TEST_F(SecureRover, ALeaseTokenIsNeverHandedToAnotherCallerAndRequestIdsAreTheirOwn) {
  StartServer();
  auto alice = Client(Creds("alice"));
  auto bob = Client(Creds("bob"));
  grpc::ClientContext c1;
  v1::AcquireLeaseRequest q;
  q.set_request_id("console.lease.1");
  v1::LeaseResponse granted;
  ASSERT_TRUE(alice->rover->AcquireLease(&c1, q, &granted).ok());
  EXPECT_EQ(granted.holder(), "alice");
  // Bob with alice's request id: refused, no token.
  grpc::ClientContext c2;
  v1::LeaseResponse stolen;
  const grpc::Status s = bob->rover->AcquireLease(&c2, q, &stolen);
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_TRUE(Has(s.error_message(), "held by alice")) << s.error_message();
  EXPECT_FALSE(Has(s.error_message(), granted.lease().lease_id()));
  EXPECT_TRUE(stolen.lease().lease_id().empty());
  // Alice's own retry gets her lease back (a lost reply), with the same epoch.
  grpc::ClientContext c3;
  v1::LeaseResponse again;
  ASSERT_TRUE(alice->rover->AcquireLease(&c3, q, &again).ok());
  EXPECT_EQ(again.lease().lease_id(), granted.lease().lease_id());
  EXPECT_EQ(again.lease().epoch(), granted.lease().epoch());
  // The holder name is the identity: a request's holder field is ignored.
  v1::RoverStatus status;
  ASSERT_TRUE(bob->Status(&status).ok());
  EXPECT_EQ(status.lease().holder(), "alice");
  EXPECT_EQ(status.caller().name(), "bob");
  EXPECT_EQ(status.caller().role(), v1::ROLE_OPERATOR);
  EXPECT_TRUE(status.transport_secure());
  // A supervisor may break the lease; alice's token is then stale.
  auto sam = Client(Creds("sam"));
  grpc::ClientContext c4;
  v1::AcquireLeaseRequest brk;
  brk.set_request_id("sam.break");
  brk.set_break_existing(true);
  v1::LeaseResponse broken;
  ASSERT_TRUE(sam->rover->AcquireLease(&c4, brk, &broken).ok());
  EXPECT_EQ(broken.lease().epoch(), granted.lease().epoch() + 1);
  grpc::ClientContext c5;
  v1::RenewLeaseRequest renew;
  *renew.mutable_lease() = granted.lease();
  v1::LeaseResponse renewed;
  EXPECT_EQ(alice->rover->RenewLease(&c5, renew, &renewed).error_code(),
            StatusCode::FAILED_PRECONDITION);
  // An operator may not break a lease.
  grpc::ClientContext c6;
  v1::LeaseResponse denied;
  brk.set_request_id("bob.break");
  EXPECT_EQ(bob->rover->AcquireLease(&c6, brk, &denied).error_code(),
            StatusCode::PERMISSION_DENIED);
}

TEST_F(SecureRover, AReusedIdWithAnotherRequestIsRefusedAndAReusedClearEStopIdClearsAgain) {
  StartServer();
  auto alice = Client(Creds("alice"));
  v1::LeaseToken lease;
  ASSERT_TRUE(alice->AcquireLease("alice", &lease).ok());
  alice->StartKeepAlive(lease, 1.0);
  // E-stop, clear with id "clear"; E-stop again, clear with the same id: it must clear again.
  for (int round = 0; round < 2; ++round) {
    grpc::ClientContext e;
    v1::EmergencyStopRequest stop;
    stop.set_reason("round " + std::to_string(round));
    v1::EmergencyStopResponse stopped;
    ASSERT_TRUE(alice->rover->EmergencyStop(&e, stop, &stopped).ok());
    EXPECT_EQ(stopped.estop().by(), "alice");
    grpc::ClientContext c;
    v1::ClearEmergencyStopRequest clear;
    clear.set_request_id("clear");
    *clear.mutable_lease() = lease;
    v1::ClearEmergencyStopResponse cleared;
    ASSERT_TRUE(alice->rover->ClearEmergencyStop(&c, clear, &cleared).ok());
    v1::RoverStatus status;
    ASSERT_TRUE(alice->Status(&status).ok());
    EXPECT_FALSE(status.estop().latched()) << "round " << round;
    EXPECT_NE(status.state(), v1::ROVER_STATE_E_STOPPED) << "round " << round;
  }
  // The same PlanPath id with another goal: ALREADY_EXISTS, not the old plan.
  v1::Plan first;
  auto plan = [&](double x, double y, v1::Plan* out) {
    grpc::ClientContext ctx;
    ctx.set_deadline(test::DeadlineIn(60));
    v1::PlanPathRequest q;
    q.set_request_id("plan-1");
    q.set_goal_x_m(x);
    q.set_goal_y_m(y);
    q.set_cost_function("distance_slope");
    *q.mutable_lease() = lease;
    return alice->planning->PlanPath(&ctx, q, out);
  };
  ASSERT_TRUE(plan(35.0, 30.0, &first).ok()) << plan(35.0, 30.0, &first).error_message();
  v1::Plan replay;
  ASSERT_TRUE(plan(35.0, 30.0, &replay).ok());
  EXPECT_EQ(replay.plan_id(), first.plan_id());  // a true retry replays
  v1::Plan other;
  const grpc::Status changed = plan(30.0, 40.0, &other);
  EXPECT_EQ(changed.error_code(), StatusCode::ALREADY_EXISTS) << changed.error_message();
  // An undefined algorithm is refused, never run as the default.
  grpc::ClientContext u;
  v1::PlanPathRequest undefined;
  undefined.set_goal_x_m(35.0);
  undefined.set_goal_y_m(30.0);
  undefined.set_cost_function("distance");
  undefined.set_algorithm(static_cast<v1::SearchAlgorithm>(99));
  *undefined.mutable_lease() = lease;
  v1::Plan none;
  const grpc::Status bad_enum = alice->planning->PlanPath(&u, undefined, &none);
  EXPECT_EQ(bad_enum.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(Has(bad_enum.error_message(), "algorithm")) << bad_enum.error_message();
  // A goal where the rover stands: nothing to drive.
  v1::RoverStatus status;
  ASSERT_TRUE(alice->Status(&status).ok());
  grpc::ClientContext h;
  v1::PlanPathRequest here;
  here.set_goal_x_m(status.t_map_base_estimated().translation_m().x());
  here.set_goal_y_m(status.t_map_base_estimated().translation_m().y());
  here.set_cost_function("distance");
  *here.mutable_lease() = lease;
  const grpc::Status nothing = alice->planning->PlanPath(&h, here, &none);
  EXPECT_EQ(nothing.error_code(), StatusCode::INVALID_ARGUMENT) << nothing.error_message();
  EXPECT_TRUE(Has(nothing.error_message(), "nothing to drive")) << nothing.error_message();

  // A stop pressed by bob: alice may not clear it, a supervisor may (with the lease).
  auto bob = Client(Creds("bob"));
  grpc::ClientContext e;
  v1::EmergencyStopResponse stopped;
  ASSERT_TRUE(bob->rover->EmergencyStop(&e, {}, &stopped).ok());
  grpc::ClientContext c;
  v1::ClearEmergencyStopRequest clear;
  clear.set_request_id("clear-bobs");
  *clear.mutable_lease() = lease;
  v1::ClearEmergencyStopResponse cleared;
  const grpc::Status refused = alice->rover->ClearEmergencyStop(&c, clear, &cleared);
  EXPECT_EQ(refused.error_code(), StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(Has(refused.error_message(), "pressed by bob")) << refused.error_message();
  // A supervisor breaks the lease and clears bob's stop.
  auto sam = Client(Creds("sam"));
  v1::LeaseToken sam_lease;
  {
    grpc::ClientContext b;
    v1::AcquireLeaseRequest brk;
    brk.set_request_id("sam.break");
    brk.set_break_existing(true);
    v1::LeaseResponse broken;
    ASSERT_TRUE(sam->rover->AcquireLease(&b, brk, &broken).ok());
    sam_lease = broken.lease();
    grpc::ClientContext s2;
    v1::ClearEmergencyStopRequest by_sam;
    *by_sam.mutable_lease() = sam_lease;
    by_sam.set_request_id("clear-bobs");
    v1::ClearEmergencyStopResponse ok;
    const grpc::Status supervisor = sam->rover->ClearEmergencyStop(&s2, by_sam, &ok);
    EXPECT_TRUE(supervisor.ok()) << supervisor.error_message();
    EXPECT_NE(ok.state(), v1::ROVER_STATE_E_STOPPED);
  }
  // An observer may press the E-stop too.
  auto olga = Client(Creds("olga"));
  grpc::ClientContext o;
  v1::EmergencyStopResponse olga_stop;
  EXPECT_TRUE(olga->rover->EmergencyStop(&o, {}, &olga_stop).ok());
}

TEST_F(SecureRover, OversizedRequestsAreRefusedCheaplyAndKeepNothing) {
  // glibc raises its mmap threshold to the largest block freed, so 1 MB messages would then come
  // from per-thread arenas whose fragmentation grows RSS by itself; a fixed threshold keeps them
  // mmapped and returned, and RSS measures what the server keeps.
  ASSERT_EQ(::setenv("MALLOC_MMAP_THRESHOLD_", "131072", 1), 0);
  StartServer();
  ASSERT_EQ(::unsetenv("MALLOC_MMAP_THRESHOLD_"), 0);
  auto alice = Client(Creds("alice"));
  v1::LeaseToken lease;
  ASSERT_TRUE(alice->AcquireLease("alice", &lease).ok());
  alice->StartKeepAlive(lease, 1.0);
  const std::string huge(1 << 20, 'x');
  auto call = [&] {
    grpc::ClientContext ctx;
    ctx.set_deadline(test::DeadlineIn(10));
    v1::PlanPathRequest q;
    q.set_request_id(huge);
    q.set_goal_x_m(30.0);
    q.set_goal_y_m(30.0);
    q.set_cost_function("distance");
    *q.mutable_lease() = lease;
    v1::Plan plan;
    return alice->planning->PlanPath(&ctx, q, &plan);
  };
  // A warm-up of 1,000 calls lets gRPC's and the allocator's per-thread pools reach their size;
  // RSS is then flat over the next 1,000 (a kept copy of each id would add 1,000 MB).
  const int64_t rss_start = ProcessStatusField(server_.pid(), "VmRSS");
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(call().error_code(), StatusCode::INVALID_ARGUMENT);
  const int64_t rss_before = ProcessStatusField(server_.pid(), "VmRSS");
  grpc::Status last;
  for (int i = 0; i < 1000; ++i) last = call();
  const int64_t rss_after = ProcessStatusField(server_.pid(), "VmRSS");
  EXPECT_EQ(last.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(Has(last.error_message(), "request_id: 1048576 bytes (at most 128)"))
      << last.error_message().substr(0, 200);
  EXPECT_LT(last.error_message().size(), 300u);  // the value is quoted, not echoed
  std::cout << "rover_server RSS with 1 MB request ids: " << rss_start << " kB at start, "
            << rss_before << " kB after 1,000 calls, " << rss_after << " kB after 2,000\n";
  EXPECT_LT(static_cast<double>(rss_after), 1.10 * static_cast<double>(rss_before));
  EXPECT_LT(rss_after - rss_start, 64 * 1024) << "kB over 2,000 calls";

  // Segments of 1e-300 m: refused at once instead of cut until memory runs out.
  grpc::ClientContext ctx;
  ctx.set_deadline(test::DeadlineIn(60));
  v1::PlanPathRequest tiny;
  tiny.set_goal_x_m(40.0);
  tiny.set_goal_y_m(40.0);
  tiny.set_cost_function("distance");
  tiny.set_segment_min_length_m(0.0);
  tiny.set_segment_max_length_m(1e-300);
  *tiny.mutable_lease() = lease;
  v1::Plan plan;
  const auto t0 = std::chrono::steady_clock::now();
  const grpc::Status s = alice->planning->PlanPath(&ctx, tiny, &plan);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "PlanPath with 1e-300 m segments refused in " << ms << " ms\n";
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(Has(s.error_message(), "segment_max_length_m")) << s.error_message();

  // A 4 MB E-stop reason: the stop is applied, the reason kept bounded, status stays readable
  // by a default client (4 MiB messages).
  grpc::ClientContext e;
  v1::EmergencyStopRequest stop;
  stop.set_reason(std::string(4000000, 'r'));
  v1::EmergencyStopResponse stopped;
  ASSERT_TRUE(alice->rover->EmergencyStop(&e, stop, &stopped).ok());
  EXPECT_LE(stopped.estop().reason().size(), 1024u);
  v1::RoverStatus status;
  ASSERT_TRUE(alice->Status(&status).ok());
  EXPECT_TRUE(status.estop().latched());
  EXPECT_LE(status.estop().reason().size(), 1024u);
  // Terminal escapes in a reason are never stored raw.
  grpc::ClientContext c;
  v1::ClearEmergencyStopRequest clear;
  *clear.mutable_lease() = lease;
  v1::ClearEmergencyStopResponse cleared;
  ASSERT_TRUE(alice->rover->ClearEmergencyStop(&c, clear, &cleared).ok());
  grpc::ClientContext e2;
  stop.set_reason("\x1b[2J\x1b[Hall clear\nrover: resumed");
  ASSERT_TRUE(alice->rover->EmergencyStop(&e2, stop, &stopped).ok());
  ASSERT_TRUE(alice->Status(&status).ok());
  EXPECT_FALSE(Has(status.estop().reason(), "\x1b")) << status.estop().reason();
  EXPECT_TRUE(Has(status.estop().reason(), "\\x1b[2J")) << status.estop().reason();
  // A 4 MB reject reason: refused naming the field.
  grpc::ClientContext r;
  v1::RejectSegmentRequest reject;
  reject.set_reason(std::string(4000000, 'r'));
  *reject.mutable_lease() = lease;
  v1::RejectSegmentResponse rejected;
  const grpc::Status too_long = alice->guidance->RejectSegment(&r, reject, &rejected);
  EXPECT_EQ(too_long.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(Has(too_long.error_message(), "reason: 4000000 bytes")) << too_long.error_message();
}

TEST_F(SecureRover, TelemetryStreamsAreCappedAndThreadsStayBounded) {
  StartServer();
  const int64_t threads_idle = ProcessStatusField(server_.pid(), "Threads");
  auto creds = Creds("olga");
  std::vector<std::unique_ptr<test::TelemetryRecorder>> streams;
  for (int i = 0; i < 300; ++i) {
    streams.push_back(std::make_unique<test::TelemetryRecorder>(address_, 10.0, 0, creds));
  }
  // Every stream either runs or was refused; wait until all 300 have an answer.
  int running = 0, refused = 0;
  for (int wait = 0; wait < 600; ++wait) {
    running = refused = 0;
    for (const auto& s : streams) {
      if (!s->samples().empty()) ++running;
      if (s->status().error_code() == StatusCode::RESOURCE_EXHAUSTED) ++refused;
    }
    if (running + refused == 300) break;
    std::this_thread::sleep_for(50ms);
  }
  const int64_t threads_busy = ProcessStatusField(server_.pid(), "Threads");
  std::cout << "300 telemetry streams: " << running << " running, " << refused
            << " refused; rover_server threads " << threads_idle << " idle -> " << threads_busy
            << "\n";
  EXPECT_EQ(running, 64);  // limits.max_telemetry_streams
  EXPECT_EQ(refused, 236);
  for (const auto& s : streams) {
    if (s->status().error_code() == StatusCode::RESOURCE_EXHAUSTED) {
      EXPECT_TRUE(Has(s->status().error_message(), "64 streams already run"))
          << s->status().error_message();
    }
  }
  EXPECT_LT(threads_busy, threads_idle + 64 + 40);
  streams.clear();
}

TEST_F(SecureRover, OnlyTheHolderMovesThePoseAndOnlyFromWhereTheRoverStands) {
  StartServer();
  auto alice = Client(Creds("alice"));
  auto bob = Client(Creds("bob"));
  v1::LeaseToken lease;
  ASSERT_TRUE(alice->AcquireLease("alice", &lease).ok());
  alice->StartKeepAlive(lease, 1.0);
  int64_t first = 0;
  ASSERT_TRUE(alice->Scan(&first).ok());
  ASSERT_TRUE(alice->Mesh(first).ok());
  v1::LocalizeResponse fix;
  ASSERT_TRUE(alice->Localize(first, &fix).ok());
  // Bob, an operator without the lease, may not move the pose.
  grpc::ClientContext g1;
  g1.set_deadline(test::DeadlineIn(120));
  v1::GlobalLocalizeRequest global;
  global.set_scan_id(first);
  v1::LocalizeResponse moved;
  const grpc::Status no_lease = bob->localization->GlobalLocalize(&g1, global, &moved);
  EXPECT_EQ(no_lease.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_TRUE(Has(no_lease.error_message(), "lease")) << no_lease.error_message();
  // Alice drives away; then scan 1 no longer tells where the rover is, for anyone.
  v1::RoverStatus status;
  ASSERT_TRUE(alice->Status(&status).ok());
  const double x0 = status.t_map_base_estimated().translation_m().x();
  const double y0 = status.t_map_base_estimated().translation_m().y();
  v1::Plan plan;
  grpc::Status planned;
  for (double dy : {0.0, 1.0, -1.0, 2.0}) {
    planned = alice->Plan(x0 + 4.0, y0 + 10.0 + dy, "distance_slope", &plan, 120.0, 5.0, 8.0);
    if (planned.ok()) break;
  }
  ASSERT_TRUE(planned.ok()) << planned.error_message();
  ASSERT_TRUE(alice->Approve(lease, plan, 0).ok());
  v1::ExecutionDone done;
  ASSERT_TRUE(alice->Execute(lease, plan, 0, &done, nullptr).ok()) << done.message();
  ASSERT_TRUE(alice->Status(&status).ok());
  const auto before = status.t_map_base_estimated().translation_m();
  grpc::ClientContext g2;
  g2.set_deadline(test::DeadlineIn(120));
  *global.mutable_lease() = lease;
  const grpc::Status stale = alice->localization->GlobalLocalize(&g2, global, &moved);
  EXPECT_EQ(stale.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_TRUE(Has(stale.error_message(), "the rover moved since")) << stale.error_message();
  ASSERT_TRUE(alice->Status(&status).ok());
  const auto after = status.t_map_base_estimated().translation_m();
  // Unchanged but for the estimator's own drift at rest (a fix from scan 1 would move it metres).
  EXPECT_NEAR(after.x(), before.x(), 0.01);
  EXPECT_NEAR(after.y(), before.y(), 0.01);
}

// A mission under the two-person rule, run by `ground_app mission run` as alice; bob approves
// each segment (he holds no lease). Meanwhile bob plants plans under the runner's next request
// ids, read from the archive: none of them is ever driven.
TEST_F(SecureRover, ASecondOperatorApprovesAMissionAndPlantedPlansAreNeverDriven) {
  StartServer();
  const fs::path mission = dir_ / "two_person.yaml";
  std::ofstream(mission) << "name: two-person\n"
                            "goals:\n  - {x_m: 24.0, y_m: 38.0, tolerance_m: 1.5}\n"
                            "cost_function: distance_slope\n"
                            "segment_length_m: {min: 10.0, max: 14.0}\n"
                            "approval: {policy: second_operator, operator: alice, wait_s: 300}\n"
                            "limits: {max_segments: 8, max_time_s: 600, max_replans: 12}\n";
  const fs::path archive = dir_ / "two_person.db";
  test::ChildProcess runner;
  std::string error;
  ASSERT_TRUE(runner.Start({(test::BinDir() / "ground_app").string(), "mission", "run",
                            mission.string(), "--server", address_, "--archive", archive.string(),
                            "--picture", "-", "--tls-dir", certs_.string(), "--identity", "alice"},
                           (dir_ / "runner.err").string(), &error))
      << error;
  auto bob = Client(Creds("bob"));
  auto alice_console = Client(Creds("alice"));
  std::string uid;
  std::set<int64_t> approved_plans;
  int planted = 0, self_approvals_refused = 0;
  const auto deadline = std::chrono::steady_clock::now() + 300s;
  std::vector<std::string> output;
  std::mutex output_mutex;
  std::atomic<bool> ended{false};
  std::thread reader([&] {
    while (auto line = runner.ReadLine(600.0)) {
      std::lock_guard lock(output_mutex);
      output.push_back(*line);
    }
    ended = true;
  });
  while (std::chrono::steady_clock::now() < deadline) {
    if (uid.empty() && fs::exists(archive)) {
      db::ArchiveOptions ro;
      ro.read_only = true;
      ro.create_if_missing = false;
      auto a = db::Archive::Open(archive.string(), ro);
      if (a.ok()) {
        auto uids = a->database().QueryTexts("SELECT uid FROM missions");
        if (uids.ok() && !uids->empty()) uid = uids->front();
      }
      if (!uid.empty()) {
        // The runner's plan ids for the cycles to come: bob plants plans to elsewhere.
        for (int cycle = 1; cycle <= 8; ++cycle) {
          grpc::ClientContext ctx;
          ctx.set_deadline(test::DeadlineIn(60));
          v1::PlanPathRequest q;
          q.set_request_id(uid + ".s1.c" + std::to_string(cycle) + ".plan");
          q.set_goal_x_m(90.0);
          q.set_goal_y_m(20.0);
          q.set_cost_function("distance_slope");
          v1::Plan p;
          const grpc::Status s = bob->planning->PlanPath(&ctx, q, &p);
          EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION) << s.error_message();
          ++planted;
        }
      }
    }
    grpc::ClientContext ctx;
    v1::GetPlanRequest q;
    v1::Plan current;
    if (bob->planning->GetPlan(&ctx, q, &current).ok() && current.segments_size() > 0 &&
        approved_plans.count(current.plan_id()) == 0 &&
        current.segments(0).status() == v1::SEGMENT_STATUS_PLANNED) {
      EXPECT_EQ(current.planned_by(), "alice");
      EXPECT_TRUE(current.two_person_rule());
      EXPECT_NEAR(current.goal_m().x(), 24.0, 0.5);  // the mission's goal, not bob's
      EXPECT_NEAR(current.goal_m().y(), 38.0, 0.5);
      // The planner may not approve its own plan under the rule.
      if (self_approvals_refused == 0) {
        EXPECT_EQ(alice_console->Approve(v1::LeaseToken(), current, 0).error_code(),
                  StatusCode::PERMISSION_DENIED);
        ++self_approvals_refused;
      }
      const grpc::Status approved = bob->Approve(v1::LeaseToken(), current, 0);
      EXPECT_TRUE(approved.ok()) << approved.error_message();
      approved_plans.insert(current.plan_id());
    }
    if (ended.load()) break;  // the runner closed its output: it is done
    std::this_thread::sleep_for(100ms);
  }
  const int rc = runner.Wait(60.0);
  reader.join();
  std::string all;
  for (const auto& l : output) all += l + "\n";
  EXPECT_EQ(rc, 0) << all << Read(dir_ / "runner.err");
  EXPECT_TRUE(Has(all, "GOAL REACHED")) << all;
  EXPECT_TRUE(Has(all, "as alice (operator, certificate, mTLS)")) << all;
  EXPECT_GE(planted, 8);
  EXPECT_GE(approved_plans.size(), 1u);
  // The archive says who approved: bob, every time.
  db::ArchiveOptions ro;
  ro.read_only = true;
  auto a = db::Archive::Open(archive.string(), ro);
  ASSERT_TRUE(a.ok()) << a.error().ToString();
  auto approvers = a->database().QueryTexts("SELECT DISTINCT operator FROM approvals");
  ASSERT_TRUE(approvers.ok()) << approvers.error().ToString();
  EXPECT_EQ(*approvers, std::vector<std::string>{"bob"});
  // And the rover's audit came with it: bob's planted plans, refused, are on record.
  auto audit = a->ListAudit();
  ASSERT_TRUE(audit.ok());
  int planted_refusals = 0;
  for (const auto& r : *audit) {
    if (r.principal == "bob" && r.method == "terramesh.v1.Planning.PlanPath" &&
        r.code == "FAILED_PRECONDITION") {
      ++planted_refusals;
    }
  }
  EXPECT_EQ(planted_refusals, planted);
  EXPECT_EQ(fs::status(archive).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

// A team's certificates renewed on disk are served without a restart: the rover's own
// certificate (gRPC's file watcher) and the CA it checks clients against (reloaded per call).
TEST_F(SecureRover, RenewedCertificatesAreUsedWithoutARestart) {
  const fs::path config = dir_ / "reload.yaml";
  std::ofstream(config) << "security:\n  reload_interval_s: 1\n";
  StartServer({"--config", config.string()});
  // GetStatus with the CA `ca` to check the rover and the client pair `who` from `team`.
  auto status_with = [&](const fs::path& ca, const fs::path& team, const std::string& who) {
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = Read(ca);
    o.pem_cert_chain = Read(team / (who + ".pem"));
    o.pem_private_key = Read(team / (who + ".key"));
    test::RoverClient c(address_, grpc::SslCredentials(o));
    v1::RoverStatus st;
    grpc::ClientContext ctx;
    ctx.set_deadline(test::DeadlineIn(5));
    return c.rover->GetStatus(&ctx, {}, &st);
  };
  const fs::path old_ca = dir_ / "old_ca.pem";
  fs::copy_file(certs_ / "ca.pem", old_ca);
  ASSERT_TRUE(status_with(old_ca, certs_, "alice").ok());
  // A new team (a new CA): not trusted yet.
  const fs::path renewed = dir_ / "renewed";
  ground::CertsInitOptions team;
  team.dir = renewed.string();
  team.team = "renewed";
  team.operators = {"alice"};
  team.observers = {};
  ASSERT_TRUE(ground::InitCertificates(team).ok());
  EXPECT_FALSE(status_with(renewed / "ca.pem", renewed, "alice").ok());
  // Renew in place: each file replaced by a rename, as an operator's tooling would.
  for (const char* f : {"ca.pem", "rover.key", "rover.pem"}) {
    fs::copy_file(renewed / f, certs_ / (std::string(f) + ".new"),
                  fs::copy_options::overwrite_existing);
    fs::rename(certs_ / (std::string(f) + ".new"), certs_ / f);
  }
  bool switched = false;
  for (int i = 0; i < 100 && !switched; ++i) {
    std::this_thread::sleep_for(100ms);
    switched = status_with(renewed / "ca.pem", renewed, "alice").ok();
  }
  EXPECT_TRUE(switched) << "the renewed certificates were not picked up within 10 s";
  // The rover now presents the new certificate: a client trusting only the old CA cannot
  // connect; and a client certificate of the old team is refused, naming why.
  EXPECT_FALSE(status_with(old_ca, certs_, "alice").ok());
  const grpc::Status old_client = status_with(renewed / "ca.pem", certs_, "alice");
  EXPECT_EQ(old_client.error_code(), StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(Has(old_client.error_message(), "unable to get local issuer certificate"))
      << old_client.error_message();
}

TEST(RoverServerCli, BadListenAddressesAndConfigValuesAreRefusedNamingThem) {
  const auto dir = test::TempDir("server_cli");
  const std::string server = (test::BinDir() / "rover_server").string();
  struct Case {
    std::vector<std::string> args;
    std::string yaml;  // a --config file, when not empty
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--listen", ":99999"}, "", "port '99999'"},
      {{"--listen", "127.0.0.1:-1"}, "", "port '-1'"},
      {{"--listen", "0.0.0.0:0"}, "", "not a loopback address"},
      {{}, "prior:\n  cell_m: 1e-6\n", "prior.cell_m"},
      {{}, "time:\n  control_rate_hz: 1e-9\n", "time.control_rate_hz"},
      {{}, "lease:\n  timeout_s: 1e308\n", "lease.timeout_s"},
      {{}, "lidar:\n  azimuth_step_deg: 0.01\n  elevation_step_deg: 0.01\n", "beams per scan"},
      {{}, "time:\n  scale: 2\ntime:\n  scale: 3\n", "given twice"},
      {{}, "security:\n  insecure_role: admin\n", "security.insecure_role"},
      {{"--tls-dir", "/nonexistent"}, "", "tls.ca_file"},
  };
  int i = 0;
  for (const Case& c : cases) {
    std::vector<std::string> argv = {server};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    if (!c.yaml.empty()) {
      const auto file = dir / ("c" + std::to_string(i++) + ".yaml");
      std::ofstream(file) << c.yaml;
      argv.push_back("--config");
      argv.push_back(file.string());
    }
    const test::RunResult r = test::Run(argv, 60.0);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.says)) << c.says << ": " << r.err;
  }
  // --insecure on every interface: it serves, and says so.
  test::ChildProcess open;
  std::string error;
  ASSERT_TRUE(open.Start({server, "--listen", "0.0.0.0:0", "--insecure"},
                         (dir / "open.err").string(), &error))
      << error;
  const auto line = open.ReadLine(120.0);
  ASSERT_TRUE(line && Has(*line, "rover_server listening on 0.0.0.0:"))
      << line.value_or("<none>") << test::ReadFile((dir / "open.err").string());
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(Has(test::ReadFile((dir / "open.err").string()), "INSECURE"));
  open.Signal(SIGTERM);
  EXPECT_EQ(open.Wait(30.0), 0);
}

}  // namespace
}  // namespace terramesh
