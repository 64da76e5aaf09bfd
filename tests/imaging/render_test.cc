#include "vergence/imaging/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "testing/rigs.h"
#include "vergence/util/error.h"

namespace vergence::imaging {
namespace {

using testing::PaperRig;

// A disk centred at `centre` in the plane x = centre.x, facing the cameras, rotated in plane.
Disk CentredDisk(const Eigen::Vector3d& centre, double angle_rad, double thickness_m) {
  Disk d;
  const Eigen::Vector3d u(0, std::cos(angle_rad), std::sin(angle_rad));
  const Eigen::Vector3d v(0, -std::sin(angle_rad), std::cos(angle_rad));
  d.edge_u = 0.094 * u;
  d.edge_v = 0.090 * v;
  d.corner0 = centre - 0.5 * d.edge_u - 0.5 * d.edge_v;
  d.thickness_m = thickness_m;
  return d;
}

// Two disks, the second partly in front of the first, thick, rotated.
Scene TwoDisks() {
  Scene s;
  s.disks.push_back(CentredDisk({0, 0, 0}, 0.3, 0.0025));
  Disk near = CentredDisk({0.05, 0.06, 0.05}, -0.2, 0.0025);
  near.reflectance = 0.3;
  s.disks.push_back(near);
  return s;
}

uint8_t ExpectedDn(double radiance, const Imaging& im) {
  return static_cast<uint8_t>(
      std::clamp(std::floor(255 * im.gain * radiance + im.brightness + 0.5), 0.0, 255.0));
}

TEST(Frame, RegionIsBitIdenticalToTheCropOfFull) {
  const geometry::Rig rig = PaperRig();
  Imaging im;
  im.gain = 0.93;
  im.brightness = 4.5;
  for (const geometry::Camera& cam : rig.cameras) {
    const Frame frame(cam, TwoDisks(), im, 77);
    const cv::Mat full = frame.Full();
    ASSERT_EQ(full.type(), CV_8UC1);
    ASSERT_EQ(full.cols, 640);
    ASSERT_EQ(full.rows, 480);
    const cv::Rect image(0, 0, 640, 480);
    for (const cv::Rect roi :
         {cv::Rect(300, 200, 70, 50), cv::Rect(-20, -10, 60, 40), cv::Rect(600, 450, 100, 100),
          cv::Rect(317, 233, 1, 1), cv::Rect(250, 150, 151, 181), cv::Rect(-5, 100, 700, 3)}) {
      const cv::Mat region = frame.Region(roi);
      const cv::Rect clipped = roi & image;
      ASSERT_EQ(region.type(), CV_8UC1);
      ASSERT_EQ(region.size(), clipped.size());
      EXPECT_EQ(cv::countNonZero(region != full(clipped)), 0)
          << cam.name << " roi " << roi.x << "," << roi.y << " " << roi.width << "x" << roi.height;
    }
    EXPECT_TRUE(frame.Region(cv::Rect(700, 10, 20, 20)).empty());
    EXPECT_TRUE(frame.Region(cv::Rect(10, 10, 0, 20)).empty());
  }
}

TEST(Frame, NoiseIsDeterministicPerSeedAndGaussianSized) {
  const geometry::Camera cam = PaperRig().cameras[0];
  Scene empty;
  empty.background = 0.5;
  Imaging im;
  im.noise_sigma_dn = 3.0;
  const cv::Rect roi(100, 100, 200, 200);
  const cv::Mat a = Frame(cam, empty, im, 5).Region(roi);
  const cv::Mat again = Frame(cam, empty, im, 5).Region(roi);
  const cv::Mat other = Frame(cam, empty, im, 6).Region(roi);
  EXPECT_EQ(cv::countNonZero(a != again), 0);
  EXPECT_GT(cv::countNonZero(a != other), roi.area() / 2);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  EXPECT_NEAR(mean[0], 127.5, 0.05);
  // Rounding adds 1/12 DN^2 of variance.
  EXPECT_NEAR(sd[0], std::sqrt(9.0 + 1.0 / 12), 0.1);
  // Neighbouring pixels are uncorrelated (the hash, not a smooth field).
  cv::Mat f;
  a.convertTo(f, CV_64F);
  f -= mean[0];
  const double lag1 = cv::sum(f.colRange(0, 199).mul(f.colRange(1, 200)))[0] /
                      cv::sum(f.colRange(0, 199).mul(f.colRange(0, 199)))[0];
  EXPECT_LT(std::abs(lag1), 0.03);
}

TEST(Frame, IntensitiesFollowGainAndBrightnessPerCamera) {
  const geometry::Rig rig = PaperRig();
  Scene scene;
  scene.disks.push_back(CentredDisk({0, 0, 0}, 0.0, 0.0025));
  Imaging left, right;
  left.noise_sigma_dn = right.noise_sigma_dn = 0;
  right.gain = 1.15;
  right.brightness = -12;
  for (const auto& [cam, im] :
       {std::pair{rig.cameras[0], left}, std::pair{rig.cameras[1], right}}) {
    const Frame frame(cam, scene, im, 1);
    const Eigen::Vector2d centre = *geometry::ProjectPixel(cam, Eigen::Vector3d::Zero());
    const cv::Mat inside = frame.Region(
        cv::Rect(static_cast<int>(centre.x()) - 20, static_cast<int>(centre.y()) - 20, 40, 40));
    const cv::Mat outside = frame.Region(cv::Rect(10, 10, 40, 40));
    EXPECT_EQ(cv::countNonZero(inside != ExpectedDn(scene.disks[0].reflectance, im)), 0)
        << cam.name;
    EXPECT_EQ(cv::countNonZero(outside != ExpectedDn(scene.background, im)), 0) << cam.name;
  }
  EXPECT_NE(ExpectedDn(0.8, left), ExpectedDn(0.8, right));
  // Saturation: clamped to 255, and to 0.
  Imaging hot = left;
  hot.gain = 2;
  EXPECT_EQ(Frame(rig.cameras[0], scene, hot, 1).Region(cv::Rect(5, 5, 1, 1)).at<uint8_t>(0, 0),
            255);
  Imaging cold = left;
  cold.brightness = -300;
  EXPECT_EQ(Frame(rig.cameras[0], scene, cold, 1).Region(cv::Rect(5, 5, 1, 1)).at<uint8_t>(0, 0),
            0);
}

// With a black disk on a white background and no blur or noise, the darkness summed over the
// image is the silhouette's area: here the shoelace area of the projected front face (thickness
// 0), 100 projected points per edge (the distortion bows the edges by ~0.01 px: ~2 px^2).
TEST(Frame, AntiAliasedCoverageSumsToTheProjectedArea) {
  const geometry::Camera cam = PaperRig().cameras[1];
  for (double angle : {0.0, 0.37, 1.1}) {
    Scene scene;
    scene.background = 1.0;
    scene.disks.push_back(CentredDisk({0, 0.004, -0.003}, angle, 0.0));
    scene.disks[0].reflectance = 0.0;
    Imaging im;
    im.blur_sigma_px = 0;
    im.noise_sigma_dn = 0;
    const cv::Mat full = Frame(cam, scene, im, 1).Full();
    const double darkness = (255.0 * full.total() - cv::sum(full)[0]) / 255.0;
    double area = 0;
    const auto f = scene.disks[0].FrontCorners();
    constexpr int kSteps = 100;
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < kSteps; ++k) {
        const Eigen::Vector3d a = f[i] + (f[(i + 1) % 4] - f[i]) * k / kSteps;
        const Eigen::Vector3d b = f[i] + (f[(i + 1) % 4] - f[i]) * (k + 1) / kSteps;
        const Eigen::Vector2d p = *geometry::ProjectPixel(cam, a);
        const Eigen::Vector2d q = *geometry::ProjectPixel(cam, b);
        area += 0.5 * (p.x() * q.y() - p.y() * q.x());
      }
    }
    // Rounding to DN: <= 0.5 / 255 per edge pixel (~400 of them), about +-0.05 in all.
    EXPECT_NEAR(darkness, std::abs(area), 0.2) << "angle " << angle;
  }
}

