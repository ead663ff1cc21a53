// OMPL's FMT* on one fmt-bench-problem/1 problem, with the same validity rules as
// `limp fmt` (crates/bench/src/checkers.rs): "disc_vs_boxes" (exact point-box distance,
// with the same per-cell box lists) and "voxel_edt" (valid-voxel table from an exact
// squared EDT). Motions are checked by OMPL's DiscreteMotionValidator at
// edge_check_resolution. Prints one JSON line like `limp fmt --json`.
//
// Build: g++ -O2 -std=c++17 -I/usr/include/ompl-1.5 -I/usr/include/eigen3 \
//          fmt_ompl.cpp -o fmt_ompl -lompl
// Usage: fmt_ompl PROBLEM.json SAMPLES SEED
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using json = nlohmann::json;

struct Box { std::vector<double> lo, hi; };

// Exact "disc_vs_boxes", as crates/bench/src/checkers.rs: a fine grid marks the cells
// that are wholly valid (0) or wholly invalid (1), elsewhere (2) the cells of a coarser
// grid list the boxes within r.
struct DiscBoxes {
    int d; std::vector<double> lo, hi; double r2; std::vector<Box> boxes;
    double cell; std::vector<int> dims, strides; std::vector<unsigned> start, list;
    double fcell; std::vector<int> fdims, fstrides; std::vector<unsigned char> fclass;
    static double sq_point_box(const double *p, const Box &b, int d) {
        double s = 0; for (int k = 0; k < d; ++k) { double v = std::max({b.lo[k] - p[k], p[k] - b.hi[k], 0.0}); s += v * v; } return s;
    }
    DiscBoxes(int d_, std::vector<double> lo_, std::vector<double> hi_, double r, std::vector<Box> bx, double cell_)
        : d(d_), lo(lo_), hi(hi_), r2(r * r), boxes(bx), cell(cell_) {
        int total = 1; dims.resize(d); strides.resize(d);
        for (int k = 0; k < d; ++k) { dims[k] = std::max(1, (int)std::ceil((hi[k] - lo[k]) / cell)); strides[k] = total; total *= dims[k]; }
        start.push_back(0); std::vector<int> idx(d, 0);
        for (int c = 0; c < total; ++c) {
            for (size_t b = 0; b < boxes.size(); ++b) {
                double s = 0;
                for (int k = 0; k < d; ++k) {
                    double clo = lo[k] + idx[k] * cell, chi = lo[k] + (idx[k] + 1) * cell;
                    double v = std::max({boxes[b].lo[k] - chi, clo - boxes[b].hi[k], 0.0}); s += v * v;
                }
                if (s <= r2 * (1 + 1e-9) + 1e-12) list.push_back(b);
            }
            start.push_back(list.size());
            for (int k = 0; k < d; ++k) { if (++idx[k] < dims[k]) break; idx[k] = 0; }
        }
        // Fine cells (an eighth of the coarse side), enlarged by a relative 1e-9 and
        // compared with a relative 1e-9 slack, so that every answer is the exact rule's.
        fcell = cell / 8.0; int ftotal = 1; fdims.resize(d); fstrides.resize(d);
        for (int k = 0; k < d; ++k) { fdims[k] = std::max(1, (int)std::ceil((hi[k] - lo[k]) / fcell)); fstrides[k] = ftotal; ftotal *= fdims[k]; }
        fclass.assign(ftotal, 0);
        double scale = 1.0; for (int k = 0; k < d; ++k) scale = std::max({scale, std::fabs(lo[k]), std::fabs(hi[k])});
        double eps = 1e-9 * scale, rr = std::sqrt(r2), touch = r2 * (1 + 1e-9) + 1e-12, inside = r2 * (1 - 1e-9) - 1e-12;
        auto fidx = [&](double x, int k) { double t = std::floor((x - lo[k]) / fcell); return t <= 0 ? 0 : std::min((int)t, fdims[k] - 1); };
        for (const auto &b : boxes) {
            std::vector<int> first(d), last(d);
            for (int k = 0; k < d; ++k) { first[k] = fidx(b.lo[k] - rr - eps, k); last[k] = fidx(b.hi[k] + rr + eps, k); }
            std::vector<int> ix = first;
            while (true) {
                double mn = 0, far = 0; int c = 0;
                for (int k = 0; k < d; ++k) {
                    double clo = lo[k] + ix[k] * fcell - eps, chi = lo[k] + (ix[k] + 1) * fcell + eps;
                    double v = std::max({b.lo[k] - chi, clo - b.hi[k], 0.0}); mn += v * v;
                    auto at = [&](double x) { return std::max({b.lo[k] - x, x - b.hi[k], 0.0}); };
                    double f = std::max(at(clo), at(chi)); far += f * f;
                    c += ix[k] * fstrides[k];
                }
                if (fclass[c] != 1 && mn <= touch) fclass[c] = far < inside ? 1 : 2;
                int k = 0;
                for (; k < d; ++k) { if (++ix[k] <= last[k]) break; ix[k] = first[k]; }
                if (k == d) break;
            }
        }
    }
    bool valid(const double *p) const {
        int f = 0;
        for (int k = 0; k < d; ++k) {
            if (!(p[k] >= lo[k] && p[k] <= hi[k])) return false;
            double x = (p[k] - lo[k]) / fcell;
            int i = x <= 0 ? 0 : std::min((int)x, fdims[k] - 1); f += i * fstrides[k];
        }
        if (fclass[f] != 2) return fclass[f] == 0;
        int c = 0;
        for (int k = 0; k < d; ++k) {
            double x = std::floor((p[k] - lo[k]) / cell);
            int i = x <= 0 ? 0 : std::min((int)x, dims[k] - 1); c += i * strides[k];
        }
        for (unsigned t = start[c]; t < start[c + 1]; ++t) if (sq_point_box(p, boxes[list[t]], d) <= r2) return false;
        return true;
    }
};

