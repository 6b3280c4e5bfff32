#include "mixsup/labels/pseudo_boxes.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/labels/error.hpp"
#include "mixsup/labels/label_set_file.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

constexpr geometry::Box kCarA{0.0F, 0.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.0F};
constexpr geometry::Box kCarB{0.0F, 8.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.0F};
constexpr geometry::Box kPed{10.0F, 0.0F, -1.0F, 0.8F, 0.8F, 1.7F, 0.0F};

// Two cars and a pedestrian whose points fill their boxes on a 4 x 4 x 4 grid.
io::Frame frame() {
  io::Frame f;
  f.id = "000000";
  testing::add_object(f, io::ObjectType::car, kCarA, 4);
  testing::add_object(f, io::ObjectType::car, kCarB, 4);
  testing::add_object(f, io::ObjectType::pedestrian, kPed, 4);
  return f;
}

LabelSet clusters_only(const io::Frame& f) {
  LabelConfig cfg;
  cfg.mode = BudgetMode::all_clusters;
  return make_label_set(std::span(&f, 1), cfg, "test");
}

io::Object prediction(io::ObjectType type, geometry::Box box, float score) {
  io::Object o;
  o.type = type;
  o.box = box;
  o.score = score;
  return o;
}

geometry::Box shifted(geometry::Box b, float dx) {
  b.x += dx;
  return b;
}

TEST(PseudoBoxesTest, AConfidentPredictionReplacesTheClusterItCovers) {
  const io::Frame f = frame();
  LabelSet set = clusters_only(f);
  ASSERT_EQ(set.frames[0].clusters.size(), 3U);
  const geometry::Box predicted = shifted(kCarA, 0.2F);
  const std::vector<io::Object> preds = {prediction(io::ObjectType::car, predicted, 0.9F)};
  const PseudoBoxReport r = replace_clusters(set.frames[0], f.points, preds, {});
  EXPECT_EQ(r.confident, 1U);
  EXPECT_EQ(r.unmatched, 0U);
  EXPECT_EQ(r.clusters[0], 2U);
  EXPECT_EQ(r.replaced[0], 1U);
  ASSERT_EQ(set.frames[0].boxes.size(), 1U);
  const BoxLabel& b = set.frames[0].boxes[0];
  EXPECT_EQ(b.object, 0U);
  EXPECT_EQ(b.cls, io::ObjectClass::car);
  EXPECT_FLOAT_EQ(b.box.x, predicted.x);  // the prediction's geometry, not the truth's
  EXPECT_FLOAT_EQ(b.pseudo_score, 0.9F);
  EXPECT_TRUE(b.is_pseudo());
  ASSERT_EQ(set.frames[0].clusters.size(), 2U);
  EXPECT_EQ(set.frames[0].clusters[0].object, 1U);  // the others keep their order
  EXPECT_EQ(set.frames[0].clusters[1].object, 2U);
}

TEST(PseudoBoxesTest, PredictionsBelowTheScoreOrOfAnotherClassChangeNothing) {
  const io::Frame f = frame();
  LabelSet set = clusters_only(f);
  const std::vector<io::Object> preds = {
      prediction(io::ObjectType::car, kCarA, 0.69F),        // below 0.7
      prediction(io::ObjectType::pedestrian, kCarA, 0.9F),  // no pedestrian cluster there
      prediction(io::ObjectType::van, kCarB, 0.95F),        // not a label class
  };
  const PseudoBoxReport r = replace_clusters(set.frames[0], f.points, preds, {});
  EXPECT_EQ(r.confident, 1U);
  EXPECT_EQ(r.unmatched, 1U);
  EXPECT_EQ(r.replaced[0] + r.replaced[1] + r.replaced[2], 0U);
  EXPECT_TRUE(set.frames[0].boxes.empty());
  EXPECT_EQ(set.frames[0].clusters.size(), 3U);
}

TEST(PseudoBoxesTest, TheShareOfClusterPointsInTheBoxDecides) {
  const io::Frame f = frame();
  // Half a length forward, the box holds two of the four point layers along the car: 0.5.
  const std::vector<io::Object> half = {
      prediction(io::ObjectType::car, shifted(kCarA, 0.5F * kCarA.l), 0.9F)};
  LabelSet at_half = clusters_only(f);
  EXPECT_EQ(replace_clusters(at_half.frames[0], f.points, half, {}).replaced[0], 1U);
  LabelSet stricter = clusters_only(f);
  PseudoBoxConfig cfg;
  cfg.min_point_share = 0.6F;
  const PseudoBoxReport r = replace_clusters(stricter.frames[0], f.points, half, cfg);
  EXPECT_EQ(r.replaced[0], 0U);
  EXPECT_EQ(r.unmatched, 1U);
}

