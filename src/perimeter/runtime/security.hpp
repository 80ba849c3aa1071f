// SPDX-License-Identifier: MIT
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "perimeter/io/scenario.hpp"

namespace perimeter::runtime {

/// The DDS Security files of one participant (docs/runtime.md, "Security"),
/// all absolute paths, checked by verify_security().
struct SecurityFiles {
  std::filesystem::path identity_ca;     ///< identity CA certificate (PEM)
  std::filesystem::path permissions_ca;  ///< permissions CA certificate (PEM)
  std::filesystem::path governance;      ///< governance.p7s (S/MIME, signed by the permissions CA)
  std::filesystem::path certificate;     ///< this participant's identity certificate (PEM)
  std::filesystem::path private_key;     ///< its private key (PEM)
  std::filesystem::path permissions;     ///< its permissions.p7s (S/MIME, signed by the permissions CA)
  std::string identity;                  ///< "world" or "robot_<id>"

  /// The dds.sec.* participant QoS properties (builtin PKI-DH, Permissions
  /// access control, AES-GCM-GMAC crypto plugins), as name/value pairs.
  std::vector<std::pair<std::string, std::string>> dds_properties() const;
};

/// Name of a robot's identity in a security folder: "robot_<id>".
std::string robot_identity(int id);
/// The world's identity (also used by `launch`'s own time-keeping reader).
inline constexpr const char* kWorldIdentity = "world";

/// The files of `identity` in a folder written by init_security(), verified
/// before any participant exists (fail closed): every file present and
/// readable; the CA certificates self-signed and within their validity; the
/// identity certificate issued by the identity CA and within its validity;
/// the private key matching it; governance and permissions S/MIME documents
/// with a valid signature of the permissions CA; the permissions' grant for
/// this certificate's subject and within its validity dates.
/// Throws perimeter::InputError naming the file and what is wrong.
SecurityFiles verify_security(const std::filesystem::path& dir, const std::string& identity);

struct SecurityInitOptions {
  int days = 365;                 ///< validity of certificates and permissions [days]
  int domain_min = 0, domain_max = 230;  ///< DDS domains the governance and permissions allow
};

/// `perimeter security init`: writes into `out` an identity CA and a
/// permissions CA (ca/, private keys 0600), per identity (world, robot_<id>
/// for every robot of the scenario) a key and a certificate of the identity
/// CA, and permissions allowing robot K to publish only
/// rt/perimeter/robot_K/{cmd_vel,status} (subscribing to every pose), the
/// world to publish only the poses (subscribing to every cmd_vel, status and
/// pose); governance.xml with authentication required, join access control,
/// encrypted discovery, liveliness and data. Both XML documents are signed
/// (S/MIME) with the permissions CA. Uses the `openssl` program (PATH).
/// Throws perimeter::InputError (bad options, openssl failing).
void init_security(const io::Scenario& scenario, const std::filesystem::path& out, const SecurityInitOptions& options);

}  // namespace perimeter::runtime
