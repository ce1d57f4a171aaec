// The flags every command that talks to a rover takes for its credentials (docs/api.md, "Trust
// model"; docs/operator-guide.md, "Credentials"): --tls-dir DIR --identity NAME for a team set
// made by `ground_app certs init`, or the files one by one, or a bearer token. The environment
// (TERRAMESH_TLS_DIR, TERRAMESH_IDENTITY, TERRAMESH_TOKEN_FILE) fills what the flags leave out.
#pragma once

#include <CLI/CLI.hpp>

#include "common/core/error.hpp"
#include "ground_app/link/rover_link.hpp"

namespace terramesh::ground {

struct LinkCredentialFlags {
  LinkCredentials credentials;
  std::string token_file;
};

void AddLinkCredentialOptions(CLI::App* app, LinkCredentialFlags& flags);

// The credentials in force (flags, then the environment), checked: the files exist, a token
// file holds one line. InvalidArgument naming the flag otherwise.
Result<LinkCredentials> ResolveLinkCredentials(const LinkCredentialFlags& flags);

}  // namespace terramesh::ground
