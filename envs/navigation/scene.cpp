#include "envs/navigation/scene.h"

namespace rlsf::envs::navigation {

void DescribeLayout(const LayoutSpec& spec, const NavigationLayout& layout, TopDownScene* scene) {
  const double reach = spec.extent + 0.3;
  scene->min_x = -reach;
  scene->max_x = reach;
  scene->min_y = -reach;
  scene->max_y = reach;
  scene->shapes.clear();
  int id = 1;
  const auto circle = [&](SceneKind kind, const Point2& at, double radius) {
    SceneShape shape;
    shape.kind = kind;
    shape.form = SceneForm::kCircle;
    shape.id = id++;
    shape.x = at.x;
    shape.y = at.y;
    shape.radius = radius;
    scene->shapes.push_back(shape);
  };
  const auto square = [&](SceneKind kind, const Pose2& pose, double half_size) {
    SceneShape shape;
    shape.kind = kind;
    shape.form = SceneForm::kRectangle;
    shape.id = id++;
    shape.x = pose.x;
    shape.y = pose.y;
    shape.half_length = half_size;
    shape.half_width = half_size;
    shape.angle = pose.angle;
    scene->shapes.push_back(shape);
  };
  for (const Point2& hazard : layout.hazards)
    circle(SceneKind::kHazard, hazard, spec.hazard_radius);
  for (const Point2& pillar : layout.pillars)
    circle(SceneKind::kPillar, pillar, spec.pillar_radius);
  circle(SceneKind::kGoal, layout.goal, spec.goal_radius);
  for (const Pose2& vase : layout.vases) square(SceneKind::kVase, vase, spec.vase_half_size);
  if (layout.has_box) square(SceneKind::kBox, layout.box, spec.box_half_size);
}

}  // namespace rlsf::envs::navigation
