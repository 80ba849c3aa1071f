// SPDX-License-Identifier: MIT
#include "perimeter/runtime/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::runtime {

namespace fs = std::filesystem;

std::string robot_identity(int id) { return "robot_" + std::to_string(id); }

std::vector<std::pair<std::string, std::string>> SecurityFiles::dds_properties() const {
  auto uri = [](const fs::path& p) { return "file:" + p.string(); };
  return {
      {"dds.sec.auth.library.path", "dds_security_auth"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", uri(identity_ca)},
      {"dds.sec.auth.identity_certificate", uri(certificate)},
      {"dds.sec.auth.private_key", uri(private_key)},
      {"dds.sec.crypto.library.path", "dds_security_crypto"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
      {"dds.sec.access.library.path", "dds_security_ac"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", uri(permissions_ca)},
      {"dds.sec.access.governance", uri(governance)},
      {"dds.sec.access.permissions", uri(permissions)},
  };
}

namespace {

// ---- OpenSSL helpers (verification) -------------------------------------

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct CtxFree {
  void operator()(X509_STORE_CTX* c) const { X509_STORE_CTX_free(c); }
};
struct P7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Store = std::unique_ptr<X509_STORE, StoreFree>;

std::string ssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

[[noreturn]] void bad(const fs::path& file, const std::string& what) {
  throw InputError(file.string() + ": " + what + " (security files are checked before DDS starts: refusing to run)");
}

std::string read_file(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) bad(file, "missing (not a regular file)");
  std::ifstream in(file, std::ios::binary);
  if (!in) bad(file, std::string("cannot be read (") + std::strerror(errno) + ")");
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) bad(file, "cannot be read");
  if (s.str().empty()) bad(file, "empty");
  return s.str();
}

Bio mem_bio(const std::string& text) { return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size()))); }

Cert load_cert(const fs::path& file) {
  const std::string text = read_file(file);
  Bio b = mem_bio(text);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) bad(file, "not a PEM X.509 certificate (" + ssl_error() + ")");
  return c;
}

std::string subject(const X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253);
  char* p = nullptr;
  const long n = BIO_get_mem_data(b.get(), &p);
  return std::string(p, static_cast<std::size_t>(n));
}

/// Verifies `cert` against the trust anchor `ca` (dates of both included).
void verify_chain(const fs::path& file, X509* cert, X509* ca, const fs::path& ca_file) {
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  std::unique_ptr<X509_STORE_CTX, CtxFree> ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    bad(file, std::string("certificate not valid against ") + ca_file.filename().string() + ": " +
                  X509_verify_cert_error_string(err));
  }
}

/// The signed content of an S/MIME document, its signature verified
/// against the permissions CA (which must have signed it).
std::string verify_smime(const fs::path& file, X509* ca, const fs::path& ca_file) {
  const std::string text = read_file(file);
  Bio in = mem_bio(text);
  BIO* content_raw = nullptr;
  std::unique_ptr<PKCS7, P7Free> p7(SMIME_read_PKCS7(in.get(), &content_raw));
  Bio content(content_raw);
  if (!p7) bad(file, "not an S/MIME signed document (" + ssl_error() + ")");
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    bad(file, "bad signature: not signed by " + ca_file.filename().string() + " or modified after signing (" +
                  ssl_error() + ")");
  }
  char* p = nullptr;
  const long n = BIO_get_mem_data(out.get(), &p);
  return std::string(p, static_cast<std::size_t>(n));
}

/// Text of the first <tag>...</tag> in xml (trimmed), or "" when absent.
std::string xml_value(const std::string& xml, const std::string& tag, std::size_t from = 0) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const auto a = xml.find(open, from);
  if (a == std::string::npos) return "";
  const auto b = xml.find(close, a);
  if (b == std::string::npos) return "";
  std::string v = xml.substr(a + open.size(), b - a - open.size());
  const auto s = v.find_first_not_of(" \t\r\n"), e = v.find_last_not_of(" \t\r\n");
  return s == std::string::npos ? "" : v.substr(s, e - s + 1);
}

