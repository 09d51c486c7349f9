#include "apps/train.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "apps/chart.h"
#include "apps/dataset_reader.h"
#include "apps/export_labels.h"
#include "apps/pictures.h"
#include "common/error.h"
#include "common/files.h"
#include "common/format.h"
#include "common/interrupt.h"
#include "common/progress.h"
#include "perception/depth_proposals/depth_proposals.h"
#include "perception/mobility_aids/tracker.h"
#include "perception/proposal_net/training.h"
#include "scoring/detection_ap.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;
namespace an = perception::aid_net;
namespace dp = perception::depth_proposals;
namespace pn = perception::proposal_net;
using nlohmann::ordered_json;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The files a training folder may hold: what RunTraining writes there.
bool OursInTrainingDir(const std::string& name) {
  for (const char* n : {"plan.json", "checkpoint.pt", "report.json", "report.md", "curves.png"})
    if (name == n) return true;
  return name.find(".tmp-") != std::string::npos;
}

// Everything that decides the weights: a checkpoint of another plan is never resumed.
ordered_json PlanJson(const TrainCommand& c, const std::string& dataset_manifest) {
  return {{"detector", c.detector},
          {"dataset", fs::absolute(c.dataset).lexically_normal().string()},
          {"dataset_manifest_hash", std::to_string(std::hash<std::string>{}(dataset_manifest))},
          {"modality", c.modality},
          {"camera", c.camera},
          {"epochs", c.train.epochs},
          {"batch", c.train.batch},
          {"learning_rate", c.train.learning_rate},
          {"seed", c.train.seed},
          {"flip", c.train.flip},
          {"class_balance_beta", c.train.class_balance_beta},
          {c.detector == "aid_net" ? "input_width_px" : "crop_px", c.detector == "aid_net" ? c.input_width_px : c.crop_px},
          {"channels", c.channels},
          {"threads", c.threads},
          {"max_train_samples", c.max_train_samples},
          {"max_val_samples", c.max_val_samples},
          {"min_visibility", c.min_visibility},
          {"min_box_height_px", c.min_box_height_px},
          {"proposals", c.detector == "proposal_net" ? ordered_json::parse(dp::ConfigJson({})) : ordered_json(nullptr)}};
}

void CheckCommand(const TrainCommand& c) {
  CB_CHECK(c.detector == "aid_net" || c.detector == "proposal_net",
           "--detector " << c.detector << ": unknown (known: aid_net, proposal_net)");
  CB_CHECK(c.modality == "depth" || c.modality == "rgb", "--modality " << c.modality << ": use depth or rgb");
  CB_CHECK(c.train.epochs >= 1 && c.train.epochs <= 1000, "--epochs " << c.train.epochs << ": use 1..1000");
  CB_CHECK(c.train.batch >= 1 && c.train.batch <= 256, "--batch " << c.train.batch << ": use 1..256");
  CB_CHECK(c.train.learning_rate > 0 && c.train.learning_rate < 1, "--learning-rate " << c.train.learning_rate << ": use (0, 1)");
  CB_CHECK(c.train.class_balance_beta >= 0 && c.train.class_balance_beta < 1,
           "--class-balance " << c.train.class_balance_beta << ": use [0, 1)");
  CB_CHECK(c.crop_px >= 32 && c.crop_px <= 256 && c.crop_px % 16 == 0, "--crop " << c.crop_px << ": use 32..256, a multiple of 16");
  CB_CHECK(c.channels >= 4 && c.channels <= 64, "--channels " << c.channels << ": use 4..64");
  CB_CHECK(c.threads >= 1 && c.threads <= 64, "--threads " << c.threads << ": use 1..64");
}

// The model path and its training folder: what may be written, and whether to resume.
// @return true when a checkpoint of the same plan is there to go on from.
bool PrepareOutput(const TrainCommand& c, const fs::path& dir, const std::string& plan) {
  std::error_code ec;
  CheckModelOut(c.out, c.force, [](const fs::path& p) { return an::IsModelFile(p); }, "crowdbench model");
  if (!fs::exists(fs::symlink_status(dir, ec))) {
    fs::create_directory(dir, ec);
    CB_CHECK(!ec, "cannot create " << dir.string() << ": " << ec.message());
    return false;
  }
  CB_CHECK(fs::is_directory(fs::symlink_status(dir, ec)), dir.string() << " exists and is not a training folder");
  for (const auto& e : fs::directory_iterator(dir))
    CB_CHECK(OursInTrainingDir(e.path().filename().string()),
             dir.string() << " holds " << e.path().filename().string()
                          << ", which training did not write: the folder is not used");
  const fs::path plan_file = dir / "plan.json", checkpoint = dir / "checkpoint.pt";
  const bool same_plan = fs::exists(plan_file, ec) && ReadFile(plan_file) == plan;
  if (fs::exists(checkpoint, ec) && !c.force) {
    CB_CHECK(same_plan, dir.string() << " holds an unfinished training of another command; --force starts over");
    return !fs::exists(c.out, ec);  // a finished training with --force starts over (above)
  }
  for (const auto& e : fs::directory_iterator(dir)) fs::remove(e.path(), ec);
  return false;
}