// Exact 1D squared distance transform (Felzenszwalb-Huttenlocher) along one axis.
static void edt1d(std::vector<double> &f, size_t n, size_t off, size_t stride) {
    std::vector<double> g(n), z(n + 1); std::vector<size_t> v(n);
    for (size_t i = 0; i < n; ++i) g[i] = f[off + i * stride];
    const double INF = std::numeric_limits<double>::infinity();
    size_t k = 0; bool any = false;
    for (size_t q = 0; q < n; ++q) {
        if (g[q] == INF) continue;
        if (!any) { v[0] = q; z[0] = -INF; z[1] = INF; k = 0; any = true; continue; }
        double s;
        while (true) {
            size_t p = v[k];
            s = ((g[q] + double(q) * q) - (g[p] + double(p) * p)) / (2.0 * q - 2.0 * p);
            if (s <= z[k] && k > 0) { --k; continue; }
            if (s <= z[k]) { k = 0; v[0] = q; z[0] = -INF; z[1] = INF; s = -INF; }
            break;
        }
        if (s != -INF) { ++k; v[k] = q; z[k] = s; z[k + 1] = INF; }
    }
    if (!any) return;
    k = 0;
    for (size_t q = 0; q < n; ++q) {
        while (z[k + 1] < double(q)) ++k;
        double dq = double(q) - double(v[k]);
        f[off + q * stride] = dq * dq + g[v[k]];
    }
}

struct VoxelEdt {
    int d; std::vector<double> lo, hi, origin; double res; std::vector<size_t> dims, strides; std::vector<bool> ok;
    VoxelEdt(int d_, std::vector<double> lo_, std::vector<double> hi_, const json &c, const std::vector<Box> &boxes)
        : d(d_), lo(lo_), hi(hi_) {
        res = c["resolution"]; origin = c["origin"].get<std::vector<double>>();
        dims = c["dims"].get<std::vector<size_t>>(); double clear = c["clearance_vox2"];
        strides.assign(d, 1); for (int k = d - 2; k >= 0; --k) strides[k] = strides[k + 1] * dims[k + 1];
        size_t total = 1; for (auto n : dims) total *= n;
        const double INF = std::numeric_limits<double>::infinity();
        std::vector<double> f(total, INF);
        for (const auto &b : boxes) {
            std::vector<long> a(d), e(d); bool empty = false;
            for (int k = 0; k < d; ++k) {
                a[k] = std::max(0L, (long)std::ceil((b.lo[k] - origin[k]) / res - 0.5));
                e[k] = std::min((long)dims[k] - 1, (long)std::floor((b.hi[k] - origin[k]) / res - 0.5));
                if (a[k] > e[k]) empty = true;
            }
            if (empty) continue;
            std::vector<long> idx = a;
            while (true) {
                size_t c2 = 0; for (int k = 0; k < d; ++k) c2 += idx[k] * strides[k];
                f[c2] = 0;
                int k = d - 1;
                for (; k >= 0; --k) { if (++idx[k] <= e[k]) break; idx[k] = a[k]; }
                if (k < 0) break;
            }
        }
        for (int ax = 0; ax < d; ++ax) {
            size_t n = dims[ax], st = strides[ax];
            for (size_t base = 0; base < total; ++base) {
                if ((base / st) % n != 0) continue;  // first element of a line along ax
                edt1d(f, n, base, st);
            }
        }
        ok.resize(total); for (size_t i = 0; i < total; ++i) ok[i] = f[i] > clear;
    }
    bool valid(const double *p) const {
        size_t c = 0;
        for (int k = 0; k < d; ++k) {
            if (!(p[k] >= lo[k] && p[k] <= hi[k])) return false;
            double x = std::floor((p[k] - origin[k]) / res);
            size_t i = x <= 0 ? 0 : std::min((size_t)x, dims[k] - 1); c += i * strides[k];
        }
        return ok[c];
    }
};

