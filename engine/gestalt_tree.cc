#include "engine/gestalt_tree.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace gestalt {

void GestaltTree::Prepare(const LineStore& lines, const EdgeSegmentStore& segments,
                          const LowLevelSummary& low_level, const GestaltOptions& options,
                          const EllipseStore* ellipses, const EdgeMapView& gradient,
                          const ArcStore* arcs) {
  grouper_.Prepare(lines, segments, low_level, options.lines, ellipses, &gradient);
  arcs_ = arcs;
  closures_.Prepare(options.closures);
  rectangles_.Prepare(low_level.width, low_level.height, options.rectangles);
  flaps_.Prepare(options.flaps);
  const int w = low_level.width, h = low_level.height;
  edge_map_.assign(
      static_cast<std::size_t>(std::max(0, w)) * static_cast<std::size_t>(std::max(0, h)), 0);
  const auto xs = segments.x();
  const auto ys = segments.y();
  for (std::size_t e = 0; e < xs.size(); ++e) {
    const long x = std::lround(xs[e]), y = std::lround(ys[e]);
    if (x >= 0 && y >= 0 && x < w && y < h) {
      edge_map_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                static_cast<std::size_t>(x)] = 1;
    }
  }
  cubes_.Prepare(options.cubes, edge_map_.data(), w, h, gradient);
  cylinders_.Prepare(options.cylinders, edge_map_.data(), w, h, gradient);
  cones_.Prepare(options.cones, edge_map_.data(), w, h, gradient);
  verdict_options_ = options.verdicts;
  ellipses_ = ellipses;
  gradient_ = gradient;
  min_body_shading_ = options.cylinders.min_body_shading;
  silhouettes_done_ = false;
}

void GestaltTree::Reserve(const GestaltCapacity& c) {
  grouper_.Reserve(c.grouping);
  // Closure search nodes, blacklist and masking are per line piece.
  const uint32_t pieces = std::max(c.grouping.line_pieces, c.grouping.lines);
  closures_.Reserve(pieces, c.closures, c.closure_steps, c.closure_heap, c.closure_lines);
  rectangles_.Reserve(c.rectangles, c.rectangle_keys, c.closure_lines);
  flaps_.Reserve(c.flaps);
  cubes_.Reserve(c.cubes, c.cube_keys, c.cube_candidates, c.flaps, c.closure_lines);
  // What one junction, closure, rectangle or flap creates is at most the whole store.
  new_closures_.reserve(c.closures);
  new_rectangles_.reserve(c.rectangles);
  new_flaps_.reserve(c.flaps);
  new_cubes_.reserve(c.cubes);
  cylinders_.Reserve(c.cylinders, c.cylinder_keys, c.rim_arcs);
  cones_.Reserve(c.cones);
  new_cylinders_.reserve(c.cylinders);
  weak_cylinders_.reserve(c.cylinders);
  new_cones_.reserve(c.cones);
}

GestaltCapacity GestaltTree::Used() const {
  GestaltCapacity c;
  c.grouping = grouper_.Used();
  c.closures = closures().Size();
  c.closure_steps = closures().StepCount();
  c.closure_lines = 0;
  for (uint32_t k = 0; k < closures().Size(); ++k) {
    c.closure_lines = std::max(c.closure_lines, closures().size(ClosureId(k)));
  }
  c.closure_heap = closures_.peak_heap();
  c.rectangles = rectangles().Size();
  c.rectangle_keys = rectangles_.keys();
  c.flaps = flaps().Size();
  c.cubes = cubes().Size();
  c.cube_keys = cubes_.keys();
  c.cube_candidates = cubes_.candidates();
  c.cylinders = cylinders().Size();
  c.cylinder_keys = cylinders_.keys();
  c.rim_arcs = cylinders_.rim_arcs();
  c.cones = cones().Size();
  return c;
}