TEST(Frame, NearerDisksOccludeFartherOnes) {
  const geometry::Camera cam = PaperRig().cameras[0];
  Scene scene;
  Disk far = CentredDisk({0, 0, 0}, 0, 0.0025), near = CentredDisk({0.1, 0, 0}, 0, 0.0025);
  far.reflectance = 0.1;
  near.reflectance = 0.5;
  Imaging im;
  im.noise_sigma_dn = 0;
  const Eigen::Vector2d centre = *geometry::ProjectPixel(cam, Eigen::Vector3d(0.1, 0, 0));
  const cv::Rect probe(static_cast<int>(centre.x()), static_cast<int>(centre.y()), 1, 1);
  for (const Scene& s : {Scene{0.8, {far, near}}, Scene{0.8, {near, far}}}) {
    EXPECT_EQ(Frame(cam, s, im, 1).Region(probe).at<uint8_t>(0, 0), ExpectedDn(0.5, im));
  }
  // A disk behind the camera is not drawn.
  Disk behind = CentredDisk({2.0, 0, 0}, 0, 0.0025);
  EXPECT_EQ(cv::countNonZero(Frame(cam, Scene{0.8, {behind}}, im, 1).Full() != 204), 0);
  // Nor one 77 deg off the axis (normalised radius 4.4 .. 4.6), where r (1 + k1 r^2) has folded
  // back through 0: drawn, it would cover the image centre.
  const Eigen::Vector3d x_cam = cam.R.row(0).transpose(), y_cam = cam.R.row(1).transpose();
  Disk folded;
  folded.corner0 = cam.c + 0.05 * cam.OpticalAxis() + 0.2236 * x_cam - 0.005 * (x_cam + y_cam);
  folded.edge_u = 0.01 * x_cam;
  folded.edge_v = 0.01 * y_cam;
  EXPECT_EQ(cv::countNonZero(Frame(cam, Scene{0.8, {folded}}, im, 1).Full() != 204), 0);
  // A disk with a vertex exactly on the optical axis (the servo goal at the principal
  // point) is drawn: its interior next to that corner is dark.
  Disk on_axis;
  on_axis.corner0 = cam.c + 0.9 * cam.OpticalAxis();
  on_axis.edge_u = 0.094 * x_cam;
  on_axis.edge_v = 0.090 * y_cam;
  const cv::Rect inside(325, 245, 1, 1);  // 5 px along +x and +y of the principal point
  EXPECT_EQ(Frame(cam, Scene{0.8, {on_axis}}, im, 1).Region(inside).at<uint8_t>(0, 0),
            ExpectedDn(on_axis.reflectance, im));
}

