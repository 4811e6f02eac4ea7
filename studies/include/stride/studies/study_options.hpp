#pragma once
/// \file study_options.hpp
/// The scalar options of each study declared once (models::ParameterSchema): the [study] table
/// of a scenario is read through these, `stride models` lists them, and their defaults are the
/// options structs' default member values. Tolerance overrides appear as <name>_rtol and
/// <name>_atol (0: the scenario's [solver]).

#include "stride/models/parameters.hpp"
#include "stride/studies/bauer_structure_study.hpp"
#include "stride/studies/bauer_study.hpp"
#include "stride/studies/farrell_study.hpp"
#include "stride/studies/hzd_study.hpp"
#include "stride/studies/visser_study.hpp"

namespace stride::studies {

/// [study] name = "hzd": basin_points, basin_lower, basin_upper, basin_steps, basin_tolerance,
/// orbit_rtol/atol, basin_rtol/atol, orbit_newton_tolerance, threads.
const models::ParameterSchema<HzdStudyOptions>& hzd_study_schema();

/// [study] name = "bauer2016": degree, n_theta, start_speed, max_evaluations, ftol_rel, xtol_rel,
/// constraint_tolerance, cross_starts, verify, max_speed_halvings, gain_omega, gain_periods, basin,
/// basin_steps, edge_tolerance, threads.
const models::ParameterSchema<BauerStudyOptions>& bauer_study_schema();

/// [study] name = "bauer2016_structure": degree, n_theta, paper_beta, combination, threads,
/// max_evaluations, ftol_rel, xtol_rel, constraint_tolerance.
const models::ParameterSchema<BauerStructureStudyOptions>& bauer_structure_study_schema();

/// [study] name = "farrell": speed, n_samples, case1_grid, verify, standing_calibration,
/// max_evaluations, ftol_rel, xtol_rel, constraint_tolerance.
const models::ParameterSchema<FarrellStudyOptions>& farrell_study_schema();

/// [study] name = "visser": every scalar of VisserOptions.
const models::ParameterSchema<VisserOptions>& visser_study_schema();

}  // namespace stride::studies
