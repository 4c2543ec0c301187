// The live server; see server.hpp. Boost.Beast over Boost.Asio: one network thread runs every
// connection's reads, writes and frame timers; chunks are made on a thread pool and their
// completion posted back to the network thread, which owns all connection state.
#include "orate/server/server.hpp"

#include <utility>  // before Asio: Boost 1.74 uses std::exchange without including it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <queue>
#include <sstream>
#include <thread>
#include <sys/resource.h>
#include <unistd.h>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/pipeline/default_avatar.hpp"
#include "orate/pipeline/default_motion_database.hpp"
#include "orate/server/live_session.hpp"
#include "orate/server/phrases.hpp"
#include "orate/server/protocol.hpp"

namespace orate::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kLateSeconds = 0.05;
constexpr int kWorkerNice = 5;
constexpr std::size_t kReadBytes = 64 * 1024;
constexpr auto kHttpTimeout = std::chrono::seconds(30);
constexpr std::size_t kMaxHttpHeaderBytes = 16 * 1024;

std::int64_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::int64_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::int64_t>(sysconf(_SC_PAGESIZE));
}

std::string_view mime_type(std::string_view path) {
  auto ends = [&](std::string_view ext) { return path.ends_with(ext); };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".glb")) return "model/gltf-binary";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".wasm")) return "application/wasm";
  return "application/octet-stream";
}

// A request path that names a file under the web root: letters, digits and ._-/ only, no "..",
// no hidden files.
std::optional<std::string> safe_path(std::string_view target) {
  const std::string_view path = target.substr(0, target.find('?'));
  if (path.empty() || path.front() != '/') return std::nullopt;
  std::string out(path == "/" ? "/index.html" : path);
  for (char c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ||
          c == '/'))
      return std::nullopt;
  if (out.find("/.") != std::string::npos || out.find("//") != std::string::npos)
    return std::nullopt;
  return out;
}

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return std::move(bytes).str();
}

// The worker threads: chunks are made most urgent first (the session whose frames run out
// soonest, an utterance's first piece at once), not in the order they were asked for.
class WorkQueue {
 public:
  explicit WorkQueue(int threads) {
    for (int i = 0; i < threads; ++i)
      threads_.emplace_back([this] {
        // Below the network thread, so that frames go out on time while chunks are made.
        setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), kWorkerNice);
        serve();
      });
  }
  ~WorkQueue() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    ready_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  void push(Clock::time_point deadline, std::function<void()> job) {
    {
      std::lock_guard lock(mutex_);
      jobs_.push({deadline, order_++, std::move(job)});
    }
    ready_.notify_one();
  }

 private:
  struct Item {
    Clock::time_point deadline;
    std::uint64_t order = 0;
    std::function<void()> job;
    bool operator<(const Item& other) const {  // the top of the heap: the earliest deadline
      return deadline != other.deadline ? deadline > other.deadline : order > other.order;
    }
  };
  void serve() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
        if (stopping_) return;
        job = std::move(const_cast<Item&>(jobs_.top()).job);
        jobs_.pop();
      }
      job();
    }
  }
  std::mutex mutex_;
  std::condition_variable ready_;
  std::priority_queue<Item> jobs_;
  std::uint64_t order_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace

struct Server::Impl {
  ServerOptions options;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  WorkQueue pool;
  const body::MotionDatabase* db = nullptr;
  std::shared_ptr<const std::string> avatar_glb;
  std::optional<net::signal_set> signals;

  // Owned by the network thread; stats() copies them under the mutex.
  mutable std::mutex stats_mutex;
  ServerStats counters;
  std::int64_t next_session = 1;

  explicit Impl(ServerOptions o)
      : options(std::move(o)), pool(options.workers) {}

  void accept();
  void count(const std::function<void(ServerStats&)>& change) {
    std::lock_guard lock(stats_mutex);
    change(counters);
  }
};

namespace {

// One WebSocket session (protocol.md).
class LiveConnection : public std::enable_shared_from_this<LiveConnection> {
 public:
  LiveConnection(Server::Impl& server, beast::tcp_stream stream)
      : server_(server), ws_(std::move(stream)), timer_(server.ioc) {}