bool Taught(const DatasetObject& o, const TrainCommand& c) {
  return !IsDifficult(o, c.min_visibility, c.min_box_height_px);
}

cv::Mat ReadImage(const fs::path& file, const DatasetImage& d, int flags) {
  const cv::Mat image = cv::imread(file.string(), flags);
  CB_CHECK(!image.empty(), "cannot read " << file.string() << " (the dataset is incomplete)");
  CB_CHECK(image.cols == d.width_px && image.rows == d.height_px,
           file.string() << ": " << image.cols << " x " << image.rows << " px where the labels say " << d.width_px
                         << " x " << d.height_px);
  return image;
}

cv::Mat ModalityImage(const DatasetImage& d, const TrainCommand& c) {
  return ReadImage(c.modality == "depth" ? d.depthjet : d.rgb, d, cv::IMREAD_COLOR);
}

// The labels of one image in its own pixels (edges), the difficult ones ignored.
std::vector<an::TargetBox> TargetBoxes(const DatasetImage& d, const TrainCommand& c, double sx, double sy) {
  std::vector<an::TargetBox> boxes;
  for (const DatasetObject& o : d.objects)
    boxes.push_back({o.category, o.box.x0 * sx, o.box.y0 * sy, (o.box.x1 + 1) * sx, (o.box.y1 + 1) * sy,
                     o.centroid_depth_m, !Taught(o, c)});
  return boxes;
}

// One detector's side of a training: its samples, its steps, its detections on the val split
// and its files. RunTraining does the rest (plan, resume, epochs, validation, report).
class Learner {
 public:
  virtual ~Learner() = default;
  /// "total" first.
  virtual std::vector<std::string> LossNames() const = 0;
  virtual int StepsPerEpoch() const = 0;
  virtual std::vector<double> Step(int epoch, int index) = 0;
  /// Val image i's detections in the dataset's pixels.
  virtual std::vector<an::Detection> DetectVal(size_t i, double min_score) = 0;
  virtual std::array<double, an::kClasses> ClassWeights() const = 0;
  virtual void SaveCheckpoint(const fs::path& path, const std::string& state) = 0;
  virtual std::string LoadCheckpoint(const fs::path& path) = 0;
  /// The record's detector fields and shape filled in, then the model written.
  virtual void SaveModel(const fs::path& path, an::ModelInfo info) = 0;

  std::vector<DatasetImage> val;  ///< The val split's labels.
  int train_images = 0, taught = 0, ignored = 0, foreground_crops = 0, background_crops = 0;
  /// proposal_net: proposals per image, and the taught labels (train and val) a proposal overlaps.
  double proposals_per_image = 0;
  long labels_seen = 0, labels_covered = 0;

 protected:
  void Count(const DatasetImage& d, const TrainCommand& c) {
    for (const DatasetObject& o : d.objects) (Taught(o, c) ? taught : ignored)++;
  }
};

// Seed 001's own detector: every image at the net's input size with its boxes.
class AidNetLearner final : public Learner {
 public:
  AidNetLearner(const std::vector<DatasetImage>& train_images, std::vector<DatasetImage> val_images, const TrainCommand& c)
      : shape_(an::ShapeFor(c.input_width_px, c.channels, train_images[0].width_px, train_images[0].height_px)) {
    train_ = Load(train_images, c, "train images", true);
    val_ = Load(val_images, c, "val images", false);
    val = std::move(val_images);
    this->train_images = static_cast<int>(train_.size());
    trainer_ = std::make_unique<an::Trainer>(shape_, c.train, &train_);
  }
  std::vector<std::string> LossNames() const override { return {"total", "heatmap", "offset", "size", "depth"}; }
  int StepsPerEpoch() const override { return trainer_->StepsPerEpoch(); }
  std::vector<double> Step(int epoch, int index) override {
    const an::LossValues l = trainer_->Step(epoch, index);
    return {l.total, l.heatmap, l.offset, l.size, l.depth};
  }
  std::vector<an::Detection> DetectVal(size_t i, double min_score) override {
    const double sx = double(val[i].width_px) / shape_.input_width_px, sy = double(val[i].height_px) / shape_.input_height_px;
    std::vector<an::Detection> found = trainer_->Detect(val_[i].image_bgr, min_score, 100);
    for (an::Detection& a : found) a.x0 *= sx, a.x1 *= sx, a.y0 *= sy, a.y1 *= sy;
    return found;
  }
  std::array<double, an::kClasses> ClassWeights() const override { return trainer_->ClassWeights(); }
  void SaveCheckpoint(const fs::path& path, const std::string& state) override { trainer_->SaveCheckpoint(path, state); }
  std::string LoadCheckpoint(const fs::path& path) override { return trainer_->LoadCheckpoint(path); }
  void SaveModel(const fs::path& path, an::ModelInfo info) override {
    info.detector = "aid_net";
    info.shape = shape_;
    trainer_->SaveModel(path, info);
  }

