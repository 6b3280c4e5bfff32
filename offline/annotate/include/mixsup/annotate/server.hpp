#pragma once
// The annotator's HTTP server (cpp-httplib): the embedded page and the JSON / binary interface
// of offline/annotate/README.md over a Session. Only fixed routes exist, so no URL reaches a
// file; frame ids are looked up among the data set's frames.

#include <memory>
#include <string>

#include "mixsup/annotate/session.hpp"

namespace mixsup::annotate {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  int port = 0;  // 0: any free port
  // Off (the default): requests whose Host header is not a loopback name, or that come from
  // another address, are refused (403), which also stops DNS rebinding from a web page.
  bool allow_remote = false;
};

class Server {
 public:
  Server(Session& session, ServerOptions options);
  ~Server();  // stops
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and serves on a background thread; returns the port. Throws std::runtime_error when
  // the address cannot be bound.
  int start();
  // Stops accepting, finishes the requests in flight (each saves before it answers) and joins.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mixsup::annotate
