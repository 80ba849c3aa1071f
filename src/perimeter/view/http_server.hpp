// SPDX-License-Identifier: MIT
#pragma once
// A small HTTP/1.1 static file server over POSIX sockets, for the browser
// viewer (`perimeter view`): GET and HEAD only, files from mounted folders
// and in-memory resources, one short-lived thread per connection,
// `Connection: close` after every response.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace perimeter::view {

struct HttpServerConfig {
  std::string host = "127.0.0.1";        ///< IPv4 address to bind (loopback by default)
  std::uint16_t port = 8765;             ///< 0: the system picks a free port
  std::size_t max_request_bytes = 8192;  ///< request line + headers; larger gets 431
  int read_timeout_ms = 5000;            ///< a client that sends no full request by then gets 408
};

/// A parsed request line (headers are read but not used).
struct HttpRequest {
  std::string method;
  std::string target;  ///< as sent, e.g. "/run/metrics.csv?x=1"
};

enum class ParseStatus : std::uint8_t { incomplete, ok, bad_request, too_large };

/// Parses `data` (bytes received so far): ok once the header block ends
/// with an empty line; too_large when it has not ended within `max_bytes`.
ParseStatus parse_request(std::string_view data, std::size_t max_bytes, HttpRequest& out);

/// The file under `root` that URL path `url_path` (after the mount prefix,
/// query removed) names: percent-decoded, and rejected (nullopt) when it
/// has a NUL, a backslash, an empty, "." or ".." segment, or resolves (with
/// symlinks) outside root.
std::optional<std::filesystem::path> resolve_under(const std::filesystem::path& root, std::string_view url_path);

/// Content-Type by file extension (text types with charset=utf-8).
std::string content_type_for(const std::filesystem::path& file);

class HttpServer {
 public:
  /// Binds and listens. Throws perimeter::InputError naming the address
  /// when the host is not an IPv4 address or the port cannot be bound.
  explicit HttpServer(const HttpServerConfig& config);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// The bound port (the chosen one when config.port was 0).
  std::uint16_t port() const noexcept { return port_; }

  /// Serves files of `dir` under URL prefix `prefix` ("/" or "/run/"):
  /// the longest matching prefix wins; "/" alone serves index.html.
  void mount(const std::string& prefix, const std::filesystem::path& dir);

  /// Serves `body` at exactly `path`.
  void add_resource(const std::string& path, const std::string& content_type, std::string body);

  /// Accepts and serves until `stop` becomes true (checked every 100 ms),
  /// then waits for the connections in flight and returns.
  void serve(const std::atomic<bool>& stop);

 private:
  struct Resource {
    std::string content_type;
    std::string body;
  };
  void handle(int fd, const std::atomic<bool>& stop) const;
  void respond(int fd, const HttpRequest& req) const;

  HttpServerConfig config_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::vector<std::pair<std::string, std::filesystem::path>> mounts_;  // longest prefix first
  std::map<std::string, Resource> resources_;
};

}  // namespace perimeter::view
