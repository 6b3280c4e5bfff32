#include "mixsup/annotate/server.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>
#include <thread>

#include "mixsup/annotate/error.hpp"

#include "assets.hpp"

namespace mixsup::annotate {
namespace {

using Json = nlohmann::json;

bool loopback_host(std::string host) {
  // Host is "name" or "name:port"; an IPv6 literal is bracketed.
  if (!host.empty() && host.front() == '[') {
    return host.rfind("[::1]", 0) == 0;
  }
  if (const auto colon = host.find(':'); colon != std::string::npos) {
    host.resize(colon);
  }
  return host == "127.0.0.1" || host == "localhost";
}

bool loopback_peer(const std::string& addr) {
  return addr == "127.0.0.1" || addr == "::1" || addr == "::ffff:127.0.0.1";
}

void json_error(httplib::Response& res, int status, const std::string& what) {
  res.status = status;
  res.set_content(Json{{"error", what}}.dump(), "application/json");
}

// Every handler's errors become a status and a JSON message; none escapes into the server.
template <class F>
httplib::Server::Handler guarded(F f) {
  return [f](const httplib::Request& req, httplib::Response& res) {
    try {
      f(req, res);
    } catch (const AnnotateError& e) {
      json_error(res, e.kind() == AnnotateError::Kind::not_found ? 404 : 400, e.what());
    } catch (const std::exception& e) {
      json_error(res, 500, e.what());
    }
  };
}

std::uint64_t parse_uint(const std::string& s) {
  try {
    return std::stoull(s);
  } catch (const std::exception&) {
    bad_request("not a number: '" + s + "'");
  }
}

}  // namespace

struct Server::Impl {
  Session& session;
  ServerOptions options;
  httplib::Server http;
  std::thread thread;

  Impl(Session& s, ServerOptions o) : session(s), options(std::move(o)) {}

  void routes() {
    http.set_payload_max_length(64U << 20U);
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_header("X-Content-Type-Options", "nosniff");
      if (!options.allow_remote &&
          (!loopback_host(req.get_header_value("Host")) || !loopback_peer(req.remote_addr))) {
        json_error(res, 403,
                   "this annotator serves its own machine only (start it with --bind to "
                   "serve others)");
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    const auto asset = [](std::string_view content, const char* type) {
      return [content, type](const httplib::Request&, httplib::Response& res) {
        // The page runs only its own script: nothing is fetched from elsewhere.
        res.set_header(
            "Content-Security-Policy",
            "default-src 'self'; img-src 'self' data:; style-src 'self' 'unsafe-inline'");
        res.set_content(std::string(content), type);
      };
    };
    http.Get("/", asset(index_html(), "text/html; charset=utf-8"));
    http.Get("/app.js", asset(app_js(), "text/javascript; charset=utf-8"));
    http.Get("/api/session", guarded([this](const httplib::Request&, httplib::Response& res) {
               res.set_content(session.overview_json(), "application/json");
             }));
    http.Get(R"(/api/frame/([^/]+))",
             guarded([this](const httplib::Request& req, httplib::Response& res) {
               res.set_content(session.frame_json(req.matches[1]), "application/json");
             }));
    http.Get(R"(/api/frame/([^/]+)/points)",
             guarded([this](const httplib::Request& req, httplib::Response& res) {
               const std::vector<float> p = session.points(req.matches[1]);
               res.set_content(
                   std::string(reinterpret_cast<const char*>(p.data()), p.size() * sizeof(float)),
                   "application/octet-stream");
             }));
    http.Post(R"(/api/frame/([^/]+)/cluster)",
              guarded([this](const httplib::Request& req, httplib::Response& res) {
                const Json j = Json::parse(req.body, nullptr, false);
                const Json c = j.is_object() ? j.value("clicks", Json()) : Json();
                if (!c.is_array() || c.size() != 3) {
                  bad_request("clicks must be three [x, y] pairs");
                }
                labels::ThreeClicks clicks{};
                geometry::Vec2* p[3] = {&clicks.p0, &clicks.p1, &clicks.p2};
                for (std::size_t k = 0; k < 3; ++k) {
                  if (!c[k].is_array() || c[k].size() != 2 || !c[k][0].is_number() ||
                      !c[k][1].is_number()) {
                    bad_request("clicks must be three [x, y] pairs");
                  }
                  *p[k] = {c[k][0].get<float>(), c[k][1].get<float>()};
                }
                res.set_content(
                    Json{{"points", session.cluster_points(req.matches[1], clicks)}}.dump(),
                    "application/json");
              }));
    http.Post(R"(/api/frame/([^/]+)/labels)",
              guarded([this](const httplib::Request& req, httplib::Response& res) {
                res.set_content(session.add_label(req.matches[1], req.body), "application/json");
              }));
    http.Patch(R"(/api/frame/([^/]+)/labels/([0-9]+))",
               guarded([this](const httplib::Request& req, httplib::Response& res) {
                 res.set_content(
                     session.update_label(req.matches[1], parse_uint(req.matches[2]), req.body),
                     "application/json");
               }));
    http.Delete(R"(/api/frame/([^/]+)/labels/([0-9]+))",
                guarded([this](const httplib::Request& req, httplib::Response& res) {
                  res.set_content(session.delete_label(req.matches[1], parse_uint(req.matches[2])),
                                  "application/json");
                }));
    http.Post(
        R"(/api/frame/([^/]+)/suggestions/([0-9]+))",
        guarded([this](const httplib::Request& req, httplib::Response& res) {
          const Json j = Json::parse(req.body, nullptr, false);
          const std::string state = j.is_object() && j.contains("state") && j["state"].is_string()
                                        ? j["state"].get<std::string>()
                                        : std::string();
          res.set_content(
              session.set_suggestion(req.matches[1],
                                     static_cast<std::uint32_t>(parse_uint(req.matches[2])), state),
              "application/json");
        }));
  }
};

Server::Server(Session& session, ServerOptions options)
    : impl_(std::make_unique<Impl>(session, std::move(options))) {
  impl_->routes();
}

Server::~Server() {
  stop();
}

int Server::start() {
  int port = impl_->options.port;
  if (port == 0) {
    port = impl_->http.bind_to_any_port(impl_->options.bind);
  } else if (!impl_->http.bind_to_port(impl_->options.bind, port)) {
    port = -1;
  }
  if (port < 0) {
    throw std::runtime_error("cannot listen on " + impl_->options.bind + ":" +
                             std::to_string(impl_->options.port));
  }
  // The socket listens from here on; the thread only accepts.
  impl_->thread = std::thread([this] { impl_->http.listen_after_bind(); });
  return port;
}

void Server::stop() {
  impl_->http.stop();
  if (impl_->thread.joinable()) {
    impl_->thread.join();
  }
}

}  // namespace mixsup::annotate
