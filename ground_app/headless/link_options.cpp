#include "ground_app/headless/link_options.hpp"

#include <filesystem>
#include <fstream>

#include "common/core/text.hpp"

namespace terramesh::ground {

void AddLinkCredentialOptions(CLI::App* app, LinkCredentialFlags& f) {
  LinkCredentials& c = f.credentials;
  app->add_option("--tls-dir", c.tls_dir,
                  "mTLS: the folder of `ground_app certs init` (ca.pem, IDENTITY.pem/.key); env "
                  "TERRAMESH_TLS_DIR");
  app->add_option("--identity", c.identity,
                  "mTLS: whose certificate in --tls-dir to present; env TERRAMESH_IDENTITY");
  app->add_option("--tls-ca", c.ca_file,
                  "mTLS: the team CA (PEM) that signs the rover's certificate");
  app->add_option("--tls-cert", c.cert_file, "mTLS: this station's certificate (PEM)");
  app->add_option("--tls-key", c.key_file, "mTLS: this station's private key (PEM)");
  app->add_option("--tls-server-name", c.server_name,
                  "mTLS: the name to expect in the rover's certificate (default: the host)");
  app->add_option("--token-file", f.token_file,
                  "a bearer token (one line) for tools without a certificate; env "
                  "TERRAMESH_TOKEN_FILE");
}

Result<LinkCredentials> ResolveLinkCredentials(const LinkCredentialFlags& f) {
  LinkCredentials c = f.credentials;
  if (!f.token_file.empty()) {
    std::ifstream in(f.token_file);
    if (!in) return InvalidArgument("--token-file: cannot read " + f.token_file);
    std::getline(in, c.token);
  }
  CredentialsFromEnvironment(c);
  while (!c.token.empty() && (c.token.back() == '\r' || c.token.back() == ' ')) c.token.pop_back();
  if (!c.token.empty()) {
    TM_RETURN_IF_ERROR(CheckText("--token-file", c.token, TextLimit{512, false, false}));
  }
  if (c.tls()) {
    if (!std::filesystem::is_regular_file(c.ca())) {
      return InvalidArgument("--tls-dir/--tls-ca: " + Quote(c.ca()) +
                             " is not a file (ground_app certs init DIR writes DIR/ca.pem)");
    }
    if (c.cert().empty() && c.token.empty()) {
      return InvalidArgument(
          "--identity: name whose certificate to present (a file IDENTITY.pem in " + c.tls_dir +
          "), or give --token-file");
    }
    for (const auto& [flag, path] :
         {std::pair<const char*, std::string>{"--tls-cert", c.cert()}, {"--tls-key", c.key()}}) {
      if (!c.cert().empty() && !std::filesystem::is_regular_file(path)) {
        return InvalidArgument(std::string(flag) + ": " + Quote(path) + " is not a file");
      }
    }
  }
  return c;
}

}  // namespace terramesh::ground
