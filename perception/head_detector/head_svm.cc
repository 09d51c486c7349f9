#include "perception/head_detector/head_svm.h"

#include <opencv2/core/persistence.hpp>

#include <cmath>

#include "common/error.h"
#include "common/files.h"

namespace crowdbench::perception::head_detector {
namespace fs = std::filesystem;

namespace {

/// Largest model file read: an SVM of 10 000 support vectors × 308 bins is ~50 MB of YAML.
constexpr std::uintmax_t kMaxModelBytes = std::uintmax_t{128} << 20;

// LIBSVM's grid.py ranges (the paper trained with LIBSVM), in steps of ×4; the upper bound is
// exclusive in trainAuto, hence the margin.
cv::ml::ParamGrid Grid(int lo_log2, int hi_log2) {
  return cv::ml::ParamGrid(std::ldexp(1.0, lo_log2), std::ldexp(1.0, hi_log2) * 1.01, 4.0);
}

// The first line of `text` and the rest.
std::pair<std::string, std::string> SplitFirstLine(const std::string& text) {
  const size_t eol = text.find('\n');
  if (eol == std::string::npos) return {text, ""};
  return {text.substr(0, eol), text.substr(eol + 1)};
}

// What OpenCV says, on one line. (Its parse errors hold the reason in `func`, the function in
// `err`: both are given.)
std::string CvText(const cv::Exception& e) { return OneLine(e.err + "; " + e.func); }

void CheckSvm(const cv::ml::SVM& svm, const std::string& what) {
  CB_CHECK(svm.isTrained() && svm.getVarCount() == kVfhBins,
           what << ": its SVM is not a trained one on " << kVfhBins << " bins (it has "
                << svm.getVarCount() << ")");
  CB_CHECK(svm.getType() == cv::ml::SVM::C_SVC && svm.getKernelType() == cv::ml::SVM::RBF,
           what << ": its SVM is not an RBF C-SVC (type " << svm.getType() << ", kernel "
                << svm.getKernelType() << ")");
}

}  // namespace

HeadSvm::HeadSvm(cv::Ptr<cv::ml::SVM> svm, double scale) : svm_(std::move(svm)), scale_(scale) {
  FindSign();
}

namespace {

// Rows of descriptors (scaled) and their labels.
void Rows(const std::vector<const LabelledDescriptor*>& samples, double scale, cv::Mat* x, cv::Mat* y) {
  *x = cv::Mat(static_cast<int>(samples.size()), kVfhBins, CV_32F);
  *y = cv::Mat(static_cast<int>(samples.size()), 1, CV_32S);
  for (size_t i = 0; i < samples.size(); ++i) {
    for (int j = 0; j < kVfhBins; ++j)
      x->at<float>(static_cast<int>(i), j) = static_cast<float>(samples[i]->vfh[j] * scale);
    y->at<int>(static_cast<int>(i)) = samples[i]->label > 0 ? 1 : -1;
  }
}

cv::Ptr<cv::ml::SVM> RbfSvm() {
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::RBF);
  // LIBSVM's stopping tolerance (1e-3); the iteration cap only guards against a stall.
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        1000000, 1e-3));
  return svm;
}

// Every k-th sample of each label, k chosen so that at most `most` remain (both labels in their
// proportion): the cross-validation's search set.
std::vector<const LabelledDescriptor*> Thinned(const std::vector<LabelledDescriptor>& samples, int most) {
  const int step = std::max<int>(1, static_cast<int>((samples.size() + most - 1) / std::max(most, 1)));
  std::vector<const LabelledDescriptor*> out;
  int seen[2] = {0, 0};
  for (const LabelledDescriptor& s : samples)
    if (seen[s.label > 0]++ % step == 0) out.push_back(&s);
  return out;
}

}  // namespace

HeadSvm HeadSvm::Train(const std::vector<LabelledDescriptor>& samples, const SvmTraining& t) {
  int heads = 0, others = 0;
  for (const auto& s : samples) (s.label > 0 ? heads : others)++;
  CB_CHECK(heads >= t.k_fold && others >= t.k_fold && t.k_fold >= 2,
           "training the head SVM with " << t.k_fold << "-fold cross-validation needs at least "
                                         << std::max(t.k_fold, 2) << " samples of each label, got "
                                         << heads << " heads and " << others << " others");
  // C and γ by k-fold cross-validation on at most max_search_samples (the grid's 121 pairs × k
  // fits grow with the square of the samples), then the SVM of those on every sample.
  const std::vector<const LabelledDescriptor*> search = Thinned(samples, t.max_search_samples);
  std::vector<const LabelledDescriptor*> all;
  for (const LabelledDescriptor& s : samples) all.push_back(&s);
  cv::Mat x, y;
  Rows(search, t.descriptor_scale, &x, &y);
  cv::Ptr<cv::ml::SVM> svm = RbfSvm();
  try {
    const bool ok = svm->trainAuto(
        cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y), t.k_fold, Grid(-5, 15), Grid(-15, 5),
        cv::ml::SVM::getDefaultGrid(cv::ml::SVM::P), cv::ml::SVM::getDefaultGrid(cv::ml::SVM::NU),
        cv::ml::SVM::getDefaultGrid(cv::ml::SVM::COEF),
        cv::ml::SVM::getDefaultGrid(cv::ml::SVM::DEGREE), t.balanced);
    CB_CHECK(ok, "training the head SVM failed (OpenCV's trainAuto gave no model)");
    if (search.size() < all.size()) {
      cv::Ptr<cv::ml::SVM> full = RbfSvm();
      full->setC(svm->getC());
      full->setGamma(svm->getGamma());
      Rows(all, t.descriptor_scale, &x, &y);
      CB_CHECK(full->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y)),
               "training the head SVM failed (OpenCV's train gave no model)");
      svm = full;
    }
  } catch (const cv::Exception& e) {
    CB_FAIL("training the head SVM failed (OpenCV: " << CvText(e) << ")");
  }
  return HeadSvm(svm, t.descriptor_scale);
}

