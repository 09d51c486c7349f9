#include "perception/pcl_people/hog_svm.h"

#include <opencv2/ml.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "common/error.h"
#include "common/files.h"

namespace crowdbench::perception::pcl_people {
namespace fs = std::filesystem;

namespace {

/// Largest file read: 3024 weights of at most 25 characters each are 76 KB.
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{4} << 20;

constexpr std::string_view kKeys[4] = {"window_height:", "window_width:", "SVM_offset:",
                                       "SVM_weights:"};

std::string CvText(const cv::Exception& e) { return OneLine(e.err + "; " + e.func); }

std::string_view Trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

// The whole of `text` as a number, read as PCL reads it (std::atof: strtod), or nullopt.
std::optional<double> Number(std::string_view text) {
  const std::string s(Trim(text));
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> Integer(std::string_view text) {
  const std::string_view s = Trim(text);
  int v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

// A float written so that strtod gives back exactly its double, hence exactly the float.
std::string FloatText(float v) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, static_cast<double>(v));
  return std::string(buffer, ec == std::errc() ? end : buffer);
}

void CheckShape(const HogSvm& svm, const std::string& what) {
  CB_CHECK(svm.window_height == kWindowHeight && svm.window_width == kWindowWidth,
           what << ": a PersonClassifier SVM for a " << svm.window_width << " x "
                << svm.window_height << " window; PCL's HOG works on " << kWindowWidth << " x "
                << kWindowHeight << " only");
  CB_CHECK(static_cast<int>(svm.weights.size()) == kHogLength,
           what << ": " << svm.weights.size() << " SVM weights; PCL's HOG descriptor has "
                << kHogLength);
}

// Rows of descriptors and their labels (+1, −1), as OpenCV wants them.
void Rows(const std::vector<const HogSample*>& samples, cv::Mat* x, cv::Mat* y) {
  *x = cv::Mat(static_cast<int>(samples.size()), kHogLength, CV_32F);
  *y = cv::Mat(static_cast<int>(samples.size()), 1, CV_32S);
  for (size_t i = 0; i < samples.size(); ++i) {
    std::copy(samples[i]->descriptor.begin(), samples[i]->descriptor.end(),
              x->ptr<float>(static_cast<int>(i)));
    y->at<int>(static_cast<int>(i)) = samples[i]->label > 0 ? 1 : -1;
  }
}

cv::Ptr<cv::ml::SVM> LinearSvm() {
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::LINEAR);
  // LIBSVM's stopping tolerance (1e-3); the iteration cap only guards against a stall.
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        1000000, 1e-3));
  return svm;
}

// Every k-th sample of each label, k chosen so that at most `most` remain.
std::vector<const HogSample*> Thinned(const std::vector<HogSample>& samples, int most) {
  const int step = std::max<int>(1, static_cast<int>((samples.size() + most - 1) / std::max(most, 1)));
  std::vector<const HogSample*> out;
  int seen[2] = {0, 0};
  for (const HogSample& s : samples)
    if (seen[s.label > 0]++ % step == 0) out.push_back(&s);
  return out;
}

