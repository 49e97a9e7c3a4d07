#include "tools/result_writer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <type_traits>

#include "engine/ext_ellipses.h"
#include "pipeline/media.h"

namespace gestalt {
namespace {

// Coordinates are written with 2 decimals (0.01 px is far below the detectors' accuracy).
double Round2(double v) { return std::round(v * 100.0) / 100.0; }

// PNGs are written by the media module (OpenCV imgcodecs, loaded on the first overlay).
Status WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  MediaApi* media = nullptr;
  if (Status s = LoadMedia(media); !s.ok()) return s;
  return media->WriteImage(path, image);
}

}  // namespace

std::vector<Segment2> SegmentsOf(const LineStore& lines) {
  std::vector<Segment2> out;
  out.reserve(lines.Size());
  for (uint32_t i = 0; i < lines.Size(); ++i) {
    const LineId id(i);
    out.push_back({lines.x1(id), lines.y1(id), lines.x2(id), lines.y2(id)});
  }
  return out;
}

nlohmann::json SummaryJson(const LowLevelSummary& s) {
  return {{"maxima", s.maxima},
          {"edgels", s.edgels},
          {"edge_segments", s.segments},
          {"lines", s.lines},
          {"arcs", s.arcs},
          {"arc_junctions", s.ellipses.arc_junctions},
          {"arc_groups", s.ellipses.groups},
          {"ellipse_candidates", s.ellipses.candidates},
          {"ellipse_strips", s.ellipses.strips},
          {"ellipses", s.ellipses.ellipses},
          {"edgel_noise_px", s.edgel_noise_px},
          {"threshold_high", s.thresholds.high},
          {"threshold_low", s.thresholds.low},
          {"p_e", s.p_e},
          {"p_ee", s.p_ee}};
}

nlohmann::json SummaryJson(const LineGroupingSummary& s) {
  return {{"stop", StopReasonName(s.stop)},
          {"cycles", s.cycles},
          {"idle_cycles", s.idle_cycles},
          {"steps", s.steps},
          {"intersections", s.intersections},
          {"collinearities", s.collinearities},
          {"l_junctions", s.l_junctions},
          {"t_junctions", s.t_junctions},
          {"lines", s.lines},
          {"splits", s.splits},
          {"search_lines", s.search_lines},
          {"growable_search_lines", s.growable},
          {"index_bytes", s.index_bytes},
          {"grouping_ms", std::round(s.elapsed_ms * 1000.0) / 1000.0}};
}

nlohmann::json JunctionsJson(const LineGrouper& g) {
  nlohmann::json out = nlohmann::json::array();
  const LineStore& lines = g.lines();
  const auto point = [](float x, float y) { return nlohmann::json::array({Round2(x), Round2(y)}); };
  const auto& c = g.collinearities();
  for (uint32_t i = 0; i < c.Size(); ++i) {
    const CollinearityId id(i);
    out.push_back({{"type", "collinear"},
                   {"point", point(c.x(id), c.y(id))},
                   {"lines", {c.line(id, 0).value, c.line(id, 1).value}},
                   {"gap", Round2(c.gap(id))},
                   {"acc", c.acc(id)},
                   {"sig", c.sig(id)}});
  }
  const auto& l = g.l_junctions();
  for (uint32_t i = 0; i < l.Size(); ++i) {
    const LJunctionId id(i);
    nlohmann::json arms = nlohmann::json::array();
    for (int k = 0; k < 2; ++k) {
      const LineId line = l.line(id, k);
      // From the corner into the arm: away from the end at the junction.
      double dx = lines.x2(line) - lines.x1(line), dy = lines.y2(line) - lines.y1(line);
      const double len = std::max(1e-9, std::hypot(dx, dy));
      const double sign = l.end(id, k) == 0 ? 1.0 : -1.0;
      dx *= sign / len;
      dy *= sign / len;
      arms.push_back({std::round(dx * 1e4) / 1e4, std::round(dy * 1e4) / 1e4});
    }
    out.push_back({{"type", "L"},
                   {"point", point(l.x(id), l.y(id))},
                   {"lines", {l.line(id, 0).value, l.line(id, 1).value}},
                   {"arms", std::move(arms)},
                   {"acc", l.acc(id)},
                   {"sig", l.sig(id)}});
  }
  const auto& t = g.t_junctions();
  for (uint32_t i = 0; i < t.Size(); ++i) {
    const TJunctionId id(i);
    out.push_back({{"type", "T"},
                   {"point", point(t.x(id), t.y(id))},
                   {"lines", {t.line(id, 0).value, t.line(id, 1).value, t.line(id, 2).value}},
                   {"gap", Round2(t.gap(id))},
                   {"acc", t.acc(id)},
                   {"sig", t.sig(id)}});
  }
  return out;
}