 private:
  std::vector<an::TrainSample> Load(const std::vector<DatasetImage>& images, const TrainCommand& c, const char* what,
                                    bool count) {
    std::vector<an::TrainSample> out;
    const Clock::time_point t0 = Clock::now();
    for (size_t i = 0; i < images.size(); ++i) {
      ThrowIfInterrupted();
      const DatasetImage& d = images[i];
      const double sx = double(shape_.input_width_px) / d.width_px, sy = double(shape_.input_height_px) / d.height_px;
      out.push_back({an::ResizeToInput(ModalityImage(d, c), shape_), TargetBoxes(d, c, sx, sy)});
      if (count) Count(d, c);
      if (c.progress) ProgressBar(static_cast<int>(i + 1), static_cast<int>(images.size()), Since(t0), what);
    }
    return out;
  }

  an::NetShape shape_;
  std::vector<an::TrainSample> train_, val_;
  std::unique_ptr<an::Trainer> trainer_;
};

// Seed 001's prior pipeline: each image's depth proposals, labelled and cropped once.
class ProposalLearner final : public Learner {
 public:
  ProposalLearner(const std::vector<DatasetImage>& train_images, std::vector<DatasetImage> val_images, const TrainCommand& c)
      : shape_{c.crop_px, c.crop_px, c.channels} {
    const Clock::time_point t0 = Clock::now();
    for (size_t i = 0; i < train_images.size(); ++i) {
      ThrowIfInterrupted();
      const DatasetImage& d = train_images[i];
      const cv::Mat image = ModalityImage(d, c);
      const std::vector<dp::Proposal> proposals = Proposals(d);
      const std::vector<an::TargetBox> labels = TargetBoxes(d, c, 1, 1);
      Cover(proposals, labels);
      for (pn::CropSample& s : pn::LabelProposals(image, proposals, labels, c.crop_px, c.crop_px)) {
        (s.class_index > 0 ? foreground_crops : background_crops)++;
        crops_.push_back(std::move(s));
      }
      Count(d, c);
      if (c.progress)
        ProgressBar(static_cast<int>(i + 1), static_cast<int>(train_images.size()), Since(t0), "train images (proposals)");
    }
    for (size_t i = 0; i < val_images.size(); ++i) {
      ThrowIfInterrupted();
      val_.push_back({ModalityImage(val_images[i], c), Proposals(val_images[i])});
      Cover(val_.back().proposals, TargetBoxes(val_images[i], c, 1, 1));
      if (c.progress)
        ProgressBar(static_cast<int>(i + 1), static_cast<int>(val_images.size()), Since(t0), "val images (proposals)");
    }
    val = std::move(val_images);
    this->train_images = static_cast<int>(train_images.size());
    proposals_per_image = double(proposals_) / (train_images.size() + val.size());
    trainer_ = std::make_unique<pn::ProposalTrainer>(shape_, c.train, &crops_);
  }
  std::vector<std::string> LossNames() const override { return {"total", "class", "box"}; }
  int StepsPerEpoch() const override { return trainer_->StepsPerEpoch(); }
  std::vector<double> Step(int epoch, int index) override {
    const pn::ClassifierLoss l = trainer_->Step(epoch, index);
    return {l.total, l.cls, l.box};
  }
  std::vector<an::Detection> DetectVal(size_t i, double min_score) override {
    return trainer_->Detect(val_[i].image, val_[i].proposals, min_score, 100);
  }
  std::array<double, an::kClasses> ClassWeights() const override { return trainer_->ClassWeights(); }
  void SaveCheckpoint(const fs::path& path, const std::string& state) override { trainer_->SaveCheckpoint(path, state); }
  std::string LoadCheckpoint(const fs::path& path) override { return trainer_->LoadCheckpoint(path); }
  void SaveModel(const fs::path& path, an::ModelInfo info) override {
    info.detector = "proposal_net";
    info.detector_config = dp::ConfigJson(config_);
    info.shape = shape_;
    trainer_->SaveModel(path, info);
  }

 private:
  // Counts the taught labels some proposal overlaps by IoU ≥ 0.5: the recall the classifier can reach.
  void Cover(const std::vector<dp::Proposal>& proposals, const std::vector<an::TargetBox>& labels) {
    proposals_ += static_cast<long>(proposals.size());
    for (const an::TargetBox& g : labels) {
      if (g.ignore) continue;
      dp::Proposal box;
      box.x0 = g.x0, box.y0 = g.y0, box.x1 = g.x1, box.y1 = g.y1;
      bool covered = false;
      for (const dp::Proposal& p : proposals) covered = covered || dp::Iou(p, box) >= pn::kForegroundIou;
      ++labels_seen;
      labels_covered += covered;
    }
  }
  std::vector<dp::Proposal> Proposals(const DatasetImage& d) const {
    return dp::Propose(ReadImage(d.depth, d, cv::IMREAD_UNCHANGED), d.intrinsics, d.X_FC, config_);
  }