const char* GestaltTypeName(GestaltType t) {
  switch (t) {
    case GestaltType::kCollinearity:
      return "collinear";
    case GestaltType::kLJunction:
      return "L";
    case GestaltType::kTJunction:
      return "T";
    case GestaltType::kClosure:
      return "closure";
    case GestaltType::kRectangle:
      return "rectangle";
    case GestaltType::kFlap:
      return "flap";
    case GestaltType::kCube:
      return "cube";
    case GestaltType::kEJunction:
      return "E";
    case GestaltType::kApex:
      return "apex";
    case GestaltType::kCylinder:
      return "cylinder";
    case GestaltType::kCone:
      return "cone";
  }
  return "?";
}

const LineGroupingSummary& GestaltTree::Run(const Budget& budget, const GestaltObserver& observer) {
  const JunctionObserver chain = [&](const JunctionEvent& e) {
    Propagate(e, observer);
    if (!observer) return;
    GestaltType type = GestaltType::kCollinearity;
    switch (e.type) {
      case JunctionType::kCollinearity:
        break;
      case JunctionType::kL:
        type = GestaltType::kLJunction;
        break;
      case JunctionType::kT:
        type = GestaltType::kTJunction;
        break;
      case JunctionType::kE:
        type = GestaltType::kEJunction;
        break;
      case JunctionType::kApex:
        type = GestaltType::kApex;
        break;
    }
    observer({type, e.id});
  };
  // Claims across classes are made after growth; during it no cylinder is claimed, so that
  // the cylinders' own masking does not depend on an earlier Run's claims.
  CylinderStore& cylinders = cylinders_.mutable_cylinders();
  for (uint32_t k = 0; k < cylinders.Size(); ++k) {
    cylinders.set_claimed_by_cube(CylinderId(k), CylinderId::kInvalid);
  }
  Budget loop_budget = budget;
  if (!silhouettes_done_) {
    // Ways 3 and 4 of cylinders need the ellipses and arcs alone: formed before the first
    // growth step. Their time is the budget's too (1-3 ms on textured clutter frames, with
    // hundreds of cap candidates and arcs): the loop gets what is left.
    const auto start = std::chrono::steady_clock::now();
    silhouettes_done_ = true;
    cylinders_.OnEllipses(grouper_, arcs_, new_cylinders_);
    if (observer) {
      for (const CylinderId id : new_cylinders_) observer({GestaltType::kCylinder, id.value});
    }
    if (loop_budget.ms >= 0) {
      const double spent =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      loop_budget.ms = std::max(0.0, loop_budget.ms - spent);
    }
  }
  const LineGroupingSummary& s = grouper_.Run(loop_budget, chain);
  // Line-ownership masking of the closures found so far (reference 5).
  closures_.mutable_closures().Mask(grouper_.lines().Size());
  // Across classes: the weakest cubes on a cylinder's place are that cylinder, and a cylinder
  // on a cap candidate on a cube's place is that cube.
  weak_cylinders_.resize(cylinders.Size());
  for (uint32_t k = 0; k < cylinders.Size(); ++k) {
    bool weak = false;
    for (int cap = 0; cap < 2; ++cap) {
      const uint32_t e = cylinders.ellipse(CylinderId(k), cap);
      weak = weak || (e != CylinderId::kInvalid && grouper_.ellipse_cap_only(e));
    }
    weak_cylinders_[k] = weak ? 1 : 0;
  }
  ClaimByCylinders(cubes_.mutable_cubes(), cylinders, weak_cylinders_,
                   cubes_.options().cylinder_overlap, cubes_.options().weak_cubes_claim);
  return s;
}

