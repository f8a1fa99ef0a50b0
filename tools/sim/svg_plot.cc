#include "tools/sim/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace rls::tools::sim {
namespace {

constexpr double kWidth = 860;
constexpr double kHeight = 520;
constexpr double kLeft = 70;
constexpr double kRight = 200;  // room for the legend
constexpr double kTop = 50;
constexpr double kBottom = 60;

// Colour-blind-safe palette (Okabe-Ito).
const char* const kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                "#E69F00", "#56B4E9", "#000000", "#F0E442"};

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks.
double tick_step(double range, int target) {
  if (range <= 0) return 1;
  const double raw = range / target;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / power;
  const double nice = fraction < 1.5 ? 1 : fraction < 3.5 ? 2 : fraction < 7.5 ? 5 : 10;
  return std::max(1.0, nice * power);
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", value);
  return text;
}

// One plot's elements, in a kWidth x kHeight box at the origin.
void write_plot(std::ostringstream& svg, const PlotText& text,
                const std::vector<PlotSeries>& series) {
  double x_max = 1;
  double y_max = 1;
  for (const PlotSeries& s : series) {
    for (double v : s.x)
      x_max = std::max(x_max, v);
    for (double v : s.high)
      y_max = std::max(y_max, v);
  }
  const double plot_w = kWidth - kLeft - kRight;
  const double plot_h = kHeight - kTop - kBottom;
  auto px = [&](double x) { return kLeft + plot_w * x / x_max; };
  auto py = [&](double y) { return kTop + plot_h * (1.0 - y / y_max); };

  svg << "<text x=\"" << kLeft + plot_w / 2 << "\" y=\"28\" text-anchor=\"middle\" "
      << "font-size=\"16\">" << escape(text.title) << "</text>\n";

  const double x_step = tick_step(x_max, 8);
  for (double x = 0; x <= x_max + 1e-9; x += x_step) {
    svg << "<line x1=\"" << number(px(x)) << "\" y1=\"" << number(kTop) << "\" x2=\""
        << number(px(x)) << "\" y2=\"" << number(kTop + plot_h)
        << "\" stroke=\"#e6e6e6\"/>\n<text x=\"" << number(px(x)) << "\" y=\""
        << number(kTop + plot_h + 18) << "\" text-anchor=\"middle\">" << x << "</text>\n";
  }
  const double y_step = tick_step(y_max, 6);
  for (double y = 0; y <= y_max + 1e-9; y += y_step) {
    svg << "<line x1=\"" << number(kLeft) << "\" y1=\"" << number(py(y)) << "\" x2=\""
        << number(kLeft + plot_w) << "\" y2=\"" << number(py(y))
        << "\" stroke=\"#e6e6e6\"/>\n<text x=\"" << number(kLeft - 8) << "\" y=\""
        << number(py(y) + 4) << "\" text-anchor=\"end\">" << y << "</text>\n";
  }
  svg << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << plot_w << "\" height=\""
      << plot_h << "\" fill=\"none\" stroke=\"#333\"/>\n"
      << "<text x=\"" << kLeft + plot_w / 2 << "\" y=\"" << kHeight - 18
      << "\" text-anchor=\"middle\">" << escape(text.x_label) << "</text>\n"
      << "<text transform=\"translate(20," << kTop + plot_h / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << escape(text.y_label) << "</text>\n";

  for (size_t i = 0; i < series.size(); ++i) {
    const PlotSeries& s = series[i];
    const char* colour = kColours[i % (sizeof(kColours) / sizeof(kColours[0]))];
    if (s.x.empty()) continue;
    svg << "<polygon fill=\"" << colour << "\" fill-opacity=\"0.15\" stroke=\"none\" points=\"";
    for (size_t j = 0; j < s.x.size(); ++j)
      svg << number(px(s.x[j])) << ',' << number(py(s.high[j])) << ' ';
    for (size_t j = s.x.size(); j-- > 0;)
      svg << number(px(s.x[j])) << ',' << number(py(s.low[j])) << ' ';
    svg << "\"/>\n<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (size_t j = 0; j < s.x.size(); ++j)
      svg << number(px(s.x[j])) << ',' << number(py(s.mean[j])) << ' ';
    svg << "\"/>\n";
    const double legend_y = kTop + 10 + 22 * static_cast<double>(i);
    svg << "<line x1=\"" << kLeft + plot_w + 15 << "\" y1=\"" << legend_y << "\" x2=\""
        << kLeft + plot_w + 40 << "\" y2=\"" << legend_y << "\" stroke=\"" << colour
        << "\" stroke-width=\"3\"/>\n<text x=\"" << kLeft + plot_w + 46 << "\" y=\"" << legend_y + 4
        << "\">" << escape(s.label) << "</text>\n";
  }
  svg << "<text x=\"" << kLeft + plot_w + 15 << "\" y=\""
      << kTop + 22 * static_cast<double>(series.size()) + 20
      << "\" font-size=\"11\" fill=\"#555\">line: mean over seeds</text>\n"
      << "<text x=\"" << kLeft + plot_w + 15 << "\" y=\""
      << kTop + 22 * static_cast<double>(series.size()) + 35
      << "\" font-size=\"11\" fill=\"#555\">band: min to max</text>\n";
}

void open_svg(std::ostringstream& svg, double width, double height) {
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << ' ' << height
      << "\" font-family=\"sans-serif\" font-size=\"13\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

}  // namespace

std::string render_svg_plot(const PlotText& text, const std::vector<PlotSeries>& series) {
  std::ostringstream svg;
  open_svg(svg, kWidth, kHeight);
  write_plot(svg, text, series);
  svg << "</svg>\n";
  return svg.str();
}

std::string render_svg_panels(const std::string& title, const std::vector<PlotPanel>& panels) {
  constexpr double kTitle = 44;
  std::ostringstream svg;
  const double width = kWidth * static_cast<double>(std::max<size_t>(panels.size(), 1));
  open_svg(svg, width, kHeight + kTitle);
  svg << "<text x=\"" << width / 2 << "\" y=\"30\" text-anchor=\"middle\" font-size=\"19\">"
      << escape(title) << "</text>\n";
  for (size_t i = 0; i < panels.size(); ++i) {
    svg << "<g transform=\"translate(" << kWidth * static_cast<double>(i) << ',' << kTitle
        << ")\">\n";
    write_plot(svg, panels[i].text, panels[i].series);
    svg << "</g>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace rls::tools::sim
