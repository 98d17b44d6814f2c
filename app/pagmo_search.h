#pragma once
// The population searches of the tuner (pagmo2's NSGA-II, CMA-ES and MOEA/D), in a module of
// their own (riasmc_pagmo.so) that only `tune` loads: libpagmo fills about 35 MB with tables
// and relocations when it is loaded, which every command (a run, --version) would pay if the
// executable linked it.
//
// The module is looked for next to the executable (the build tree), in ../lib/riasmc-tuner
// (a relocated install) and in the installed folder; when the process is privileged (setuid,
// setgid or file capabilities: AT_SECURE) only in folders that root owns (as the plugins).
//
// How each method asks for its evaluations (the batches of BatchFitness):
// - nsga2: one batch per generation (pagmo's batch evaluator).
// - cmaes: one batch per generation as well: CMA-ES samples the whole generation from its
//   distribution before it looks at any fitness, so a dry step on a copy of the algorithm
//   (fitness unknown) yields the generation's points; they are evaluated as one batch, then
//   the real step reads them back. It minimises the scalar
//   log(accuracy) + scalarWeight * log(smoothness).
// - moead: one point per batch (MOEA/D-DE is steady state: each child replaces neighbours
//   before the next is bred); the caller evaluates that point's runs in parallel.
//
// Threading: the caller's thread; the fitness callback is called on it.

#include <functional>
#include <string>
#include <vector>

namespace riasmc::app {

/// Two objectives for each point of a batch (each point dim values in [0, 1]) of a generation
/// (0: the initial population). May throw: the exception passes through the search to the
/// caller of runPagmoSearch().
using BatchFitness = std::function<std::vector<std::vector<double>>(
    int generation, const std::vector<std::vector<double>> &points)>;

enum class PagmoMethod
{
    Nsga2,
    Cmaes,
    Moead
};

struct PagmoSearch
{
    PagmoMethod method = PagmoMethod::Nsga2;
    unsigned dim = 1;
    unsigned population = 8;
    int generations = 1; ///< the initial population counts as generation 0
    unsigned long long seed = 1;
    double scalarWeight = 0.25; ///< cmaes: the weight of log(smoothness)
    const BatchFitness *fitness = nullptr;
};

/// Runs the search through the module. False with *error when the module cannot be loaded.
bool runPagmoSearch(const PagmoSearch &search, std::string *error);

} // namespace riasmc::app

/// The module's entry point (resolved by runPagmoSearch()).
extern "C" void riasmc_pagmo_search(const riasmc::app::PagmoSearch *search);