nlohmann::json ResultJson(const ResultHeader& header, const std::vector<Segment2>& lines,
                          const nlohmann::json& summary) {
  nlohmann::json line_array = nlohmann::json::array();
  for (const Segment2& l : lines) {
    line_array.push_back({Round2(l.x1), Round2(l.y1), Round2(l.x2), Round2(l.y2)});
  }
  nlohmann::json doc;
  doc["image"] = header.image;
  doc["width"] = header.width;
  doc["height"] = header.height;
  doc["budget_ms"] = header.budget_ms ? nlohmann::json(*header.budget_ms) : nlohmann::json();
  doc["elapsed_ms"] = std::round(header.elapsed_ms * 1000.0) / 1000.0;
  doc["shapes"] = nlohmann::json::array();
  doc["gestalts"] = {{"lines", std::move(line_array)}};
  doc["summary"] = summary;
  return doc;
}

namespace {
nlohmann::json PointJson(Vec2 p) { return nlohmann::json::array({Round2(p.x), Round2(p.y)}); }
nlohmann::json PointsJson(const std::vector<Vec2>& ps) {
  nlohmann::json a = nlohmann::json::array();
  for (const Vec2& p : ps) a.push_back(PointJson(p));
  return a;
}
// A typed id as a number, or null when invalid (masked_by, claimed_by_*).
template <typename Id>
nlohmann::json IdOrNullJson(Id id) {
  return id.valid() ? nlohmann::json(id.value) : nlohmann::json();
}
nlohmann::json CubePartsJson(const CubeStore& cubes, CubeId id) {
  nlohmann::json flaps = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) {
    if (cubes.flap(id, k) != CubeId::kInvalid) flaps.push_back(cubes.flap(id, k));
  }
  nlohmann::json parts = {{"flaps", std::move(flaps)}};
  const uint32_t l = cubes.closing_l_junction(id);
  parts["closing_l_junction"] = l != CubeId::kInvalid ? nlohmann::json(l) : nlohmann::json();
  return parts;
}
}  // namespace

static const char* CubeKindName(CubeKind k) {
  switch (k) {
    case CubeKind::kThreeFlaps:
      return "three_flaps";
    case CubeKind::kClosedFlap:
      return "closed_flap";
    case CubeKind::kTwoFaces:
      return "two_faces";
    case CubeKind::kSilhouette:
      return "silhouette";
  }
  return "?";
}

namespace {
// Ids of the unmasked hypotheses of a store, strongest first (ties: the older first), at most
// `max` of them.
template <typename Store, typename Id>
std::vector<uint32_t> UnmaskedBySig(const Store& store, std::size_t max);
}  // namespace

nlohmann::json ShapesJson(const GestaltTree& tree) {
  nlohmann::json out = nlohmann::json::array();
  const CubeStore& cubes = tree.cubes();
  std::vector<uint32_t> order;
  for (uint32_t i = 0; i < cubes.Size(); ++i) {
    if (!cubes.masked(CubeId(i))) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return cubes.sig(CubeId(a)) != cubes.sig(CubeId(b))
               ? cubes.sig(CubeId(a)) > cubes.sig(CubeId(b))
               : a < b;
  });
  for (uint32_t i : order) {
    const CubeId id(i);
    const auto& v = cubes.geometry(id).v;
    out.push_back({{"type", "cube"},
                   {"score", cubes.sig(id)},
                   {"outline", PointsJson(cubes.Outline(id))},
                   {"vertices", PointsJson({v.begin(), v.begin() + 7})},
                   {"hidden_vertex", PointJson(v[7])},
                   {"kind", CubeKindName(cubes.kind(id))},
                   {"cube_id", i},
                   {"parts", CubePartsJson(cubes, id)}});
  }
  const LineGrouper& g = tree.grouper();
  // Side lines as ids of gestalts.lines (the pieces at the attached ends), caps and bases as
  // ids of gestalts.ellipses (the grouper registers the unmasked ellipses in that order).
  const auto piece = [&](uint32_t original) -> nlohmann::json {
    if (original == CylinderId::kInvalid) return nullptr;
    return g.PieceAt(original, 0);
  };
  const auto ellipse_json = [](uint32_t e) -> nlohmann::json {
    if (e == CylinderId::kInvalid) return nullptr;
    return e;
  };
  const auto& arc_json = ellipse_json;  // rim arcs (way 4) as ids of gestalts.arcs
  const CylinderStore& cyl = tree.cylinders();
  for (uint32_t i : UnmaskedBySig<CylinderStore, CylinderId>(cyl, cyl.Size())) {
    const CylinderId id(i);
    out.push_back(
        {{"type", "cylinder"},
         {"score", cyl.sig(id)},
         {"outline", PointsJson(cyl.Outline(id))},
         {"kind", CylinderKindName(cyl.kind(id))},
         {"cylinder_id", i},
         {"parts",
          {{"ellipses", {ellipse_json(cyl.ellipse(id, 0)), ellipse_json(cyl.ellipse(id, 1))}},
           {"sides", {piece(cyl.side(id, 0)), piece(cyl.side(id, 1))}},
           {"arcs", {arc_json(cyl.arc(id, 0)), arc_json(cyl.arc(id, 1))}}}}});
  }
  const ConeStore& cones = tree.cones();
  for (uint32_t i : UnmaskedBySig<ConeStore, ConeId>(cones, cones.Size())) {
    const ConeId id(i);
    out.push_back(
        {{"type", "cone"},
         {"score", cones.sig(id)},
         {"outline", PointsJson(cones.Outline(id))},
         {"apex", PointJson(cones.apex(id))},
         {"kind", cones.kind(id) == ConeKind::kEllipseBase ? "ellipse_base" : "drawn_base"},
         {"cone_id", i},
         {"parts",
          {{"ellipse", ellipse_json(cones.ellipse(id))},
           {"sides", {piece(cones.side(id, 0)), piece(cones.side(id, 1))}}}}});
  }
  return out;
}