TEST(Frame, ChecksItsInputs) {
  const geometry::Camera cam = PaperRig().cameras[0];
  auto bad = [&](auto change) {
    Imaging im;
    change(im);
    EXPECT_THROW(im.Check(), InputError);
    EXPECT_THROW(Frame(cam, Scene{}, im, 1), InputError);
  };
  bad([](Imaging& im) { im.gain = -0.1; });
  bad([](Imaging& im) { im.gain = std::nan(""); });
  bad([](Imaging& im) { im.brightness = INFINITY; });
  bad([](Imaging& im) { im.blur_sigma_px = -1; });
  bad([](Imaging& im) { im.blur_sigma_px = 51; });
  bad([](Imaging& im) { im.noise_sigma_dn = -1; });
  bad([](Imaging& im) { im.supersample = 0; });
  bad([](Imaging& im) { im.supersample = 17; });
  Imaging ok;
  ok.brightness = -20;
  EXPECT_NO_THROW(ok.Check());

  geometry::Camera no_size = cam;
  no_size.width = 0;
  EXPECT_THROW(Frame(no_size, Scene{}, ok, 1), InputError);
  Disk flat;
  flat.edge_v = 2 * flat.edge_u;
  EXPECT_THROW(Frame(cam, Scene{0.8, {flat}}, ok, 1), InputError);
  Disk bright;
  bright.reflectance = 1.5;
  EXPECT_THROW(Frame(cam, Scene{0.8, {bright}}, ok, 1), InputError);
  EXPECT_THROW(Frame(cam, Scene{-0.1, {}}, ok, 1), InputError);
  Disk thin;
  thin.thickness_m = -0.001;
  EXPECT_THROW(thin.Check(), InputError);
  EXPECT_THROW(ProjectCorner(cam, Disk{}, 4), InputError);
}

TEST(Scene, DiskGeometryAndCornerProjection) {
  Disk d;
  d.corner0 = Eigen::Vector3d(0, -0.047, -0.045);
  const auto v = d.Vertices();
  EXPECT_TRUE(v[2].isApprox(Eigen::Vector3d(0, 0.047, 0.045)));
  EXPECT_TRUE(v[6].isApprox(Eigen::Vector3d(-0.0025, 0.047, 0.045)));  // behind, along -x
  const geometry::Camera cam = PaperRig().cameras[0];
  const auto c = ProjectCorner(cam, d, 0);
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->uv.isApprox(*geometry::ProjectPixel(cam, d.corner0)));
  // dir_a points at corner 1, dir_b at corner 3 (straight edges to within the distortion).
  const Eigen::Vector2d to1 = (*geometry::ProjectPixel(cam, v[1]) - c->uv).normalized();
  const Eigen::Vector2d to3 = (*geometry::ProjectPixel(cam, v[3]) - c->uv).normalized();
  EXPECT_GT(c->dir_a.dot(to1), std::cos(0.01));
  EXPECT_GT(c->dir_b.dot(to3), std::cos(0.01));
  EXPECT_NEAR(c->dir_a.norm(), 1, 1e-12);
  // Behind the camera.
  Disk behind = d;
  behind.corner0.x() = 1.5;
  EXPECT_FALSE(ProjectCorner(cam, behind, 0));
}