  struct ValImage {
    cv::Mat image;
    std::vector<dp::Proposal> proposals;
  };
  an::NetShape shape_;
  dp::ProposalConfig config_;
  std::vector<pn::CropSample> crops_;
  std::vector<ValImage> val_;
  long proposals_ = 0;
  std::unique_ptr<pn::ProposalTrainer> trainer_;
};

scoring::BoxDetection ToScored(const DatasetImage& d, const an::Detection& a) {
  return {d.id, a.class_index, a.score,
          {int(std::lround(a.x0)), int(std::lround(a.y0)), int(std::lround(a.x1)) - 1, int(std::lround(a.y1)) - 1},
          a.depth_m};
}

// The val split scored as seed 001 scores it: VOC AP at IoU 0.5 per class, and with the depth
// within 0.5 m; labels that are not taught are VOC "difficult".
void Validate(Learner* learner, const TrainCommand& c, EpochRecord* r) {
  std::vector<scoring::BoxDetection> detections;
  std::vector<scoring::BoxLabel> labels;
  for (size_t i = 0; i < learner->val.size(); ++i) {
    ThrowIfInterrupted();
    const DatasetImage& d = learner->val[i];
    for (const an::Detection& a : learner->DetectVal(i, 0.01)) detections.push_back(ToScored(d, a));
    for (const DatasetObject& o : d.objects) labels.push_back({d.id, o.category, o.box, o.centroid_depth_m, !Taught(o, c)});
  }
  const std::vector<scoring::DistanceApPoint> curve =
      scoring::DistanceApCurve(detections, labels, an::kClasses, {0.5});
  r->val_map_05m = curve[0].map;
  r->val_map = curve[1].map;
  r->val_ap = curve[1].ap;
  r->val_labels.clear();
  for (int k = 1; k <= an::kClasses; ++k)
    r->val_labels.push_back(scoring::AveragePrecision({}, labels, k).labels);
}

// What seed 001's tracker takes from its detector (Sec. 3.2), on the val split: the confusion
// counts of the detections at ≥ info->stats_min_score matched to labels (IoU ≥ 0.5, greedy by
// score; unmatched detections are background rows, missed labels background columns), and R,
// the covariance of (u, v, depth) detection − label over the pairs of the same class (eq. 15).
int TrackerStats(Learner* learner, const TrainCommand& c, an::ModelInfo* info) {
  std::vector<double> confusion(36, 0.0);
  std::vector<Eigen::Vector3d> detected, labelled;
  for (size_t i = 0; i < learner->val.size(); ++i) {
    const DatasetImage& d = learner->val[i];
    std::vector<bool> taken(d.objects.size(), false);
    for (const an::Detection& a : learner->DetectVal(i, info->stats_min_score)) {
      const sim::BoxPx box = ToScored(d, a).box;
      int match = -1;
      double best = 0.5;
      for (size_t j = 0; j < d.objects.size(); ++j) {
        const double iou = scoring::BoxIou(box, d.objects[j].box);
        if (!taken[j] && iou >= best) best = iou, match = static_cast<int>(j);
      }
      if (match < 0) {
        confusion[0 * 6 + a.class_index] += 1;
        continue;
      }
      taken[match] = true;
      const DatasetObject& o = d.objects[match];
      confusion[o.category * 6 + a.class_index] += 1;
      if (o.category == a.class_index) {
        detected.push_back({(a.x0 + a.x1) / 2, (a.y0 + a.y1) / 2, a.depth_m});
        labelled.push_back({(o.box.x0 + o.box.x1 + 1) / 2.0, (o.box.y0 + o.box.y1 + 1) / 2.0, o.centroid_depth_m});
      }
    }
    for (size_t j = 0; j < d.objects.size(); ++j)
      if (!taken[j] && Taught(d.objects[j], c)) confusion[d.objects[j].category * 6 + 0] += 1;
  }
  info->confusion = confusion;
  if (detected.size() >= TrainSummary::kMinPairsForR) {
    const Eigen::Matrix3d R = perception::mobility_aids::EstimateR(detected, labelled);
    info->R.assign(R.data(), R.data() + 9);
  }
  return static_cast<int>(detected.size());
}

std::string TrackerRLine(const TrainSummary& s) {
  return s.tracker_pairs >= TrainSummary::kMinPairsForR
             ? Format("tracker R estimated from %d val detections of their label's class", s.tracker_pairs)
             : Format("tracker R not estimated: %d val detections of their label's class (needs %d); the "
                      "tracker uses its default",
                      s.tracker_pairs, TrainSummary::kMinPairsForR);
}

