// The picture explains itself: a legend of what is drawn, the detector's grid, a scale bar, and
// the font they are written in.

#include <gtest/gtest.h>

#include "mixsup/render/bev.hpp"
#include "mixsup/render/text.hpp"

namespace mixsup::render {
namespace {

bool same_colour(Rgb a, Rgb b) {
  return a.r == b.r && a.g == b.g && a.b == b.b;
}

// Does the rectangle [x0, x1) x [y0, y1) hold a pixel of colour c?
bool holds(const Image& img, int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      if (same_colour(img.at(x, y), c)) {
        return true;
      }
    }
  }
  return false;
}

io::Frame frame_with_a_pedestrian() {
  io::Frame f;
  f.id = "000000";
  f.points = {{10.0F, 0.0F, -1.0F, 0.5F}};
  f.instance = {1};
  f.point_class = {io::PointClass::pedestrian};
  return f;
}

TEST(TextTest, DrawsTheGlyphsPixels) {
  Image img(20, 10, Rgb{0, 0, 0});
  const Rgb w{255, 255, 255};
  draw_text(img, 0, 0, "e", w, 1);  // lower case is drawn upper case
  for (int x = 0; x < 5; ++x) {
    EXPECT_TRUE(same_colour(img.at(x, 0), w)) << x;  // the top bar
    EXPECT_TRUE(same_colour(img.at(x, 6), w)) << x;  // the bottom bar
  }
  EXPECT_TRUE(same_colour(img.at(0, 1), w));
  EXPECT_FALSE(same_colour(img.at(1, 1), w));
  EXPECT_TRUE(same_colour(img.at(3, 3), w));  // the middle bar is 4 wide
  EXPECT_FALSE(same_colour(img.at(4, 3), w));
  EXPECT_FALSE(same_colour(img.at(5, 0), w));  // the gap before the next glyph
  EXPECT_EQ(text_width("AB", 1), 11);
  EXPECT_EQ(text_width("AB", 2), 22);
  EXPECT_EQ(text_width("", 2), 0);
  draw_text(img, 18, 8, "W", w, 3);  // mostly outside: clipped, not a crash
}

TEST(RenderAnnotationsTest, LegendNamesWhatIsDrawnAndNothingElse) {
  const io::Frame f = frame_with_a_pedestrian();
  io::Object truth;
  truth.type = io::ObjectType::car;
  truth.box = {20.0F, -10.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F};
  io::Object car = truth;
  car.box.x = 30.0F;
  const io::Object objects[] = {truth};
  const io::Object predictions[] = {car};
  const std::uint32_t ids[] = {0};
  const ClusterOverlay clusters[] = {{io::ObjectClass::pedestrian, ids}};
  Overlays all{objects, clusters, predictions, {}};
  all.detector_grid = Region{0.0F, 51.2F, -25.6F, 25.6F};
  const Image img = render_bev(f, BevView{}, Colouring::by_intensity, all);
  // The legend panel sits in the top-left corner, above every object of this scene.
  EXPECT_TRUE(holds(img, 0, 0, 400, 150, ground_truth_colour()));
  EXPECT_TRUE(holds(img, 0, 0, 400, 150, prediction_colour(io::ObjectClass::car)));
  EXPECT_TRUE(holds(img, 0, 0, 400, 150, cluster_colour(io::ObjectClass::pedestrian)));
  EXPECT_TRUE(holds(img, 0, 0, 400, 150, grid_colour()));

  const Image plain = render_bev(f, BevView{}, Colouring::by_intensity, {objects, {}, {}, {}});
  EXPECT_TRUE(holds(plain, 0, 0, 400, 150, ground_truth_colour()));
  EXPECT_FALSE(holds(plain, 0, 0, 400, 150, prediction_colour(io::ObjectClass::car)));
  EXPECT_FALSE(holds(plain, 0, 0, 400, 150, cluster_colour(io::ObjectClass::pedestrian)));
  EXPECT_FALSE(holds(plain, 0, 0, 400, 150, grid_colour()));

  BevView bare;
  bare.legend = false;
  bare.scale_bar = false;
  const Image none = render_bev(f, bare, Colouring::by_intensity, {objects, {}, {}, {}});
  EXPECT_FALSE(holds(none, 0, 0, 400, 150, ground_truth_colour()));
}

TEST(RenderAnnotationsTest, PredictionsTakeTheirClassColour) {
  const io::Frame f = frame_with_a_pedestrian();
  io::Object ped;
  ped.type = io::ObjectType::pedestrian;
  ped.box = {20.0F, -10.0F, -1.0F, 1.0F, 1.0F, 1.7F, 0.0F};
  const io::Object predictions[] = {ped};
  const Image img = render_bev(f, BevView{}, Colouring::by_intensity, {{}, {}, predictions, {}});
  // Front-left corner (20.5, -9.5): col (60 + 9.5) * 10, row (60 - 20.5) * 10.
  EXPECT_TRUE(same_colour(img.at(695, 395), prediction_colour(io::ObjectClass::pedestrian)));
  EXPECT_FALSE(same_colour(prediction_colour(io::ObjectClass::pedestrian),
                           prediction_colour(io::ObjectClass::car)));
}

TEST(RenderAnnotationsTest, GridOutlineRunsAlongTheGridsEdges) {
  const io::Frame f = frame_with_a_pedestrian();
  Overlays o;
  o.detector_grid = Region{0.0F, 51.2F, -25.6F, 25.6F};
  BevView view;
  view.legend = false;
  const Image img = render_bev(f, view, Colouring::by_intensity, o);
  // The far edge x = 51.2 is row (60 - 51.2) * 10 = 88; the left edge y = 25.6 is col 344.
  EXPECT_TRUE(same_colour(img.at(600, 88), grid_colour()));
  EXPECT_TRUE(same_colour(img.at(344, 300), grid_colour()));
  EXPECT_TRUE(same_colour(img.at(856, 300), grid_colour()));
  EXPECT_FALSE(same_colour(img.at(600, 300), grid_colour()));
}

TEST(RenderAnnotationsTest, ScaleBarIsTheLongestRoundLengthInAFifthOfTheWidth) {
  const io::Frame f = frame_with_a_pedestrian();
  BevView view;  // 1200 px wide at 10 px/m: 240 px allowed, so 20 m = 200 px
  view.legend = false;
  const Image img = render_bev(f, view, Colouring::by_intensity, {});
  const Rgb bar = img.at(16 + 100, 1200 - 16 - 1);
  EXPECT_GT(bar.r, 200);
  EXPECT_GT(img.at(16 + 199, 1200 - 16 - 1).r, 200);
  EXPECT_LT(img.at(16 + 215, 1200 - 16 - 1).r, 100);

  view.pixels_per_metre = 2.0F;  // 240 px wide: 48 px allowed, so 20 m = 40 px
  const Image small = render_bev(f, view, Colouring::by_intensity, {});
  EXPECT_GT(small.at(16 + 39, 240 - 16 - 1).r, 200);
  EXPECT_LT(small.at(16 + 45, 240 - 16 - 1).r, 100);
}

}  // namespace
}  // namespace mixsup::render
