// The annotator's server through an in-process server on an ephemeral port: what it refuses
// (paths outside its routes, unknown frames, other hosts, corrupt label files) and that two
// tabs saving at once lose nothing.

#include "mixsup/annotate/server.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/annotate/atomic_file.hpp"
#include "mixsup/annotate/error.hpp"
#include "mixsup/annotate/ground.hpp"
#include "mixsup/annotate/session.hpp"
#include "mixsup/eval/result_files.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/image.hpp"
#include "mixsup/labels/budget.hpp"
#include "mixsup/labels/label_set_file.hpp"
#include "mixsup/sim/scene.hpp"
#include "mixsup/sim/sensor.hpp"

// After Eigen (through the mixsup headers): httplib.h brings <resolv.h>, whose _res macro
// breaks Eigen's parameter names.
#include <httplib.h>

namespace mixsup::annotate {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

// Two simulated frames, written once per process: ctest runs each test in a process of its own,
// in parallel, so a folder shared between processes would be rewritten under another's feet.
// Removed when the process ends.
struct DataDir {
  DataDir()
      : path(fs::path(::testing::TempDir()) /
             ("mixsup_annotate_data_" + std::to_string(static_cast<long>(::getpid())))) {
    fs::remove_all(path);
    for (int i = 0; i < 2; ++i) {
      io::Frame f =
          sim::simulate_frame(sim::preset("default"), sim::SensorConfig{},
                              static_cast<std::uint64_t>(11 + i), "00000" + std::to_string(i));
      kitti::fill_image_fields(f);
      kitti::write_frame(path, f);
    }
  }
  DataDir(const DataDir&) = delete;
  DataDir& operator=(const DataDir&) = delete;
  ~DataDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  fs::path path;
};

const fs::path& data_dir() {
  static const DataDir dir;
  return dir.path;
}

fs::path temp(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("mixsup_annotate_" + name);
  fs::remove_all(p);
  return p;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SessionOptions options(const fs::path& out) {
  SessionOptions o;
  o.data = data_dir();
  o.out = out;
  o.box_share = 0.5;
  return o;
}

// A labellable object of frame 0 with its true box.
io::Object some_object(std::uint32_t* index) {
  const io::Frame f = kitti::read_frame(data_dir(), "000000");
  const auto refs = labels::labellable_objects(f, 0);
  EXPECT_FALSE(refs.empty());
  *index = refs.front().object;
  return f.objects[refs.front().object];
}

struct Running {
  explicit Running(SessionOptions o, ServerOptions so = {})
      : session(std::move(o)),
        server(session, so),
        port(server.start()),
        client("127.0.0.1", port) {}
  Session session;
  Server server;
  int port;
  httplib::Client client;
};

TEST(AnnotateServerTest, ServesThePageAndNothingOutsideItsRoutes) {
  Running r(options(temp("traversal.json")));
  const auto page = r.client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("mixsup annotate"), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'self'"),
            std::string::npos);
  for (const std::string path :
       {"/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/velodyne/000000.bin",
        "/label_2/000000.txt", "/api/frame/..%2F..%2F..%2Fetc%2Fpasswd/points",
        "/api/frame/../label_2/000000.txt", "/api/frame/%2e%2e/points", "/app.js/../../x",
        "/api/frame/000000/points/../../../../etc/passwd"}) {
    const auto res = r.client.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_GE(res->status, 400) << path;
    EXPECT_EQ(res->body.find("root:"), std::string::npos) << path;
    EXPECT_EQ(res->body.find("Car "), std::string::npos) << path;  // a label_2 row
  }
}

TEST(AnnotateServerTest, ABadFrameIdOrLabelIsAClearError) {
  Running r(options(temp("bad_id.json")));
  const auto res = r.client.Get("/api/frame/999999");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_NE(Json::parse(res->body)["error"].get<std::string>().find("no frame '999999'"),
            std::string::npos);
  const auto pts = r.client.Get("/api/frame/nope/points");
  ASSERT_TRUE(pts);
  EXPECT_EQ(pts->status, 404);
  const auto post =
      r.client.Post("/api/frame/999999/labels", R"({"kind":"box"})", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 404);
  const auto del = r.client.Delete("/api/frame/000000/labels/12345");
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 404);
  for (const std::string body :
       {"not json", R"({"kind":"box","class":"Car","box":[1,2]})",
        R"({"kind":"box","class":"Van","box":[1,2,3,4,2,1.5,0]})",
        R"({"kind":"cluster","class":"Car","points":[4000000000]})",
        R"({"kind":"cluster","class":"Car","clicks":[[0,0],[0,0],[0,0]]})"}) {
    const auto bad = r.client.Post("/api/frame/000000/labels", body, "application/json");
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->status, 400) << body;
    EXPECT_TRUE(Json::parse(bad->body).contains("error")) << body;
  }
  // Nothing of that reached the file.
  EXPECT_EQ(labels::read_label_set(r.session.out()).num_clusters(), 0U);
}

