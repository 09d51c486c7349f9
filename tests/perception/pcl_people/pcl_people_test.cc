// PCL's people detector as a method (perception/pcl_people): the HOG descriptor against PCL's
// own PersonClassifier::evaluate, the SVM trainer and its file, and the method on synthetic
// RGB-D frames. Expectations are derived here (hand arithmetic, geometry of the scenes, PCL's
// own classifier), never copied from output.

#include "perception/pcl_people/pcl_people.h"

#include <gtest/gtest.h>
#include <pcl/people/person_classifier.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <sstream>

#include "common/config.h"
#include "common/error.h"
#include "common/rng.h"
#include "perception/pcl_people/hog_features.h"
#include "perception/pcl_people/hog_svm.h"
#include "tests/perception/pcl_people/synthetic_rgbd.h"

namespace crowdbench::perception::pcl_people {
namespace {

namespace fs = std::filesystem;
using Classifier = pcl::people::PersonClassifier<pcl::RGB>;

// ---------------------------------------------------------------------------------------------
// Helpers

// The image as PCL's app hands it to PersonClassifier (extractRGBFromPointCloud: organised
// pcl::RGB, r g b from the cloud's colours).
pcl::PointCloud<pcl::RGB>::Ptr RgbImage(const cv::Mat& bgr) {
  auto image = std::make_shared<pcl::PointCloud<pcl::RGB>>();
  image->width = bgr.cols;
  image->height = bgr.rows;
  image->points.resize(static_cast<size_t>(bgr.cols) * bgr.rows);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(v, u);
      pcl::RGB& p = (*image)(u, v);
      p.r = c[2], p.g = c[1], p.b = c[0];
    }
  return image;
}

cv::Scalar RandomColour(Rng& rng, int lo = 20, int hi = 235) {
  return cv::Scalar(rng.Uniform(lo, hi), rng.Uniform(lo, hi), rng.Uniform(lo, hi));
}

// A textured background: a coarse colour field interpolated, random rectangles and lines.
cv::Mat Background(Rng& rng, int width, int height) {
  cv::Mat coarse(height / 24 + 2, width / 24 + 2, CV_8UC3);
  for (int v = 0; v < coarse.rows; ++v)
    for (int u = 0; u < coarse.cols; ++u)
      for (int c = 0; c < 3; ++c) coarse.at<cv::Vec3b>(v, u)[c] = static_cast<uchar>(rng.Uniform(60, 200));
  cv::Mat image;
  cv::resize(coarse, image, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  for (int i = 0; i < 8; ++i) {
    const cv::Point a(static_cast<int>(rng.Uniform(0, width)), static_cast<int>(rng.Uniform(0, height)));
    const cv::Point b = a + cv::Point(static_cast<int>(rng.Uniform(-80, 80)), static_cast<int>(rng.Uniform(-80, 80)));
    cv::rectangle(image, a, b, RandomColour(rng), cv::FILLED);
  }
  for (int i = 0; i < 5; ++i) {
    const cv::Point a(static_cast<int>(rng.Uniform(0, width)), static_cast<int>(rng.Uniform(0, height)));
    const cv::Point b(static_cast<int>(rng.Uniform(0, width)), static_cast<int>(rng.Uniform(0, height)));
    cv::line(image, a, b, RandomColour(rng), static_cast<int>(rng.Uniform(1, 4)));
  }
  return image;
}

// An upright person-like silhouette (head, torso, arms, legs) standing on `feet`, `h` pixels
// tall; its whole-body box (x0, y0, x1, y1 inclusive): rows feet.y − h … feet.y − 1.
Eigen::Vector4i DrawPerson(cv::Mat& image, Rng& rng, cv::Point feet, int h) {
  const int top = feet.y - h, x = feet.x;
  const cv::Scalar skin = RandomColour(rng, 90, 230), shirt = RandomColour(rng),
                   trousers = RandomColour(rng, 10, 120);
  const auto P = [&](double dx, double dy) { return cv::Point(x + static_cast<int>(dx * h), top + static_cast<int>(dy * h)); };
  const auto T = [&](double t) { return std::max(1, static_cast<int>(t * h)); };
  cv::line(image, P(-0.06, 0.52), P(-0.08, 0.98), trousers, T(0.07));  // legs
  cv::line(image, P(0.06, 0.52), P(0.08, 0.98), trousers, T(0.07));
  cv::ellipse(image, P(0, 0.33), cv::Size(T(0.14), T(0.2)), 0, 0, 360, shirt, cv::FILLED);  // torso
  cv::line(image, P(-0.15, 0.18), P(-0.19, 0.52), shirt, T(0.05));  // arms
  cv::line(image, P(0.15, 0.18), P(0.19, 0.52), shirt, T(0.05));
  cv::ellipse(image, P(0, 0.07), cv::Size(T(0.055), T(0.065)), 0, 0, 360, skin, cv::FILLED);  // head
  return {x - h / 5, top, x + h / 5, feet.y - 1};
}

struct ImageSample {
  cv::Mat image;
  PersonWindow window;
  int label = 0;
};

// A 320 × 240 textured image with a silhouette in the window (label +1), or a window of the
// same range of sizes somewhere on a background without one (label −1).
ImageSample SilhouetteSample(uint64_t seed, bool person) {
  Rng rng(seed);
  ImageSample s;
  s.image = Background(rng, 320, 240);
  const int h = static_cast<int>(rng.Uniform(90, 200));
  s.label = person ? 1 : -1;
  if (person) {
    const cv::Point feet(static_cast<int>(rng.Uniform(0.25 * h, 320 - 0.25 * h)),
                         static_cast<int>(rng.Uniform(h + 5, 236)));
    s.window = WindowOfBox(DrawPerson(s.image, rng, feet, h));
  } else {
    s.window = {static_cast<float>(h), static_cast<float>(rng.Uniform(30, 290)),
                static_cast<float>(rng.Uniform(60, 180))};
  }
  return s;
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("pcl_people_test_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(dir);
  return dir;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// ---------------------------------------------------------------------------------------------
// The window and the crop

TEST(CropTest, EvaluatesArithmeticByHand) {
  // h = 201.3: height = round(201.3 / 0.75) = round(268.4) = 268, width = round(201.3·64/96) =
  // round(134.2) = 134; xmin = floor(320.7 − 67 + 0.5) = 254, ymin = floor(240.2 − 134 + 0.5) = 106.
  CropRect c = CropOf({201.3f, 320.7f, 240.2f});
  EXPECT_EQ(c.height, 268);
  EXPECT_EQ(c.width, 134);
  EXPECT_EQ(c.x, 254);
  EXPECT_EQ(c.y, 106);
  // h = 100: height = round(133.33) = 133, width = round(66.67) = 67 (both odd: 133 / 2 = 66 and
  // 67 / 2 = 33 in integers); xmin = floor(50.6 − 33 + 0.5) = 18 (not floor(50.6 − 33.5 + 0.5) =
  // 17), ymin = floor(60.7 − 66 + 0.5) = floor(−4.8) = −5.
  c = CropOf({100.f, 50.6f, 60.7f});
  EXPECT_EQ(c.height, 133);
  EXPECT_EQ(c.width, 67);
  EXPECT_EQ(c.x, 18);
  EXPECT_EQ(c.y, -5);
  // No crop for no height (evaluate: NaN), nor for what no image holds.
  EXPECT_LE(CropOf({0.f, 10.f, 10.f}).height, 0);
  EXPECT_LE(CropOf({-5.f, 10.f, 10.f}).height, 0);
  EXPECT_LE(CropOf({std::nanf(""), 10.f, 10.f}).height, 0);
  EXPECT_TRUE(ComputeHog(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)), {0.f, 5.f, 5.f}).empty());
  // Nor past 2^24 = 16.8 M pixels: h = 5000 gives 6667 × 3333 = 22.2 M px, h = 4000 gives
  // 5333 × 2667 = 14.2 M px.
  EXPECT_TRUE(ComputeHog(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)), {5000.f, 5.f, 5.f}).empty());
  EXPECT_EQ(ComputeHog(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)), {4000.f, 5.f, 5.f}).size(),
            static_cast<size_t>(kHogLength));
  EXPECT_THROW(ComputeHog(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), {30.f, 5.f, 5.f}), Error);
  EXPECT_THROW(ComputeHog(cv::Mat(), {30.f, 5.f, 5.f}), Error);
}

