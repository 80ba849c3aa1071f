// SPDX-License-Identifier: MIT
#include "perimeter/view/http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>

#include "perimeter/core/error.hpp"

namespace perimeter::view {
namespace {

namespace fs = std::filesystem;

// Sends raw bytes to 127.0.0.1:port and returns everything the server sends
// back before it closes the connection.
std::string raw_exchange(std::uint16_t port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return out;
}

std::string get(std::uint16_t port, const std::string& target) {
  return raw_exchange(port, "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
}
int status(const std::string& response) { return response.size() > 12 ? std::stoi(response.substr(9, 3)) : 0; }
std::string body(const std::string& response) { return response.substr(response.find("\r\n\r\n") + 4); }
bool has_header(const std::string& response, const std::string& line) {
  return (response.substr(0, response.find("\r\n\r\n")) + "\r\n").find("\r\n" + line + "\r\n") != std::string::npos;
}

void write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("perimeter_http_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "page" / "js");
    fs::create_directories(root_ / "run");
    write(root_ / "page" / "index.html", "<!doctype html><p>hi</p>");
    write(root_ / "page" / "js" / "main.js", "export const x = 1;\n");
    write(root_ / "run" / "metrics.csv", "t,W\n0,1\n");
    write(root_ / "secret.txt", "do not serve");
    fs::create_symlink(root_ / "secret.txt", root_ / "run" / "link.txt");
    HttpServerConfig cfg;
    cfg.port = 0;
    cfg.max_request_bytes = 1024;
    cfg.read_timeout_ms = 300;
    server_ = std::make_unique<HttpServer>(cfg);
    server_->mount("/", root_ / "page");
    server_->mount("/run/", root_ / "run");
    server_->add_resource("/api/scene.json", "application/json", "{\"a\":1}");
    thread_ = std::thread([this] { server_->serve(stop_); });
  }
  void TearDown() override {
    stop_ = true;
    thread_.join();
    fs::remove_all(root_);
  }
  fs::path root_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<HttpServer> server_;
  std::thread thread_;
};

TEST_F(ServerTest, ServesFilesWithTheirTypes) {
  ASSERT_NE(server_->port(), 0);
  const std::string r = get(server_->port(), "/");
  EXPECT_EQ(status(r), 200);
  EXPECT_TRUE(has_header(r, "Content-Type: text/html; charset=utf-8"));
  EXPECT_TRUE(has_header(r, "Content-Length: 24"));  // "<!doctype html><p>hi</p>"
  EXPECT_EQ(body(r), "<!doctype html><p>hi</p>");
  const std::string js = get(server_->port(), "/js/main.js?v=2");
  EXPECT_EQ(status(js), 200);
  EXPECT_TRUE(has_header(js, "Content-Type: text/javascript; charset=utf-8"));
  EXPECT_EQ(body(js), "export const x = 1;\n");
  const std::string csv = get(server_->port(), "/run/metrics.csv");
  EXPECT_TRUE(has_header(csv, "Content-Type: text/csv; charset=utf-8"));
  EXPECT_EQ(body(csv), "t,W\n0,1\n");
  const std::string api = get(server_->port(), "/api/scene.json");
  EXPECT_TRUE(has_header(api, "Content-Type: application/json"));
  EXPECT_EQ(body(api), "{\"a\":1}");
  EXPECT_EQ(status(get(server_->port(), "/run/missing.csv")), 404);
  EXPECT_EQ(status(get(server_->port(), "/js")), 404);  // a folder is not a file
}

TEST_F(ServerTest, NoWayOutOfTheMountedFolders) {
  for (const char* t : {"/run/../secret.txt", "/../secret.txt", "/run/%2e%2e/secret.txt", "/run/%2E%2E%2Fsecret.txt",
                        "/run//etc/passwd", "/run/link.txt", "/run/%00", "/run/a%2", "/run/..%5csecret.txt"}) {
    const std::string r = get(server_->port(), t);
    EXPECT_EQ(status(r), 404) << t;
    EXPECT_EQ(r.find("do not serve"), std::string::npos) << t;
  }
}

TEST_F(ServerTest, GetAndHeadOnly) {
  const std::string head = raw_exchange(server_->port(), "HEAD /run/metrics.csv HTTP/1.1\r\n\r\n");
  EXPECT_EQ(status(head), 200);
  EXPECT_TRUE(has_header(head, "Content-Length: 8"));
  EXPECT_EQ(body(head), "");
  const std::string post = raw_exchange(server_->port(), "POST /run/metrics.csv HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(status(post), 405);
  EXPECT_TRUE(has_header(post, "Allow: GET, HEAD"));
}

TEST_F(ServerTest, BadAndOversizedRequests) {
  EXPECT_EQ(status(raw_exchange(server_->port(), "GARBAGE\r\n\r\n")), 400);
  EXPECT_EQ(status(raw_exchange(server_->port(), "GET /x HTTP/9.9\r\n\r\n")), 400);
  EXPECT_EQ(status(raw_exchange(server_->port(), "GET x HTTP/1.1\r\n\r\n")), 400);
  // 2000 bytes of headers against max_request_bytes = 1024.
  EXPECT_EQ(status(raw_exchange(server_->port(), "GET / HTTP/1.1\r\nX: " + std::string(2000, 'a') + "\r\n\r\n")), 431);
  // An incomplete request is timed out (read_timeout_ms = 300).
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(status(raw_exchange(server_->port(), "GET / HTTP/1.1\r\n")), 408);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
}

TEST(HttpServer, StopsPromptlyAndRefusesABusyPort) {
  HttpServerConfig cfg;
  cfg.port = 0;
  HttpServer a(cfg);
  cfg.port = a.port();
  EXPECT_THROW(HttpServer b(cfg), InputError);
  cfg.host = "localhost-not-an-ip";
  EXPECT_THROW(HttpServer c(cfg), InputError);
  std::atomic<bool> stop{false};
  std::thread t([&] { a.serve(stop); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto t0 = std::chrono::steady_clock::now();
  stop = true;
  t.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1000));  // polls every 100 ms
}

TEST(ParseRequest, Cases) {
  HttpRequest r;
  EXPECT_EQ(parse_request("GET / HTTP/1.1\r\nHost: x\r\n", 100, r), ParseStatus::incomplete);
  EXPECT_EQ(parse_request("GET /a?b HTTP/1.0\r\n\r\n", 100, r), ParseStatus::ok);
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.target, "/a?b");
  EXPECT_EQ(parse_request("get / HTTP/1.1\r\n\r\n", 100, r), ParseStatus::bad_request);
  EXPECT_EQ(parse_request("GET  / HTTP/1.1\r\n\r\n", 100, r), ParseStatus::bad_request);
  EXPECT_EQ(parse_request(std::string(100, 'G'), 100, r), ParseStatus::too_large);
  EXPECT_EQ(parse_request("GET / HTTP/1.1\r\nX: " + std::string(90, 'a') + "\r\n\r\n", 100, r), ParseStatus::too_large);
}

TEST(ContentType, ByExtension) {
  EXPECT_EQ(content_type_for("a/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type_for("x.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type_for("x.css"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type_for("summary.json"), "application/json");
  EXPECT_EQ(content_type_for("fig.png"), "image/png");
  EXPECT_EQ(content_type_for("noext"), "application/octet-stream");
}

}  // namespace
}  // namespace perimeter::view