// "loss" for the total, "loss_<part>" for each other part.
std::string LossKey(const std::string& name) { return name == "total" ? "loss" : "loss_" + name; }

ordered_json EpochJson(const EpochRecord& e, const std::vector<std::string>& names) {
  ordered_json j = {{"epoch", e.epoch}};
  for (size_t k = 0; k < names.size(); ++k) j[LossKey(names[k])] = k < e.loss.size() ? e.loss[k] : 0.0;
  j["val_map"] = e.val_map;
  j["val_map_0.5m"] = e.val_map_05m;
  j["val_ap"] = e.val_ap;
  j["val_labels"] = e.val_labels;
  j["seconds"] = e.seconds;
  return j;
}

EpochRecord EpochFromJson(const nlohmann::json& j, const std::vector<std::string>& names) {
  EpochRecord e;
  e.epoch = j.at("epoch");
  for (const std::string& n : names) e.loss.push_back(j.at(LossKey(n)).get<double>());
  e.val_map = j.at("val_map");
  e.val_map_05m = j.at("val_map_0.5m");
  e.val_ap = j.at("val_ap").get<std::vector<double>>();
  e.val_labels = j.at("val_labels").get<std::vector<int>>();
  e.seconds = j.at("seconds");
  return e;
}

// Where a run stands: the next step, the running sums of this epoch's loss parts, the epochs done.
struct Position {
  int epoch = 0, step = 0;
  std::vector<double> sums;
  double epoch_s = 0, training_s = 0;
  EpochRecord untrained;
  std::vector<EpochRecord> history;
  std::string Json(const std::vector<std::string>& names) const {
    ordered_json h = ordered_json::array();
    for (const EpochRecord& e : history) h.push_back(EpochJson(e, names));
    return ordered_json{{"untrained", EpochJson(untrained, names)},
                        {"epoch", epoch},
                        {"step", step},
                        {"sums", sums},
                        {"epoch_s", epoch_s},
                        {"training_s", training_s},
                        {"history", h}}
        .dump();
  }
  static Position FromJson(const std::string& text, const std::vector<std::string>& names) {
    const nlohmann::json j = nlohmann::json::parse(text);
    Position p;
    p.epoch = j.at("epoch");
    p.step = j.at("step");
    p.sums = j.at("sums").get<std::vector<double>>();
    p.epoch_s = j.at("epoch_s");
    p.training_s = j.at("training_s");
    p.untrained = EpochFromJson(j.at("untrained"), names);
    for (const auto& e : j.at("history")) p.history.push_back(EpochFromJson(e, names));
    return p;
  }
};

std::string LossLabel(const std::string& name) {
  if (name == "heatmap") return "heat map (focal) loss";
  if (name == "class") return "classification (cross-entropy) loss";
  return name + " loss";
}

cv::Mat CurvesPlot(const std::vector<EpochRecord>& epochs, const std::vector<std::string>& names) {
  cv::Mat img(500, 1000, CV_8UC3, cv::Scalar(255, 255, 255));
  const double n = std::max<double>(2, epochs.size());
  double max_loss = 0.1;
  for (const EpochRecord& e : epochs) max_loss = std::max(max_loss, e.loss[0]);
  const Chart loss{&img, {70, 60, 400, 320}, 1, n, 0, std::ceil(max_loss)};
  loss.Axes("training loss (mean per epoch)", "epoch", "loss", std::max(1.0, std::round(n / 6)),
            std::max(0.5, std::ceil(max_loss) / 5));
  std::vector<std::pair<double, double>> total, first;
  for (const EpochRecord& e : epochs) total.push_back({e.epoch, e.loss[0]}), first.push_back({e.epoch, e.loss[1]});
  const cv::Scalar blue(200, 90, 20), orange(20, 120, 230), grey(120, 120, 120);
  loss.Polyline(total, blue);
  loss.Polyline(first, grey);
  const Chart ap{&img, {560, 60, 400, 320}, 1, n, 0, 1};
  ap.Axes("validation mAP (5 classes)", "epoch", "mAP", std::max(1.0, std::round(n / 6)), 0.1);
  std::vector<std::pair<double, double>> map, map05;
  for (const EpochRecord& e : epochs) map.push_back({e.epoch, e.val_map}), map05.push_back({e.epoch, e.val_map_05m});
  ap.Polyline(map, blue);
  ap.Polyline(map05, orange);
  for (const EpochRecord& e : epochs) ap.Dot(e.epoch, e.val_map, blue, true), ap.Dot(e.epoch, e.val_map_05m, orange, true);
  Chart::LegendEntry(&img, {70, 440}, blue, "total loss");
  Chart::LegendEntry(&img, {70, 465}, grey, LossLabel(names[1]));
  Chart::LegendEntry(&img, {560, 440}, blue, "mAP at IoU 0.5");
  Chart::LegendEntry(&img, {560, 465}, orange, "mAP at IoU 0.5, depth within 0.5 m");
  return img;
}

