// The viewer's HTTP + WebSocket server (websocketpp on standalone asio, one port): plain
// GETs get the built page from web_dir, a WebSocket upgrade (any path, the page uses /ws)
// gets the scene as a stream of JSON text messages.
//
// Every published update is one channel's full state, so the server keeps the latest of
// each channel and sends them all to a client when it connects: a page opened mid-flight
// shows the whole scene at once. A client that cannot keep up (more than
// max_buffered_bytes queued) skips updates until it drains; the next update of the same
// channel carries the newest state anyway.
//
// GET /scene.json returns the latest updates as one JSON array (debugging, curl).
// Without web_dir/index.html, GET / returns a short page saying the web build is missing.
//
// The server runs its own I/O thread; publish() may be called from any thread.
// (Compiled as C++17: websocketpp 0.8.2 does not build as C++20; this header keeps it out.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace gust::viz {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";  // "0.0.0.0" to serve other hosts (containers)
  int port = 8080;                          // 0: any free port (see VizServer::port())
  std::string web_dir;                      // the built page (index.html + assets)
  size_t max_buffered_bytes = 8u << 20;     // per client
};

struct ServerCounters {
  uint64_t http_requests = 0;
  uint64_t http_not_found = 0;
  uint64_t connections_opened = 0;
  uint64_t messages_sent = 0;
  uint64_t messages_skipped = 0;  // slow client
  uint64_t published = 0;
};

class VizServer {
 public:
  // Binds and starts serving. Throws std::runtime_error naming the address on failure
  // (port in use, bad address), or when web_dir is given but is not a directory.
  explicit VizServer(const ServerOptions& options);
  ~VizServer();
  VizServer(const VizServer&) = delete;
  VizServer& operator=(const VizServer&) = delete;

  // Sends `json` (one update of `channel`) to every client and keeps it as that
  // channel's latest. Thread-safe, never blocks on clients.
  void publish(const std::string& channel, std::string json);

  int port() const;  // the bound port
  size_t clients() const;
  ServerCounters counters() const;
  // Whether web_dir holds an index.html.
  bool has_page() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The Content-Type for a file name by its extension (application/octet-stream if unknown).
const char* mime_type(const std::string& path);
// The file under `root` a request target names, or "" when it is not a safe relative
// path (".." segments, backslashes, NUL). "/" and "" -> "index.html"; the query and
// fragment are ignored.
std::string resolve_web_path(const std::string& root, const std::string& target);

}  // namespace gust::viz
