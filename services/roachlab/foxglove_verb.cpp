// `roachlab foxglove`: a Foxglove WebSocket bridge (protocol v1) for the live topics, and the live
// page (services/roachlab/web) served by the same port (docs/live-view.md). Every DDS topic is a
// channel of CDR messages with the IDL as its schema; the derived views of
// roachlab_liveview (robot, trail, desired path, predicted trajectory, commands, status) are
// JSON channels for Foxglove's 3D and Plot panels and the page.
//
// Threads: websocketpp runs on one thread (`io`), which alone touches connections and
// subscriptions; DDS callbacks post their messages to it. A client that does not keep up (more
// than --client-buffer-mib queued) loses messages, counted, instead of growing the bridge.
#define ASIO_STANDALONE
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "learning_verbs.hpp"
#include "roach_idl_text.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/dds/serialized.hpp"
#include "roachlab/liveview/foxglove_protocol.hpp"
#include "roachlab/liveview/views.hpp"
#include "roachlab/runtime/cli_checks.hpp"

#ifndef ROACHLAB_WEB_DIR
#define ROACHLAB_WEB_DIR ""
#endif

namespace roachlab::cli {
namespace {

namespace lv = liveview;
using Server = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

struct FoxgloveOptions {
  std::string bind = "127.0.0.1";
  int port = 8765;
  std::string web_dir = ROACHLAB_WEB_DIR;
  std::size_t client_buffer_mib = 16;
};

// The files of the live page, by URL path; nothing else is served.
const std::map<std::string, std::pair<std::string, std::string>>& web_files() {
  static const std::map<std::string, std::pair<std::string, std::string>> f{
      {"/", {"index.html", "text/html; charset=utf-8"}},
      {"/index.html", {"index.html", "text/html; charset=utf-8"}},
      {"/live.js", {"live.js", "text/javascript; charset=utf-8"}},
      {"/live.css", {"live.css", "text/css; charset=utf-8"}},
  };
  return f;
}

class Bridge {
 public:
  Bridge(runtime::ServiceApp& app, const FoxgloveOptions& o) : app_(app), o_(o) {
    std::uint32_t id = 1;
    for (const auto& t : dds::kAllTopics)
      add_channel({id++, std::string(t.name), "cdr", std::string(t.type),
                   std::string(idl::kRoachIdl), "omgidl"});
    for (const auto& v : lv::LiveView::channels())
      add_channel({id++, v.topic, "json", v.schema_name, v.schema, "jsonschema"});
    subscribers_ = std::make_unique<std::atomic<int>[]>(id);
    session_ = std::to_string(wall_now_ns());
  }

  int run() {
    if (!o_.web_dir.empty() && !std::filesystem::is_regular_file(o_.web_dir + "/index.html"))
      throw std::invalid_argument("--web " + o_.web_dir + " holds no index.html");
    server_.clear_access_channels(websocketpp::log::alevel::all);
    server_.clear_error_channels(websocketpp::log::elevel::all);
    server_.init_asio();
    server_.set_reuse_addr(true);
    server_.set_validate_handler([this](Hdl h) { return validate(h); });
    server_.set_open_handler([this](Hdl h) { on_open(h); });
    server_.set_close_handler([this](Hdl h) { on_close(h); });
    server_.set_message_handler(
        [this](Hdl h, Server::message_ptr m) { on_message(h, m->get_opcode(), m->get_payload()); });
    server_.set_http_handler([this](Hdl h) { on_http(h); });
    asio::error_code ec;
    const auto address = asio::ip::make_address(o_.bind, ec);
    if (ec)
      throw std::invalid_argument("--bind '" + o_.bind + "' is not an IP address");
    std::error_code lec;
    server_.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(o_.port)), lec);
    if (lec)
      throw std::runtime_error("cannot listen on " + o_.bind + ":" + std::to_string(o_.port) +
                               ": " + lec.message());
    server_.start_accept();
    const auto local = server_.get_local_endpoint(ec);
    std::printf(
        "roachlab foxglove: ws://%s:%u (Foxglove: open connection, Foxglove WebSocket); "
        "live page http://%s:%u/\n",
        o_.bind.c_str(), local.port(), o_.bind.c_str(), local.port());
    std::fflush(stdout);

