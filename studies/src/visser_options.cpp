#include <stdexcept>
#include <string>

#include "stride/studies/visser_study.hpp"

namespace stride::studies {

void VisserOptions::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("visser study: " + what); };
  auto count = [&](const char* name, int v, int lo, int hi) {
    if (v < lo || v > hi)
      fail(std::string(name) + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
           "], got " + std::to_string(v));
  };
  solver.validate();
  count("family_points", family_points, 2, 200);
  count("boundary_iterations", boundary_iterations, 0, 40);
  count("cot_steps", cot_steps, 1, 1000);
  count("compare_harmonics", compare_harmonics, 1, 64);
  count("figure_steps", figure_steps, 1, 1000);
  count("figure_samples", figure_samples, 10, 5000);
  count("passive_steps", passive_steps, 1, 1000);
  count("terrain_steps", terrain_steps, 4, 1000);
  count("basin_resolution", basin_resolution, 2, 101);
  count("basin_steps_passive", basin_steps_passive, 1, 1000);
  count("basin_steps", basin_steps, 1, 1000);
  count("swing_basin_resolution", swing_basin_resolution, 2, 101);
  count("swing_basin_steps", swing_basin_steps, 1, 1000);
  if (threads < 0) fail("threads must be >= 0 (0: all cores)");
  if (!(family_energy_hi > family_energy_lo)) fail("family_energy_hi must exceed family_energy_lo");
  if (!(basin_height_hi > basin_height_lo) || !(basin_speed_hi > basin_speed_lo))
    fail("basin bounds: hi must exceed lo");
  if (!(swing_basin_speed_hi > swing_basin_speed_lo) || !(swing_basin_height > 0.0))
    fail("swing basin bounds: speed hi must exceed lo and the height span be positive");
  for (const double v : {terrain_tolerance, swing_terrain_tolerance, basin_tolerance})
    if (!(v > 0.0)) fail("tolerances must be positive");
  for (const double t : swing_time_sweep)
    if (!(t > 0.05 && t < 5.0)) fail("swing_time_sweep entries must lie in (0.05, 5) s");
  gait_tolerances.validate("visser study: gait tolerances");
  basin_passive_tolerances.validate("visser study: basin_passive tolerances");
  basin_tolerances.validate("visser study: basin tolerances");
  swing_basin_tolerances.validate("visser study: swing_basin tolerances");
}

double Slice::fraction(analysis::SampleClass c) const {
  return result.samples.empty()
             ? 0.0
             : static_cast<double>(result.count(c)) / static_cast<double>(result.samples.size());
}

}  // namespace stride::studies
