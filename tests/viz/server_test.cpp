// VizServer: serves files from the web folder, refuses paths outside it, and streams
// updates over WebSocket (websocketpp's own client), the latest per channel on connect.
// C++17 like the server (websocketpp 0.8.2); ASIO_STANDALONE from CMake.
#include <gtest/gtest.h>

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <asio.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "gust/viz/server.hpp"

using namespace gust::viz;

namespace {

// One HTTP/1.0 GET over a plain socket: status line and body (websocketpp answers 1.1).
std::pair<std::string, std::string> http_get(int port, const std::string& target) {
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
  const std::string req = "GET " + target + " HTTP/1.0\r\nHost: localhost\r\n\r\n";
  asio::write(s, asio::buffer(req));
  std::string all;
  asio::error_code ec;
  char buf[4096];
  for (;;) {
    const size_t n = s.read_some(asio::buffer(buf), ec);
    all.append(buf, n);
    if (ec) break;
  }
  const auto eol = all.find("\r\n");
  const auto body = all.find("\r\n\r\n");
  return {all.substr(0, eol), body == std::string::npos ? "" : all.substr(body + 4)};
}

struct TempWeb {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("gust_viz_web_" + std::to_string(::getpid()));
  TempWeb() {
    std::filesystem::create_directories(dir / "assets");
    std::ofstream(dir / "index.html") << "<html>gust page</html>";
    std::ofstream(dir / "assets" / "main.js") << "console.log(1);";
  }
  ~TempWeb() { std::filesystem::remove_all(dir); }
};

using Client = websocketpp::client<websocketpp::config::asio_client>;

// Connects, collects text messages until `want` arrived or 5 s passed.
std::vector<std::string> ws_collect(int port, size_t want, const std::function<void()>& on_open = {}) {
  Client c;
  c.clear_access_channels(websocketpp::log::alevel::all);
  c.clear_error_channels(websocketpp::log::elevel::all);
  c.init_asio();
  std::vector<std::string> got;
  std::mutex m;
  c.set_message_handler([&](websocketpp::connection_hdl h, Client::message_ptr msg) {
    std::lock_guard<std::mutex> lock(m);
    got.push_back(msg->get_payload());
    if (got.size() >= want) c.close(h, websocketpp::close::status::normal, "done");
  });
  c.set_open_handler([&](websocketpp::connection_hdl) {
    if (on_open) std::thread(on_open).detach();
  });
  c.set_close_handler([&](websocketpp::connection_hdl) { c.stop(); });
  websocketpp::lib::error_code ec;
  auto con = c.get_connection("ws://127.0.0.1:" + std::to_string(port) + "/ws", ec);
  EXPECT_FALSE(ec) << ec.message();
  if (ec) return got;
  c.connect(con);
  c.set_timer(5000, [&](const websocketpp::lib::error_code&) { c.stop(); });
  c.run();
  return got;
}

}  // namespace

TEST(VizServer, ServesFilesWithTypesAndRefusesEscapes) {
  TempWeb web;
  ServerOptions o;
  o.port = 0;
  o.web_dir = web.dir.string();
  VizServer server(o);
  ASSERT_GT(server.port(), 0);
  EXPECT_TRUE(server.has_page());
  auto [status, body] = http_get(server.port(), "/");
  EXPECT_EQ(status, "HTTP/1.1 200 OK");
  EXPECT_EQ(body, "<html>gust page</html>");
  std::tie(status, body) = http_get(server.port(), "/assets/main.js?v=2");
  EXPECT_EQ(status, "HTTP/1.1 200 OK");
  EXPECT_EQ(body, "console.log(1);");
  std::tie(status, body) = http_get(server.port(), "/../" + web.dir.filename().string() + "/index.html");
  EXPECT_EQ(status, "HTTP/1.1 404 Not Found");
  std::tie(status, body) = http_get(server.port(), "/missing.js");
  EXPECT_EQ(status, "HTTP/1.1 404 Not Found");
  EXPECT_EQ(server.counters().http_not_found, 2u);
}

TEST(VizServer, WithoutPageServesNoticeAndSceneJson) {
  ServerOptions o;
  o.port = 0;
  VizServer server(o);
  EXPECT_FALSE(server.has_page());
  const auto [status, body] = http_get(server.port(), "/");
  EXPECT_EQ(status, "HTTP/1.1 200 OK");
  EXPECT_NE(body.find("not built"), std::string::npos);
  server.publish("pose", "{\"type\":\"pose\"}");
  server.publish("map", "{\"type\":\"map\",\"n\":1}");
  server.publish("map", "{\"type\":\"map\",\"n\":2}");
  EXPECT_EQ(http_get(server.port(), "/scene.json").second, "[{\"type\":\"map\",\"n\":2},{\"type\":\"pose\"}]");
}

TEST(VizServer, WebSocketClientGetsLatestOnConnectThenLiveUpdates) {
  ServerOptions o;
  o.port = 0;
  VizServer server(o);
  server.publish("map", "{\"type\":\"map\",\"n\":1}");
  server.publish("map", "{\"type\":\"map\",\"n\":2}");  // replaces n=1
  server.publish("path", "{\"type\":\"path\"}");
  const auto got = ws_collect(server.port(), 3, [&] {
    // Once connected (the snapshot is queued on open), a live update.
    for (int i = 0; i < 200 && server.clients() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    server.publish("pose", "{\"type\":\"pose\",\"live\":true}");
  });
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], "{\"type\":\"map\",\"n\":2}");
  EXPECT_EQ(got[1], "{\"type\":\"path\"}");
  EXPECT_EQ(got[2], "{\"type\":\"pose\",\"live\":true}");
  EXPECT_EQ(server.counters().connections_opened, 1u);
  EXPECT_GE(server.counters().messages_sent, 3u);
}

TEST(VizServer, PortInUseAndMissingWebDirAreErrors) {
  ServerOptions o;
  o.port = 0;
  VizServer first(o);
  ServerOptions same;
  same.port = first.port();
  same.bind_address = "127.0.0.1";
  try {
    VizServer second(same);
    FAIL() << "bound a port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << e.what();
  }
  ServerOptions bad;
  bad.port = 0;
  bad.web_dir = "/nonexistent/gust/web";
  EXPECT_THROW({ VizServer s(bad); }, std::runtime_error);
  bad.web_dir.clear();
  bad.bind_address = "not-an-address";
  EXPECT_THROW({ VizServer s(bad); }, std::runtime_error);
}

TEST(ResolveWebPath, MapsTargetsInsideTheRoot) {
  EXPECT_EQ(resolve_web_path("/w", "/"), "/w/index.html");
  EXPECT_EQ(resolve_web_path("/w", "/a/b.js?x#y"), "/w/a/b.js");
  EXPECT_EQ(resolve_web_path("/w", "/sub/"), "/w/sub/index.html");
  EXPECT_EQ(resolve_web_path("/w", "/../etc/passwd"), "");
  EXPECT_EQ(resolve_web_path("/w", "/a/./b"), "");
  EXPECT_EQ(resolve_web_path("/w", "/a\\b"), "");
  EXPECT_STREQ(mime_type("x/index.html"), "text/html; charset=utf-8");
  EXPECT_STREQ(mime_type("a.js"), "text/javascript; charset=utf-8");
  EXPECT_STREQ(mime_type("blob"), "application/octet-stream");
}
