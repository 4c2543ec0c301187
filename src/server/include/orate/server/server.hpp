// `orate serve`: the live server (docs/protocol.md). HTTP for the viewer's files and the built-in
// avatar, a WebSocket at /live for sessions; every session's frames are paced to the wall clock
// on one network thread while chunks are made on a pool of worker threads.
//
//   orate::server::ServerOptions options;
//   options.port = 0;                                  // any free port
//   orate::server::Server server(options);            // binds; loads the defaults
//   std::thread thread([&] { server.run(); });
//   ... connect to ws://127.0.0.1:server.port()/live ...
//   server.stop();
//   thread.join();
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace orate::server {

struct ServerOptions {
  std::string host = "127.0.0.1";  // the address to bind; any other only when asked
  int port = 8080;                 // 0: any free port
  std::filesystem::path web_root;  // the viewer's files; empty: no viewer (404)
  int max_sessions = 64;           // [1, 10000]
  int workers = 2;                 // chunk-making threads; [1, 64]
  bool serve_avatar = true;        // /avatar/default.glb: the built-in avatar (made at start)
};

// Counters since the server started (GET /stats answers them as JSON).
struct ServerStats {
  std::int64_t connections = 0;      // accepted, ever
  std::int64_t sessions = 0;         // open now
  std::int64_t sessions_total = 0;
  std::int64_t frames = 0;           // sent
  std::int64_t late_frames = 0;      // sent more than 50 ms after their time
  double max_lateness = 0.0;         // seconds
  std::int64_t underruns = 0;        // frames due before their chunk was made
  std::int64_t rss_bytes = 0;        // the process's resident memory now
};

class Server {
 public:
  // Binds and listens (throws orate::Error when it cannot) and loads the built-in motion
  // database, lip model and avatar, so the first session does not wait for them.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;  // the bound port
  // Serves until stop() (or SIGINT / SIGTERM when handle_signals): blocks.
  void run(bool handle_signals = false);
  void stop();  // any thread
  ServerStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace orate::server