  void accept(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    // The message limit is kept here (read): Beast 1.74's own closes the socket while the client
    // still sends, so the client often sees a reset instead of the 1009 close.
    ws_.read_message_max(0);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->open_deadline();
      self->read();
    });
  }

 private:
  struct Outgoing {
    std::string bytes;
    bool binary = false;
    std::optional<websocket::close_reason> close;  // a close frame instead of a message
  };

  struct PendingAudio {
    std::string id;
    int rate = 16000;
    std::string transcript, language;
    std::vector<float> samples;  // not yet sent to the session
    std::size_t total = 0;       // samples received
    PauseFinder pauses;          // over `samples`, when there is no transcript
  };

  // Session time: 0 until `ready` is sent.
  double clock() const {
    return started_ ? std::chrono::duration<double>(Clock::now() - t0_).count() : 0.0;
  }

  // Closed if no `open` comes within kOpenTimeoutSeconds.
  void open_deadline() {
    timer_.expires_after(std::chrono::milliseconds(static_cast<int>(kOpenTimeoutSeconds * 1000)));
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec || self->session_ || self->closed_) return;
      self->send_close(websocket::close_code::policy_error, "no open message in time");
    });
  }

  // A message is read in parts, so that one over kMaxMessageBytes is refused before it is
  // held: an error, then a close (1009) that reads and drops the rest of it.
  void read() {
    ws_.async_read_some(in_, kReadBytes, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) return end();  // closed or reset
    if (in_.size() > kMaxMessageBytes) {
      in_.consume(in_.size());
      send_error("too_large", fmt::format("the message is larger than {} bytes", kMaxMessageBytes));
      return send_close(websocket::close_code::too_big, "message too big");
    }
    if (!ws_.is_message_done()) return read();
    const bool binary = ws_.got_binary();
    const std::string data = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    if (closed_) return;
    try {
      if (binary) on_binary(data);
      else on_text(data);
    } catch (const ProtocolError& e) {
      send_error(e.code(), e.what());
    } catch (const std::exception& e) {
      send_error("bad_message", e.what());
    }
    if (!closed_) read();
  }

  void on_binary(const std::string& data) {
    if (!pending_audio_) throw ProtocolError("bad_message", "binary data outside audio_start ... audio_end");
    if (data.size() % 2) throw ProtocolError("bad_message", "audio: an odd number of bytes (16-bit samples)");
    PendingAudio& a = *pending_audio_;
    const std::size_t samples = data.size() / 2;
    a.total += samples;
    if (a.total > static_cast<std::size_t>(kMaxClientAudioSeconds * a.rate)) {
      pending_audio_.reset();
      throw ProtocolError("too_large", fmt::format("audio: more than {} s in one utterance; it is dropped",
                                                   kMaxClientAudioSeconds));
    }
    const std::size_t arrived = a.samples.size();
    for (std::size_t i = 0; i < samples; ++i) {
      std::int16_t s = 0;
      std::memcpy(&s, data.data() + 2 * i, 2);
      a.samples.push_back(static_cast<float>(s) / 32768.0f);
    }
    if (!a.transcript.empty() || !session_) return;  // a transcript is aligned once it is whole
    // Speech alone is animated piece by piece as it arrives, cut at its pauses.
    a.pauses.append(std::span<const float>(a.samples).subspan(arrived));
    while (const auto cut = a.pauses.find()) {
      std::vector<float> piece(a.samples.begin(), a.samples.begin() + static_cast<std::ptrdiff_t>(*cut));
      a.samples.erase(a.samples.begin(), a.samples.begin() + static_cast<std::ptrdiff_t>(*cut));
      a.pauses.drop(*cut);
      submit_piece(a, std::move(piece), false);
    }
  }

  // A piece of arriving speech to the session (silence alone is not sent: nothing to animate).
  void submit_piece(const PendingAudio& a, std::vector<float> samples, bool last) {
    const bool sound = std::any_of(samples.begin(), samples.end(),
                                   [](float x) { return std::abs(x) > kSilenceFloor; });
    if (!sound) samples.clear();
    if (samples.empty() && !last) return;
    const double now = clock();
    session_->stream_audio(a.id, audio::resample({std::move(samples), a.rate}, audio::kInternalSampleRate),
                           a.language, last, now);
    if (started_) flush(now);
    schedule_work();
  }

  void on_text(const std::string& data) {
    const Message message = parse_message(data);
    const nlohmann::json& m = message.json;
    const std::string& type = message.type;
    if (type == "ping") {
      nlohmann::json pong{{"type", "pong"}, {"t", session_ ? clock() : 0.0}};
      if (auto it = m.find("id"); it != m.end()) pong["id"] = *it;
      return send(pong.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    }
    if (type == "close") return send_close(websocket::close_code::normal, "closed by the client");
    if (type == "open") return on_open(m);
    if (type != "say" && type != "audio_start" && type != "audio_end" && type != "interrupt")
      throw ProtocolError("unknown_type", fmt::format("unknown message type '{}' (types: open, say, "
                                                      "audio_start, audio_end, interrupt, ping, close)",
                                                      type.substr(0, 64)));
    if (!session_) throw ProtocolError("not_open", "send 'open' first");
    const double now = clock();
    if (type == "say") {
      if (m.find("text") == m.end()) throw ProtocolError("bad_message", "say: 'text' is required");
      const std::string text = string_field(m, "text", "");
      if (text.size() > kMaxSayBytes)
        throw ProtocolError("too_large", fmt::format("say: the text is {} bytes; at most {}",
                                                     text.size(), kMaxSayBytes));
      bool markup = true;
      if (auto it = m.find("markup"); it != m.end()) {
        if (!it->is_boolean()) throw ProtocolError("bad_message", "say: 'markup' must be true or false");
        markup = it->get<bool>();
      }
      if (session_->queued() >= kMaxQueuedUtterances)
        throw ProtocolError("queue_full", fmt::format("say: {} utterances are already waiting",
                                                      kMaxQueuedUtterances));
      session_->say(utterance_id(m), text, markup, now);
    } else if (type == "audio_start") {
      if (pending_audio_) throw ProtocolError("bad_message", "audio_start: an utterance is already open");
      const double rate = number_field(m, "sample_rate", 0.0);
      if (!(rate >= 8000 && rate <= 48000) || rate != std::floor(rate))
        throw ProtocolError("bad_message", "audio_start: 'sample_rate' must be an integer in [8000, 48000]");
      pending_audio_ = PendingAudio{utterance_id(m), static_cast<int>(rate),
                                    string_field(m, "transcript", ""), string_field(m, "language", ""),
                                    {}, 0, PauseFinder(static_cast<int>(rate))};
    } else if (type == "audio_end") {
      if (!pending_audio_) throw ProtocolError("bad_message", "audio_end: no audio_start before it");
      PendingAudio a = std::move(*pending_audio_);
      pending_audio_.reset();
      if (a.transcript.empty()) return submit_piece(a, std::move(a.samples), true);
      if (a.samples.empty()) throw ProtocolError("bad_message", "audio_end: the utterance has no samples");
      if (session_->queued() >= kMaxQueuedUtterances)
        throw ProtocolError("queue_full", fmt::format("audio_end: {} utterances are already waiting",
                                                      kMaxQueuedUtterances));
      audio::AudioBuffer buffer{std::move(a.samples), a.rate};
      session_->speak(a.id, audio::resample(buffer, audio::kInternalSampleRate), a.transcript,
                      a.language, now);
    } else {
      pending_audio_.reset();  // speech still arriving is dropped with the rest
      session_->interrupt(now);
    }
    if (started_) flush(now);
    schedule_work();
  }

  std::string utterance_id(const nlohmann::json& m) {
    std::string id = string_field(m, "id", "");
    if (id.size() > 256) throw ProtocolError("bad_message", "'id' is longer than 256 bytes");
    return id.empty() ? fmt::format("u{}", ++utterances_) : id;
  }

  void on_open(const nlohmann::json& m) {
    if (session_) throw ProtocolError("bad_message", "open: the session is already open");
    OpenRequest request = parse_open(m);
    std::int64_t sessions = 0;
    server_.count([&](ServerStats& s) { sessions = s.sessions; });
    if (sessions >= server_.options.max_sessions) {
      send_error("unavailable", fmt::format("the server holds {} sessions, its limit", sessions));
      return send_close(websocket::close_code::try_again_later, "too many sessions");
    }
    try {
      session_ = std::make_shared<LiveSession>(*server_.db, std::move(request.live));
    } catch (const Error& e) {
      throw ProtocolError("bad_message", fmt::format("open: {}", e.what()));
    }
    binary_ = request.binary_frames;
    audio_ = request.audio;
    timer_.cancel();
    server_.count([](ServerStats& s) {
      ++s.sessions;
      ++s.sessions_total;
    });
    counted_ = true;
    session_id_ = std::to_string(server_.next_session++);
    schedule_work();  // the first idle chunk; `ready` follows it (start)
  }

  // The clock starts once the first frames are made, so the first is not late.
  void start() {
    started_ = true;
    t0_ = Clock::now();
    send(ready_json(*session_, session_id_));
    tick();
  }

  // Sends what is due and waits for the next frame's time.
  void tick() {
    if (closed_ || !session_) return;
    const double now = clock();
    flush(now);
    if (closed_) return;  // a client that does not read is dropped while sending
    schedule_work();
    const double fps = session_->options().fps;
    const double next = static_cast<double>(session_->frames_sent()) / fps;
    // The next frame's time, or soon when it is overdue (its chunk is still being made).
    if (next <= now && session_->frames_sent() != underrun_frame_) {
      underrun_frame_ = session_->frames_sent();
      server_.count([](ServerStats& s) { ++s.underruns; });
    }
    const double wait = std::max(next - clock(), next <= now ? 0.004 : 0.0);
    timer_.expires_after(std::chrono::microseconds(static_cast<std::int64_t>(wait * 1e6)));
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->tick();
    });
  }

  void flush(double now) {
    const std::shared_ptr<LiveSession> session = session_;  // send() may end the session
    if (!session) return;
    LiveOutput out = session->take_due(now);
    for (const LiveEvent& e : out.events) send(event_json(e));
    if (audio_)
      for (const LiveAudio& a : out.audio) send(binary_ ? audio_binary(a) : audio_json(a), binary_);
    if (out.frames.empty()) return;
    const double fps = session->options().fps;
    std::int64_t late = 0;
    double worst = 0.0;
    for (const LiveFrame& f : out.frames) {
      const double lateness = now - static_cast<double>(f.index) / fps;
      worst = std::max(worst, lateness);
      if (lateness > kLateSeconds) {
        ++late;
        log::info("live: session {} sent frame {} {:.0f} ms late", session_id_, f.index, lateness * 1e3);
      }
      send(binary_ ? frame_binary(f, fps) : frame_json(f, fps), binary_);
    }
    server_.count([&](ServerStats& s) {
      s.frames += static_cast<std::int64_t>(out.frames.size());
      s.late_frames += late;
      s.max_lateness = std::max(s.max_lateness, worst);
    });
  }

  // At most two chunks at once per session: a piece, and idle frames while it is made.
  void schedule_work() {
    if (working_ >= 2 || closed_ || !session_) return;
    const std::optional<double> deadline = session_->work_deadline(clock());
    if (!deadline) return;
    ++working_;
    const Clock::time_point due =
        started_ ? t0_ + std::chrono::microseconds(static_cast<std::int64_t>(*deadline * 1e6))
                 : Clock::now();
    server_.pool.push(due, [self = shared_from_this(), session = session_, t0 = t0_,
                            started = started_] {
      session->work(started ? std::chrono::duration<double>(Clock::now() - t0).count() : 0.0);
      net::post(self->server_.ioc, [self] {
        --self->working_;
        if (self->closed_) return;
        if (!self->started_) return self->start();
        self->flush(self->clock());
        self->schedule_work();
      });
    });
  }

  void send_error(std::string_view code, std::string_view message) {
    send(error_json(code, message));
  }

  void send(std::string bytes, bool binary = false) {
    if (closed_ || closing_) return;
    unsent_ += bytes.size();
    if (unsent_ > kMaxUnsentBytes) {
      log::info("live: a client is not reading ({} bytes unsent); disconnecting it", unsent_);
      return abort();
    }
    outgoing_.push_back({std::move(bytes), binary, std::nullopt});
    if (!writing_) write_next();
  }

  void send_close(websocket::close_code code, std::string reason) {
    if (closed_ || closing_) return;
    closing_ = true;
    outgoing_.push_back({"", false, websocket::close_reason(code, reason)});
    if (!writing_) write_next();
  }

  void write_next() {
    if (outgoing_.empty() || closed_) {
      writing_ = false;
      return;
    }
    writing_ = true;
    Outgoing& next = outgoing_.front();
    if (next.close) {
      ws_.async_close(*next.close, [self = shared_from_this()](beast::error_code) { self->end(); });
      return;
    }
    ws_.binary(next.binary);
    ws_.async_write(net::buffer(next.bytes),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      if (ec) return self->end();
                      self->unsent_ -= self->outgoing_.front().bytes.size();
                      self->outgoing_.pop_front();
                      self->write_next();
                    });
  }

  // Drops the connection at once (a client that does not read cannot take a close frame).
  void abort() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
    end();
  }

  // The session ends: nothing it queued goes on.
  void end() {
    if (closed_) return;
    closed_ = true;
    timer_.cancel();
    outgoing_.clear();
    unsent_ = 0;
    session_.reset();
    if (counted_) server_.count([](ServerStats& s) { --s.sessions; });
    counted_ = false;
  }

  Server::Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer in_;
  net::steady_timer timer_;
  std::deque<Outgoing> outgoing_;
  std::size_t unsent_ = 0;
  bool writing_ = false, closing_ = false, closed_ = false, counted_ = false;
  int working_ = 0;  // chunks being made
  bool started_ = false;
  std::string session_id_;
  std::int64_t underrun_frame_ = -1;
  std::shared_ptr<LiveSession> session_;
  bool binary_ = false, audio_ = true;
  Clock::time_point t0_;
  std::optional<PendingAudio> pending_audio_;
  int utterances_ = 0;
};