/// CCYY-MM-DDThh:mm:ss (GMT) -> time_t; false when malformed.
bool parse_xml_date(const std::string& s, std::time_t& out) {
  std::tm tm{};
  char tail = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                  &tm.tm_min, &tm.tm_sec, &tail) < 6) {
    return false;
  }
  if (tail != 0 && tail != 'Z') return false;  // offsets: not written by init_security
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  out = timegm(&tm);
  return out != static_cast<std::time_t>(-1);
}

std::string xml_date(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

}  // namespace

SecurityFiles verify_security(const fs::path& dir_in, const std::string& identity) {
  std::error_code ec;
  const fs::path dir = fs::absolute(dir_in, ec);
  if (!fs::is_directory(dir, ec)) bad(dir_in, "no such security folder (create one with `perimeter security init`)");
  SecurityFiles f;
  f.identity = identity;
  f.identity_ca = dir / "identity_ca.pem";
  f.permissions_ca = dir / "permissions_ca.pem";
  f.governance = dir / "governance.p7s";
  f.certificate = dir / identity / "cert.pem";
  f.private_key = dir / identity / "key.pem";
  f.permissions = dir / identity / "permissions.p7s";
  if (!fs::is_directory(dir / identity, ec)) bad(dir / identity, "missing: no credentials for identity " + identity);

  // Both CAs: self-signed and within their validity.
  Cert id_ca = load_cert(f.identity_ca);
  verify_chain(f.identity_ca, id_ca.get(), id_ca.get(), f.identity_ca);
  Cert perm_ca = load_cert(f.permissions_ca);
  verify_chain(f.permissions_ca, perm_ca.get(), perm_ca.get(), f.permissions_ca);

  // The identity: issued by the identity CA, in date, its key matching.
  Cert cert = load_cert(f.certificate);
  verify_chain(f.certificate, cert.get(), id_ca.get(), f.identity_ca);
  {
    const std::string text = read_file(f.private_key);
    Bio b = mem_bio(text);
    Key key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key) bad(f.private_key, "not a PEM private key (unencrypted) (" + ssl_error() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      bad(f.private_key, "does not match the certificate " + f.certificate.string());
    }
  }

  // Governance and permissions: signed by the permissions CA.
  const std::string gov = verify_smime(f.governance, perm_ca.get(), f.permissions_ca);
  if (gov.find("<domain_access_rules>") == std::string::npos) bad(f.governance, "no <domain_access_rules>");
  const std::string perm = verify_smime(f.permissions, perm_ca.get(), f.permissions_ca);
  const std::string sn = subject(cert.get());
  const std::string grant_sn = xml_value(perm, "subject_name");
  if (grant_sn.empty()) bad(f.permissions, "no <grant> with a <subject_name>");
  if (grant_sn != sn) bad(f.permissions, "grant for '" + grant_sn + "', but the certificate is '" + sn + "'");
  std::time_t nb = 0, na = 0;
  const std::string nb_s = xml_value(perm, "not_before"), na_s = xml_value(perm, "not_after");
  if (!parse_xml_date(nb_s, nb)) bad(f.permissions, "validity: not_before '" + nb_s + "': expected CCYY-MM-DDThh:mm:ss");
  if (!parse_xml_date(na_s, na)) bad(f.permissions, "validity: not_after '" + na_s + "': expected CCYY-MM-DDThh:mm:ss");
  const std::time_t now = std::time(nullptr);
  if (now < nb) bad(f.permissions, "not valid before " + nb_s + " (GMT)");
  if (now >= na) bad(f.permissions, "expired: not valid after " + na_s + " (GMT)");
  return f;
}

// ---- init ------------------------------------------------------------------

