// mixsup's own publish -> take latency for LiDAR clouds on loopback DDS, measured like
// Cyclone's ddsperf ping/pong: a forked pong process takes each cloud and writes it back, the
// ping side times write -> echo taken and reports RTT/2. Both sides use io/dds (the node's
// wrappers, pre-sized samples, XCDR1 PointCloud2 on rt/ topics). Three Cyclone configurations:
//   default  Cyclone 0.10's defaults on lo (runtime/node/config/cyclonedds-loopback-default.xml)
//   tuned    64 kB messages and fragments, 4 MiB socket buffers (cyclonedds-loopback.xml)
//   shm      tuned + iceoryx shared memory (cyclonedds-shm.xml; RouDi started here if needed)
// each on its own domain, created from the file with dds_create_domain. Compare with ddsperf in
// the same run: bench/dds_ddsperf prints its figures for the same two files. ddsperf quotes
// medians of per-second lines, so the counter p50_ms is the one to set beside its p50 (the time
// column is Google Benchmark's mean, which a few slow round trips move a long way); faults/rt
// counts the ping process's minor page faults per round trip.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <signal.h>
#include <sstream>
#include <string>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/dds/entities.hpp"
#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"

namespace {

namespace dds = mixsup::dds;
using Cloud = dds::PointCloud2Msg;

#ifndef MIXSUP_SOURCE_DIR
#error "MIXSUP_SOURCE_DIR must name the source tree (for the Cyclone configuration files)"
#endif

const char* const kConfigs[] = {"cyclonedds-loopback-default.xml", "cyclonedds-loopback.xml",
                                "cyclonedds-shm.xml"};
constexpr std::uint32_t kBaseDomain = 190;
constexpr int kWarmUpRounds = 20;

std::string read_config(int which) {
  const std::string path =
      std::string(MIXSUP_SOURCE_DIR) + "/runtime/node/config/" + kConfigs[which];
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "dds_latency_bench: cannot read %s\n", path.c_str());
    std::exit(1);
  }
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Endpoints {
  dds::Participant participant;
  dds::Topic ping, pong;
  dds::Writer writer;
  dds::Reader reader;
};

void must(const dds::DdsError& e, const char* what) {
  if (!e.ok()) {
    std::fprintf(stderr, "dds_latency_bench: %s: %s\n", what, e.message.c_str());
    std::exit(1);
  }
}

// The ping side writes on "ping" and reads "pong"; the pong side the other way round.
void open(int config, bool ping_side, Endpoints& ep) {
  const std::uint32_t domain = kBaseDomain + static_cast<std::uint32_t>(config);
  // Once per process and configuration: later repetitions join the domain made first.
  static bool created[3] = {false, false, false};
  if (!created[config]) {
    const std::string xml = read_config(config);
    if (dds_create_domain(domain, xml.c_str()) < 0) {
      std::fprintf(stderr, "dds_latency_bench: dds_create_domain(%u) failed\n", domain);
      std::exit(1);
    }
    created[config] = true;
  }
  const dds_topic_descriptor_t* type = dds::TypeSupport<Cloud>::descriptor();
  must(dds::Participant::create(domain, ep.participant), "participant");
  must(dds::Topic::create(ep.participant, type, "mixsup_bench/ping", ep.ping), "topic");
  must(dds::Topic::create(ep.participant, type, "mixsup_bench/pong", ep.pong), "topic");
  const dds::QosSpec qos{.reliable = true, .depth = 1};
  must(dds::Writer::create(ep.participant, ping_side ? ep.ping : ep.pong, qos, ep.writer),
       "writer");
  must(dds::Reader::create(ep.participant, ping_side ? ep.pong : ep.ping, qos, ep.reader),
       "reader");
}

void wait_matched(Endpoints& ep) {
  for (int i = 0; i < 500 && (ep.writer.matched_readers() == 0 || ep.reader.matched_writers() == 0);
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the far side's discovery
}

// Echoes every cloud until its parent goes (PR_SET_PDEATHSIG) or a cloud of width 0 arrives.
}  // namespace

[[noreturn]] void pong(int config, std::uint32_t max_points);
[[noreturn]] void pong(int config, std::uint32_t max_points) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  Endpoints ep;
  open(config, false, ep);
  dds::Sample<Cloud> s;
  (void)dds::reserve_point_cloud(s.get(), max_points);
  dds_sample_info_t info{};
  while (true) {
    if (!ep.reader.wait(1'000'000'000)) {
      continue;
    }
    while (ep.reader.take_one(s.ptr(), info) > 0) {
      if (!info.valid_data) {
        continue;
      }
      if (s->width == 0) {
        // A normal exit, after Cyclone is closed: iceoryx's runtime deregisters from RouDi on
        // the way out (RouDi aborts at its own shutdown over an app that vanished).
        (void)dds_delete(DDS_CYCLONEDDS_HANDLE);
        std::exit(0);
      }
      (void)ep.writer.write(s.ptr());
    }
  }
}

namespace {

constexpr int kShmConfig = 2;

bool roudi_running() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    std::ifstream comm(entry.path() / "comm");
    std::string name;
    if (comm >> name && name == "iox-roudi") {
      return true;
    }
  }
  return false;
}