int main(int argc, char **argv) {
    if (argc != 4) { std::cerr << "usage: fmt_ompl PROBLEM.json SAMPLES SEED\n"; return 2; }
    std::ifstream in(argv[1]); json pj; in >> pj;
    unsigned samples = std::stoul(argv[2]); unsigned long seed = std::stoul(argv[3]);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(seed);
    int d = pj["dim"];
    auto slo = pj["state_bounds"]["min"].get<std::vector<double>>(), shi = pj["state_bounds"]["max"].get<std::vector<double>>();
    std::vector<Box> boxes;
    for (auto &o : pj["obstacles"]) boxes.push_back({o["min"].get<std::vector<double>>(), o["max"].get<std::vector<double>>()});
    auto t0 = std::chrono::steady_clock::now();
    std::function<bool(const double *)> valid;
    std::shared_ptr<DiscBoxes> disc; std::shared_ptr<VoxelEdt> vox;
    std::string type = pj["collision"]["type"];
    if (type == "disc_vs_boxes") { disc = std::make_shared<DiscBoxes>(d, slo, shi, pj["robot_radius"].get<double>(), boxes, 0.25); valid = [disc](const double *p) { return disc->valid(p); }; }
    else { vox = std::make_shared<VoxelEdt>(d, slo, shi, pj["collision"], boxes); valid = [vox](const double *p) { return vox->valid(p); }; }
    auto space = std::make_shared<ob::RealVectorStateSpace>(d);
    ob::RealVectorBounds bounds(d);
    for (int k = 0; k < d; ++k) { bounds.setLow(k, slo[k]); bounds.setHigh(k, shi[k]); }
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([valid](const ob::State *s) { return valid(s->as<ob::RealVectorStateSpace::StateType>()->values); });
    si->setStateValidityCheckingResolution(pj["edge_check_resolution"].get<double>() / space->getMaximumExtent());
    si->setup();
    double setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(space), goal(space);
    for (int k = 0; k < d; ++k) { start[k] = pj["start"][k].get<double>(); goal[k] = pj["goal"]["center"][k].get<double>(); }
    pdef->addStartState(start);
    auto g = std::make_shared<ob::GoalState>(si); g->setState(goal); g->setThreshold(pj["goal"]["radius"].get<double>());
    pdef->setGoal(g);
    auto fmt = std::make_shared<og::FMT>(si);
    fmt->setNumSamples(samples); fmt->setNearestK(true); fmt->setCacheCC(true); fmt->setHeuristics(false);
    fmt->setExtendedFMT(false); fmt->setRadiusMultiplier(1.1);
    fmt->setProblemDefinition(pdef);
    fmt->setup();
    auto t1 = std::chrono::steady_clock::now();
    ob::PlannerStatus st = fmt->solve(ob::timedPlannerTerminationCondition(600.0));
    double solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    bool success = st == ob::PlannerStatus::EXACT_SOLUTION;
    json out;
    out["problem"] = pj["name"]; out["planner"] = "ompl-fmt"; out["success"] = success; out["outcome"] = st.asString();
    if (success) {
        auto path = pdef->getSolutionPath()->as<og::PathGeometric>();
        out["cost"] = path->length();
    } else out["cost"] = nullptr;
    out["solve_ms"] = solve_ms; out["setup_ms"] = setup_ms; out["samples"] = samples; out["seed"] = seed;
    auto props = fmt->getPlannerProgressProperties();
    auto it = props.find("collision checks INTEGER");
    out["collision_checks"] = it != props.end() ? std::stol(it->second()) : -1;
    struct rusage ru; getrusage(RUSAGE_SELF, &ru); out["peak_rss_kib"] = ru.ru_maxrss;
    std::cout << out.dump() << std::endl;
    return 0;
}