// Plain HTTP: the viewer's files, the built-in avatar, /stats; an upgrade at /live becomes a
// LiveConnection.
class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(Server::Impl& server, tcp::socket socket)
      : server_(server), stream_(std::move(socket)) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(kMaxHttpHeaderBytes);
    parser_->body_limit(64 * 1024);
    stream_.expires_after(kHttpTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_read(ec);
                     });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec != http::error::end_of_stream && ec != beast::error::timeout) {
        // A malformed request gets one answer before the connection closes.
        auto response = std::make_shared<http::response<http::string_body>>(http::status::bad_request, 11);
        response->set(http::field::content_type, "text/plain");
        response->body() = "bad request\n";
        response->keep_alive(false);
        response->prepare_payload();
        return write(response);
      }
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return;
    }
    http::request<http::string_body> request = parser_->release();
    if (websocket::is_upgrade(request)) {
      if (request.target() == "/live") {
        stream_.expires_never();
        std::make_shared<LiveConnection>(server_, std::move(stream_))->accept(std::move(request));
        return;
      }
    }
    write(respond(request));
  }

  std::shared_ptr<http::response<http::string_body>> respond(
      const http::request<http::string_body>& request) {
    auto response = std::make_shared<http::response<http::string_body>>();
    response->version(request.version());
    response->keep_alive(request.keep_alive());
    response->set(http::field::server, "orate");
    auto text = [&](http::status status, std::string body) {
      response->result(status);
      response->set(http::field::content_type, "text/plain; charset=utf-8");
      response->body() = std::move(body);
    };
    const std::string target(request.target());
    if (request.method() != http::verb::get && request.method() != http::verb::head) {
      text(http::status::method_not_allowed, "only GET and HEAD\n");
    } else if (target == "/live") {
      text(http::status::upgrade_required, "the live endpoint takes a WebSocket (docs/protocol.md)\n");
    } else if (target == "/stats") {
      const ServerStats s = [&] {
        std::lock_guard lock(server_.stats_mutex);
        return server_.counters;
      }();
      response->result(http::status::ok);
      response->set(http::field::content_type, "application/json");
      response->body() = nlohmann::json{{"connections", s.connections},
                                        {"sessions", s.sessions},
                                        {"sessions_total", s.sessions_total},
                                        {"frames", s.frames},
                                        {"late_frames", s.late_frames},
                                        {"underruns", s.underruns},
                                        {"max_lateness", s.max_lateness},
                                        {"rss_bytes", resident_bytes()}}
                             .dump();
    } else if (target == "/avatar/default.glb" && server_.avatar_glb) {
      response->result(http::status::ok);
      response->set(http::field::content_type, "model/gltf-binary");
      response->body() = *server_.avatar_glb;
    } else if (const auto path = safe_path(target); !path) {
      text(http::status::not_found, "not found\n");
    } else if (server_.options.web_root.empty()) {
      text(http::status::not_found, "orate serve: no viewer folder (--web)\n");
    } else if (auto body = read_file(server_.options.web_root / path->substr(1)); !body) {
      text(http::status::not_found, "not found\n");
    } else {
      response->result(http::status::ok);
      response->set(http::field::content_type, std::string(mime_type(*path)));
      response->set(http::field::cache_control, "no-cache");
      response->body() = std::move(*body);
    }
    response->prepare_payload();
    if (request.method() == http::verb::head) response->body().clear();
    return response;
  }

  void write(std::shared_ptr<http::response<http::string_body>> response) {
    http::async_write(stream_, *response,
                      [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
                        if (!ec && response->keep_alive()) return self->read();
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
                      });
  }

  Server::Impl& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