TEST(CropTest, WindowsOfABoxOfProjectionsAndOfAPerson) {
  // A box of rows 100…299: the person spans 200 rows, centred at (x0 + x1)/2, (y0 + y1)/2.
  const PersonWindow box = WindowOfBox({50, 100, 129, 299});
  EXPECT_FLOAT_EQ(box.height_px, 200.f);
  EXPECT_FLOAT_EQ(box.xc_px, 89.5f);
  EXPECT_FLOAT_EQ(box.yc_px, 199.5f);
  const PersonWindow hf = WindowOfHeadAndFeet({300, 80}, {304, 380});
  EXPECT_FLOAT_EQ(hf.height_px, 300.f);
  EXPECT_FLOAT_EQ(hf.xc_px, 302.f);
  EXPECT_FLOAT_EQ(hf.yc_px, 230.f);
  // A person 4 m ahead of a level camera 1 m up, 1.8 m tall: feet at y = +1 m, head top at
  // y = −0.8 m (optical y down); pixels v = f·y/z + cy.
  const render::Intrinsics k = synthetic::Kinect();
  const PersonWindow p = WindowOfPerson({0.5, 1.0, 4.0}, {0.5, -0.8, 4.0}, k);
  EXPECT_NEAR(p.height_px, k.fy * 1.8 / 4.0, 1e-3);
  EXPECT_NEAR(p.xc_px, k.fx * 0.5 / 4.0 + k.cx, 1e-3);
  EXPECT_NEAR(p.yc_px, k.fy * 0.1 / 4.0 + k.cy, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// The descriptor is PersonClassifier's own

class HogFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(HogFileTest, DescriptorDottedWithTheWeightsIsEvaluatesConfidence) {
  Rng rng(7);
  cv::Mat image = Background(rng, 640, 480);
  DrawPerson(image, rng, {330, 400}, 300);
  auto rgb = RgbImage(image);
  // Windows inside, across each border, odd sizes with centres of fraction ≥ 0.5 (where the
  // integer division moves the crop), larger than the image, and one pixel high and none wide.
  const std::vector<PersonWindow> windows = {
      {300.f, 330.f, 250.f},   {201.3f, 320.7f, 240.2f}, {100.f, 50.6f, 60.7f},
      {250.f, 12.5f, 200.f},   {300.6f, 600.4f, 400.9f}, {37.2f, 100.5f, 100.5f},
      {700.f, 320.f, 240.f},   {0.5f, 200.f, 200.f},     {151.f, 639.6f, 479.5f}};
  // Known weights: random ones (every value of the descriptor counts), and one-hot ones.
  HogSvm svm;
  svm.weights.resize(kHogLength);
  for (float& w : svm.weights) w = static_cast<float>(rng.Uniform(-1, 1));
  svm.offset = 0.37f;
  const fs::path path = dir_ / "random.yaml";
  WriteHogSvm(path, svm);
  Classifier classifier;
  ASSERT_TRUE(classifier.loadSVMFromFile(path.string()));
  for (const PersonWindow& w : windows) {
    const HogDescriptor d = ComputeHog(image, w);
    ASSERT_EQ(d.size(), static_cast<size_t>(kHogLength));
    double predicted = -0.37;  // Σ w_i d_i − b, in double
    for (int i = 0; i < kHogLength; ++i) predicted += static_cast<double>(svm.weights[i]) * d[i];
    const double pcl = classifier.evaluate(w.height_px, w.xc_px, w.yc_px, rgb);
    EXPECT_NEAR(pcl, predicted, 1e-4 * (1 + std::abs(predicted))) << w.height_px << " " << w.xc_px;
    EXPECT_EQ(pcl, svm.Confidence(d)) << w.height_px << " " << w.xc_px;  // the same arithmetic
  }
  // One weight of 1 at i, bias 0.25: evaluate gives d_i − 0.25.
  for (int i : {0, 1, 757, 1512, 3023}) {
    HogSvm one;
    one.weights.assign(kHogLength, 0.f);
    one.weights[i] = 1.f;
    one.offset = 0.25f;
    const fs::path p = dir_ / ("one_" + std::to_string(i) + ".yaml");
    WriteHogSvm(p, one);
    Classifier c;
    ASSERT_TRUE(c.loadSVMFromFile(p.string()));
    for (const PersonWindow& w : {windows[0], windows[2], windows[4]}) {
      auto image_ptr = rgb;
      EXPECT_DOUBLE_EQ(c.evaluate(w.height_px, w.xc_px, w.yc_px, image_ptr),
                       static_cast<double>(ComputeHog(image, w)[i]) - 0.25)
          << i;
    }
  }
  // The app's own call: from the projections of top, bottom and centre.
  const Eigen::Vector3f top(331, 101.5f, 1), bottom(329, 399.25f, 1), centre(330.2f, 251.7f, 1);
  Eigen::Vector3f t = top, b = bottom, m = centre;
  auto image_ptr = rgb;
  const double app = classifier.evaluate(image_ptr, b, t, m, false);
  const PersonWindow w = WindowOfProjections(top.head<2>(), bottom.head<2>(), centre.head<2>());
  EXPECT_EQ(app, svm.Confidence(ComputeHog(image, w)));
  // The crop of a window, cut beforehand and given whole, has the same descriptor.
  const CropRect c = CropOf(windows[0]);
  ASSERT_TRUE(c.x >= 0 && c.y >= 0 && c.x + c.width <= image.cols && c.y + c.height <= image.rows);
  EXPECT_EQ(ComputeHogOfCrop(image(cv::Rect(c.x, c.y, c.width, c.height)).clone()),
            ComputeHog(image, windows[0]));
}

// ---------------------------------------------------------------------------------------------
// The trainer and its file

std::vector<HogSample> SilhouetteSamples(uint64_t first_seed, int per_label) {
  std::vector<HogSample> out;
  for (int i = 0; i < 2 * per_label; ++i) {
    const ImageSample s = SilhouetteSample(first_seed + i, i % 2 == 0);
    out.push_back({ComputeHog(s.image, s.window), s.label});
  }
  return out;
}

TEST_F(HogFileTest, TrainerSeparatesSilhouettesFromBackgroundsOnHeldOutWindows) {
  const std::vector<HogSample> train = SilhouetteSamples(1000, 120);
  const HogSvm svm = TrainHogSvm(train);
  EXPECT_GT(svm.c, 0);
  ASSERT_EQ(svm.weights.size(), static_cast<size_t>(kHogLength));
  const fs::path path = dir_ / "silhouettes.yaml";
  WriteHogSvm(path, svm);
  Classifier classifier;
  ASSERT_TRUE(classifier.loadSVMFromFile(path.string()));
  // Held out: other seeds. The trainer's sign and PCL's evaluate on the file agree, and a
  // person scores > 0.
  int right = 0, agree = 0, n = 0;
  for (int i = 0; i < 200; ++i) {
    const ImageSample s = SilhouetteSample(50000 + i, i % 2 == 0);
    const double mine = svm.Confidence(ComputeHog(s.image, s.window));
    auto rgb = RgbImage(s.image);
    const double pcl = classifier.evaluate(s.window.height_px, s.window.xc_px, s.window.yc_px, rgb);
    right += (mine > 0) == (s.label > 0);
    agree += (pcl > 0) == (mine > 0);
    EXPECT_NEAR(pcl, mine, 1e-6 * (1 + std::abs(mine)));
    ++n;
  }
  EXPECT_GE(right, 0.9 * n) << right << " of " << n << " held-out windows right";
  EXPECT_EQ(agree, n);
  // Training positives score > 0 under PCL's evaluate with the written file.
  int positives = 0, above = 0;
  for (int i = 0; i < 40; ++i) {
    const ImageSample s = SilhouetteSample(1000 + 2 * i, true);
    auto rgb = RgbImage(s.image);
    ++positives;
    above += classifier.evaluate(s.window.height_px, s.window.xc_px, s.window.yc_px, rgb) > 0;
  }
  EXPECT_GE(above, 0.95 * positives) << above << " of " << positives;
  std::cout << "silhouettes: C = " << svm.c << ", held out " << right << " / " << n << " right\n";
}

TEST(HogSvmTest, TrainingNeedsEnoughOfEachLabelAndFullDescriptors) {
  std::vector<HogSample> few = SilhouetteSamples(1, 3);  // 3 of each for 5 folds
  EXPECT_THROW(TrainHogSvm(few), Error);
  few = SilhouetteSamples(1, 6);
  few[0].descriptor.pop_back();
  EXPECT_THROW(TrainHogSvm(few), Error);
}

TEST_F(HogFileTest, FileRoundTripsAndIsPclsFormat) {
  HogSvm svm;
  Rng rng(3);
  svm.weights.resize(kHogLength);
  for (float& w : svm.weights) w = static_cast<float>(rng.Normal() * 1e-3);
  svm.weights[5] = 1e-38f;  // tiny, and negative zero, read back as they were
  svm.weights[6] = -0.f;
  svm.offset = -1.3812137f;
  const fs::path path = dir_ / "svm.yaml";
  WriteHogSvm(path, svm);
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "svm.yaml");
  // Four lines, as loadSVMFromFile reads them.
  std::istringstream text(ReadText(path));
  std::string line;
  std::getline(text, line);
  EXPECT_EQ(line, "window_height: 128");
  std::getline(text, line);
  EXPECT_EQ(line, "window_width: 64");
  std::getline(text, line);
  EXPECT_EQ(line.rfind("SVM_offset: ", 0), 0u);
  std::getline(text, line);
  EXPECT_EQ(line.rfind("SVM_weights: [", 0), 0u);
  EXPECT_EQ(line.back(), ']');
  EXPECT_EQ(std::count(line.begin(), line.end(), ','), kHogLength - 1);
  // Read back by this module and by PCL: the same floats.
  const HogSvm back = ReadHogSvm(path);
  EXPECT_EQ(back.weights, svm.weights);
  EXPECT_EQ(back.offset, svm.offset);
  Classifier classifier;
  ASSERT_TRUE(classifier.loadSVMFromFile(path.string()));
  int h = 0, w = 0;
  std::vector<float> weights;
  float offset = 0;
  classifier.getSVM(h, w, weights, offset);
  EXPECT_EQ(h, 128);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(weights, svm.weights);
  EXPECT_EQ(offset, svm.offset);
  // Not written: another shape.
  HogSvm shorter = svm;
  shorter.weights.pop_back();
  EXPECT_THROW(WriteHogSvm(dir_ / "short.yaml", shorter), Error);
  HogSvm turned = svm;
  std::swap(turned.window_height, turned.window_width);
  EXPECT_THROW(WriteHogSvm(dir_ / "turned.yaml", turned), Error);
}

TEST_F(HogFileTest, AnotherFormatOrShapeThrowsOneLineNamingTheFile) {
  HogSvm svm;
  svm.weights.assign(kHogLength, 0.25f);  // written "0.25"
  const fs::path good = dir_ / "good.yaml";
  WriteHogSvm(good, svm);
  const std::string text = ReadText(good);
  const auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(dir_ / name, std::ios::binary) << body;
    return dir_ / name;
  };
  const auto replace = [&](std::string s, const std::string& from, const std::string& to) {
    return s.replace(s.find(from), from.size(), to);
  };
  const std::string weights_line = text.substr(text.find("SVM_weights"));
  const std::vector<fs::path> bad = {
      write("head_vfh_svm.yml", "crowdbench head_vfh_svm model 1\n%YAML:1.0\n---\ndetector: head_vfh_svm\n"),
      write("empty.yaml", ""),
      write("turned.yaml", replace(replace(text, "window_height: 128", "window_height: 64"),
                                   "window_width: 64", "window_width: 128")),
      write("short.yaml", replace(text, ", 0.25]", "]")),
      write("nan.yaml", replace(text, "[0.25,", "[nan,")),
      write("word.yaml", replace(text, ", 0.25, ", ", x, ")),
      write("unclosed.yaml", text.substr(0, text.size() - 2) + "\n"),
      write("trailing.yaml", text + "more: 1\n"),
      write("offset.yaml", replace(text, "SVM_offset: 0", "SVM_offset: zero")),
      dir_ / "missing.yaml",
      dir_};
  for (const fs::path& p : bad) {
    std::string message;
    try {
      ReadHogSvm(p);
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(p.string()), std::string::npos) << p << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << p << ": " << message;
  }
  // The method names its key too, and the file.
  for (const fs::path& p : {bad[0], bad[3]}) {
    PclPeopleConfig config;
    config.model_path = p.string();
    try {
      PclPeople method(config);
      ADD_FAILURE() << "no error for " << p;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key_path(), "perception.pcl_people.model_path");
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(ReadHogSvm(write("crlf.yaml", replace(replace(text, "128\n", "128\r\n"), "64\n", "64\r\n"))));
}

// ---------------------------------------------------------------------------------------------
// The method on synthetic RGB-D frames

const Eigen::Isometry3d& Camera() {
  static const Eigen::Isometry3d X_WC = synthetic::CameraPose({0, 0, 1.1}, 0, 5);
  return X_WC;
}

synthetic::Person RandomPerson(Rng& rng, const Eigen::Vector2d& floor_W) {
  synthetic::Person p;
  p.floor_W = floor_W;
  p.height_m = rng.Uniform(1.6, 1.9);
  const auto colour = [&](int lo, int hi) {
    return cv::Vec3b(static_cast<uchar>(rng.Uniform(lo, hi)), static_cast<uchar>(rng.Uniform(lo, hi)),
                     static_cast<uchar>(rng.Uniform(lo, hi)));
  };
  p.shirt = colour(20, 230);
  p.trousers = colour(10, 120);
  const double tone = rng.Uniform(0.5, 1.0);
  p.skin = cv::Vec3b(static_cast<uchar>(110 * tone), static_cast<uchar>(150 * tone), static_cast<uchar>(200 * tone));
  return p;
}

// People standing where the camera sees them whole: 3.3–6.5 m ahead, inside 80 % of the view.
std::vector<synthetic::Person> RandomPeople(Rng& rng, int count) {
  std::vector<synthetic::Person> people;
  for (int tries = 0; tries < 100 && static_cast<int>(people.size()) < count; ++tries) {
    const double x = rng.Uniform(3.3, 6.5);
    const double half = 0.8 * (x * 320.0 / synthetic::Kinect().fx - 0.3);
    const Eigen::Vector2d p(x, rng.Uniform(-half, half));
    if (std::all_of(people.begin(), people.end(), [&](const auto& q) { return (q.floor_W - p).norm() > 1.0; }))
      people.push_back(RandomPerson(rng, p));
  }
  return people;
}

PersonWindow WindowOf(const synthetic::Person& p, const Eigen::Isometry3d& X_WC) {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  return WindowOfPerson(X_CW * Eigen::Vector3d(p.floor_W.x(), p.floor_W.y(), 0),
                        X_CW * Eigen::Vector3d(p.floor_W.x(), p.floor_W.y(), p.height_m),
                        synthetic::Kinect());
}

double Overlap(const CropRect& a, const CropRect& b) {
  const int x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const int x1 = std::min(a.x + a.width, b.x + b.width), y1 = std::min(a.y + a.height, b.y + b.height);
  const double inter = std::max(0, x1 - x0) * 1.0 * std::max(0, y1 - y0);
  return inter / (a.width * 1.0 * a.height + b.width * 1.0 * b.height - inter);
}

// Training windows from rendered rooms: each person's window (as the app would cut it from
// their feet and head top, a little jittered) and windows elsewhere.
std::vector<HogSample> RenderedSamples(uint64_t seed, int frames) {
  Rng rng(seed);
  std::vector<HogSample> out;
  for (int f = 0; f < frames; ++f) {
    synthetic::Room room;
    room.texture_seed = rng.Next();
    room.people = RandomPeople(rng, f % 4);  // 0–3 people
    const render::SensorFrame frame = synthetic::Render(room, Camera());
    std::vector<CropRect> people;
    for (const synthetic::Person& p : room.people) {
      const PersonWindow exact = WindowOf(p, Camera());
      people.push_back(CropOf(exact));
      for (int j = 0; j < 2; ++j) {
        PersonWindow w = exact;
        w.height_px *= static_cast<float>(rng.Uniform(0.95, 1.05));
        w.xc_px += static_cast<float>(rng.Uniform(-0.04, 0.04) * exact.height_px);
        w.yc_px += static_cast<float>(rng.Uniform(-0.04, 0.04) * exact.height_px);
        out.push_back({ComputeHog(frame.bgr, w), 1});
      }
    }
    for (int n = 0; n < 5;) {
      const PersonWindow w{static_cast<float>(rng.Uniform(120, 420)), static_cast<float>(rng.Uniform(0, 640)),
                           static_cast<float>(rng.Uniform(120, 360))};
      if (std::any_of(people.begin(), people.end(), [&](const CropRect& c) { return Overlap(c, CropOf(w)) > 0.3; }))
        continue;
      out.push_back({ComputeHog(frame.bgr, w), -1});
      ++n;
    }
  }
  return out;
}

class PclPeopleTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(TempDir("method"));
    const std::vector<HogSample> samples = RenderedSamples(42, 48);
    const HogSvm svm = TrainHogSvm(samples);
    model_ = new fs::path(*dir_ / "people.yaml");
    WriteHogSvm(*model_, svm);
    int people = 0;
    for (const auto& s : samples) people += s.label > 0;
    std::cout << "rendered rooms: " << people << " person windows, " << samples.size() - people
              << " others, C = " << svm.c << "\n";
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete model_;
  }
  static PclPeopleConfig Config() {
    PclPeopleConfig c;
    c.model_path = model_->string();
    return c;
  }
  // Two people the training never saw.
  static synthetic::Room TwoPeople() {
    synthetic::Room room;
    room.texture_seed = 991;
    synthetic::Person a, b;
    a.floor_W = {4.2, -0.9};
    a.height_m = 1.78;
    a.shirt = {30, 140, 40};
    b.floor_W = {5.3, 1.0};
    b.height_m = 1.66;
    b.shirt = {170, 60, 60};
    b.trousers = {90, 90, 95};
    room.people = {a, b};
    return room;
  }
  static fs::path* dir_;
  static fs::path* model_;
};
fs::path* PclPeopleTest::dir_ = nullptr;
fs::path* PclPeopleTest::model_ = nullptr;