std::string ReportMarkdown(const TrainCommand& c, const TrainSummary& s) {
  std::ostringstream o;
  o << "# Training report: " << c.out.filename().string() << "\n\n    " << c.command << "\n\n"
    << "Detector " << c.detector << ". Dataset " << c.dataset.string() << ", camera " << c.camera << ", modality "
    << c.modality << ": " << s.train_images << " training images (" << s.taught_boxes << " boxes taught, "
    << s.ignored_boxes << " left out as difficult), " << s.val_images << " validation images. ";
  if (s.foreground_crops + s.background_crops > 0)
    o << (s.foreground_crops + s.background_crops) << " training crops of the depth proposals and the labels' own "
      << "boxes: " << s.foreground_crops << " of people, " << s.background_crops << " background. "
      << Format("%.1f", s.proposals_per_image) << " proposals per image; "
      << (s.proposal_recall < 0 ? std::string("no taught labels") : Format("%.1f %%", 100 * s.proposal_recall))
      << " of the taught labels (train and val) have one with IoU ≥ 0.5, the most the classifier can find. ";
  o << s.steps << " steps, " << Format("%.1f", s.training_s / 60) << " min. " << TrackerRLine(s) << ".";
  if (c.train.class_balance_beta > 0) {
    o << " Class weights (--class-balance " << c.train.class_balance_beta << "):";
    for (size_t k = 0; k < s.class_weights.size(); ++k)
      o << (k ? ", " : " ") << an::ClassNames()[k] << " " << Format("%.3f", s.class_weights[k]);
    o << ".";
  }
  o << "\n\n| epoch |";
  for (const std::string& n : s.loss_names) o << " " << (n == "total" ? std::string("loss") : n) << " |";
  o << " val mAP | val mAP (0.5 m) |";
  for (const std::string& n : an::ClassNames()) o << " AP " << n << " |";
  o << " s |\n|---|";
  for (size_t k = 0; k < s.loss_names.size() + 2 + an::ClassNames().size() + 1; ++k) o << "---|";
  o << "\n";
  for (const EpochRecord& e : s.epochs) {
    o << "| " << e.epoch << " |";
    for (double v : e.loss) o << " " << Format("%.3f", v) << " |";
    o << " " << Format("%.3f", e.val_map) << " | " << Format("%.3f", e.val_map_05m) << " |";
    for (size_t k = 0; k < e.val_ap.size(); ++k)
      o << " " << (e.val_labels[k] > 0 ? Format("%.3f", e.val_ap[k]) : std::string("no labels")) << " |";
    o << " " << Format("%.0f", e.seconds) << " |\n";
  }
  o << "\nBefore the first step (the seeded initial weights, the chance level): val mAP "
    << Format("%.3f", s.untrained.val_map) << ", at 0.5 m " << Format("%.3f", s.untrained.val_map_05m)
    << ". A class with no validation labels is left out of the mAP.\n\n![curves](curves.png)\n";
  return o.str();
}

void WriteReport(const TrainCommand& c, const fs::path& dir, const TrainSummary& s, const std::string& plan) {
  ordered_json epochs = ordered_json::array();
  for (const EpochRecord& e : s.epochs) epochs.push_back(EpochJson(e, s.loss_names));
  const ordered_json j = {{"command", c.command},
                          {"plan", nlohmann::json::parse(plan)},
                          {"model", c.out.string()},
                          {"detector", c.detector},
                          {"train_images", s.train_images},
                          {"val_images", s.val_images},
                          {"taught_boxes", s.taught_boxes},
                          {"ignored_boxes", s.ignored_boxes},
                          {"foreground_crops", s.foreground_crops},
                          {"background_crops", s.background_crops},
                          {"proposals_per_image", s.proposals_per_image},
                          {"proposal_recall", s.proposal_recall < 0 ? ordered_json(nullptr) : ordered_json(s.proposal_recall)},
                          {"steps", s.steps},
                          {"resumed_from_step", s.resumed_from_step},
                          {"tracker_pairs", s.tracker_pairs},
                          {"training_s", s.training_s},
                          {"classes", an::ClassNames()},
                          {"class_weights", s.class_weights},
                          {"untrained", EpochJson(s.untrained, s.loss_names)},
                          {"epochs", epochs}};
  WriteFileAtomic(dir / "report.json", j.dump(2) + "\n");
  WriteFileAtomic(dir / "report.md", ReportMarkdown(c, s));
  WritePng(dir / "curves.png", CurvesPlot(s.epochs, s.loss_names));
}

