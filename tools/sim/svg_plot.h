// A line plot with min-max bands, written as a standalone SVG: the paper's score-against-epoch
// figures, drawn without any plotting library.
#pragma once

#include <string>
#include <vector>

namespace rls::tools::sim {

struct PlotSeries {
  std::string label;
  std::vector<double> x;
  std::vector<double> mean;
  std::vector<double> low;   // band bottom (min over seeds)
  std::vector<double> high;  // band top (max over seeds)
};

struct PlotText {
  std::string title;
  std::string x_label;
  std::string y_label;
};

std::string render_svg_plot(const PlotText& text, const std::vector<PlotSeries>& series);

// Several plots side by side under one title (the paper's three grids of one figure).
struct PlotPanel {
  PlotText text;
  std::vector<PlotSeries> series;
};
std::string render_svg_panels(const std::string& title, const std::vector<PlotPanel>& panels);

}  // namespace rls::tools::sim