// The trained linear SVM as PersonClassifier's weights and offset: OpenCV's decision value is
// Σ_k α_k (sv_k · x) − ρ (one compressed support vector for a linear kernel), positive for the
// label it sorts first; the sign that makes a person positive is read off its own prediction.
HogSvm ToPersonClassifier(const cv::ml::SVM& svm, const cv::Mat& x) {
  const cv::Mat sv = svm.getSupportVectors();
  cv::Mat alpha, index;
  const double rho = svm.getDecisionFunction(0, alpha, index);
  CB_CHECK(sv.cols == kHogLength && sv.type() == CV_32F,
           "training the HOG SVM gave support vectors of " << sv.cols << " values");
  alpha.convertTo(alpha, CV_64F);
  std::vector<double> w(kHogLength, 0.0);
  for (int k = 0; k < alpha.rows * alpha.cols; ++k) {
    const float* row = sv.ptr<float>(index.at<int>(k));
    for (int j = 0; j < kHogLength; ++j) w[j] += alpha.at<double>(k) * row[j];
  }
  double sign = 0;
  for (int i = 0; i < x.rows && sign == 0; ++i) {
    double raw = -rho;
    for (int j = 0; j < kHogLength; ++j) raw += w[j] * x.at<float>(i, j);
    const float opencv_raw = svm.predict(x.row(i), cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    CB_CHECK(std::abs(raw - opencv_raw) <= 1e-3 * (1 + std::abs(raw)),
             "the trained HOG SVM's weights do not give OpenCV's decision value (" << raw << " vs "
                                                                                  << opencv_raw << ")");
    if (std::abs(raw) < 1e-6) continue;
    const bool person = svm.predict(x.row(i)) > 0;
    sign = (raw > 0) == person ? 1.0 : -1.0;
  }
  CB_CHECK(sign != 0, "the trained HOG SVM puts every sample on its boundary");
  HogSvm out;
  out.weights.resize(kHogLength);
  for (int j = 0; j < kHogLength; ++j) out.weights[j] = static_cast<float>(sign * w[j]);
  out.offset = static_cast<float>(sign * rho);  // confidence = sign · (w · x − ρ)
  out.c = svm.getC();
  return out;
}

}  // namespace

double HogSvm::Confidence(const HogDescriptor& descriptor) const {
  if (descriptor.size() != weights.size() || descriptor.empty())
    return std::numeric_limits<double>::quiet_NaN();
  double confidence = 0.0;
  for (size_t i = 0; i < weights.size(); ++i) confidence += weights[i] * descriptor[i];
  confidence -= offset;
  return confidence;
}

HogSvm TrainHogSvm(const std::vector<HogSample>& samples, const HogSvmTraining& t) {
  int people = 0, others = 0;
  for (const HogSample& s : samples) {
    CB_CHECK(static_cast<int>(s.descriptor.size()) == kHogLength,
             "a HOG training sample has " << s.descriptor.size() << " values, not " << kHogLength);
    (s.label > 0 ? people : others)++;
  }
  CB_CHECK(t.k_fold >= 2 && people >= t.k_fold && others >= t.k_fold,
           "training the HOG SVM with " << t.k_fold << "-fold cross-validation needs at least "
                                        << std::max(t.k_fold, 2)
                                        << " samples of each label, got " << people
                                        << " people and " << others << " others");
  CB_CHECK(t.c_min > 0 && t.c_max >= t.c_min && t.c_step > 1,
           "the HOG SVM's C grid must have 0 < c_min <= c_max and c_step > 1");
  const std::vector<const HogSample*> search = Thinned(samples, t.max_search_samples);
  std::vector<const HogSample*> all;
  for (const HogSample& s : samples) all.push_back(&s);
  cv::Mat x, y;
  Rows(search, &x, &y);
  cv::Ptr<cv::ml::SVM> svm = LinearSvm();
  try {
    // trainAuto's upper bound is exclusive: the margin keeps c_max in the grid.
    const cv::ml::ParamGrid c_grid(t.c_min, t.c_max * 1.01, t.c_step);
    const bool ok = svm->trainAuto(
        cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y), t.k_fold, c_grid,
        cv::ml::SVM::getDefaultGrid(cv::ml::SVM::GAMMA), cv::ml::SVM::getDefaultGrid(cv::ml::SVM::P),
        cv::ml::SVM::getDefaultGrid(cv::ml::SVM::NU), cv::ml::SVM::getDefaultGrid(cv::ml::SVM::COEF),
        cv::ml::SVM::getDefaultGrid(cv::ml::SVM::DEGREE), t.balanced);
    CB_CHECK(ok, "training the HOG SVM failed (OpenCV's trainAuto gave no model)");
    if (search.size() < all.size()) {
      cv::Ptr<cv::ml::SVM> full = LinearSvm();
      full->setC(svm->getC());
      Rows(all, &x, &y);
      CB_CHECK(full->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y)),
               "training the HOG SVM failed (OpenCV's train gave no model)");
      svm = full;
    }
    return ToPersonClassifier(*svm, x);
  } catch (const cv::Exception& e) {
    CB_FAIL("training the HOG SVM failed (OpenCV: " << CvText(e) << ")");
  }
}