std::unique_ptr<Learner> MakeLearner(const std::vector<DatasetImage>& train, std::vector<DatasetImage> val,
                                     const TrainCommand& c) {
  if (c.detector == "proposal_net") return std::make_unique<ProposalLearner>(train, std::move(val), c);
  return std::make_unique<AidNetLearner>(train, std::move(val), c);
}

}  // namespace

void CheckModelOut(const fs::path& out, bool force, const std::function<bool(const fs::path&)>& is_model,
                   const std::string& kind) {
  std::error_code ec;
  CB_CHECK(!out.empty() && out.filename() != "" && out.filename() != "." && out.filename() != "..",
           "--out " << out.string() << ": name a model file");
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  CB_CHECK(fs::is_directory(parent, ec), "--out " << out.string() << ": no folder " << parent.string());
  if (!fs::exists(fs::symlink_status(out, ec))) return;
  CB_CHECK(fs::is_regular_file(fs::symlink_status(out, ec)) && is_model(out),
           out.string() << " exists and is not a " << kind << ": it is not replaced");
  CB_CHECK(force, out.string() << " exists (a " << kind << "); --force replaces it");
}

TrainSummary RunTraining(const TrainCommand& command) {
  TrainCommand c = command;
  if (c.train.batch == 0) c.train.batch = c.detector == "proposal_net" ? 64 : 8;
  CheckCommand(c);
  if (c.camera.empty()) {
    const std::vector<std::string> cameras = DatasetCameras(c.dataset);
    std::string list;
    for (const std::string& k : cameras) list += (list.empty() ? "" : ", ") + k;
    CB_CHECK(cameras.size() == 1, c.dataset.string() << ": " << (cameras.empty() ? std::string("no COCO files in coco/")
                                                                                : "cameras " + list + ": choose one with --camera"));
    c.camera = cameras[0];
  }
  const fs::path manifest = c.dataset / "dataset.json";
  std::vector<DatasetImage> train_images = ReadDatasetSplit(c.dataset, c.camera, "train");
  std::vector<DatasetImage> val_images = ReadDatasetSplit(c.dataset, c.camera, "val");
  CB_CHECK(!train_images.empty(), c.dataset.string() << ": the train split of camera " << c.camera
                                                     << " is empty (export more seeds, or a larger train share)");
  CB_CHECK(!val_images.empty(), c.dataset.string() << ": the val split of camera " << c.camera
                                                   << " is empty: training is scored on it after every epoch "
                                                      "(export with --split giving val a share, and enough seeds)");
  for (const DatasetImage& d : train_images)
    CB_CHECK(d.width_px == train_images[0].width_px && d.height_px == train_images[0].height_px,
             c.dataset.string() << ": camera " << c.camera << " has images of " << train_images[0].width_px << " x "
                                << train_images[0].height_px << " and of " << d.width_px << " x " << d.height_px
                                << " px; train on one size");
  if (c.detector == "aid_net")  // a shape the network cannot take is refused before anything is written
    an::ShapeFor(c.input_width_px, c.channels, train_images[0].width_px, train_images[0].height_px);
  if (c.max_train_samples > 0 && static_cast<int>(train_images.size()) > c.max_train_samples)
    train_images.resize(c.max_train_samples);
  if (c.max_val_samples > 0 && static_cast<int>(val_images.size()) > c.max_val_samples)
    val_images.resize(c.max_val_samples);
  const std::string plan = PlanJson(c, ReadFile(manifest, kMaxScenarioBytes * 8)).dump(2) + "\n";
  fs::path dir = c.out;
  dir += ".training";
  const bool resume = PrepareOutput(c, dir, plan);
  WriteFileAtomic(dir / "plan.json", plan);

  perception::aid_net::SetThreads(c.threads);
  const std::unique_ptr<Learner> learner = MakeLearner(train_images, std::move(val_images), c);
  const std::vector<std::string> names = learner->LossNames();
  Position at;
  TrainSummary s;
  s.model = c.out;
  s.report_dir = dir;
  s.loss_names = names;
  s.train_images = learner->train_images;
  s.val_images = static_cast<int>(learner->val.size());
  s.taught_boxes = learner->taught;
  s.ignored_boxes = learner->ignored;
  s.foreground_crops = learner->foreground_crops;
  s.background_crops = learner->background_crops;
  s.proposals_per_image = learner->proposals_per_image;
  s.proposal_recall = learner->labels_seen > 0 ? double(learner->labels_covered) / learner->labels_seen : -1;
  const std::array<double, an::kClasses> weights = learner->ClassWeights();
  s.class_weights.assign(weights.begin(), weights.end());
  const int per_epoch = learner->StepsPerEpoch(), total = per_epoch * c.train.epochs;
  if (resume) {
    at = Position::FromJson(learner->LoadCheckpoint(dir / "checkpoint.pt"), names);
    s.resumed_from_step = at.epoch * per_epoch + at.step;
  }
  if (!resume) {
    Validate(learner.get(), c, &at.untrained);  // the chance level, from the seeded weights
    at.untrained.loss.assign(names.size(), 0.0);
  }
  if (at.sums.size() != names.size()) at.sums.assign(names.size(), 0.0);
  s.untrained = at.untrained;
  const Clock::time_point t0 = Clock::now();
  const double before_s = at.training_s;
  auto save = [&] { learner->SaveCheckpoint(dir / "checkpoint.pt", at.Json(names)); };
  while (at.epoch < c.train.epochs) {
    const Clock::time_point epoch_t0 = Clock::now();
    const double epoch_before_s = at.epoch_s;
    for (; at.step < per_epoch; ++at.step) {
      try {
        ThrowIfInterrupted();
      } catch (const Interrupted&) {
        at.training_s = before_s + Since(t0);
        at.epoch_s = epoch_before_s + Since(epoch_t0);
        save();
        throw;
      }
      const std::vector<double> l = learner->Step(at.epoch, at.step);
      CB_CHECK(std::isfinite(l[0]), "training diverged at epoch " << at.epoch + 1 << ", step " << at.step + 1
                                                                  << " (loss " << l[0] << "): try a lower --learning-rate");
      for (size_t k = 0; k < l.size(); ++k) at.sums[k] += l[k];
      const int done = at.epoch * per_epoch + at.step + 1;
      if (c.progress) {
        const std::string note = "epoch " + std::to_string(at.epoch + 1) + "/" + std::to_string(c.train.epochs) +
                                 "  loss " + Format("%.3f", l[0]);
        ProgressBar(done, total, Since(t0), "steps", note.c_str());
      }
      if ((done % c.checkpoint_every_steps) == 0 && at.step + 1 < per_epoch) {
        at.training_s = before_s + Since(t0);
        at.epoch_s = epoch_before_s + Since(epoch_t0);
        ++at.step;
        save();
        --at.step;
      }
    }
    EpochRecord e;
    e.epoch = at.epoch + 1;
    for (double sum : at.sums) e.loss.push_back(sum / per_epoch);
    e.seconds = epoch_before_s + Since(epoch_t0);
    Validate(learner.get(), c, &e);
    at.history.push_back(e);
    ++at.epoch;
    at.step = 0;
    at.sums.assign(names.size(), 0.0);
    at.epoch_s = 0;
    at.training_s = before_s + Since(t0);
    save();
    s.epochs = at.history;
    s.steps = at.epoch * per_epoch;
    s.training_s = at.training_s;
    WriteReport(c, dir, s, plan);
  }
  s.epochs = at.history;
  s.steps = total;
  s.training_s = at.training_s;
  an::ModelInfo info;
  info.modality = c.modality;
  info.camera = c.camera;
  info.dataset = fs::absolute(c.dataset).lexically_normal().string();
  info.epochs = c.train.epochs;
  info.steps = total;
  info.training_s = s.training_s;
  info.val_map = s.epochs.empty() ? -1 : s.epochs.back().val_map;
  info.command = c.command;
  s.tracker_pairs = TrackerStats(learner.get(), c, &info);
  learner->SaveModel(c.out, info);
  WriteReport(c, dir, s, plan);
  return s;
}