// iceoryx's RouDi for the shared-memory rows: one for the whole process, since the domain made
// from cyclonedds-shm.xml registers with it once (and Cyclone aborts after 60 s without one).
// Started with runtime/node/config/roudi.toml unless one runs already; stopped at exit.
class RouDi {
 public:
  ~RouDi() {
    if (pid_ > 0) {
      kill(pid_, SIGINT);
      waitpid(pid_, nullptr, 0);
    }
  }
  // Empty when RouDi runs, else why not.
  std::string ensure() {
    if (pid_ > 0 || roudi_running()) {
      return {};
    }
    const std::string config = std::string(MIXSUP_SOURCE_DIR) + "/runtime/node/config/roudi.toml";
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGINT);
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, STDOUT_FILENO);
      execlp("iox-roudi", "iox-roudi", "-c", config.c_str(), static_cast<char*>(nullptr));
      std::_Exit(127);
    }
    for (int i = 0; i < 100; ++i) {  // ready once its management segment exists
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = 0;
        return "iox-roudi did not start (install it: toolchain/install-deps installs iceoryx)";
      }
      if (std::filesystem::exists("/dev/shm/iceoryx_mgmt")) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        return {};
      }
    }
    return "iox-roudi started but made no /dev/shm/iceoryx_mgmt in 5 s";
  }

 private:
  pid_t pid_ = 0;
};

void BM_CloudPingPong(benchmark::State& state) {
  const int config = static_cast<int>(state.range(0));
  const auto points = static_cast<std::uint32_t>(state.range(1));
  static RouDi roudi;
  if (config == kShmConfig) {
    if (const std::string why = roudi.ensure(); !why.empty()) {
      state.SkipWithError(why.c_str());
      return;
    }
  }
  // fork + exec, never a bare fork: this process runs Cyclone's threads after the first run.
  const std::string arg = "--pong=" + std::to_string(config) + "," + std::to_string(points);
  const pid_t child = fork();
  if (child == 0) {
    execl("/proc/self/exe", "dds_latency_bench", arg.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  {
    Endpoints ep;
    open(config, true, ep);
    wait_matched(ep);
    std::vector<mixsup::geometry::Point> cloud(points);
    for (std::uint32_t i = 0; i < points; ++i) {
      const float f = static_cast<float>(i);
      cloud[i] = {f * 1e-3F, -f * 1e-3F, 0.5F, f};
    }
    dds::Sample<Cloud> out;
    dds::Sample<Cloud> echo;
    (void)dds::reserve_point_cloud(out.get(), points);
    (void)dds::reserve_point_cloud(echo.get(), points);
    dds_sample_info_t info{};
    std::int64_t lost = 0;
    (void)dds::fill_cloud(cloud, 0, "lidar", out.get());
    std::vector<double> half_rtt;
    half_rtt.reserve(static_cast<std::size_t>(state.max_iterations));
    // One write -> echo taken; false when no echo came within 2 s (a reliable echo of keep-last
    // 1 can still be lost if a newer one overwrote it).
    auto round_trip = [&] {
      const auto t0 = std::chrono::steady_clock::now();
      (void)ep.writer.write(out.ptr());
      bool got = false;
      while (!got && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2)) {
        if (ep.reader.wait(100'000'000)) {
          while (ep.reader.take_one(echo.ptr(), info) > 0) {
            got = got || info.valid_data;
          }
        }
      }
      return got;
    };
    // Untimed: the first round trips fault in Cyclone's buffers on both sides (none fault once
    // warm), which ddsperf's median of per-second lines leaves out as well.
    for (int i = 0; i < kWarmUpRounds; ++i) {
      (void)round_trip();
    }
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    for (auto _ : state) {
      const auto t0 = std::chrono::steady_clock::now();
      const bool got = round_trip();
      const double rtt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      lost += got ? 0 : 1;
      state.SetIterationTime(rtt / 2.0);
      half_rtt.push_back(rtt / 2.0);
    }
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    const auto rounds = static_cast<double>(half_rtt.size());
    std::sort(half_rtt.begin(), half_rtt.end());
    auto quantile = [&half_rtt](double q) {
      return half_rtt[static_cast<std::size_t>(q * static_cast<double>(half_rtt.size() - 1))];
    };
    state.counters["p50_ms"] = quantile(0.5) * 1e3;
    state.counters["p99_ms"] = quantile(0.99) * 1e3;
    state.counters["faults/rt"] = static_cast<double>(after.ru_minflt - before.ru_minflt) / rounds;
    state.counters["lost"] = static_cast<double>(lost);
    state.counters["MiB"] = static_cast<double>(16.0 * points / (1 << 20));
    state.SetLabel(kConfigs[config]);
    (void)dds::fill_cloud({}, 0, "lidar", out.get());  // width 0: the pong's stop
    (void)ep.writer.write(out.ptr());
  }
  int status = 0;
  for (int i = 0; i < 100 && waitpid(child, &status, WNOHANG) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (waitpid(child, &status, WNOHANG) == 0) {
    kill(child, SIGKILL);
    waitpid(child, &status, 0);
  }
}
// 2 MiB = 131,072 points of 16 bytes (the size; a 64-beam spinning LiDAR's cloud).
// Cyclone's defaults take ~40 ms a round trip: 100 of them; the tuned rows 1,000, so that p99
// is more than the second-slowest round trip.
BENCHMARK(BM_CloudPingPong)
    ->ArgNames({"config", "points"})
    ->Args({0, 131072})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(100);
BENCHMARK(BM_CloudPingPong)
    ->ArgNames({"config", "points"})
    ->Args({1, 131072})
    ->Args({1, 8192})
    ->Args({2, 131072})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1000);

}  // namespace

int main(int argc, char** argv) {
  int config = 0;
  unsigned points = 0;
  if (argc == 2 && std::sscanf(argv[1], "--pong=%d,%u", &config, &points) == 2) {
    pong(config, points);
  }
  return mixsup::bench::run_and_print_table(argc, argv, "DDS cloud latency (RTT/2, loopback)");
}
