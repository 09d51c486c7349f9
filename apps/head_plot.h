#pragma once
// The picture of a head detector's run (METHOD_heads.png in the run folder): precision against
// recall over the detector's score with the EER point marked (seed 002, Fig. 6 and Table I), and
// the recall per pose at the EER's cut.

#include <opencv2/core.hpp>
#include <string>

#include "scoring/head_score.h"

namespace crowdbench::apps {

cv::Mat DrawHeadCurve(const std::string& method, const scoring::HeadScore& score);

}  // namespace crowdbench::apps