namespace {
nlohmann::json EllipseJson(const Ellipse& e) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  return {Round2(e.cx), Round2(e.cy), Round2(e.a), Round2(e.b), Round2(e.angle * kDeg)};
}

void AddCurvedGestaltsJson(const GestaltTree& tree, nlohmann::json& gestalts) {
  const LineGrouper& g = tree.grouper();
  const EJunctionStore& ej = g.e_junctions();
  nlohmann::json ejs = nlohmann::json::array();
  for (uint32_t i = 0; i < ej.Size(); ++i) {
    const EJunctionId id(i);
    ejs.push_back({{"point", PointJson({ej.x(id), ej.y(id)})},
                   {"line", g.PieceAt(ej.line(id), ej.end(id))},
                   {"line_end", ej.end(id) == 0 ? "start" : "end"},
                   {"ellipse", ej.ellipse(id)},
                   {"vertex", ej.vertex(id) == 0 ? "left" : "right"},
                   {"gap", {Round2(ej.gap_line(id)), Round2(ej.gap_axis(id))}}});
  }
  // Extended ellipses (reference 9.1): per ellipse with E-junctions, its E-junctions and the
  // far end of each attached line's collinearity chain.
  nlohmann::json ext = nlohmann::json::array();
  for (uint32_t e = 0; e < g.ellipse_count(); ++e) {
    nlohmann::json attached = nlohmann::json::array();
    for (EJunctionId j = ej.first_of_ellipse(e); j.valid(); j = ej.next_of_ellipse(j)) {
      const ChainEnd far = ChainFar(g, ej.line(j), ej.end(j));
      attached.push_back({{"e_junction", j.value},
                          {"chain_lines", far.lines},
                          {"far_point", PointJson(far.point)}});
    }
    if (attached.empty()) continue;
    ext.push_back({{"ellipse", e}, {"attached", std::move(attached)}});
  }
  const ApexStore& ap = g.apexes();
  nlohmann::json aps = nlohmann::json::array();
  for (uint32_t i = 0; i < ap.Size(); ++i) {
    const ApexId id(i);
    aps.push_back({{"point", PointJson({ap.x(id), ap.y(id)})},
                   {"lines", {ap.line(id, 0).value, ap.line(id, 1).value}},
                   {"gap", Round2(ap.gap(id))}});
  }
  const CylinderStore& cyl = tree.cylinders();
  nlohmann::json cs = nlohmann::json::array();
  for (uint32_t i = 0; i < cyl.Size(); ++i) {
    const CylinderId id(i);
    cs.push_back({{"kind", CylinderKindName(cyl.kind(id))},
                  {"caps", {EllipseJson(cyl.cap(id, 0)), EllipseJson(cyl.cap(id, 1))}},
                  {"geometry", Round2(cyl.geometry(id))},
                  {"far_support", Round2(cyl.far_support(id))},
                  {"interior_edges", Round2(cyl.interior(id))},
                  {"polarity", Round2(cyl.polarity(id))},
                  {"shading", Round2(cyl.shading(id))},
                  {"body_edges", Round2(cyl.body_edges(id))},
                  {"sig", cyl.sig(id)},
                  {"masked_by", IdOrNullJson(cyl.masked_by(id))},
                  {"claimed_by_cube", IdOrNullJson(CubeId(cyl.claimed_by_cube(id)))}});
  }
  const ConeStore& cones = tree.cones();
  nlohmann::json cn = nlohmann::json::array();
  for (uint32_t i = 0; i < cones.Size(); ++i) {
    const ConeId id(i);
    cn.push_back(
        {{"kind", cones.kind(id) == ConeKind::kEllipseBase ? "ellipse_base" : "drawn_base"},
         {"apex", PointJson(cones.apex(id))},
         {"base", EllipseJson(cones.base(id))},
         {"base_support", Round2(cones.base_support(id))},
         {"asymmetry", Round2(cones.asymmetry(id))},
         {"polarity", Round2(cones.polarity(id))},
         {"sig", cones.sig(id)},
         {"masked_by", IdOrNullJson(cones.masked_by(id))}});
  }
  gestalts["e_junctions"] = std::move(ejs);
  gestalts["ext_ellipses"] = std::move(ext);
  gestalts["apexes"] = std::move(aps);
  gestalts["cylinders"] = std::move(cs);
  gestalts["cones"] = std::move(cn);
}
}  // namespace

