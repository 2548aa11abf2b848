// The figures of the qbd commands: what each command draws, from a Study and its fits to the
// plain inputs of libs/qbd/plot, and the lines that name the files written. Computation stays
// in the commands; this only evaluates the models on a fine grid for drawing.
#ifndef BLENDSIM_QBD_CLI_FIGURES_H_
#define BLENDSIM_QBD_CLI_FIGURES_H_

#include <array>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "blendsim/qbd/design_space.h"
#include "blendsim/qbd/mixture_design.h"
#include "blendsim/qbd/plot.h"
#include "study.h"

namespace blendsim::qbd::cli {

// Evaluation points per axis of the contour and overlay figures.
inline constexpr int kFigureGrid = 201;

// The label of factor j (study file `label`, else from the column name, e.g. "speed [rpm]").
std::string FactorLabel(const Study& study, int j);
std::string ResponseLabel(const ResponseSpec& response);
// " at time [min] = 24": the factors off the plane with their labels (SliceTitle with labels).
std::string SliceLabel(const Study& study, const SliceGrid& grid);
// "in [95, 105]", ">= 95", "<= 5".
std::string LimitText(double lower, double upper);

// One response on a plane figure: its fit, label and the limits drawn (infinite = none).
struct PlaneResponse {
  const ResponseSurfaceFit* fit = nullptr;
  std::string label;
  double lower = -kInf, upper = kInf;
};
struct PlaneFigure {
  std::string title;         // e.g. "drug content [%] at time [min] = 24"
  std::string limit_kind;    // "specification limits" or "desirability bounds (d > 0)"
  DesignSpaceOptions bound;  // how the region is judged
  std::vector<Eigen::VectorXd> set_points;  // coded, full points
};
// Contour of one response (with its limits and the region meeting them where it has any).
absl::StatusOr<plot::FigureContents> DrawContour(const Study& study, const Eigen::MatrixXd& coded,
                                                 const PlaneResponse& response,
                                                 const SliceGrid& grid, const PlaneFigure& figure,
                                                 const std::string& path);
// Every response's limits on one plane, the region meeting all of them shaded.
absl::StatusOr<plot::FigureContents> DrawOverlay(const Study& study, const Eigen::MatrixXd& coded,
                                                 const std::vector<PlaneResponse>& responses,
                                                 const SliceGrid& grid, const PlaneFigure& figure,
                                                 const std::string& path);
// Surface, perturbation and interaction plots of one fit: DIR/BASE-surface.png,
// -perturbation.png, -interaction.png (interaction: axis x against axis y's low and high).
absl::StatusOr<std::vector<plot::FigureContents>> DrawModelPlots(
    const Study& study, const ResponseSpec& response, const ResponseSurfaceFit& fit,
    const SliceGrid& grid, const std::string& title_prefix, const std::string& base);

// The ternary slice of a mixture fit: components axes[0..2] (0-based) are plotted, the others
// held at their pseudocomponent values in `point`, the process factors at its coded values.
struct MixtureSlice {
  std::array<int, 3> axes = {0, 1, 2};
  Eigen::VectorXd point = {};  // q pseudocomponents (the plotted three unused), r coded factors
  double share = 1;            // 1 - the held pseudocomponents: the plotted three's sum
};
// --axes i,j,k (1-based components; "1,2", the fit command's default, means 1,2,3) and --at
// (q fractions then r process values, actual units; the plotted components' values are
// ignored). Default: the held components at the pseudocomponent centroid 1/q, the process
// factors at their centres. InvalidArgument for fewer than 3 components, a bad axis, a held
// pseudocomponent outside [0, 1] or held ones summing to 1 or more.
absl::StatusOr<MixtureSlice> MakeMixtureSlice(const Study& study, const PseudoComponents& pc,
                                              const std::string& axes, const std::string& at);
// Ternary contour of a mixture fit over the slice; `coordinates` are the runs' pseudocomponents
// and coded process factors (marked on the slice where the held values match, else projected).
absl::StatusOr<plot::FigureContents> DrawMixtureContour(
    const Study& study, const PseudoComponents& pc, const MixtureFit& fit,
    const ResponseSpec& response, const Eigen::MatrixXd& coordinates, const MixtureSlice& slice,
    const std::string& path);

// "figure: PATH" and the caption, indented.
void PrintFigure(std::ostream& out, const plot::FigureContents& figure);
// Creates DIR (and parents) for --plot-dir; InvalidArgument naming the flag on failure.
absl::Status MakePlotDir(const std::string& dir, const std::string& flag);

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_FIGURES_H_
