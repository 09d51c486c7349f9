#pragma once
// The classifier of seed 002 (Sec. III-F): an RBF C-SVM on the head sections' VFH descriptors.
// The paper trains LIBSVM with probability estimates (Platt's sigmoid fitted by cross-validation);
// here OpenCV's cv::ml::SVM (the same SMO solver family, C_SVC, RBF) with C and γ chosen by
// k-fold cross-validation (trainAuto) over LIBSVM's grid.py ranges, and a fixed logistic of the
// decision value as the score (ScoreOfMargin) instead of a fitted sigmoid.
//
// Model file (text): the first line names the detector and the format version,
//   crowdbench head_vfh_svm model 1
// then OpenCV YAML: `detector` (head_vfh_svm), `descriptor` and `descriptor_length` (308),
// `descriptor_scale` (each VFH bin, a percentage, is multiplied by it before the SVM), `score`
// (the margin-to-score map, as text) and `svm` (OpenCV's own record of the trained SVM).

#include <opencv2/ml.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "perception/head_detector/extraction.h"

namespace crowdbench::perception::head_detector {

inline constexpr const char* kModelName = "head_vfh_svm";
/// The model file's first line.
inline constexpr const char* kModelHeader = "crowdbench head_vfh_svm model 1";

struct SvmTraining {
  int k_fold = 10;  ///< Folds of trainAuto's cross-validation (≤ the samples of either label).
  /// Percentages to [0, 1]: each VFH part then sums to about 1 and an RBF distance weighs the
  /// five parts alike.
  double descriptor_scale = 0.01;
  bool balanced = true;  ///< Folds keep the labels' proportion (trainAuto's `balanced`).
  /// C and γ are searched on every k-th sample of each label, at most this many in all; the
  /// SVM is then fitted on all samples with them.
  int max_search_samples = 1500;
};

class HeadSvm {
 public:
  /// C_SVC, RBF kernel, C ∈ 2^-5…2^15 and γ ∈ 2^-15…2^5 (×4 steps) by k-fold cross-validation
  /// (on at most max_search_samples), then fitted on every sample.
  /// @param samples labels +1 (head) and −1. @throws Error when either label has fewer samples
  /// than k_fold.
  static HeadSvm Train(const std::vector<LabelledDescriptor>& samples,
                       const SvmTraining& training = {});
  /// @throws Error, one line naming `path`: unreadable, not a head_vfh_svm model (another
  /// detector's, or anything else), a head_vfh_svm model that is corrupt or of another size.
  static HeadSvm Load(const std::filesystem::path& path);
  /// Written to a temporary name beside `path`, then renamed onto it. @throws Error naming it.
  void Save(const std::filesystem::path& path) const;

  /// The SVM's signed decision value: > 0 a head.
  double Margin(const Descriptor& vfh) const;
  /// ScoreOfMargin(Margin(vfh)).
  double Score(const Descriptor& vfh) const { return ScoreOfMargin(Margin(vfh)); }
  /// 1 / (1 + e^−margin): monotone, 0.5 at the decision boundary, in (0, 1).
  static double ScoreOfMargin(double margin);

  double C() const;
  double gamma() const;
  int support_vectors() const;
  double descriptor_scale() const { return scale_; }

 private:
  HeadSvm(cv::Ptr<cv::ml::SVM> svm, double scale);
  /// +1 or −1: OpenCV's raw output is positive for the first of its sorted labels (−1, here);
  /// found from the support vectors so that it does not rest on that convention.
  void FindSign();
  cv::Mat Row(const Descriptor& vfh) const;

  cv::Ptr<cv::ml::SVM> svm_;
  double scale_ = 0.01;
  double sign_ = -1;
};

}  // namespace crowdbench::perception::head_detector