TEST(AnnotateServerTest, OtherHostsAreRefusedUnlessBound) {
  Running local(options(temp("host.json")));
  httplib::Headers evil{{"Host", "evil.example:80"}};
  const auto res = local.client.Get("/api/session", evil);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403);
  const auto ok = local.client.Get("/api/session");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);

  ServerOptions open;
  open.allow_remote = true;
  Running remote(options(temp("host_open.json")), open);
  const auto allowed = remote.client.Get("/api/session", evil);
  ASSERT_TRUE(allowed);
  EXPECT_EQ(allowed->status, 200);
}

TEST(AnnotateServerTest, ACorruptLabelFileIsRefusedAndLeftAsItWas) {
  const fs::path out = temp("corrupt.json");
  const std::string corrupt = R"({"format": "mixsup-label-set", "version": 1, "frames": [)";
  { std::ofstream(out) << corrupt; }
  EXPECT_THROW(Session s(options(out)), std::exception);
  EXPECT_EQ(read_text(out), corrupt);

  // A corrupt starting file as well, and one of another data set.
  SessionOptions o = options(temp("from_corrupt.json"));
  o.start_labels = out;
  EXPECT_THROW(Session s(o), std::exception);
  EXPECT_FALSE(fs::exists(o.out));
}

TEST(AnnotateServerTest, TwoTabsSavingAtOnceLoseNothing) {
  const fs::path out = temp("two_tabs.json");
  Running r(options(out));
  constexpr int kPerTab = 12;
  const auto tab = [&](int which) {
    httplib::Client c("127.0.0.1", r.port);
    for (int k = 0; k < kPerTab; ++k) {
      const float shift = 30.0F + static_cast<float>(which * kPerTab + k);
      const Json box = {{"kind", "box"},
                        {"class", "Car"},
                        {"box", {shift, -20.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.0F}},
                        {"seconds", 1.5 + k}};
      const auto res = c.Post("/api/frame/000001/labels", box.dump(), "application/json");
      ASSERT_TRUE(res);
      ASSERT_EQ(res->status, 200) << res->body;
    }
  };
  std::thread a(tab, 0);
  std::thread b(tab, 1);
  a.join();
  b.join();
  const labels::LabelSet saved = labels::read_label_set(out);
  EXPECT_EQ(saved.frames.at(1).boxes.size(), 2U * kPerTab);
  const auto frame = Json::parse(r.client.Get("/api/frame/000001")->body);
  EXPECT_EQ(frame["revision"].get<int>(), 2 * kPerTab);
  for (const auto& label : saved.frames.at(1).boxes) {
    ASSERT_TRUE(label.seconds.has_value());
    EXPECT_GE(*label.seconds, 1.5F);
  }
  // A second session on the same file resumes every label.
  r.server.stop();
  const Session again(options(out));
  EXPECT_EQ(again.summary().boxes, 2U * kPerTab);
}

TEST(AnnotateServerTest, ClicksAroundAnObjectMakeItsClusterWithoutGround) {
  const fs::path out = temp("clicks.json");
  Running r(options(out));
  std::uint32_t object = 0;
  const io::Object truth = some_object(&object);
  const auto c = geometry::bev_corners(truth.box);
  const Json body = {{"kind", "cluster"},
                     {"class", std::string(io::name(*io::label_class(truth.type)))},
                     {"clicks", {{c[0].x, c[0].y}, {c[1].x, c[1].y}, {c[2].x, c[2].y}}},
                     {"seconds", 4.25}};
  const auto res = r.client.Post("/api/frame/000000/labels", body.dump(), "application/json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const Json frame = Json::parse(res->body);
  ASSERT_EQ(frame["labels"].size(), 1U);
  EXPECT_TRUE(frame["labels"][0]["matched"].get<bool>());
  EXPECT_EQ(frame["labels"][0]["object"].get<std::uint32_t>(), object);

  // The same ids as the three-click rule minus the ground mask.
  const io::Frame f = kitti::read_frame(data_dir(), "000000");
  auto want = labels::points_in_parallelogram(f.points, {c[0], c[1], c[2]});
  const auto ground = ground_mask(f.points);
  std::erase_if(want, [&](std::uint32_t id) { return ground[id] != 0; });
  EXPECT_EQ(frame["labels"][0]["points"].get<std::vector<std::uint32_t>>(), want);

  // Saved as the label-set file `mixsup train` reads: it fits the data set's frames.
  const labels::LabelSet saved = labels::read_label_set(out);
  std::vector<io::Frame> frames{f, kitti::read_frame(data_dir(), "000001")};
  EXPECT_NO_THROW(labels::check_fits(frames, saved));
  ASSERT_EQ(saved.frames[0].clusters.size(), 1U);
  EXPECT_EQ(saved.frames[0].clusters[0].seconds, 4.25F);
  EXPECT_EQ(saved.frames[0].clusters[0].object, object);

  // Undo (delete) takes it out of the file again.
  const auto uid = frame["labels"][0]["uid"].get<std::uint64_t>();
  const auto del = r.client.Delete("/api/frame/000000/labels/" + std::to_string(uid));
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 200);
  EXPECT_EQ(labels::read_label_set(out).num_clusters(), 0U);
}

