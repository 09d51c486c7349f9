#pragma once
// A compile-only stand-in for PCL's pcl/visualization/pcl_visualizer.h, which
// pcl/people/person_cluster.h includes for one member it never needs here,
// PersonCluster::drawTBoundingBox(PCLVisualizer&, int). The real header pulls in VTK's headers,
// whose static initialisers (vtkDebugLeaksManager, vtkObjectFactoryRegistryCleanup) then want
// libvtkCommonCore on the link line: the bench links no VTK (CROWDBENCH_PCL_LIBS).
//
// This folder goes in front of PCL's include folder only for the targets that include
// pcl/people/* (crowdbench_pcl_people and its test). The class below declares the members
// drawTBoundingBox names and defines none: calling it fails to link, it cannot misbehave. No
// target of the bench includes the real header, so no program sees both definitions.

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <fstream>  // person_classifier.hpp reads its file with std::ifstream
#include <string>

namespace pcl::visualization {

// The two of PCL's RenderingProperties that drawTBoundingBox names, with PCL's values.
enum RenderingProperties { PCL_VISUALIZER_LINE_WIDTH = 2, PCL_VISUALIZER_COLOR = 4 };

class PCLVisualizer {
 public:
  bool removeShape(const std::string& id = "cloud", int viewport = 0);
  bool addCube(const pcl::ModelCoefficients& coefficients, const std::string& id = "cube",
               int viewport = 0);
  bool setShapeRenderingProperties(int property, double value, const std::string& id,
                                   int viewport = 0);
  bool setShapeRenderingProperties(int property, double val1, double val2, double val3,
                                   const std::string& id, int viewport = 0);
};

}  // namespace pcl::visualization