void WriteHogSvm(const fs::path& path, const HogSvm& svm) {
  const std::string what = path.string();
  CheckShape(svm, "cannot write " + what);
  CB_CHECK(std::isfinite(svm.offset), "cannot write " << what << ": SVM_offset is " << svm.offset);
  std::string text;
  text.reserve(32 * svm.weights.size());
  text += "window_height: " + std::to_string(svm.window_height) + "\n";
  text += "window_width: " + std::to_string(svm.window_width) + "\n";
  text += "SVM_offset: " + FloatText(svm.offset) + "\n";
  text += "SVM_weights: [";
  for (size_t i = 0; i < svm.weights.size(); ++i) {
    CB_CHECK(std::isfinite(svm.weights[i]),
             "cannot write " << what << ": SVM weight " << i << " is " << svm.weights[i]);
    if (i > 0) text += ", ";
    text += FloatText(svm.weights[i]);
  }
  text += "]\n";
  WriteFileAtomic(path, text);
}

HogSvm ReadHogSvm(const fs::path& path) {
  const std::string what = path.string();
  const std::string text = ReadFile(path, kMaxFileBytes);
  std::vector<std::string_view> lines;
  for (size_t begin = 0; begin < text.size();) {
    const size_t end = std::min(text.find('\n', begin), text.size());
    lines.emplace_back(text.data() + begin, end - begin);
    begin = end + 1;
  }
  const auto not_ours = [&](size_t i, const std::string& expected) {
    const std::string line = i < lines.size() ? std::string(lines[i].substr(0, 60)) : "";
    CB_FAIL(what << ": not a PCL PersonClassifier HOG SVM file (line " << i + 1 << " is \""
                 << OneLine(line) << "\", expected " << expected << ")");
  };
  for (size_t i = 0; i < 4; ++i)
    if (i >= lines.size() || lines[i].substr(0, kKeys[i].size()) != kKeys[i])
      not_ours(i, std::string(1, '"').append(kKeys[i]).append(" …\""));
  const auto value = [&](size_t i) { return lines[i].substr(kKeys[i].size()); };
  HogSvm svm;
  const std::optional<int> height = Integer(value(0)), width = Integer(value(1));
  if (!height) not_ours(0, "\"window_height: <integer>\"");
  if (!width) not_ours(1, "\"window_width: <integer>\"");
  const std::optional<double> offset = Number(value(2));
  if (!offset) not_ours(2, "\"SVM_offset: <finite number>\"");
  svm.window_height = *height;
  svm.window_width = *width;
  svm.offset = static_cast<float>(*offset);
  const std::string_view list = Trim(value(3));
  if (list.size() < 2 || list.front() != '[' || list.back() != ']' ||
      list.find(']') != list.size() - 1)
    not_ours(3, "\"SVM_weights: [w0, w1, …]\"");
  const std::string_view inside = list.substr(1, list.size() - 2);
  for (size_t begin = 0; begin <= inside.size();) {
    const size_t end = std::min(inside.find(',', begin), inside.size());
    const std::optional<double> w = Number(inside.substr(begin, end - begin));
    if (!w) {
      CB_FAIL(what << ": not a PCL PersonClassifier HOG SVM file (SVM weight "
                   << svm.weights.size() << " is \""
                   << OneLine(std::string(Trim(inside.substr(begin, std::min<size_t>(end - begin, 30)))))
                   << "\", not a finite number)");
    }
    svm.weights.push_back(static_cast<float>(*w));
    begin = end + 1;
  }
  for (size_t i = 4; i < lines.size(); ++i)
    if (!Trim(lines[i]).empty()) not_ours(i, "nothing after the SVM_weights line");
  CheckShape(svm, what);
  return svm;
}

}  // namespace crowdbench::perception::pcl_people