TEST_F(PclPeopleTest, FindsBothPeopleOnTheFloorWithTheirHeads) {
  const synthetic::Room room = TwoPeople();
  const render::SensorFrame frame = synthetic::Render(room, Camera());
  PclPeople method(Config());
  EXPECT_EQ(method.name(), "pcl_people");
  const PerceptionOutput out = method.Process(frame, nullptr);
  EXPECT_EQ(out.health.why_nothing, "");
  EXPECT_EQ(out.health.ground_plane, true);
  ASSERT_TRUE(out.ground_C.has_value());
  // The floor z = 0 in the camera frame: its normal is the world's up, 1.1 m below the camera.
  const Eigen::Vector3d up_C = Camera().linear().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(out.ground_C->head<3>().dot(up_C), std::cos(1.0 * M_PI / 180));
  EXPECT_NEAR((*out.ground_C)[3], 1.1, 0.03);
  ASSERT_EQ(out.detections.size(), 2u);
  for (const synthetic::Person& p : room.people) {
    const auto it = std::min_element(out.detections.begin(), out.detections.end(), [&](const auto& a, const auto& b) {
      return (a.p_W - p.floor_W).norm() < (b.p_W - p.floor_W).norm();
    });
    // On the floor within 0.3 m; the height that of the head top within a voxel and a half; the
    // head centre within the bench's head rule (0.15 m, scoring/head_score.h).
    EXPECT_LT((it->p_W - p.floor_W).norm(), 0.3) << it->p_W.transpose();
    EXPECT_NEAR(it->height_m, p.height_m, 0.09);
    ASSERT_TRUE(it->head_W.has_value());
    EXPECT_LT((*it->head_W - p.head_W()).norm(), 0.15) << it->head_W->transpose();
    // Its height: 15/16 of the cluster's, which for a head of radius r = 0.06·H is the centre's
    // H − r within |r − H/16| < 0.005 m, plus the top voxel's centroid (≤ half a voxel, 0.03 m).
    EXPECT_NEAR(it->head_W->z(), p.head_W().z(), 0.05);
    EXPECT_NEAR(it->head_W->z(), 15.0 / 16.0 * it->height_m, 0.02);  // PCL's floor, refined, is z ≈ 0
    // Above PCL's boundary (confidence > 0, score > 0.5), not only above min_confidence −1.5:
    // the SVM, trained on rooms like this one, takes them for people.
    EXPECT_GT(it->score, 0.5);
    EXPECT_LT(it->score, 1.0);
    EXPECT_GE(it->points, 36);  // PCL's smallest cluster: 1.3 · 0.1 / 0.06²
  }
  EXPECT_EQ(out.counts.at("people"), 2);
  EXPECT_GE(out.counts.at("clusters"), 2);
  // Every cluster's window is the one the app scored: the descriptor of that window in the
  // frame's image, dotted with the file's weights, is the confidence PCL gave it; and the people's
  // windows are near those of their feet and head tops.
  const PclPeopleOutput* clusters = out.Extension<PclPeopleOutput>();
  ASSERT_NE(clusters, nullptr);
  ASSERT_EQ(clusters->clusters.size(), static_cast<size_t>(out.counts.at("clusters")));
  const HogSvm svm = ReadHogSvm(*model_);
  for (const PclCluster& c : clusters->clusters)  // PersonCluster keeps the confidence as a float
    EXPECT_EQ(c.confidence, static_cast<float>(svm.Confidence(ComputeHog(frame.bgr, c.window))));
  for (const synthetic::Person& p : room.people) {
    const PersonWindow truth = WindowOf(p, Camera());
    const auto near = std::count_if(clusters->clusters.begin(), clusters->clusters.end(), [&](const PclCluster& c) {
      return std::abs(c.window.height_px - truth.height_px) < 0.06 * truth.height_px &&
             std::abs(c.window.xc_px - truth.xc_px) < 0.06 * truth.height_px &&
             std::abs(c.window.yc_px - truth.yc_px) < 0.06 * truth.height_px;
    });
    EXPECT_EQ(near, 1) << truth.height_px << " " << truth.xc_px << " " << truth.yc_px;
  }
  // Per-frame time on this 640 × 480 cloud.
  std::map<std::string, double> ms;
  constexpr int kFrames = 5;
  for (int i = 0; i < kFrames; ++i)
    for (const auto& [stage, t] : method.Process(frame, nullptr).stage_ms) ms[stage] += t / kFrames;
  double total = 0;
  std::cout << "per frame (640 x 480, mean of " << kFrames << "):";
  for (const auto& [stage, t] : ms) std::cout << " " << stage << " " << t << " ms", total += t;
  std::cout << "; total " << total << " ms\n";
}