void AddGestaltsJson(const GestaltTree& tree, nlohmann::json& gestalts) {
  const ClosureStore& closures = tree.closures();
  nlohmann::json cl = nlohmann::json::array();
  for (uint32_t i = 0; i < closures.Size(); ++i) {
    const ClosureId id(i);
    nlohmann::json vertices = nlohmann::json::array(), lines = nlohmann::json::array(),
                   junctions = nlohmann::json::array();
    for (uint32_t k = 0; k < closures.size(id); ++k) {
      const ClosureStep& s = closures.step(id, k);
      vertices.push_back(PointJson({s.x, s.y}));
      lines.push_back(s.line);
      junctions.push_back({{"type", JunctionTypeName(s.junction_type)}, {"id", s.junction}});
    }
    cl.push_back({{"vertices", std::move(vertices)},
                  {"lines", std::move(lines)},
                  {"junctions", std::move(junctions)},
                  {"sig", closures.sig(id)},
                  {"masked_by", IdOrNullJson(closures.masked_by(id))}});
  }
  const RectangleStore& rects = tree.rectangles();
  nlohmann::json rs = nlohmann::json::array();
  for (uint32_t i = 0; i < rects.Size(); ++i) {
    const RectangleId id(i);
    const auto& c = rects.corners(id);
    rs.push_back({{"vertices", PointsJson({c.begin(), c.end()})},
                  {"closure", rects.closure(id).value},
                  {"l_junctions",
                   {rects.l_junction(id, 0), rects.l_junction(id, 1), rects.l_junction(id, 2),
                    rects.l_junction(id, 3)}},
                  {"parallelity", rects.parallelity(id)},
                  {"support", rects.support(id)},
                  {"sig", rects.sig(id)},
                  {"crossed", rects.crossed(id)},
                  {"masked_by", IdOrNullJson(rects.masked_by(id))}});
  }
  const FlapStore& flaps = tree.flaps();
  nlohmann::json fs = nlohmann::json::array();
  for (uint32_t i = 0; i < flaps.Size(); ++i) {
    const FlapId id(i);
    const FlapGeometry& g = flaps.geometry(id);
    fs.push_back({{"vertices", PointsJson({g.inner[0], g.inner[1], g.outer[0][0], g.outer[0][1],
                                           g.outer[1][0], g.outer[1][1]})},
                  {"rectangles", {flaps.rectangle(id, 0).value, flaps.rectangle(id, 1).value}},
                  {"mean_gap", Round2(flaps.mean_gap(id))},
                  {"sig", flaps.sig(id)},
                  {"masked_by", IdOrNullJson(flaps.masked_by(id))}});
  }
  const CubeStore& cubes = tree.cubes();
  nlohmann::json cs = nlohmann::json::array();
  for (uint32_t i = 0; i < cubes.Size(); ++i) {
    const CubeId id(i);
    const auto& v = cubes.geometry(id).v;
    nlohmann::json c = {{"kind", CubeKindName(cubes.kind(id))},
                        {"vertices", PointsJson({v.begin(), v.begin() + 7})},
                        {"hidden_vertex", PointJson(v[7])},
                        {"parts", CubePartsJson(cubes, id)},
                        {"parallelity", Round2(cubes.parallelity(id))},
                        {"ratio", Round2(cubes.ratio(id))},
                        {"valid", cubes.valid(id)},
                        {"sig", cubes.sig(id)},
                        {"masked_by", IdOrNullJson(cubes.masked_by(id))},
                        {"claimed_by_cylinder", IdOrNullJson(CylinderId(cubes.claimed_by(id)))}};
    if (cubes.edge_step(id) >= 0) c["edge_step"] = Round2(cubes.edge_step(id));
    if (cubes.front_shading(id) >= 0) c["front_shading"] = Round2(cubes.front_shading(id));
    if (cubes.kind(id) == CubeKind::kTwoFaces) c["fold_runs_on"] = cubes.fold_runs_on(id);
    cs.push_back(std::move(c));
  }
  gestalts["closures"] = std::move(cl);
  gestalts["rectangles"] = std::move(rs);
  gestalts["flaps"] = std::move(fs);
  gestalts["cubes"] = std::move(cs);
  AddCurvedGestaltsJson(tree, gestalts);
}

