// Standalone asio (ASIO_STANDALONE from CMake, no Boost); websocketpp 0.8.2 needs C++17
// (see CMakeLists.txt).
#include "gust/viz/server.hpp"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace gust::viz {

namespace {
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

const char kMissingPage[] =
    "<!doctype html><html><head><meta charset=\"utf-8\"><title>gust_viz</title></head><body>"
    "<h1>gust_viz</h1><p>The web page is not built: configure with npm available (the build runs "
    "<code>npm ci</code> and <code>npm run build</code> in web/) or pass <code>--web-dir</code>. "
    "The scene is live at <a href=\"/scene.json\">/scene.json</a> and over a WebSocket on this port.</p>"
    "</body></html>";
}  // namespace

const char* mime_type(const std::string& path) {
  static const std::pair<const char*, const char*> kTypes[] = {
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".json", "application/json"}, {".svg", "image/svg+xml"}, {".png", "image/png"},
      {".ico", "image/x-icon"}, {".wasm", "application/wasm"}, {".map", "application/json"},
      {".txt", "text/plain; charset=utf-8"}};
  for (const auto& [ext, type] : kTypes)
    if (ends_with(path, ext)) return type;
  return "application/octet-stream";
}

std::string resolve_web_path(const std::string& root, const std::string& target) {
  std::string rel = target.substr(0, target.find_first_of("?#"));
  if (rel.find('\\') != std::string::npos || rel.find('\0') != std::string::npos) return "";
  while (!rel.empty() && rel.front() == '/') rel.erase(rel.begin());
  if (rel.empty()) rel = "index.html";
  std::stringstream parts(rel);
  std::string seg;
  while (std::getline(parts, seg, '/'))
    if (seg == ".." || seg == ".") return "";
  if (rel.back() == '/') rel += "index.html";
  return root + "/" + rel;
}

struct VizServer::Impl {
  ServerOptions options;
  WsServer ws;
  std::thread thread;
  int port = 0;
  bool has_page = false;

  mutable std::mutex mutex;  // latest, counters (the I/O thread and publishers)
  std::map<std::string, std::string> latest;
  ServerCounters counters;
  // Only touched on the I/O thread.
  std::set<Handle, std::owner_less<Handle>> clients;
  std::atomic<size_t> client_count{0};

  void send(const Handle& h, const std::string& json) {
    websocketpp::lib::error_code ec;
    auto con = ws.get_con_from_hdl(h, ec);
    if (ec || !con) return;
    if (con->get_buffered_amount() > options.max_buffered_bytes) {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.messages_skipped;
      return;
    }
    ec = con->send(json, websocketpp::frame::opcode::text);
    if (!ec) {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.messages_sent;
    }
  }

  void on_http(const Handle& h) {
    auto con = ws.get_con_from_hdl(h);
    const std::string target = con->get_resource();
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.http_requests;
    }
    con->append_header("Cache-Control", "no-cache");
    if (target == "/scene.json" || target.rfind("/scene.json?", 0) == 0) {
      std::string body = "[";
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& [channel, json] : latest) {
          if (body.size() > 1) body += ",";
          body += json;
        }
      }
      body += "]";
      con->append_header("Content-Type", "application/json");
      con->set_body(body);
      con->set_status(websocketpp::http::status_code::ok);
      return;
    }
    if (!has_page && (target == "/" || target == "/index.html")) {
      con->append_header("Content-Type", "text/html; charset=utf-8");
      con->set_body(kMissingPage);
      con->set_status(websocketpp::http::status_code::ok);
      return;
    }
    const std::string file = options.web_dir.empty() ? "" : resolve_web_path(options.web_dir, target);
    std::ifstream in;
    if (!file.empty() && std::filesystem::is_regular_file(file)) in.open(file, std::ios::binary);
    if (!in.is_open()) {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.http_not_found;
      con->append_header("Content-Type", "text/plain; charset=utf-8");
      con->set_body("not found: " + target + "\n");
      con->set_status(websocketpp::http::status_code::not_found);
      return;
    }
    std::ostringstream body;
    body << in.rdbuf();
    con->append_header("Content-Type", mime_type(file));
    con->set_body(body.str());
    con->set_status(websocketpp::http::status_code::ok);
  }

  void on_open(const Handle& h) {
    clients.insert(h);
    client_count = clients.size();
    std::vector<std::string> snapshot;
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.connections_opened;
      for (const auto& [channel, json] : latest) snapshot.push_back(json);
    }
    for (const auto& json : snapshot) send(h, json);
  }

  void on_close(const Handle& h) {
    clients.erase(h);
    client_count = clients.size();
  }
};

VizServer::VizServer(const ServerOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  if (!options.web_dir.empty()) {
    if (!std::filesystem::is_directory(options.web_dir))
      throw std::runtime_error("gust_viz: web directory '" + options.web_dir + "' does not exist");
    m.has_page = std::filesystem::is_regular_file(options.web_dir + "/index.html");
  }
  if (options.port < 0 || options.port > 65535)
    throw std::runtime_error("gust_viz: port " + std::to_string(options.port) + " is not in [0, 65535]");
  m.ws.clear_access_channels(websocketpp::log::alevel::all);
  m.ws.clear_error_channels(websocketpp::log::elevel::all);
  m.ws.init_asio();
  m.ws.set_reuse_addr(true);
  m.ws.set_http_handler([&m](Handle h) { m.on_http(h); });
  m.ws.set_open_handler([&m](Handle h) { m.on_open(h); });
  m.ws.set_close_handler([&m](Handle h) { m.on_close(h); });
  m.ws.set_fail_handler([&m](Handle h) { m.on_close(h); });
  websocketpp::lib::error_code ec;
  const auto address = asio::ip::make_address(options.bind_address, ec);
  if (ec) throw std::runtime_error("gust_viz: bad bind address '" + options.bind_address + "': " + ec.message());
  m.ws.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(options.port)), ec);
  if (ec)
    throw std::runtime_error("gust_viz: cannot listen on " + options.bind_address + ":" +
                             std::to_string(options.port) + ": " + ec.message());
  m.port = m.ws.get_local_endpoint(ec).port();
  m.ws.start_accept(ec);
  if (ec) throw std::runtime_error("gust_viz: cannot accept connections: " + ec.message());
  m.thread = std::thread([&m] {
    try {
      m.ws.run();
    } catch (const std::exception&) {
      // The I/O thread ends; publish() keeps caching and the process keeps running.
    }
  });
}

VizServer::~VizServer() {
  Impl& m = *impl_;
  asio::post(m.ws.get_io_service(), [&m] {
    websocketpp::lib::error_code ec;
    m.ws.stop_listening(ec);
    for (const auto& h : m.clients) m.ws.close(h, websocketpp::close::status::going_away, "server stopping", ec);
  });
  // Give the close frames a moment, then stop the loop whatever the clients do.
  for (int i = 0; i < 50 && m.client_count > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  m.ws.stop();
  if (m.thread.joinable()) m.thread.join();
}

void VizServer::publish(const std::string& channel, std::string json) {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    ++m.counters.published;
    m.latest[channel] = json;
  }
  asio::post(m.ws.get_io_service(), [&m, json = std::move(json)] {
    for (const auto& h : m.clients) m.send(h, json);
  });
}

int VizServer::port() const { return impl_->port; }
size_t VizServer::clients() const { return impl_->client_count; }
bool VizServer::has_page() const { return impl_->has_page; }
ServerCounters VizServer::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counters;
}

}  // namespace gust::viz
