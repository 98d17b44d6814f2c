// riasmc_nsga2.so: pagmo2's NSGA-II behind app/nsga2.h, loaded by `tune` only.
#include "app/nsga2.h"

#include <algorithm>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

namespace {

using riasmc::app::BatchFitness;

struct TuneProblem
{
    unsigned dim = 1;
    const BatchFitness *batch = nullptr;
    const int *generation = nullptr;
    pagmo::vector_double fitness(const pagmo::vector_double &x) const
    {
        return (*batch)(*generation, {x}).front();
    }
    std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const
    {
        return {pagmo::vector_double(dim, 0.0), pagmo::vector_double(dim, 1.0)};
    }
    pagmo::vector_double::size_type get_nobj() const { return 2; }
    std::string get_name() const { return "riasmc-tuner"; }
};

struct TuneBfe
{
    const BatchFitness *batch = nullptr;
    const int *generation = nullptr;
    pagmo::vector_double operator()(const pagmo::problem &p, const pagmo::vector_double &dvs) const
    {
        const std::size_t d = p.get_nx();
        std::vector<std::vector<double>> points;
        for (std::size_t i = 0; i + d <= dvs.size(); i += d)
            points.emplace_back(dvs.begin() + static_cast<long>(i),
                                dvs.begin() + static_cast<long>(i + d));
        pagmo::vector_double out;
        for (const std::vector<double> &f : (*batch)(*generation, points))
            out.insert(out.end(), f.begin(), f.end());
        return out;
    }
    std::string get_name() const { return "riasmc-tuner batch"; }
};

} // namespace

extern "C" __attribute__((visibility("default"))) void
riasmc_nsga2_search(const riasmc::app::Nsga2Search *s)
{
    int generation = 0;
    pagmo::problem prob{TuneProblem{s->dim, s->fitness, &generation}};
    pagmo::bfe bfe{TuneBfe{s->fitness, &generation}};
    pagmo::population population(prob, bfe,
                                 static_cast<pagmo::population::size_type>(s->population),
                                 static_cast<unsigned>(s->seed));
    for (int g = 1; g < s->generations; ++g) {
        generation = g;
        pagmo::nsga2 algo(1u, 0.95, 10.0, 1.0 / std::max(1u, s->dim), 50.0,
                          static_cast<unsigned>(s->seed + static_cast<unsigned long long>(g)));
        algo.set_bfe(bfe);
        population = algo.evolve(population);
    }
}