void HeadSvm::Save(const fs::path& path) const {
  std::string yaml;
  try {
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    out << "detector" << kModelName;
    out << "descriptor" << "pcl::VFHSignature308 with the size component (seed 002, Sec. III-F)";
    out << "descriptor_length" << kVfhBins;
    out << "descriptor_scale" << scale_;
    out << "score" << "1 / (1 + exp(-margin)); margin > 0: a head";
    out << "svm" << "{";
    svm_->write(out);
    out << "}";
    yaml = out.releaseAndGetString();
  } catch (const cv::Exception& e) {
    CB_FAIL("cannot write " << path.string() << ": " << CvText(e));
  }
  WriteFileAtomic(path, std::string(kModelHeader) + "\n" + yaml);
}

HeadSvm HeadSvm::Load(const fs::path& path) {
  const std::string what = path.string();
  const auto [first, body] = SplitFirstLine(ReadFile(path, kMaxModelBytes));
  CB_CHECK(first == kModelHeader,
           what << ": not a " << kModelName << " model (it starts with \""
                << OneLine(first.substr(0, 60)) << "\", a " << kModelName
                << " model with \"" << kModelHeader << "\")");
  try {
    const cv::FileStorage in(body, cv::FileStorage::READ | cv::FileStorage::MEMORY |
                                       cv::FileStorage::FORMAT_YAML);
    CB_CHECK(in.isOpened(), what << ": a corrupt " << kModelName << " model (no YAML after its first line)");
    CB_CHECK(static_cast<std::string>(in["detector"]) == kModelName,
             what << ": a corrupt " << kModelName << " model (its record names the detector \""
                  << OneLine(static_cast<std::string>(in["detector"])) << "\")");
    const int length = static_cast<int>(in["descriptor_length"]);
    CB_CHECK(length == kVfhBins, what << ": a model of " << length << "-bin descriptors, not VFH's "
                                      << kVfhBins);
    const double scale = static_cast<double>(in["descriptor_scale"]);
    CB_CHECK(std::isfinite(scale) && scale > 0,
             what << ": a corrupt " << kModelName << " model (descriptor_scale " << scale << ")");
    CB_CHECK(in["svm"].isMap(), what << ": a corrupt " << kModelName << " model (no svm record)");
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->read(in["svm"]);
    CheckSvm(*svm, what);
    return HeadSvm(svm, scale);
  } catch (const cv::Exception& e) {
    CB_FAIL(what << ": a corrupt " << kModelName << " model (OpenCV: " << CvText(e) << ")");
  }
}

cv::Mat HeadSvm::Row(const Descriptor& vfh) const {
  cv::Mat row(1, kVfhBins, CV_32F);
  for (int j = 0; j < kVfhBins; ++j) row.at<float>(0, j) = static_cast<float>(vfh[j] * scale_);
  return row;
}

void HeadSvm::FindSign() {
  const cv::Mat sv = svm_->getSupportVectors();
  for (int i = 0; i < sv.rows; ++i) {
    const float raw = svm_->predict(sv.row(i), cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    if (std::abs(raw) < 1e-6f) continue;
    const bool head = svm_->predict(sv.row(i)) > 0;
    sign_ = (raw > 0) == head ? 1.0 : -1.0;
    return;
  }
}

double HeadSvm::Margin(const Descriptor& vfh) const {
  return sign_ * svm_->predict(Row(vfh), cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
}

double HeadSvm::ScoreOfMargin(double margin) { return 1.0 / (1.0 + std::exp(-margin)); }

double HeadSvm::C() const { return svm_->getC(); }
double HeadSvm::gamma() const { return svm_->getGamma(); }
int HeadSvm::support_vectors() const { return svm_->getSupportVectors().rows; }

}  // namespace crowdbench::perception::head_detector
