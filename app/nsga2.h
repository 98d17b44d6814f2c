#pragma once
// NSGA-II for the tuner (pagmo2's), in a module of its own (riasmc_nsga2.so) that only
// `tune --method nsga2` loads: libpagmo fills about 35 MB with tables and relocations when it
// is loaded, which every command (a run, --version) would pay if the executable linked it.
//
// The module is looked for next to the executable (the build tree), in ../lib/riasmc-tuner
// (a relocated install) and in the installed folder; when the process is privileged (setuid,
// setgid or file capabilities: AT_SECURE) only in folders that root owns (as the plugins).
//
// Threading: the caller's thread; fitness() is called on it.

#include <functional>
#include <string>
#include <vector>

namespace riasmc::app {

/// Two objectives for each point of a batch (each point dim values in [0, 1]) of a generation
/// (0: the initial population). May throw: the exception passes through the search to the
/// caller of runNsga2().
using BatchFitness = std::function<std::vector<std::vector<double>>(
    int generation, const std::vector<std::vector<double>> &points)>;

struct Nsga2Search
{
    unsigned dim = 1;
    unsigned population = 8;
    int generations = 1; ///< the initial population counts as generation 0
    unsigned long long seed = 1;
    const BatchFitness *fitness = nullptr;
};

/// Runs the search through the module. False with *error when the module cannot be loaded.
bool runNsga2(const Nsga2Search &search, std::string *error);

} // namespace riasmc::app

/// The module's entry point (resolved by runNsga2()).
extern "C" void riasmc_nsga2_search(const riasmc::app::Nsga2Search *search);