void GestaltTree::Propagate(const JunctionEvent& e, const GestaltObserver& observer) {
  if (e.type == JunctionType::kT) return;
  // Reports what a former just appended to `ids`.
  auto report = [&](GestaltType type, const auto& ids) {
    if (!observer) return;
    for (const auto id : ids) observer({type, id.value});
  };
  if (e.type == JunctionType::kE) {
    cylinders_.OnEJunction(grouper_, EJunctionId(e.id), new_cylinders_);
    report(GestaltType::kCylinder, new_cylinders_);
    cones_.OnEJunction(grouper_, EJunctionId(e.id), new_cones_);
    report(GestaltType::kCone, new_cones_);
    return;
  }
  if (e.type == JunctionType::kApex || e.type == JunctionType::kL) {
    const auto tip = [&](const auto& store, auto id) {
      cones_.OnTip(grouper_, Vec2{store.x(id), store.y(id)}, store.line(id, 0).value,
                   store.end(id, 0), store.line(id, 1).value, store.end(id, 1), new_cones_);
      report(GestaltType::kCone, new_cones_);
    };
    if (e.type == JunctionType::kApex) {
      tip(grouper_.apexes(), ApexId(e.id));
      return;
    }
    tip(grouper_.l_junctions(), LJunctionId(e.id));
  }
  if (e.type == JunctionType::kCollinearity) {
    cylinders_.OnCollinearity(grouper_, CollinearityId(e.id), new_cylinders_);
    report(GestaltType::kCylinder, new_cylinders_);
  }
  if (e.type == JunctionType::kL) {
    cubes_.OnLJunction(grouper_, flaps(), e.id, new_cubes_);
    report(GestaltType::kCube, new_cubes_);
  }
  closures_.OnJunction(grouper_, e.type, e.id, new_closures_);
  report(GestaltType::kClosure, new_closures_);
  for (const ClosureId c : new_closures_) {
    cubes_.OnClosure(grouper_, closures(), c, new_cubes_);
    report(GestaltType::kCube, new_cubes_);
    rectangles_.OnClosure(grouper_, closures(), c, new_rectangles_);
    report(GestaltType::kRectangle, new_rectangles_);
    for (const RectangleId r : new_rectangles_) {
      flaps_.OnRectangle(closures(), rectangles(), r, new_flaps_);
      report(GestaltType::kFlap, new_flaps_);
      for (const FlapId f : new_flaps_) {
        cubes_.OnFlap(grouper_, rectangles(), flaps(), f, new_cubes_);
        report(GestaltType::kCube, new_cubes_);
      }
    }
  }
}

Status GestaltOptions::Validate() const {
  if (Status s = lines.Validate(); !s.ok()) return s;
  if (closures.max_paths < 1) return InvalidArgument("closures.max_paths must be >= 1");
  if (closures.max_settled < 1) return InvalidArgument("closures.max_settled must be >= 1");
  if (!(closures.max_cost > 0)) return InvalidArgument("closures.max_cost must be > 0");
  if (!(rectangles.min_support >= 0 && rectangles.min_support <= 10)) {
    return InvalidArgument("rectangles.min_support must be in [0, 10]");
  }
  if (!(rectangles.crossing_min_cover >= 0 && rectangles.crossing_min_cover <= 1)) {
    return InvalidArgument("rectangles.crossing_min_cover must be in [0, 1]");
  }
  if (!(rectangles.crossing_margin >= 0 && rectangles.crossing_margin <= 0.5)) {
    return InvalidArgument("rectangles.crossing_margin must be in [0, 0.5]");
  }
  if (!(rectangles.max_side_angle > 0)) {
    return InvalidArgument("rectangles.max_side_angle must be > 0");
  }
  if (!(flaps.min_bend >= 0)) return InvalidArgument("flaps.min_bend must be >= 0");
  if (!(cubes.min_edge_step >= 0 && cubes.min_edge_step <= 1)) {
    return InvalidArgument("cubes.min_edge_step must be in [0, 1]");
  }
  if (Status s = cylinders.Validate(); !s.ok()) return s;
  if (Status s = cones.Validate(); !s.ok()) return s;
  if (Status s = verdicts.Validate(); !s.ok()) return s;
  return Status::Ok();
}

GestaltCounts GestaltTree::counts() const {
  return {closures().Size(),  rectangles().Size(), flaps().Size(),      cubes().Size(),
          cylinders().Size(), cones().Size(),      closures_.searches()};
}

}  // namespace gestalt