void ToInputPixels(nlohmann::json& doc, double sx, double sy) {
  const double s = (sx + sy) / 2;
  const auto x = [&](nlohmann::json& v) { v = Round2((v.get<double>() + 0.5) / sx - 0.5); };
  const auto y = [&](nlohmann::json& v) { v = Round2((v.get<double>() + 0.5) / sy - 0.5); };
  const auto length = [&](nlohmann::json& v) {
    if (v.is_number()) v = Round2(v.get<double>() / s);
  };
  const auto point = [&](nlohmann::json& p) {
    if (!p.is_array() || p.size() < 2) return;
    x(p[0]);
    y(p[1]);
  };
  const auto points = [&](nlohmann::json& ps) {
    if (!ps.is_array()) return;
    for (auto& p : ps) point(p);
  };
  // [cx, cy, a, b, angle] (ellipses) and [cx, cy, r, start, span] (arcs): a centre, then one or
  // two lengths.
  const auto conic = [&](nlohmann::json& e, int lengths) {
    if (!e.is_array() || e.size() < static_cast<std::size_t>(2 + lengths)) return;
    point(e);
    for (int k = 0; k < lengths; ++k) length(e[2 + k]);
  };
  const auto each = [](nlohmann::json& parent, const char* key, const auto& fn) {
    if (!parent.is_object() || !parent.contains(key) || !parent[key].is_array()) return;
    for (auto& item : parent[key]) fn(item);
  };
  const auto field = [](nlohmann::json& obj, const char* key, const auto& fn) {
    if (obj.is_object() && obj.contains(key) && !obj[key].is_null()) fn(obj[key]);
  };
  each(doc, "shapes", [&](nlohmann::json& sh) {
    field(sh, "outline", points);
    field(sh, "vertices", points);
    field(sh, "hidden_vertex", point);
    field(sh, "apex", point);
  });
  if (!doc.contains("gestalts")) return;
  nlohmann::json& g = doc["gestalts"];
  each(g, "lines", [&](nlohmann::json& l) {
    if (!l.is_array() || l.size() < 4) return;
    x(l[0]);
    y(l[1]);
    x(l[2]);
    y(l[3]);
  });
  const auto point_and_gap = [&](nlohmann::json& j) {
    field(j, "point", point);
    field(j, "gap", [&](nlohmann::json& gap) {
      if (gap.is_array()) {
        for (auto& v : gap) length(v);
      } else {
        length(gap);
      }
    });
  };
  each(g, "junctions", point_and_gap);
  each(g, "apexes", point_and_gap);
  each(g, "e_junctions", point_and_gap);
  each(g, "arcs", [&](nlohmann::json& a) { conic(a, 1); });
  for (const char* key : {"ellipses", "stage_ellipses", "cap_ellipses"}) {
    each(g, key, [&](nlohmann::json& e) { conic(e, 2); });
  }
  for (const char* key : {"closures", "rectangles", "flaps", "cubes"}) {
    each(g, key, [&](nlohmann::json& h) {
      field(h, "vertices", points);
      field(h, "hidden_vertex", point);
      field(h, "mean_gap", length);
    });
  }
  each(g, "cylinders",
       [&](nlohmann::json& c) { each(c, "caps", [&](nlohmann::json& e) { conic(e, 2); }); });
  each(g, "cones", [&](nlohmann::json& c) {
    field(c, "apex", point);
    field(c, "base", [&](nlohmann::json& e) { conic(e, 2); });
  });
  each(g, "ext_ellipses", [&](nlohmann::json& e) {
    each(e, "attached", [&](nlohmann::json& a) { field(a, "far_point", point); });
  });
}

Status WriteJson(const std::filesystem::path& path, const nlohmann::json& doc) {
  std::ofstream out(path);
  if (!out) return NotFound("cannot write " + path.string());
  out << doc.dump() << '\n';
  out.close();
  if (!out) return DataLoss("error while writing " + path.string());
  return Status::Ok();
}

