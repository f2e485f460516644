// dam_picture: draws the default dam, as the dam builder makes it, in three views (front from
// upstream, side, plan) into an SVG for docs/dam.md. Every line is an element of the model.
//   dam_picture docs/img/dam-frame.svg   (or a .png)
#include <cairo-svg.h>
#include <cairo.h>

#include <cstdio>
#include <string>

#include "sabodem/engine/scene/dam_builder.h"

using namespace sabodem;

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "dam-frame.svg";
  World w;
  DamSettings ds;
  ds.upstream_face_x_m = 0.0;
  auto rep = build_dam(w, ds);
  if (!rep) {
    std::fprintf(stderr, "%s\n", rep.error().to_string().c_str());
    return 1;
  }
  const BodyStore& b = w.bodies();
  const double scale = 1400.0;  // px per m
  const double W = 1300, H = 560;
  const bool png = out.size() > 4 && out.substr(out.size() - 4) == ".png";
  cairo_surface_t* s =
      png ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(W), static_cast<int>(H))
          : cairo_svg_surface_create(out.c_str(), W, H);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  // a view maps (x, y, z) to the page through two axes
  struct View {
    const char* title;
    double ox, oy;  // page origin of the view
    int u, v;       // world axes shown horizontally and vertically (0 x, 1 y, 2 z)
    double su, sv;  // signs
  };
  const View views[] = {{"front (looking downstream)", 60, 470, 1, 2, 1, -1},
                        {"side (flow from left to right)", 520, 470, 0, 2, 1, -1},
                        {"plan (from above, flow left to right)", 800, 470, 0, 1, 1, -1}};
  for (const View& v : views) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 16);
    cairo_move_to(cr, v.ox, 40);
    cairo_show_text(cr, v.title);
    auto P = [&](const Vec3& x) {
      const double shift_u = v.u == 1 ? 0.15 : 0.0;  // across: centre line at the view's middle
      const double shift_v = v.v == 1 ? 0.15 : 0.0;
      return std::pair<double, double>{v.ox + v.su * (x[v.u] + shift_u) * scale,
                                       v.oy + v.sv * (x[v.v] + shift_v) * scale};
    };
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (b.kind[i] != BodyKind::kStructure) continue;
      const Vec3 c = b.position[i];
      if (b.shape[i] == Shape::kCylinder) {
        const Vec3 a = c - b.axis[i] * b.half_length[i], e = c + b.axis[i] * b.half_length[i];
        // alternate two greys so the elements of one member can be told apart
        const double g = (b.id[i] % 2) ? 0.25 : 0.55;
        cairo_set_source_rgb(cr, g, g, 0.6 + 0.3 * (b.id[i] % 2));
        cairo_set_line_width(cr, 2.0 * b.radius[i] * scale * 0.9);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
        auto [x0, y0] = P(a);
        auto [x1, y1] = P(e);
        cairo_move_to(cr, x0, y0);
        cairo_line_to(cr, x1, y1);
        cairo_stroke(cr);
      } else {
        cairo_set_source_rgb(cr, 0.85, 0.3, 0.1);
        auto [x0, y0] = P(c);
        cairo_arc(cr, x0, y0, b.radius[i] * scale, 0, 6.2832);
        cairo_fill(cr);
      }
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 14);
  char line[256];
  std::snprintf(line, sizeof(line),
                "default dam: %zu cylindrical elements, %zu joint spheres (orange), %zu connect "
                "springs, %zu members, clear gap %.0f mm, %.3f kg",
                rep->frame.cylinders, rep->frame.spheres, rep->frame.springs, rep->members,
                rep->clear_gap_m * 1000, rep->mass_kg);
  cairo_move_to(cr, 60, 530);
  cairo_show_text(cr, line);
  cairo_destroy(cr);
  if (png) cairo_surface_write_to_png(s, out.c_str());
  cairo_surface_finish(s);
  cairo_surface_destroy(s);
  std::printf("%s: %zu cylinders, %zu spheres, %zu springs\n", out.c_str(), rep->frame.cylinders,
              rep->frame.spheres, rep->frame.springs);
  return 0;
}
