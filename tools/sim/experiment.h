// The paper's experiments (Figs. 3-6): which curves each figure compares, the train runs that make
// them, and the aggregation of their scores.csv files into a per-epoch table and a plot.
#pragma once

#include <string>
#include <vector>

namespace rls::sim {

struct CurveSpec {
  std::string name;                // directory name, e.g. "adaptive" or "static-500"
  std::string label;               // legend text
  std::vector<std::string> flags;  // train flags that define it
};

// The curves of fig3..fig6, or an empty list for an unknown figure.
std::vector<CurveSpec> figure_curves(const std::string& figure);
std::string figure_title(const std::string& figure);

struct CurveSummary {
  std::string name;
  std::string label;
  int runs = 0;  // runs (seeds) that contributed
  std::vector<int> epochs;
  std::vector<double> mean, min, max;
};

// Reads DIR/<curve>/seed*/scores.csv; epochs are kept while every run of the curve has them.
CurveSummary summarise_curve(const std::string& dir, const CurveSpec& curve);

}  // namespace rls::sim