    subscribe_dds();
    std::thread io([this] { server_.run(); });
    while (!app_.stop_requested()) {
      app_.sleep_for(std::chrono::milliseconds(250));
      post([this] { publish_views(view_.tick(wall_now_ns())); });
    }
    readers_.clear();
    typed_.clear();
    participant_.reset();
    asio::post(server_.get_io_service(), [this] {
      std::error_code e;
      server_.stop_listening(e);
      for (auto& [h, c] : clients_)
        server_.close(h, websocketpp::close::status::going_away, "bridge stopping", e);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    server_.stop();
    io.join();
    std::printf("roachlab foxglove: %llu messages sent, %llu dropped for slow clients\n",
                static_cast<unsigned long long>(sent_), static_cast<unsigned long long>(dropped_));
    return 0;
  }

 private:
  struct Client {
    lv::Subscriptions subs;
  };

  void add_channel(lv::ChannelSpec c) {
    by_topic_[c.topic] = c.id;
    channels_[c.id] = std::move(c);
  }

  template <class F>
  void post(F&& f) {
    asio::post(server_.get_io_service(), std::forward<F>(f));
  }

  bool validate(Hdl h) {
    auto con = server_.get_con_from_hdl(h);
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == lv::kSubprotocol) {
        con->select_subprotocol(p);
        return true;
      }
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    con->set_body("this server speaks the subprotocol foxglove.websocket.v1 only\n");
    return false;
  }

  void on_close(Hdl h) {
    auto it = clients_.find(h);
    if (it == clients_.end())
      return;
    for (const auto& [sub, channel] : it->second.subs.all())
      --subscribers_[channel];
    clients_.erase(it);
  }

  void on_open(Hdl h) {
    clients_[h];
    std::vector<lv::ChannelSpec> all;
    for (const auto& [id, c] : channels_)
      all.push_back(c);
    send_text(h, lv::server_info_json("roachlab " ROACHLAB_VERSION, session_));
    send_text(h, lv::advertise_json(all));
  }

  void on_message(Hdl h, websocketpp::frame::opcode::value op, const std::string& text) {
    auto it = clients_.find(h);
    if (it == clients_.end())
      return;
    if (op != websocketpp::frame::opcode::text) {
      send_text(h, lv::status_json(2, "this bridge takes no binary client messages"));
      return;
    }
    lv::ClientRequest req;
    try {
      req = lv::parse_client_message(text);
    } catch (const std::invalid_argument& e) {
      send_text(h, lv::status_json(2, std::string("bad request: ") + e.what()));
      return;
    }
    if (auto* s = std::get_if<lv::Subscribe>(&req)) {
      for (const auto& [sub, channel] : s->subscriptions) {
        const std::string why = it->second.subs.add(sub, channel, channels_);
        if (!why.empty()) {
          send_text(h, lv::status_json(1, why));
          continue;
        }
        ++subscribers_[channel];
        // A view's newest message at once, so a late viewer sees the path and status.
        if (auto latest = view_.latest(channels_.at(channel).topic))
          send_binary(h, sub, wall_now_ns(), latest->json);
      }
    } else if (auto* u = std::get_if<lv::Unsubscribe>(&req)) {
      for (auto sub : u->subscription_ids)
        if (auto channel = it->second.subs.remove(sub))
          --subscribers_[*channel];
    } else {
      send_text(h, lv::status_json(1, "'" + std::get<lv::Unsupported>(req).op +
                                          "' is not offered by this bridge"));
    }
  }

  void on_http(Hdl h) {
    auto con = server_.get_con_from_hdl(h);
    std::string resource = con->get_resource();
    resource = resource.substr(0, resource.find('?'));
    auto f = web_files().find(resource);
    std::ifstream in;
    if (f != web_files().end() && !o_.web_dir.empty())
      in.open(o_.web_dir + "/" + f->second.first, std::ios::binary);
    if (!in.is_open() || !in) {  // an unopened stream is not in a failed state
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found\n");
      return;
    }
    std::ostringstream body;
    body << in.rdbuf();
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", f->second.second);
    con->append_header("Cache-Control", "no-store");
    con->set_body(body.str());
  }

  void send_text(Hdl h, const std::string& text) {
    std::error_code ec;
    server_.send(h, text, websocketpp::frame::opcode::text, ec);
  }

  void send_binary(Hdl h, std::uint32_t sub, std::int64_t t_ns, const std::string& payload) {
    std::error_code ec;
    auto con = server_.get_con_from_hdl(h, ec);
    if (ec)
      return;  // closed meanwhile
    if (con->get_buffered_amount() > (o_.client_buffer_mib << 20)) {
      ++dropped_;
      return;
    }
    server_.send(
        h,
        lv::message_data(sub, static_cast<std::uint64_t>(t_ns),
                         reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size()),
        websocketpp::frame::opcode::binary, ec);
    if (!ec)
      ++sent_;
  }

