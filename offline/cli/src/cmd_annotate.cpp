// mixsup annotate: label a data set by hand in the browser, the MixSup way (cheap clusters from
// three clicks, boxes for a budget), into the label-set file that `mixsup train` reads.

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "mixsup/annotate/server.hpp"
#include "mixsup/annotate/session.hpp"

#include "commands.hpp"

namespace mixsup::cli {
namespace {

struct AnnotateArgs {
  std::string data;
  std::string out;
  std::string labels;
  std::string suggest;
  int port = 8765;
  std::string bind;
  double box_share = 0.1;
  std::uint64_t seed = 0;
};

void run_annotate(const AnnotateArgs& a) {
  annotate::SessionOptions o;
  o.data = a.data;
  o.out = a.out;
  if (!a.labels.empty()) {
    o.start_labels = a.labels;
  }
  if (!a.suggest.empty()) {
    o.suggest = a.suggest;
  }
  o.box_share = a.box_share;
  o.seed = a.seed;
  // Signals go to this thread's sigwait, not to a server thread: block them before any starts.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  annotate::Session session(o);
  annotate::ServerOptions so;
  so.bind = a.bind.empty() ? "127.0.0.1" : a.bind;
  // Other hosts are let in only when the address serves other machines: --bind 127.0.0.1 keeps
  // the Host check that stops DNS rebinding.
  so.allow_remote =
      !a.bind.empty() && a.bind != "127.0.0.1" && a.bind != "::1" && a.bind != "localhost";
  so.port = a.port;
  annotate::Server server(session, so);
  const int port = server.start();
  const auto s = session.summary();
  std::printf("mixsup annotate: %zu boxes, %zu clusters so far in %s\n", s.boxes, s.clusters,
              a.out.c_str());
  std::printf("mixsup annotate: serving http://%s:%d/ (Ctrl-C to stop)\n", so.bind.c_str(), port);
  std::fflush(stdout);
  int sig = 0;
  sigwait(&stop_signals, &sig);
  server.stop();
  const auto end = session.summary();
  std::printf("mixsup annotate: stopped; %zu boxes, %zu clusters saved in %s%s\n", end.boxes,
              end.clusters, a.out.c_str(),
              end.unmatched > 0 ? " (some labels match no true object: see the page)" : "");
}

}  // namespace

void add_annotate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "annotate",
      "Label a data set by hand in the browser: clusters from three clicks, boxes for a budget, "
      "suggestions to accept or reject; writes the label-set file of `mixsup labels`, with the "
      "seconds spent on each label");
  auto a = std::make_shared<AnnotateArgs>();
  cmd->add_option("--data", a->data, "Data set folder (KITTI layout: velodyne/ at least)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out,
                  "Label-set file, saved after every change; resumed from when it exists")
      ->required();
  cmd->add_option("--labels", a->labels, "Labels to start from when --out does not exist yet")
      ->check(CLI::ExistingFile);
  cmd->add_option("--suggest", a->suggest,
                  "Suggestions: a label-set file (e.g. clusters of an automatic labeller) or a "
                  "folder of KITTI result files (a detector's boxes, as `mixsup eval` reads)")
      ->check(CLI::ExistingPath);
  cmd->add_option("--port", a->port, "TCP port (0: any free port, printed)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--bind", a->bind,
                  "Address to listen on and serve other machines from (default: 127.0.0.1 and "
                  "this machine only)");
  cmd->add_option("--box-share", a->box_share,
                  "Share of objects to box, chosen as `mixsup labels --share` chooses (of "
                  "frames where the data set has no ground truth)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", a->seed, "Seed of the box budget's draw")->capture_default_str();
  cmd->callback([a] { run_annotate(*a); });
}

}  // namespace mixsup::cli