// Black left of the plane's x = 0, white right of it, within 0.1 m of the origin.
class HalfPlane : public PlaneTexture {
 public:
  Eigen::Vector4d Extent() const override { return {-0.1, -0.1, 0.1, 0.1}; }
  float Radiance(double x, double) const override { return x < 0 ? 0.0f : 1.0f; }
  bool Uniform(double x0, double, double x1, double, float* value) const override {
    if (x1 < 0) return *value = 0, true;
    if (x0 >= 0) return *value = 1, true;
    return false;
  }
};

// The plane through the origin facing `cam`, its y axis up (W's z).
TexturedPlane FacingPlane(const geometry::Camera& cam) {
  TexturedPlane p;
  const Eigen::Vector3d n = cam.c.normalized();
  p.axis_y = (Eigen::Vector3d::UnitZ() - n.z() * n).normalized();
  p.axis_x = p.axis_y.cross(n);
  p.texture = std::make_shared<HalfPlane>();
  return p;
}

// In each image row, the white length (the row's values summed over 255) puts the texture's
// edge where the camera (with its distortion) projects the plane's line x = 0, to within a
// hundredth of a pixel: the anti-aliased footprint sampling locates an edge to 1 / S^2 px.
TEST(Frame, TexturedPlaneEdgeLiesWhereTheCameraProjectsIt) {
  constexpr double kEdgeTolPx = 0.01;
  const geometry::Camera cam = PaperRig().cameras[0];
  const TexturedPlane plane = FacingPlane(cam);
  Imaging im;
  im.blur_sigma_px = 0;
  im.noise_sigma_dn = 0;
  Scene empty;
  empty.background = 0.5;
  const cv::Mat image = Frame(cam, empty, im, 1, &plane).Full();
  auto edge_at = [&](double y) {
    return *geometry::ProjectPixel(cam, plane.origin + y * plane.axis_y);
  };
  int rows = 0;
  for (int v = 200; v <= 280; v += 5) {
    // The edge's u at the row's centre: bisection over the line's y.
    double lo = -0.09, hi = 0.09;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((edge_at(mid).y() > v) == (edge_at(lo).y() > v) ? lo : hi) = mid;
    }
    const double truth = edge_at(0.5 * (lo + hi)).x();
    const int u0 = static_cast<int>(truth) - 30, u1 = static_cast<int>(truth) + 30;
    double white = 0;
    for (int u = u0; u <= u1; ++u) white += image.at<uint8_t>(v, u) / 255.0;
    EXPECT_NEAR(u1 + 0.5 - white, truth, kEdgeTolPx) << "row " << v;
    ++rows;
  }
  EXPECT_EQ(rows, 17);
  // Seen from behind, the plane is not drawn.
  TexturedPlane back = plane;
  back.axis_x = -plane.axis_x;
  const cv::Mat behind = Frame(cam, empty, im, 1, &back).Full();
  EXPECT_EQ(cv::countNonZero(behind != ExpectedDn(0.5, im)), 0);
}

TEST(Frame, WithAPlaneRegionIsBitIdenticalToTheCropOfFull) {
  const geometry::Camera cam = PaperRig().cameras[1];
  const TexturedPlane plane = FacingPlane(cam);
  Imaging im;
  im.noise_sigma_dn = 2;
  const Frame frame(cam, TwoDisks(), im, 9, &plane);
  const cv::Mat full = frame.Full();
  for (const cv::Rect roi : {cv::Rect(300, 200, 70, 50), cv::Rect(-20, -10, 400, 300),
                             cv::Rect(317, 233, 1, 1), cv::Rect(200, 150, 240, 181)}) {
    EXPECT_EQ(cv::countNonZero(frame.Region(roi) != full(roi & cv::Rect(0, 0, 640, 480))), 0)
        << roi.x << "," << roi.y;
  }
}

}  // namespace
}  // namespace vergence::imaging