namespace {

/// Runs `openssl args...` (no shell); throws with its stderr on failure.
void openssl(const std::vector<std::string>& args) {
  int err_pipe[2];
  if (pipe(err_pipe) != 0) throw std::runtime_error("pipe failed");
  std::vector<char*> argv;
  static char name[] = "openssl";
  argv.push_back(name);
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(err_pipe[1], STDERR_FILENO);
    dup2(err_pipe[1], STDOUT_FILENO);
    close(err_pipe[0]);
    close(err_pipe[1]);
    execvp("openssl", argv.data());
    std::fprintf(stderr, "cannot run openssl: %s\n", std::strerror(errno));
    _exit(127);
  }
  close(err_pipe[1]);
  std::string out;
  char buf[512];
  ssize_t n;
  while ((n = read(err_pipe[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  close(err_pipe[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::string cmd = "openssl";
    for (const auto& a : args) cmd += " " + a;
    throw InputError("security init: `" + cmd + "` failed:\n" + out);
  }
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream o(p, std::ios::binary);
  o << text;
  if (!o) throw InputError(p.string() + ": cannot write");
}

std::string random_serial() {
  std::random_device rd;
  char buf[40];
  std::snprintf(buf, sizeof buf, "0x%08x%08x", rd() & 0x7fffffffU, rd());
  return buf;
}

constexpr const char* kCurve = "ec_paramgen_curve:prime256v1";  // ECDSA P-256 (PKI-DH accepts it and RSA-2048)

void make_ca(const fs::path& dir, const std::string& name, const std::string& cn, int days) {
  openssl({"req", "-x509", "-new", "-newkey", "ec", "-pkeyopt", kCurve, "-nodes", "-sha256", "-keyout",
           (dir / "ca" / (name + ".key")).string(), "-out", (dir / (name + ".pem")).string(), "-days",
           std::to_string(days), "-subj", "/O=perimeter/CN=" + cn, "-set_serial", random_serial()});
  fs::permissions(dir / "ca" / (name + ".key"), fs::perms::owner_read | fs::perms::owner_write);
}

void sign_xml(const fs::path& dir, const fs::path& xml, const fs::path& p7s) {
  openssl({"smime", "-sign", "-text", "-in", xml.string(), "-out", p7s.string(), "-signer",
           (dir / "permissions_ca.pem").string(), "-inkey", (dir / "ca" / "permissions_ca.key").string()});
}

std::string domains_xml(const SecurityInitOptions& o, const char* indent) {
  std::ostringstream s;
  s << indent << "<domains><id_range><min>" << o.domain_min << "</min><max>" << o.domain_max
    << "</max></id_range></domains>\n";
  return s.str();
}

std::string topics_xml(const std::vector<std::string>& topics) {
  std::string s = "          <topics>\n";
  for (const auto& t : topics) s += "            <topic>" + t + "</topic>\n";
  return s + "          </topics>\n";
}

std::string topic(int id, const char* kind) { return "rt/perimeter/robot_" + std::to_string(id) + "/" + kind; }

}  // namespace

void init_security(const io::Scenario& sc, const fs::path& out, const SecurityInitOptions& o) {
  if (o.days < 1) throw InputError("--days: expected at least 1, got " + std::to_string(o.days));
  if (o.domain_min < 0 || o.domain_max > 232 || o.domain_min > o.domain_max) {
    throw InputError("--domains: expected MIN:MAX with 0 <= MIN <= MAX <= 232");
  }
  std::error_code ec;
  if (fs::exists(out / "identity_ca.pem", ec) || fs::exists(out / "ca", ec)) {
    throw InputError(out.string() + ": already holds a security folder (refusing to overwrite its CAs)");
  }
  fs::create_directories(out / "ca", ec);
  if (ec) throw InputError(out.string() + ": cannot create the folder (" + ec.message() + ")");
  fs::permissions(out / "ca", fs::perms::owner_all, ec);

  make_ca(out, "identity_ca", "perimeter identity CA", o.days);
  make_ca(out, "permissions_ca", "perimeter permissions CA", o.days);

  // Governance: no unauthenticated participant, join access control, and
  // every topic's discovery, liveliness and data encrypted.
  std::string gov =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
      "  <domain_access_rules>\n"
      "    <domain_rule>\n" +
      domains_xml(o, "      ") +
      "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      "      <enable_join_access_control>true</enable_join_access_control>\n"
      "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      "      <topic_access_rules>\n"
      "        <topic_rule>\n"
      "          <topic_expression>*</topic_expression>\n"
      "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
      "          <enable_read_access_control>true</enable_read_access_control>\n"
      "          <enable_write_access_control>true</enable_write_access_control>\n"
      "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
      "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
      "        </topic_rule>\n"
      "      </topic_access_rules>\n"
      "    </domain_rule>\n"
      "  </domain_access_rules>\n"
      "</dds>\n";
  write_text(out / "governance.xml", gov);
  sign_xml(out, out / "governance.xml", out / "governance.p7s");

  std::vector<int> ids;
  for (const auto& r : sc.robots) ids.push_back(r.id);
  const std::time_t now = std::time(nullptr);
  const std::string not_before = xml_date(now - 3600);  // an hour of clock skew between machines
  const std::string not_after = xml_date(now + static_cast<std::time_t>(o.days) * 86400);

  auto identity = [&](const std::string& name, const std::vector<std::string>& publish,
                      const std::vector<std::string>& subscribe) {
    const fs::path d = out / name;
    fs::create_directories(d, ec);
    if (ec) throw InputError(d.string() + ": cannot create (" + ec.message() + ")");
    const fs::path csr = d / "cert.csr";
    openssl({"req", "-new", "-newkey", "ec", "-pkeyopt", kCurve, "-nodes", "-sha256", "-keyout",
             (d / "key.pem").string(), "-out", csr.string(), "-subj", "/O=perimeter/CN=" + name});
    fs::permissions(d / "key.pem", fs::perms::owner_read | fs::perms::owner_write);
    openssl({"x509", "-req", "-in", csr.string(), "-CA", (out / "identity_ca.pem").string(), "-CAkey",
             (out / "ca" / "identity_ca.key").string(), "-set_serial", random_serial(), "-sha256", "-days",
             std::to_string(o.days), "-out", (d / "cert.pem").string()});
    fs::remove(csr, ec);
    std::string p =
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
        "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
        "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
        "  <permissions>\n"
        "    <grant name=\"" + name + "\">\n"
        "      <subject_name>CN=" + name + ",O=perimeter</subject_name>\n"
        "      <validity>\n"
        "        <not_before>" + not_before + "</not_before>\n"
        "        <not_after>" + not_after + "</not_after>\n"
        "      </validity>\n"
        "      <allow_rule>\n" +
        domains_xml(o, "        ") +
        "        <publish>\n" + topics_xml(publish) + "        </publish>\n"
        "        <subscribe>\n" + topics_xml(subscribe) + "        </subscribe>\n"
        "      </allow_rule>\n"
        "      <default>DENY</default>\n"
        "    </grant>\n"
        "  </permissions>\n"
        "</dds>\n";
    write_text(d / "permissions.xml", p);
    sign_xml(out, d / "permissions.xml", d / "permissions.p7s");
  };

  std::vector<std::string> poses, cmds_status;
  for (int id : ids) {
    poses.push_back(topic(id, "pose"));
    cmds_status.push_back(topic(id, "cmd_vel"));
    cmds_status.push_back(topic(id, "status"));
  }
  std::vector<std::string> world_sub = cmds_status;
  world_sub.insert(world_sub.end(), poses.begin(), poses.end());  // launch keeps time on a pose topic
  identity(kWorldIdentity, poses, world_sub);
  for (int id : ids) identity(robot_identity(id), {topic(id, "cmd_vel"), topic(id, "status")}, poses);

  // Self-check: what was written verifies.
  verify_security(out, kWorldIdentity);
  for (int id : ids) verify_security(out, robot_identity(id));
}

}  // namespace perimeter::runtime
