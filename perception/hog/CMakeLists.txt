# Seed 000's baseline (Fig. 6): OpenCV's HOG people detector on the colour image.
crowdbench_add_library(hog
  SOURCES hog_people.cc
  PUBLIC_DEPS crowdbench::perception ${OpenCV_LIBS}
  PRIVATE_DEPS crowdbench::common)