TEST_F(PclPeopleTest, WithoutAModelItSaysSo) {
  const render::SensorFrame frame = synthetic::Render(TwoPeople(), Camera());
  PclPeople method;  // no model_path
  const PerceptionOutput out = method.Process(frame, nullptr);
  EXPECT_TRUE(out.detections.empty());
  EXPECT_NE(out.health.why_nothing.find("no model"), std::string::npos) << out.health.why_nothing;
  EXPECT_NE(out.health.why_nothing.find("perception.pcl_people.model_path"), std::string::npos);
  EXPECT_EQ(out.counts.at("clusters"), 2) << out.health.why_nothing;
  ASSERT_NE(out.Extension<PclPeopleOutput>(), nullptr);
  for (const PclCluster& c : out.Extension<PclPeopleOutput>()->clusters) EXPECT_TRUE(std::isnan(c.confidence));
}

TEST_F(PclPeopleTest, EmptyOrFloorlessOrPeoplelessFramesSayWhyAndDoNotCrash) {
  PclPeople method(Config());
  // Nothing in view: every point NaN.
  synthetic::Room nothing;
  nothing.floor = false;
  nothing.wall_x = synthetic::kNoHit;
  PerceptionOutput out = method.Process(synthetic::Render(nothing, Camera()), nullptr);
  EXPECT_EQ(out.health.why_nothing, "no valid points in the cloud");
  EXPECT_TRUE(out.detections.empty());
  // A wall 1 m ahead and no floor: no ground plane (and none from an earlier frame).
  synthetic::Room wall;
  wall.floor = false;
  wall.wall_x = 1.0;
  wall.wall_height_m = 1.2;  // lower than a person
  out = method.Process(synthetic::Render(wall, synthetic::CameraPose({0, 0, 1.1}, 0, 0)), nullptr);
  EXPECT_EQ(out.health.why_nothing, "no ground plane found");
  EXPECT_EQ(out.health.ground_plane, false);
  // Only the floor: nothing above it.
  synthetic::Room floor;
  floor.wall_x = synthetic::kNoHit;
  out = method.Process(synthetic::Render(floor, Camera()), nullptr);
  EXPECT_EQ(out.health.ground_plane, true);
  EXPECT_EQ(out.health.why_nothing, "no points above the floor");
  EXPECT_TRUE(out.detections.empty());
  // The wall frame again: the last frame's floor is kept, and the wall, 1.2 m high, is no
  // person cluster.
  out = method.Process(synthetic::Render(wall, synthetic::CameraPose({0, 0, 1.1}, 0, 0)), nullptr);
  EXPECT_EQ(out.health.ground_plane, false);
  EXPECT_TRUE(out.detections.empty());
  EXPECT_EQ(out.health.why_nothing, "no cluster of a person's size (PCL's person clusters of 1.3 to 2.3 m)");
  // A frame without a cloud, or without intrinsics.
  render::SensorFrame none;
  EXPECT_EQ(method.Process(none, nullptr).health.why_nothing, "the frame has no cloud");
  render::SensorFrame uncalibrated = synthetic::Render(floor, Camera());
  uncalibrated.intrinsics = {};
  EXPECT_EQ(method.Process(uncalibrated, nullptr).health.why_nothing.rfind("the frame has no intrinsics", 0), 0u);
}

