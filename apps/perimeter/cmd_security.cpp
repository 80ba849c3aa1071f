// SPDX-License-Identifier: MIT
// perimeter security init --scenario S --out DIR [--days N] [--domains MIN:MAX]
//   DDS Security credentials for a fleet (docs/runtime.md, "Security").
#ifdef PERIMETER_HAVE_RUNTIME
#include <cstdio>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/runtime/security.hpp"

namespace perimeter::cli {
namespace {

struct SecurityOptions {
  std::string scenario;
  std::string out;
  std::string domains;
  std::string check_identity;
  runtime::SecurityInitOptions init;
};

int security_init(SecurityOptions& o) {
  const io::Scenario sc = load_scenario(o.scenario);
  if (!o.domains.empty()) {
    char tail = 0;
    if (std::sscanf(o.domains.c_str(), "%d:%d%c", &o.init.domain_min, &o.init.domain_max, &tail) != 2) {
      throw InputError("--domains '" + o.domains + "': expected MIN:MAX (DDS domain ids)");
    }
  }
  runtime::init_security(sc, o.out, o.init);
  std::printf("wrote %s/: identity_ca.pem, permissions_ca.pem, governance.p7s, world/, robot_<id>/ for %zu robots "
              "(CA keys in %s/ca/: keep them off the robots)\n",
              o.out.c_str(), sc.robots.size(), o.out.c_str());
  return 0;
}

int security_check(SecurityOptions& o) {
  const runtime::SecurityFiles f = runtime::verify_security(o.out, o.check_identity);
  std::printf("%s: %s: valid (certificate %s, permissions %s)\n", o.out.c_str(), f.identity.c_str(),
              f.certificate.c_str(), f.permissions.c_str());
  return 0;
}

void add_security(CLI::App& app, Action& action) {
  auto o = std::make_shared<SecurityOptions>();
  CLI::App* cmd = app.add_subcommand("security", "DDS Security credentials for the fleet runtime (OpenSSL)");
  cmd->require_subcommand(1);
  CLI::App* init = cmd->add_subcommand("init", "Create CAs, per-robot certificates, governance and permissions");
  init->add_option("--scenario,-s", o->scenario, "Scenario file (YAML): one identity per robot")->required();
  init->add_option("--out,-o", o->out, "Folder to create")->required();
  init->add_option("--days", o->init.days, "Validity of certificates and permissions [days] (default 365)");
  init->add_option("--domains", o->domains, "MIN:MAX DDS domains allowed (default 0:230)");
  init->footer(
      "\nWrites identity_ca.pem, permissions_ca.pem, governance.xml/.p7s (authentication required,\n"
      "encrypted discovery and data), world/ and robot_<id>/ (cert.pem, key.pem, permissions.xml/.p7s:\n"
      "robot K may publish only rt/perimeter/robot_K/{cmd_vel,status}, the world only the poses),\n"
      "ca/ (the CAs' private keys). Signed with `openssl smime`. Use with --security DIR on\n"
      "agent, world and launch.");
  init->callback([o, &action] { action = [o] { return security_init(*o); }; });
  CLI::App* chk = cmd->add_subcommand("check", "Verify one identity's files as agent/world do before starting");
  chk->add_option("dir", o->out, "Security folder")->required();
  chk->add_option("--identity", o->check_identity, "world or robot_<id>")->required();
  chk->callback([o, &action] { action = [o] { return security_check(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("security", add_security);

}  // namespace perimeter::cli
#endif
