// SPDX-License-Identifier: MIT
#include "perimeter/view/http_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <list>

#include "perimeter/core/error.hpp"

namespace perimeter::view {
namespace {

const char* reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 431: return "Request Header Fields Too Large";
    default: return "Internal Server Error";
  }
}

bool send_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::send(fd, data, n, MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

std::string head(int status, const std::string& type, std::size_t length, const std::string& extra = "") {
  std::string h = "HTTP/1.1 " + std::to_string(status) + " " + reason(status) + "\r\n";
  h += "Content-Type: " + type + "\r\n";
  h += "Content-Length: " + std::to_string(length) + "\r\n";
  h += "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n";
  h += extra;
  h += "\r\n";
  return h;
}

void send_error(int fd, int status, const std::string& extra = "") {
  const std::string body = std::to_string(status) + " " + reason(status) + "\n";
  const std::string h = head(status, "text/plain; charset=utf-8", body.size(), extra);
  send_all(fd, h.data(), h.size()) && send_all(fd, body.data(), body.size());
}

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

ParseStatus parse_request(std::string_view data, std::size_t max_bytes, HttpRequest& out) {
  const std::size_t end = data.find("\r\n\r\n");
  if (end == std::string_view::npos) return data.size() >= max_bytes ? ParseStatus::too_large : ParseStatus::incomplete;
  if (end + 4 > max_bytes) return ParseStatus::too_large;
  const std::string_view line = data.substr(0, data.find("\r\n"));
  const std::size_t s1 = line.find(' ');
  const std::size_t s2 = s1 == std::string_view::npos ? s1 : line.find(' ', s1 + 1);
  if (s1 == std::string_view::npos || s2 == std::string_view::npos || line.find(' ', s2 + 1) != std::string_view::npos)
    return ParseStatus::bad_request;
  const std::string_view method = line.substr(0, s1);
  const std::string_view target = line.substr(s1 + 1, s2 - s1 - 1);
  const std::string_view version = line.substr(s2 + 1);
  if (method.empty() || target.empty() || target[0] != '/' || (version != "HTTP/1.1" && version != "HTTP/1.0"))
    return ParseStatus::bad_request;
  for (char c : method)
    if (c < 'A' || c > 'Z') return ParseStatus::bad_request;
  for (unsigned char c : target)
    if (c <= 0x20 || c >= 0x7f) return ParseStatus::bad_request;
  out.method = std::string(method);
  out.target = std::string(target);
  return ParseStatus::ok;
}

std::optional<std::filesystem::path> resolve_under(const std::filesystem::path& root, std::string_view url_path) {
  std::string decoded;
  for (std::size_t i = 0; i < url_path.size(); ++i) {
    char c = url_path[i];
    if (c == '%') {
      if (i + 2 >= url_path.size()) return std::nullopt;
      const int hi = hex(url_path[i + 1]);
      const int lo = hex(url_path[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    }
    if (c == '\0' || c == '\\') return std::nullopt;
    decoded += c;
  }
  std::filesystem::path rel;
  std::size_t pos = 0;
  while (pos <= decoded.size()) {
    const std::size_t slash = decoded.find('/', pos);
    const std::string seg = decoded.substr(pos, slash == std::string::npos ? std::string::npos : slash - pos);
    if (seg.empty() || seg == "." || seg == "..") return std::nullopt;
    rel /= seg;
    if (slash == std::string::npos) break;
    pos = slash + 1;
  }
  std::error_code ec;
  const std::filesystem::path base = std::filesystem::canonical(root, ec);
  if (ec) return std::nullopt;
  const std::filesystem::path full = std::filesystem::weakly_canonical(base / rel, ec);
  if (ec) return std::nullopt;
  // Inside root after symlinks: base is a prefix of full, component-wise.
  auto b = base.begin();
  auto f = full.begin();
  for (; b != base.end(); ++b, ++f)
    if (f == full.end() || *b != *f) return std::nullopt;
  return full;
}

std::string content_type_for(const std::filesystem::path& file) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},  {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},          {".csv", "text/csv; charset=utf-8"},
      {".yaml", "application/yaml"},          {".yml", "application/yaml"},
      {".txt", "text/plain; charset=utf-8"},  {".png", "image/png"},
      {".svg", "image/svg+xml"},              {".pdf", "application/pdf"},
      {".bin", "application/octet-stream"},   {".mcap", "application/octet-stream"},
      {".ico", "image/x-icon"},               {".map", "application/json"}};
  const auto it = types.find(file.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

HttpServer::HttpServer(const HttpServerConfig& config) : config_(config) {
  const std::string where = config.host + ":" + std::to_string(config.port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(config.port);
  if (::inet_pton(AF_INET, config.host.c_str(), &addr.sin_addr) != 1)
    throw InputError("view: --host: expected an IPv4 address, got '" + config.host + "'");
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw InputError("view: cannot create a socket: " + std::string(std::strerror(errno)));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd_, 64) != 0) {
    const std::string err = std::strerror(errno);
    ::close(listen_fd_);
    throw InputError("view: --port: cannot listen on " + where + ": " + err + " (try --port 0 for a free port)");
  }
  socklen_t len = sizeof addr;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

HttpServer::~HttpServer() {
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void HttpServer::mount(const std::string& prefix, const std::filesystem::path& dir) {
  mounts_.emplace_back(prefix, dir);
  std::stable_sort(mounts_.begin(), mounts_.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
}

void HttpServer::add_resource(const std::string& path, const std::string& content_type, std::string body) {
  resources_[path] = Resource{content_type, std::move(body)};
}

void HttpServer::serve(const std::atomic<bool>& stop) {
  struct Worker {
    std::thread thread;
    std::shared_ptr<std::atomic<bool>> done;
  };
  std::list<Worker> workers;
  auto reap = [&](bool all) {
    for (auto it = workers.begin(); it != workers.end();) {
      if (all || it->done->load()) {
        it->thread.join();
        it = workers.erase(it);
      } else {
        ++it;
      }
    }
  };
  while (!stop.load()) {
    pollfd p{listen_fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    reap(false);
    if (r <= 0) continue;  // timeout or EINTR (a signal): check stop
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    if (workers.size() >= 64) {  // bounded: a flood is refused, not queued
      send_error(fd, 500);
      ::close(fd);
      continue;
    }
    auto done = std::make_shared<std::atomic<bool>>(false);
    workers.push_back(Worker{std::thread([this, fd, done, &stop] {
                               handle(fd, stop);
                               ::close(fd);
                               done->store(true);
                             }),
                             done});
  }
  reap(true);
}

void HttpServer::handle(int fd, const std::atomic<bool>& stop) const {
  std::string data;
  char buf[2048];
  int waited = 0;
  HttpRequest req;
  for (;;) {
    const ParseStatus st = parse_request(data, config_.max_request_bytes, req);
    if (st == ParseStatus::ok) break;
    if (st == ParseStatus::bad_request) return send_error(fd, 400);
    if (st == ParseStatus::too_large) return send_error(fd, 431);
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (stop.load()) return;
    if (r == 0) {
      waited += 100;
      if (waited >= config_.read_timeout_ms) return send_error(fd, 408);
      continue;
    }
    if (r < 0) {
      if (errno == EINTR) continue;
      return;
    }
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return;  // closed before a full request
    data.append(buf, static_cast<std::size_t>(n));
  }
  respond(fd, req);
}

void HttpServer::respond(int fd, const HttpRequest& req) const {
  if (req.method != "GET" && req.method != "HEAD") return send_error(fd, 405, "Allow: GET, HEAD\r\n");
  const bool with_body = req.method == "GET";
  std::string path = req.target.substr(0, req.target.find_first_of("?#"));
  if (path == "/") path = "/index.html";
  if (const auto it = resources_.find(path); it != resources_.end()) {
    const std::string h = head(200, it->second.content_type, it->second.body.size());
    send_all(fd, h.data(), h.size()) && (!with_body || send_all(fd, it->second.body.data(), it->second.body.size()));
    return;
  }
  for (const auto& [prefix, dir] : mounts_) {
    if (path.compare(0, prefix.size(), prefix) != 0) continue;
    const auto file = resolve_under(dir, std::string_view(path).substr(prefix.size()));
    if (!file) return send_error(fd, 404);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*file, ec)) return send_error(fd, 404);
    std::ifstream in(*file, std::ios::binary);
    const auto size = std::filesystem::file_size(*file, ec);
    if (!in || ec) return send_error(fd, 403);
    const std::string h = head(200, content_type_for(*file), static_cast<std::size_t>(size));
    if (!send_all(fd, h.data(), h.size()) || !with_body) return;
    std::vector<char> chunk(1 << 16);
    std::uintmax_t left = size;
    while (left > 0 && in) {
      in.read(chunk.data(), static_cast<std::streamsize>(std::min<std::uintmax_t>(left, chunk.size())));
      const std::size_t got = static_cast<std::size_t>(in.gcount());
      if (got == 0 || !send_all(fd, chunk.data(), got)) return;
      left -= got;
    }
    return;
  }
  send_error(fd, 404);
}

}  // namespace perimeter::view
