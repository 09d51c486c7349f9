#include "scenes/hall.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.h"
#include "common/format.h"
#include "common/geometry.h"

namespace crowdbench::scenes {

namespace {
std::string XY(const Eigen::Vector2d& v) {
  return "[" + config::Num(v.x()) + ", " + config::Num(v.y()) + "]";
}
}  // namespace

void HallConfig::Serialize(config::Archive& a) {
  a.VisitSection({"hall", "the floor rectangle and its four walls"}, [this](config::Archive& h) {
    h.Visit({"min_m", "hall corner with the smallest x and y"}, &min_m);
    h.Visit({"max_m", "the opposite corner"}, &max_m);
    h.Visit({"wall_height_m", "height of the walls"}, &wall_height_m, config::Closed(0.5, 20));
    h.Visit({"wall_thickness_m", "thickness of the walls"}, &wall_thickness_m,
            config::Closed(0.01, 2));
    h.Visit({"shadows", "shadow maps (about 3x the frame time on a CPU renderer)"}, &shadows);
    const Eigen::Vector2d size = max_m - min_m;
    if (h.Checking() && !(size.x() >= kMinHallSize_m && size.y() >= kMinHallSize_m)) {
      h.Fail(h.Given("max_m") || !h.Given("min_m") ? "max_m" : "min_m",
             "max_m must exceed min_m by at least " + config::Num(kMinHallSize_m) +
                 " m in x and y (min_m " + XY(min_m) + ", max_m " + XY(max_m) + ")");
    }
  });
  config::VisitStructs(a, {"pillars", "round pillars from floor to wall top"}, &pillars);
  for (size_t i = 0; i < pillars.size(); ++i) {
    a.Check(Inside(pillars[i].center_m), "pillars[" + std::to_string(i) + "].center_m",
            "centre " + XY(pillars[i].center_m) + " lies outside the hall (min_m " + XY(min_m) +
                ", max_m " + XY(max_m) + ")");
  }
}

MjcfFragments HallMjcf(const HallConfig& c) {
  config::ValidateOrThrow(c);
  const Eigen::Vector2d size = c.max_m - c.min_m;
  const Eigen::Vector2d mid = 0.5 * (c.min_m + c.max_m);
  MjcfFragments out;
  // Floor tiles give the optical-flow methods texture; 1 m tiles.
  out.assets = Format(
      "<texture name=\"floor_tex\" type=\"2d\" builtin=\"checker\" width=\"64\" height=\"64\" "
      "rgb1=\"0.55 0.53 0.50\" rgb2=\"0.45 0.44 0.42\"/>\n"
      "<material name=\"floor_mat\" texture=\"floor_tex\" texrepeat=\"%g %g\"/>\n"
      "<material name=\"wall_mat\" rgba=\"0.78 0.76 0.72 1\"/>\n"
      "<material name=\"pillar_mat\" rgba=\"0.62 0.62 0.66 1\"/>\n",
      size.x() / 2.0, size.y() / 2.0);
  const int shadow = c.shadows ? 1 : 0;
  out.worldbody += Format(
      "<light name=\"sun\" directional=\"true\" castshadow=\"%s\" pos=\"%g %g %g\" dir=\"0.3 0.2 "
      "-1\" diffuse=\"0.6 0.6 0.6\" specular=\"0.1 0.1 0.1\"/>\n",
      shadow ? "true" : "false", mid.x(), mid.y(), c.wall_height_m + 5.0);
  // The plane's third size is its rendering grid: 1 m cells (a fine grid costs many triangles on a
  // CPU rasteriser and changes nothing under directional lights).
  out.worldbody += Format(
      "<geom name=\"floor\" type=\"plane\" pos=\"%g %g 0\" size=\"%g %g 1\" material=\"floor_mat\" "
      "contype=\"0\" conaffinity=\"0\"/>\n",
      mid.x(), mid.y(), size.x() / 2.0, size.y() / 2.0);
  const double t = c.wall_thickness_m, h = c.wall_height_m;
  struct Wall {
    const char* name;
    double x, y, hx, hy;
  };
  const Wall walls[] = {
      {"wall_xmin", c.min_m.x() - t / 2, mid.y(), t / 2, size.y() / 2 + t},
      {"wall_xmax", c.max_m.x() + t / 2, mid.y(), t / 2, size.y() / 2 + t},
      {"wall_ymin", mid.x(), c.min_m.y() - t / 2, size.x() / 2 + t, t / 2},
      {"wall_ymax", mid.x(), c.max_m.y() + t / 2, size.x() / 2 + t, t / 2},
  };
  for (const Wall& w : walls) {
    out.worldbody += Format(
        "<geom name=\"%s\" type=\"box\" pos=\"%g %g %g\" size=\"%g %g %g\" material=\"wall_mat\" "
        "contype=\"0\" conaffinity=\"0\"/>\n",
        w.name, w.x, w.y, h / 2, w.hx, w.hy, h / 2);
  }
  for (size_t i = 0; i < c.pillars.size(); ++i) {
    const Pillar& p = c.pillars[i];
    out.worldbody += Format(
        "<geom name=\"pillar_%zu\" type=\"cylinder\" pos=\"%g %g %g\" size=\"%g %g\" "
        "material=\"pillar_mat\" contype=\"0\" conaffinity=\"0\"/>\n",
        i, p.center_m.x(), p.center_m.y(), h / 2, p.radius_m, h / 2);
  }
  return out;
}

double HallExtent(const HallConfig& c) {
  const Eigen::Vector2d half = 0.5 * (c.max_m - c.min_m);
  return std::sqrt(half.squaredNorm() + c.wall_height_m * c.wall_height_m) + c.wall_thickness_m;
}

}  // namespace crowdbench::scenes