  // On the io thread: every client subscribed to the channel gets the payload.
  void fan_out(std::uint32_t channel, std::int64_t t_ns, const std::string& payload) {
    for (auto& [h, c] : clients_)
      if (auto sub = c.subs.on_channel(channel))
        send_binary(h, *sub, t_ns, payload);
  }

  void publish_views(const std::vector<lv::ViewMessage>& msgs) {
    const std::int64_t now = wall_now_ns();
    for (const auto& m : msgs)
      fan_out(by_topic_.at(m.topic), now, m.json);
  }

  template <class T, class F>
  void view_input(const dds::Topic<T>& topic, F on) {
    typed_.push_back(std::make_shared<std::unique_ptr<dds::Reader<T>>>(
        participant_->create_reader(topic, [this, on](const T& sample, const dds::SampleMeta&) {
          post([this, on, sample] { publish_views((view_.*on)(sample, wall_now_ns())); });
        })));
  }

  void subscribe_dds() {
    participant_ = std::make_unique<dds::Participant>(app_.participant_config());
    for (const auto& t : dds::kAllTopics) {
      const std::uint32_t channel = by_topic_.at(std::string(t.name));
      readers_.push_back(dds::create_serialized_reader(
          *participant_, t.name,
          [this, channel](const std::uint8_t* d, std::size_t n, const dds::SampleMeta& meta) {
            // No client on this channel: no copy, no post (camera images are 2 MiB at 10 Hz).
            if (subscribers_[channel].load(std::memory_order_relaxed) == 0)
              return;
            std::string bytes(reinterpret_cast<const char*>(d), n);
            const std::int64_t t_ns =
                meta.reception_timestamp_ns > 0 ? meta.reception_timestamp_ns : wall_now_ns();
            post(
                [this, channel, t_ns, bytes = std::move(bytes)] { fan_out(channel, t_ns, bytes); });
          }));
    }
    namespace t = dds::topics;
    view_input(t::kRigidBodyPose, &lv::LiveView::on_pose);
    view_input(t::kPlannerStatus, &lv::LiveView::on_planner_status);
    view_input(t::kPlannerPath, &lv::LiveView::on_planner_path);
    view_input(t::kMotorCommand, &lv::LiveView::on_command);
    view_input(t::kServiceStatus, &lv::LiveView::on_service_status);
    view_input(t::kSimGroundTruth, &lv::LiveView::on_ground_truth);
    view_input(t::kTerrainFeatures, &lv::LiveView::on_features);
  }

  runtime::ServiceApp& app_;
  FoxgloveOptions o_;
  Server server_;
  std::string session_;
  std::map<std::uint32_t, lv::ChannelSpec> channels_;
  std::map<std::string, std::uint32_t> by_topic_;
  // Subscriptions per channel id, over all clients: written on the io thread, read by the DDS
  // callbacks to skip the topics nobody watches.
  std::unique_ptr<std::atomic<int>[]> subscribers_;
  std::map<Hdl, Client, std::owner_less<Hdl>> clients_;  // io thread only
  lv::LiveView view_;                                    // io thread only
  std::uint64_t sent_ = 0, dropped_ = 0;                 // io thread only
  std::unique_ptr<dds::Participant> participant_;
  std::vector<std::unique_ptr<dds::SerializedReader>> readers_;
  std::vector<std::shared_ptr<void>> typed_;
};

}  // namespace

void add_foxglove_verb(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs) {
  auto o = std::make_shared<FoxgloveOptions>();
  auto* cmd = app.add_subcommand(
      "foxglove",
      "Serve the live topics to Foxglove (WebSocket protocol v1) and the live page on one port");
  cmd->add_option("--port", o->port, "TCP port (0: any free one, printed)")
      ->check(roachlab::cli_checks::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--bind", o->bind,
                  "Address to listen on (0.0.0.0: every interface; the default keeps it local)")
      ->capture_default_str();
  cmd->add_option("--web", o->web_dir, "Folder of the live page (index.html, live.js, live.css)")
      ->capture_default_str();
  cmd->add_option("--client-buffer-mib", o->client_buffer_mib,
                  "Messages queued for one client before its messages are dropped [MiB]")
      ->check(roachlab::cli_checks::Range(1, 1024))
      ->capture_default_str();
  verbs.push_back({cmd, [o, &service] { return Bridge(service, *o).run(); }});
}

}  // namespace roachlab::cli
