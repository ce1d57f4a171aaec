// `ground_app certs ...`: a team's credentials (docs/operator-guide.md, "Credentials").
//   certs init DIR [--team NAME] [--rover-host HOST]... [--operators A,B] [--observers C]
//                  [--supervisors D] [--days N] [--json]
//   certs issue DIR NAME --role ROLE [--days N] [--json]
//   certs token NAME --role ROLE --tokens FILE --out FILE [--json]
#include <memory>
#include <ostream>

#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/json_util.hpp"
#include "ground_app/model/certificates.hpp"

namespace terramesh::ground {
namespace {

struct CertsIssueOptions {
  std::string dir, name, role;
  int days = 365;
  bool json = false;
};

struct CertsTokenOptions {
  std::string name, role, tokens, out;
  bool json = false;
};

void Report(const std::vector<WrittenFile>& files, bool json, CommandContext& ctx) {
  if (json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& f : files) list.push_back({{"path", f.path}, {"what", f.what}});
    ctx.EmitJson({{"written", std::move(list)}});
    return;
  }
  for (const auto& f : files) *ctx.out << f.path << "  " << f.what << "\n";
}

}  // namespace

void AddCertsCommands(CLI::App& app, CommandContext& ctx) {
  auto* group = app.add_subcommand("certs", "make a team's CA, certificates and tokens");
  group->require_subcommand(1);

  auto init = std::make_shared<CertsInitOptions>();
  auto json_init = std::make_shared<bool>(false);
  auto* i = group->add_subcommand(
      "init", "a team CA, the rover's certificate and one per person, into a new DIR");
  i->add_option("dir", init->dir, "folder to create (0700)")->required();
  i->add_option("--team", init->team, "the team's name (the certificates' O)");
  i->add_option("--rover-host", init->rover_hosts,
                "a host name or address the rover is reached at (besides localhost)");
  i->add_option("--operators", init->operators, "operators' names (default: operator)")
      ->delimiter(',');
  i->add_option("--observers", init->observers, "observers' names (default: observer)")
      ->delimiter(',');
  i->add_option("--supervisors", init->supervisors, "supervisors' names")->delimiter(',');
  i->add_option("--days", init->valid_days, "validity of every certificate, days");
  i->add_flag("--json", *json_init, "machine-readable output");
  i->callback([init, json_init, &ctx] {
    auto written = InitCertificates(*init);
    if (!written.ok()) {
      ctx.Fail(*json_init, ExitCodeFor(written.error()), written.error());
      return;
    }
    Report(*written, *json_init, ctx);
    if (!*json_init) {
      *ctx.out << "serve it: rover_server --tls-dir " << init->dir << "\n"
               << "connect:  ground_app ... --tls-dir " << init->dir << " --identity NAME\n";
    }
  });

  auto issue = std::make_shared<CertsIssueOptions>();
  auto* s = group->add_subcommand("issue", "one more person's certificate from DIR's CA");
  s->add_option("dir", issue->dir, "a folder made by certs init")->required();
  s->add_option("name", issue->name, "the person's or tool's name (the CN)")->required();
  s->add_option("--role", issue->role, "observer, operator or supervisor")->required();
  s->add_option("--days", issue->days, "validity, days");
  s->add_flag("--json", issue->json, "machine-readable output");
  s->callback([issue, &ctx] {
    auto role = api::ParseRole(issue->role);
    if (!role.ok()) {
      ctx.Fail(issue->json, ExitCode::kBadInput, role.error());
      return;
    }
    auto written = IssueInto(issue->dir, issue->name, *role, issue->days);
    if (!written.ok()) {
      ctx.Fail(issue->json, ExitCodeFor(written.error()), written.error());
      return;
    }
    Report(*written, issue->json, ctx);
  });

  auto token = std::make_shared<CertsTokenOptions>();
  auto* t = group->add_subcommand(
      "token", "a bearer token for a tool without a certificate (its hash goes to the rover)");
  t->add_option("name", token->name, "the tool's name")->required();
  t->add_option("--role", token->role, "observer, operator or supervisor")->required();
  t->add_option("--tokens", token->tokens, "the rover's tokens file (rover_server --tokens)")
      ->required();
  t->add_option("--out", token->out, "where to write the token itself (0600)")->required();
  t->add_flag("--json", token->json, "machine-readable output");
  t->callback([token, &ctx] {
    auto role = api::ParseRole(token->role);
    if (!role.ok()) {
      ctx.Fail(token->json, ExitCode::kBadInput, role.error());
      return;
    }
    auto issued = IssueToken(token->name, *role, token->tokens, token->out);
    if (!issued.ok()) {
      ctx.Fail(token->json, ExitCodeFor(issued.error()), issued.error());
      return;
    }
    if (token->json) {
      ctx.EmitJson({{"name", token->name},
                    {"role", token->role},
                    {"token_file", token->out},
                    {"tokens_file", token->tokens},
                    {"sha256", issued->sha256}});
      return;
    }
    *ctx.out << "token for " << token->name << " (" << token->role << ") in " << token->out
             << "; its SHA-256 appended to " << token->tokens << "\n";
  });
}

}  // namespace terramesh::ground