TEST(PclPeopleConfigTest, KeysOnceAndTheirChecks) {
  PclPeopleConfig config;
  const std::vector<std::string> keys = config::CollectKeys([&](config::Archive& a) { config.Serialize(a); });
  for (const char* key : {"model_path", "min_confidence", "voxel_m", "min_height_m", "max_height_m"})
    EXPECT_EQ(std::count(keys.begin(), keys.end(), key), 1) << key;
  EXPECT_EQ(keys.size(), 5u);
  // PCL's app's defaults.
  EXPECT_EQ(config.min_confidence, -1.5);
  EXPECT_EQ(config.voxel_m, 0.06);
  EXPECT_EQ(config.min_height_m, 1.3);
  EXPECT_EQ(config.max_height_m, 2.3);
  config.min_height_m = 2.4;
  EXPECT_THROW(PclPeople{config}, ConfigError);
  config = {};
  config.voxel_m = 0.0;
  EXPECT_THROW(PclPeople{config}, ConfigError);
  const MethodInfo info = Info();
  EXPECT_EQ(info.name, "pcl_people");
  EXPECT_TRUE(info.capabilities.head_estimates);
  EXPECT_FALSE(info.capabilities.image_boxes);
  EXPECT_EQ(info.make(*info.default_config())->name(), "pcl_people");
}

}  // namespace
}  // namespace crowdbench::perception::pcl_people
