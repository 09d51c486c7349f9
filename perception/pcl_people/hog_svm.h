#pragma once
// The linear SVM of PCL's person classifier, trained on the bench's data, and its file.
//
// PersonClassifier::evaluate scores a window by
//     confidence = Σ_i weights[i] · descriptor[i] − SVM_offset      (> 0: a person)
// (float products summed in double), descriptor = ComputeHog (hog_features.h). TrainHogSvm
// fits OpenCV's C-SVC with a linear kernel, C chosen by k-fold cross-validation (trainAuto) over
// a small grid, and turns it into those weights and that offset, the sign set so that the
// person label scores > 0 whatever OpenCV's own convention.
//
// The file is PersonClassifier::loadSVMFromFile's format (PCL ships its own trained one as
// people/data/trainedLinearSVMForPeopleDetectionWithHOG.yaml; Debian does not), four lines:
//     window_height: 128
//     window_width: 64
//     SVM_offset: <float>
//     SVM_weights: [<w0>, <w1>, …, <w3023>]
// PCL reads the number after the first ':' of lines 1–3 (atoi, atof) and the comma-separated
// numbers between '[' and ']' of line 4 (atof), checks nothing but that there is one weight,
// and would then read out of bounds for any window but 64 × 128 or any weight count but 3024
// (HOG always writes 3024 values into a buffer of the weight count). ReadHogSvm checks all of it.

#include <filesystem>
#include <vector>

#include "perception/pcl_people/hog_features.h"

namespace crowdbench::perception::pcl_people {

/// One training window: its descriptor (ComputeHog) and its label, +1 a person, −1 not.
struct HogSample {
  HogDescriptor descriptor;
  int label = 0;
};

struct HogSvmTraining {
  int k_fold = 5;  ///< Folds of trainAuto's cross-validation (≤ the samples of either label).
  /// C ∈ {c_min, c_min·c_step, …} up to c_max: 0.01 (Dalal & Triggs' C), 0.1, 1, 10. Not
  /// lower: where the classes separate, every small C has the same cross-validated error and
  /// trainAuto keeps the first (smallest), whose margins shrink with C (±0.05 at C = 1e-4 on
  /// the tests' silhouettes, ±1 at 0.01), while PCL's min_confidence (−1.5) is an absolute
  /// threshold on that margin.
  double c_min = 0.01, c_max = 10, c_step = 10;
  bool balanced = true;  ///< Folds keep the labels' proportion (trainAuto's `balanced`).
  /// C is searched on every k-th sample of each label, at most this many in all; the SVM is
  /// then fitted on every sample with it.
  int max_search_samples = 2000;
};

/// What PersonClassifier holds (its file) and how it was trained.
struct HogSvm {
  int window_height = kWindowHeight;
  int window_width = kWindowWidth;
  float offset = 0;              ///< SVM_offset: confidence = weights · descriptor − offset.
  std::vector<float> weights;    ///< kHogLength of them.
  double c = 0;                  ///< The C cross-validation chose (0: not trained here).
  /// PersonClassifier::evaluate's confidence of `descriptor` (the same arithmetic: float
  /// products summed in double, offset subtracted last). NaN for an empty descriptor.
  double Confidence(const HogDescriptor& descriptor) const;
};

/// @throws Error when either label has fewer samples than k_fold, a descriptor is not
/// kHogLength long, or OpenCV fails.
HogSvm TrainHogSvm(const std::vector<HogSample>& samples, const HogSvmTraining& training = {});

/// The file PersonClassifier::loadSVMFromFile reads (format above), written to a temporary
/// name beside `path` and renamed onto it. Weights and offset in 9 significant digits: they
/// read back as the same floats. @throws Error naming `path` (a window other than 64 × 128, a
/// weight count other than 3024, a value not finite, or the write failing).
void WriteHogSvm(const std::filesystem::path& path, const HogSvm& svm);

/// The file back, parsed as PCL parses it (atoi / atof then float), after checking that it is
/// one (the four keys in order, 64 × 128, 3024 finite weights, nothing but blank lines after).
/// @throws Error, one line naming `path`: missing or unreadable, not PersonClassifier's format,
/// or of another window or weight count.
HogSvm ReadHogSvm(const std::filesystem::path& path);

}  // namespace crowdbench::perception::pcl_people