TEST(AnnotateSessionTest, DetectorResultFilesBecomeBoxSuggestions) {
  // The true Cars of frame 0 as a detector's output, scored.
  const io::Frame f0 = kitti::read_frame(data_dir(), "000000");
  const io::Frame f1 = kitti::read_frame(data_dir(), "000001");
  std::vector<io::Object> found;
  for (const labels::ObjectRef& ref : labels::labellable_objects(f0, 0)) {
    if (ref.cls == io::ObjectClass::car) {
      found.push_back(f0.objects[ref.object]);
      found.back().score = 0.75F;
    }
  }
  ASSERT_FALSE(found.empty());
  const fs::path results = temp("results");
  const std::vector<std::string> ids{"000000", "000001"};
  const std::vector<std::optional<io::Calib>> calibs{f0.calib, f1.calib};
  const std::vector<std::vector<io::Object>> predictions{found, {}};
  eval::write_result_folder(results, ids, calibs, predictions);
  SessionOptions o = options(temp("from_results.json"));
  o.suggest = results;
  Session s(o);
  const Json frame = Json::parse(s.frame_json("000000"));
  ASSERT_EQ(frame["suggestions"].size(), found.size());
  for (const Json& sg : frame["suggestions"]) {
    EXPECT_EQ(sg["kind"], "box");
    EXPECT_EQ(sg["class"], "Car");
    EXPECT_EQ(sg["state"], "open");
    EXPECT_FLOAT_EQ(sg["score"].get<float>(), 0.75F);
  }
  // Accepting one makes a box label of its true object, and takes it off the open list.
  const Json after = Json::parse(s.add_label("000000", Json{{"kind", "box"},
                                                            {"class", "Car"},
                                                            {"box", frame["suggestions"][0]["box"]},
                                                            {"suggestion", 0},
                                                            {"seconds", 2.0}}
                                                           .dump()));
  EXPECT_EQ(after["suggestions"][0]["state"], "accepted");
  EXPECT_TRUE(after["labels"][0]["matched"].get<bool>());
  // Undo (delete) opens it again.
  const Json undone =
      Json::parse(s.delete_label("000000", after["labels"][0]["uid"].get<std::uint64_t>()));
  EXPECT_EQ(undone["suggestions"][0]["state"], "open");
}

TEST(AnnotateSessionTest, DataWithoutGroundTruthIsBoxedByFrames) {
  // Unlabelled frames (no label_2): the budget names frames to box; labels name no object.
  const fs::path dir = temp("unlabelled");
  for (int i = 0; i < 4; ++i) {
    io::Frame f = kitti::read_frame(data_dir(), i % 2 == 0 ? "000000" : "000001");
    f.id = "00000" + std::to_string(i);
    f.objects.clear();
    f.instance.clear();
    f.point_class.clear();
    kitti::write_frame(dir, f);
  }
  SessionOptions o;
  o.data = dir;
  o.out = temp("unlabelled.json");
  o.box_share = 0.5;
  Session s(o);
  int box_frames = 0;
  const Json overview = Json::parse(s.overview_json());
  for (const Json& f : overview["frames"]) {
    box_frames += f["box_frame"].get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(box_frames, 2);  // round(0.5 * 4) frames, as mixsup labels --mode frame_share
  (void)s.add_label("000001",
                    R"({"kind":"box","class":"Pedestrian","box":[8,1,-1,0.8,0.6,1.7,0]})");
  (void)s.add_label("000001", R"({"kind":"box","class":"Car","box":[15,1,-1,4,1.8,1.5,0]})");
  const labels::LabelSet set = labels::read_label_set(o.out);
  ASSERT_EQ(set.frames[1].boxes.size(), 2U);
  // No true object to name: null in the file, and the set fits its frames, as training needs.
  EXPECT_EQ(set.frames[1].boxes[0].object, labels::kNoObject);
  EXPECT_EQ(set.frames[1].boxes[1].object, labels::kNoObject);
  EXPECT_EQ(set.frames[1].num_objects, 2U);
  EXPECT_EQ(set.frames[0].num_objects, 0U);
  std::vector<io::Frame> frames;
  for (const labels::FrameLabels& f : set.frames) {
    frames.push_back(kitti::read_frame(dir, f.frame_id));
  }
  EXPECT_NO_THROW(labels::check_fits(frames, set));
}

TEST(AtomicFileTest, ReplacesWholeAndLeavesNoTemporary) {
  const fs::path dir = temp("atomic");
  fs::create_directories(dir);
  const fs::path file = dir / "labels.json";
  write_file_atomically(file, "old");
  write_file_atomically(file, "new content");
  EXPECT_EQ(read_text(file), "new content");
  // A target that cannot be replaced (a folder) fails and leaves no temporary behind.
  fs::create_directories(dir / "taken");
  EXPECT_THROW(write_file_atomically(dir / "taken", "x"), std::runtime_error);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 2U);  // labels.json and taken/
  EXPECT_THROW(write_file_atomically(dir / "no-such-dir" / "f.json", "x"), std::runtime_error);
}

}  // namespace
}  // namespace mixsup::annotate