void Server::Impl::accept() {
  acceptor.async_accept(ioc, [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      count([](ServerStats& s) { ++s.connections; });
      std::make_shared<HttpConnection>(*this, std::move(socket))->read();
    } else {
      log::warn("serve: accept failed: {}", ec.message());  // e.g. out of file descriptors
    }
    accept();
  });
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& s = *impl_;
  if (s.options.port < 0 || s.options.port > 65535) fail("serve: --port must be in [0, 65535]");
  if (s.options.max_sessions < 1 || s.options.max_sessions > 10000)
    fail("serve: --max-sessions must be in [1, 10000]");
  if (s.options.workers < 1 || s.options.workers > 64) fail("serve: workers must be in [1, 64]");
  beast::error_code ec;
  const net::ip::address address = net::ip::make_address(s.options.host, ec);
  if (ec) fail("serve: '{}' is not an IP address", s.options.host);
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(s.options.port));
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) fail("serve: cannot listen on {}:{}: {}", s.options.host, s.options.port, ec.message());
  s.db = &pipeline::default_motion_database();
  pipeline::default_lip_model();
  if (s.options.serve_avatar) {
    const avatar::Avatar avatar = pipeline::load_default_avatar();
    auto bytes = read_file(avatar.source);
    if (!bytes) fail("serve: cannot read the built-in avatar {}", avatar.source);
    s.avatar_glb = std::make_shared<const std::string>(std::move(*bytes));
  }
}

Server::~Server() { stop(); }

int Server::port() const { return impl_->acceptor.local_endpoint().port(); }

void Server::run(bool handle_signals) {
  Impl& s = *impl_;
  if (handle_signals) {
    s.signals.emplace(s.ioc, SIGINT, SIGTERM);
    s.signals->async_wait([&s](beast::error_code, int) { s.ioc.stop(); });
  }
  s.accept();
  s.ioc.run();
}

void Server::stop() { impl_->ioc.stop(); }

ServerStats Server::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  ServerStats out = impl_->counters;
  out.rss_bytes = resident_bytes();
  return out;
}

}  // namespace orate::server
