// riasmc_pagmo.so: pagmo2's NSGA-II, CMA-ES and MOEA/D behind app/pagmo_search.h, loaded by
// `tune` only.
#include "app/pagmo_search.h"

#include <algorithm>
#include <cmath>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/moead.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

namespace {

using riasmc::app::BatchFitness;
using riasmc::app::PagmoMethod;
using riasmc::app::PagmoSearch;

/// What the problem and the batch evaluator share with the search loop.
struct State
{
    const PagmoSearch *search = nullptr;
    int generation = 0;
    bool dry = false; ///< record the points asked, answer nothing true (cmaes' dry step)
    std::vector<std::vector<double>> asked;

    /// The objectives of each point; one scalar when the problem is single-objective.
    std::vector<pagmo::vector_double> fitness(const std::vector<std::vector<double>> &points,
                                              bool scalar)
    {
        if (dry) {
            asked.insert(asked.end(), points.begin(), points.end());
            return std::vector<pagmo::vector_double>(points.size(),
                                                     pagmo::vector_double(scalar ? 1u : 2u, 0.0));
        }
        std::vector<pagmo::vector_double> out;
        for (const std::vector<double> &f : (*search->fitness)(generation, points)) {
            if (!scalar) {
                out.push_back(f);
                continue;
            }
            // Infeasible points come back as large values: their logarithms stay larger.
            out.push_back({std::log(std::max(f.at(0), 1e-300)) +
                           search->scalarWeight * std::log(std::max(f.at(1), 1e-300))});
        }
        return out;
    }
};

struct TuneProblem
{
    unsigned dim = 1;
    unsigned nobj = 2;
    State *state = nullptr;
    pagmo::vector_double fitness(const pagmo::vector_double &x) const
    {
        return state->fitness({x}, nobj == 1).front();
    }
    std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const
    {
        return {pagmo::vector_double(dim, 0.0), pagmo::vector_double(dim, 1.0)};
    }
    pagmo::vector_double::size_type get_nobj() const { return nobj; }
    std::string get_name() const { return "riasmc-tuner"; }
};

struct TuneBfe
{
    State *state = nullptr;
    pagmo::vector_double operator()(const pagmo::problem &p, const pagmo::vector_double &dvs) const
    {
        const std::size_t d = p.get_nx();
        std::vector<std::vector<double>> points;
        for (std::size_t i = 0; i + d <= dvs.size(); i += d)
            points.emplace_back(dvs.begin() + static_cast<long>(i),
                                dvs.begin() + static_cast<long>(i + d));
        pagmo::vector_double out;
        for (const pagmo::vector_double &f : state->fitness(points, p.get_nobj() == 1))
            out.insert(out.end(), f.begin(), f.end());
        return out;
    }
    std::string get_name() const { return "riasmc-tuner batch"; }
};

unsigned seedOf(const PagmoSearch &s, int generation)
{
    return static_cast<unsigned>(s.seed + static_cast<unsigned long long>(generation));
}

} // namespace

extern "C" __attribute__((visibility("default"))) void
riasmc_pagmo_search(const riasmc::app::PagmoSearch *s)
{
    State state;
    state.search = s;
    const unsigned nobj = s->method == PagmoMethod::Cmaes ? 1u : 2u;
    pagmo::problem prob{TuneProblem{s->dim, nobj, &state}};
    pagmo::bfe bfe{TuneBfe{&state}};
    pagmo::population population(prob, bfe,
                                 static_cast<pagmo::population::size_type>(s->population),
                                 static_cast<unsigned>(s->seed));
    switch (s->method) {
    case PagmoMethod::Nsga2:
        for (int g = 1; g < s->generations; ++g) {
            state.generation = g;
            pagmo::nsga2 algo(1u, 0.95, 10.0, 1.0 / std::max(1u, s->dim), 50.0, seedOf(*s, g));
            algo.set_bfe(bfe);
            population = algo.evolve(population);
        }
        break;
    case PagmoMethod::Cmaes: {
        // One generation per evolve; memory keeps the mean, step size and covariance. No
        // tolerance stops it: the budget does.
        pagmo::algorithm algo{pagmo::cmaes(1u, -1, -1, -1, -1, 0.3, 0.0, 0.0, true, true,
                                           static_cast<unsigned>(s->seed))};
        for (int g = 1; g < s->generations; ++g) {
            state.generation = g;
            {
                // The dry step: the same algorithm and population, copied, sample the same
                // generation; its points are evaluated as one batch.
                pagmo::algorithm dryAlgo = algo;
                pagmo::population dryPop = population;
                state.dry = true;
                state.asked.clear();
                dryAlgo.evolve(dryPop);
                state.dry = false;
                if (!state.asked.empty())
                    (*s->fitness)(g, state.asked);
            }
            population = algo.evolve(population);
        }
        break;
    }
    case PagmoMethod::Moead: {
        const auto neighbours =
            static_cast<pagmo::population::size_type>(std::clamp(s->population / 4u, 2u, 20u));
        for (int g = 1; g < s->generations; ++g) {
            state.generation = g;
            pagmo::moead algo(1u, "grid", "tchebycheff", neighbours, 1.0, 0.5, 20.0, 0.9, 2u, true,
                              seedOf(*s, g));
            population = algo.evolve(population);
        }
        break;
    }
    }
}