namespace {
// Sub-pixel drawing: cv::line takes fixed-point coordinates with `shift` fractional bits.
constexpr int kShift = 4;
cv::Point Fixed(double x, double y) {
  constexpr double kScale = 1 << kShift;
  return cv::Point(static_cast<int>(std::lround(x * kScale)),
                   static_cast<int>(std::lround(y * kScale)));
}
cv::Point Fixed(Vec2 p) { return Fixed(p.x, p.y); }

void DrawPolygon(cv::Mat& bgr, const std::vector<Vec2>& poly, cv::Scalar colour, int thickness) {
  std::vector<cv::Point> pts;
  for (const Vec2& p : poly) pts.push_back(Fixed(p));
  cv::polylines(bgr, pts, true, colour, thickness, cv::LINE_AA, kShift);
}

void Label(cv::Mat& bgr, const std::string& text) {
  cv::putText(bgr, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  cv::putText(bgr, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

// Colours cycled over hypotheses so that neighbours can be told apart.
cv::Scalar Palette(uint32_t i) {
  static const cv::Scalar kColours[] = {{60, 220, 255}, {255, 160, 60}, {120, 255, 120},
                                        {255, 90, 200}, {80, 160, 255}, {240, 240, 90}};
  return kColours[i % 6];
}

template <typename Store, typename Id>
std::vector<uint32_t> UnmaskedBySig(const Store& store, std::size_t max) {
  std::vector<uint32_t> order;
  for (uint32_t i = 0; i < store.Size(); ++i) {
    // masked() where the store has it: a cylinder claimed by a cube is masked too.
    bool masked;
    if constexpr (requires { store.masked(Id(i)); }) {
      masked = store.masked(Id(i));
    } else {
      masked = store.masked_by(Id(i)).valid();
    }
    if (!masked) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return store.sig(Id(a)) > store.sig(Id(b)); });
  if (order.size() > max) order.resize(max);
  return order;
}
}  // namespace

Status WriteOverlay(const std::filesystem::path& path, const cv::Mat& image,
                    const std::vector<Segment2>& lines, const LineGrouper* grouper,
                    const OverlayLayers& layers) {
  cv::Mat bgr;
  if (Status s = DrawBase(image, lines, grouper, layers, bgr); !s.ok()) return s;
  return WritePng(path, bgr);
}

namespace {
constexpr double kDegrees = 180.0 / 3.14159265358979323846;

void DrawEllipse(cv::Mat& bgr, const Ellipse& e, cv::Scalar colour, int thickness) {
  // cv::ellipse takes integer-degree angles only through its double overload; fixed point for
  // the centre and axes.
  cv::ellipse(bgr, Fixed(e.cx, e.cy),
              cv::Size(static_cast<int>(std::lround(e.a * (1 << kShift))),
                       static_cast<int>(std::lround(e.b * (1 << kShift)))),
              e.angle * kDegrees, 0, 360, colour, thickness, cv::LINE_AA, kShift);
}

void DrawArcs(cv::Mat& bgr, const ArcStore& arcs) {
  for (uint32_t i = 0; i < arcs.Size(); ++i) {
    const ArcGeometry& g = arcs.geometry(ArcId(i));
    const double r = g.r * (1 << kShift);
    cv::ellipse(bgr, Fixed(g.cx, g.cy),
                cv::Size(static_cast<int>(std::lround(r)), static_cast<int>(std::lround(r))), 0,
                g.start_angle * kDegrees, (g.start_angle + g.span) * kDegrees, Palette(i), 1,
                cv::LINE_AA, kShift);
  }
}
}  // namespace

void AddCurvesJson(const LowLevelFrame& low_level, nlohmann::json& gestalts,
                   const EllipseVerdicts* verdicts) {
  nlohmann::json arcs = nlohmann::json::array();
  const ArcStore& as = low_level.arcs();
  for (uint32_t i = 0; i < as.Size(); ++i) {
    const ArcGeometry& g = as.geometry(ArcId(i));
    arcs.push_back({Round2(g.cx), Round2(g.cy), Round2(g.r), Round2(g.start_angle * kDegrees),
                    Round2(g.span * kDegrees)});
  }
  // The stage's reported ellipses, then the cap candidates: the grouper registers the unmasked
  // ones in this order, so an ellipse id i of the cylinders and E-junctions is
  // stage_ellipses[i], or cap_ellipses[i - stage_ellipses.size()].
  nlohmann::json stage = nlohmann::json::array();
  nlohmann::json caps = nlohmann::json::array();
  std::vector<EllipseId> registered;
  const EllipseStore& es = low_level.ellipses();
  for (uint32_t i = 0; i < es.Size(); ++i) {
    const EllipseId id(i);
    if (es.masked_by(id).valid()) continue;
    (es.cap_only(id) ? caps : stage).push_back(EllipseJson(es.ellipse(id)));
    registered.push_back(id);
  }
  // gestalts.ellipses: what the frame reports after the cylinders' verdicts (the stage's
  // ellipses without their silhouettes, then the confirmed caps), with their ids.
  const bool judged = verdicts != nullptr && verdicts->verdict.size() == registered.size();
  nlohmann::json ellipses = nlohmann::json::array();
  nlohmann::json ids = nlohmann::json::array();
  nlohmann::json changes = nlohmann::json::array();
  for (uint32_t e = 0; e < registered.size(); ++e) {
    const EllipseVerdict v =
        judged ? verdicts->verdict[e]
               : (e < stage.size() ? EllipseVerdict::kReported : EllipseVerdict::kCandidate);
    if (IsReported(v)) {
      ellipses.push_back(EllipseJson(es.ellipse(registered[e])));
      ids.push_back(e);
    }
    // What the stage alone would say: its ellipses reported, the cap candidates not.
    const EllipseVerdict stage_says =
        e < stage.size() ? EllipseVerdict::kReported : EllipseVerdict::kCandidate;
    if (v != stage_says) {
      nlohmann::json change = {{"id", e},
                               {"verdict", EllipseVerdictName(v)},
                               {"cylinder", IdOrNullJson(verdicts->by[e])}};
      if (v == EllipseVerdict::kShaded) change["interior_shading"] = Round2(verdicts->shading[e]);
      if (v == EllipseVerdict::kDuplicate) change["duplicate_of"] = verdicts->duplicate_of[e];
      if (v == EllipseVerdict::kConfirmedCap) change["support"] = Round2(es.support(registered[e]));
      changes.push_back(std::move(change));
    }
  }
  gestalts["arcs"] = std::move(arcs);
  gestalts["ellipses"] = std::move(ellipses);
  gestalts["ellipse_ids"] = std::move(ids);
  gestalts["ellipse_verdicts"] = std::move(changes);
  gestalts["stage_ellipses"] = std::move(stage);
  gestalts["cap_ellipses"] = std::move(caps);
}

Status DrawOverlayPanels(const cv::Mat& image, const GestaltTree& tree, const OverlayLayers& layers,
                         cv::Mat& all, const LowLevelFrame* low_level,
                         const EllipseVerdicts* verdicts) {
  const LineGrouper& g = tree.grouper();
  const std::vector<Segment2> lines = SegmentsOf(g.lines());
  cv::Mat first, plain;
  if (Status s = DrawBase(image, lines, &g, layers, first); !s.ok()) return s;
  if (Status s = DrawBase(image, lines, nullptr, OverlayLayers{false, false, false}, plain);
      !s.ok()) {
    return s;
  }
  if (low_level != nullptr) DrawArcs(first, low_level->arcs());
  Label(first, low_level != nullptr ? "lines, junctions, search lines, arcs"
                                    : "lines, junctions, search lines");
  // Closures: the 60 strongest unmasked (a busy scene has hundreds).
  constexpr std::size_t kMaxClosures = 60;
  cv::Mat closures = plain.clone();
  const ClosureStore& cl = tree.closures();
  const auto closure_order = UnmaskedBySig<ClosureStore, ClosureId>(cl, kMaxClosures);
  for (uint32_t i : closure_order) {
    std::vector<Vec2> poly;
    for (uint32_t k = 0; k < cl.size(ClosureId(i)); ++k) {
      poly.push_back({cl.step(ClosureId(i), k).x, cl.step(ClosureId(i), k).y});
    }
    DrawPolygon(closures, poly, Palette(i), 1);
  }
  Label(closures, "closures (" + std::to_string(cl.Size()) + ", strongest unmasked)");
  cv::Mat rects = plain.clone();
  const RectangleStore& rs = tree.rectangles();
  for (uint32_t i : UnmaskedBySig<RectangleStore, RectangleId>(rs, 200)) {
    const auto& c = rs.corners(RectangleId(i));
    DrawPolygon(rects, {c.begin(), c.end()}, Palette(i), 1);
  }
  const FlapStore& fs = tree.flaps();
  for (uint32_t i : UnmaskedBySig<FlapStore, FlapId>(fs, 200)) {
    const FlapGeometry& f = fs.geometry(FlapId(i));
    cv::line(rects, Fixed(f.inner[0]), Fixed(f.inner[1]), cv::Scalar(0, 0, 255), 2, cv::LINE_AA,
             kShift);
  }
  Label(rects, "rectangles (" + std::to_string(rs.Size()) + "), flaps' shared edges (red)");
  cv::Mat shapes = plain.clone();
  const CubeStore& cubes = tree.cubes();
  int shown = 0;
  for (uint32_t i = 0; i < cubes.Size(); ++i) {
    const CubeId id(i);
    if (cubes.masked(id)) continue;
    ++shown;
    const auto& v = cubes.geometry(id).v;
    // A silhouette is a view of three faces too: drawn as one, its inner edges predicted.
    const bool two_faces = cubes.kind(id) == CubeKind::kTwoFaces;
    const cv::Scalar colour = two_faces ? cv::Scalar(255, 200, 0) : cv::Scalar(0, 255, 255);
    DrawPolygon(shapes, cubes.Outline(id), colour, 2);
    if (!two_faces) {
      // Visible inner edges from the common vertex, and the hidden vertex.
      for (int k = 1; k <= 3; ++k) {
        cv::line(shapes, Fixed(v[0]), Fixed(v[k]), colour, 1, cv::LINE_AA, kShift);
      }
      cv::circle(shapes, Fixed(v[7]), 3 << kShift, cv::Scalar(0, 0, 255), 1, cv::LINE_AA, kShift);
    } else {
      cv::line(shapes, Fixed(v[1]), Fixed(v[2]), colour, 1, cv::LINE_AA, kShift);
    }
  }
  std::string shape_label = "cubes " + std::to_string(shown) + " (3 faces yellow, 2 blue)";
  int curved = 0;
  const CylinderStore& cyl = tree.cylinders();
  for (uint32_t i = 0; i < cyl.Size(); ++i) {
    const CylinderId id(i);
    if (cyl.masked(id)) continue;
    ++curved;
    DrawPolygon(shapes, cyl.Outline(id), cv::Scalar(0, 200, 0), 2);
    for (int k = 0; k < 2; ++k) DrawEllipse(shapes, cyl.cap(id, k), cv::Scalar(0, 200, 0), 1);
  }
  const ConeStore& cones = tree.cones();
  for (uint32_t i = 0; i < cones.Size(); ++i) {
    const ConeId id(i);
    if (cones.masked(id)) continue;
    ++curved;
    DrawPolygon(shapes, cones.Outline(id), cv::Scalar(0, 140, 255), 2);
    DrawEllipse(shapes, cones.base(id), cv::Scalar(0, 140, 255), 1);
  }
  shape_label += ", cyl./cones " + std::to_string(curved);
  if (low_level != nullptr) {
    // The reported ellipses after the cylinders' verdicts, as gestalts.ellipses.
    EllipseVerdicts judged;
    if (verdicts == nullptr) {
      tree.JudgeEllipses(judged);
      verdicts = &judged;
    }
    int ellipses = 0;
    for (uint32_t e = 0; e < verdicts->verdict.size(); ++e) {
      if (!IsReported(verdicts->verdict[e])) continue;
      DrawEllipse(shapes, g.ellipse(e), cv::Scalar(255, 0, 255), 2);
      ++ellipses;
    }
    shape_label += ", ellipses " + std::to_string(ellipses);
  }
  Label(shapes, shape_label);
  cv::Mat top, bottom;
  cv::hconcat(first, closures, top);
  cv::hconcat(rects, shapes, bottom);
  cv::vconcat(top, bottom, all);
  return Status::Ok();
}

Status WriteOverlayPanels(const std::filesystem::path& path, const cv::Mat& image,
                          const GestaltTree& tree, const OverlayLayers& layers,
                          const LowLevelFrame* low_level, const EllipseVerdicts* verdicts) {
  cv::Mat all;
  if (Status s = DrawOverlayPanels(image, tree, layers, all, low_level, verdicts); !s.ok()) {
    return s;
  }
  return WritePng(path, all);
}

Status DrawBase(const cv::Mat& image, const std::vector<Segment2>& lines,
                const LineGrouper* grouper, const OverlayLayers& layers, cv::Mat& bgr) {
  cv::Mat eight = image;
  if (image.depth() == CV_16U) image.convertTo(eight, CV_8U, 1.0 / 257.0);
  switch (eight.channels()) {
    case 1:
      cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 4:
      cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR);
      break;
    case 3:
      bgr = eight.clone();
      break;
    default:
      return Unsupported("cannot draw an overlay on this pixel format");
  }
  // Dim the photograph so the lines stand out.
  bgr.convertTo(bgr, -1, 0.6, 0);
  const auto fixed = [](double x, double y) { return Fixed(x, y); };
  if (grouper != nullptr && layers.search_lines) {
    // The grown part of every search line, from its origin to its tip (pixel centres).
    const SearchLineStore& s = grouper->search_lines();
    for (uint32_t i = 0; i < s.Size(); ++i) {
      const SearchLineId id(i);
      if (s.kind(id) == SearchKind::kEdge || s.drawn(id) < 2) continue;
      const DenseLine& d = s.line(id);
      int32_t x, y;
      d.PixelAt(s.drawn(id) - 1, d.Minor(s.drawn(id) - 1), x, y);
      const cv::Scalar colour =
          IsTangent(s.kind(id)) ? cv::Scalar(200, 120, 0) : cv::Scalar(120, 60, 120);
      cv::line(bgr, fixed(d.x0, d.y0), fixed(x, y), colour, 1, cv::LINE_8, kShift);
    }
  }
  if (layers.lines) {
    for (const Segment2& l : lines) {
      const cv::Point p = fixed(l.x1, l.y1), q = fixed(l.x2, l.y2);
      cv::line(bgr, p, q, cv::Scalar(40, 255, 40), 1, cv::LINE_AA, kShift);
      cv::circle(bgr, p, 1 << kShift, cv::Scalar(0, 80, 255), 1, cv::LINE_AA, kShift);
      cv::circle(bgr, q, 1 << kShift, cv::Scalar(0, 80, 255), 1, cv::LINE_AA, kShift);
    }
  }
  if (grouper != nullptr && layers.junctions) {
    // L: red corner marks, T: yellow, collinearities: blue (only the 200 most significant of
    // each kind, so a dense texture doesn't bury the picture).
    constexpr uint32_t kMaxDrawn = 200;
    const auto draw = [&](const auto& store, cv::Scalar colour, int radius) {
      std::vector<uint32_t> order(store.Size());
      for (uint32_t i = 0; i < store.Size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return store.acc(typename std::decay_t<decltype(store)>::IdType(a)) <
               store.acc(typename std::decay_t<decltype(store)>::IdType(b));
      });
      for (std::size_t k = 0; k < order.size() && k < kMaxDrawn; ++k) {
        const auto id = typename std::decay_t<decltype(store)>::IdType(order[k]);
        cv::circle(bgr, fixed(store.x(id), store.y(id)), radius << kShift, colour, 1, cv::LINE_AA,
                   kShift);
      }
    };
    draw(grouper->collinearities(), cv::Scalar(255, 120, 40), 2);
    draw(grouper->l_junctions(), cv::Scalar(40, 40, 255), 3);
    draw(grouper->t_junctions(), cv::Scalar(0, 230, 255), 4);
  }
  return Status::Ok();
}

}  // namespace gestalt