TEST(PseudoBoxesTest, TheHighestScoreTakesAClusterAndEachClusterIsTakenOnce) {
  const io::Frame f = frame();
  LabelSet set = clusters_only(f);
  const geometry::Box second = shifted(kCarA, 0.3F);
  const std::vector<io::Object> preds = {
      prediction(io::ObjectType::car, kCarA, 0.8F),
      prediction(io::ObjectType::car, second, 0.95F),
  };
  const PseudoBoxReport r = replace_clusters(set.frames[0], f.points, preds, {});
  EXPECT_EQ(r.replaced[0], 1U);
  EXPECT_EQ(r.unmatched, 1U);
  ASSERT_EQ(set.frames[0].boxes.size(), 1U);
  EXPECT_FLOAT_EQ(set.frames[0].boxes[0].box.x, second.x);
  EXPECT_FLOAT_EQ(set.frames[0].boxes[0].pseudo_score, 0.95F);
}

TEST(PseudoBoxesTest, HumanBoxLabelsAreNeverReplaced) {
  const io::Frame f = frame();
  LabelSet set = clusters_only(f);
  // Car A as a human box label instead of a cluster.
  FrameLabels& fl = set.frames[0];
  fl.boxes.push_back({0, io::ObjectClass::car, kCarA});
  fl.clusters.erase(fl.clusters.begin());
  const std::vector<io::Object> preds = {
      prediction(io::ObjectType::car, shifted(kCarA, 0.2F), 1.0F)};
  const PseudoBoxReport r = replace_clusters(fl, f.points, preds, {});
  EXPECT_EQ(r.unmatched, 1U);
  ASSERT_EQ(fl.boxes.size(), 1U);
  EXPECT_FALSE(fl.boxes[0].is_pseudo());
  EXPECT_FLOAT_EQ(fl.boxes[0].box.x, kCarA.x);
}

TEST(PseudoBoxesTest, APseudoBoxCostsWhatItsClusterCost) {
  const io::Frame f = frame();
  const LabelSet set = clusters_only(f);
  const std::vector<std::vector<io::Object>> preds = {
      {prediction(io::ObjectType::car, kCarA, 0.9F),
       prediction(io::ObjectType::pedestrian, kPed, 0.8F)}};
  PseudoBoxReport r;
  const LabelSet out = with_pseudo_boxes(set, std::span(&f, 1), preds, {}, &r);
  EXPECT_EQ(out.num_boxes(), 2U);
  EXPECT_EQ(out.num_pseudo_boxes(), 2U);
  EXPECT_EQ(out.num_clusters(), 1U);
  EXPECT_EQ(r.replaced[0], 1U);
  EXPECT_EQ(r.replaced[1], 1U);
  EXPECT_DOUBLE_EQ(annotation_cost(out), annotation_cost(set));
  EXPECT_DOUBLE_EQ(annotation_cost(out), kClusterCost);
  EXPECT_EQ(set.num_boxes(), 0U);  // the input set is left as it was
}

TEST(PseudoBoxesTest, BadInputIsRefused) {
  const io::Frame f = frame();
  const LabelSet set = clusters_only(f);
  const std::vector<std::vector<io::Object>> two_frames(2);
  EXPECT_THROW((void)with_pseudo_boxes(set, std::span(&f, 1), two_frames, {}), LabelError);
  PseudoBoxConfig cfg;
  cfg.min_score = 0.0F;
  EXPECT_THROW(validate(cfg), LabelError);
  cfg = {};
  cfg.min_point_share = 1.5F;
  EXPECT_THROW(validate(cfg), LabelError);
}

TEST(PseudoBoxesTest, TheFileKeepsPseudoBoxesAndChecksTheirCount) {
  const io::Frame f = frame();
  const LabelSet plain = clusters_only(f);
  EXPECT_EQ(label_set_to_json(plain).find("pseudo"), std::string::npos);
  const std::vector<std::vector<io::Object>> preds = {
      {prediction(io::ObjectType::car, kCarA, 0.8125F)}};
  const LabelSet set = with_pseudo_boxes(plain, std::span(&f, 1), preds, {});
  const std::string text = label_set_to_json(set);
  const LabelSet back = label_set_from_json(text, "mem");
  testing::expect_same(set, back);
  EXPECT_EQ(back.num_pseudo_boxes(), 1U);

  const auto fails = [](std::string t, const std::string& from, const std::string& to,
                        const std::string& want) {
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    try {
      (void)label_set_from_json(t, "mem");
      ADD_FAILURE() << "no error for " << to;
    } catch (const LabelError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  fails(text, "\"pseudo_boxes\":1", "\"pseudo_boxes\":2", "summary.pseudo_boxes");
  fails(text, "\"pseudo\":0.8125", "\"pseudo\":1.5", "must be a score in (0, 1]");
  fails(text, ",\"pseudo\":0.8125", "", "summary.pseudo_boxes");
}

}  // namespace
}  // namespace mixsup::labels