std::string TrainSummaryTable(const TrainSummary& s) {
  std::ostringstream o;
  o << "epoch  loss    val mAP  val mAP(0.5 m)  s\n"
    << "    0  -       " << Format("%.3f", s.untrained.val_map) << "    " << Format("%.3f", s.untrained.val_map_05m)
    << "           (untrained)\n";
  for (const EpochRecord& e : s.epochs)
    o << std::string(5 - std::min<size_t>(5, std::to_string(e.epoch).size()), ' ') << e.epoch << "  "
      << Format("%.3f", e.loss[0]) << "   " << Format("%.3f", e.val_map) << "    " << Format("%.3f", e.val_map_05m)
      << "           " << Format("%.0f", e.seconds) << "\n";
  o << s.train_images << " training images (" << s.taught_boxes << " boxes taught, " << s.ignored_boxes
    << " difficult), ";
  if (s.foreground_crops + s.background_crops > 0)
    o << s.foreground_crops << " + " << s.background_crops << " background crops, "
      << Format("%.1f", s.proposals_per_image) << " proposals per image covering "
      << Format("%.1f %%", 100 * std::max(0.0, s.proposal_recall)) << " of the labels, ";
  o << s.val_images << " val images, " << s.steps << " steps in " << Format("%.1f", s.training_s / 60) << " min";
  if (s.resumed_from_step > 0) o << " (resumed at step " << s.resumed_from_step << ")";
  o << "\n" << TrackerRLine(s);
  o << "\nmodel: " << s.model.string() << "   report: " << s.report_dir.string() << "/report.md\n";
  return o.str();
}

}  // namespace crowdbench::apps
