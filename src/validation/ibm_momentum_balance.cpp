// Validation: momentum balance of the resolved coupling. A closed, fully periodic box holds 20
// moving, colliding grains (ρ_p/ρ_f = 2, d = 8 dx) in fluid initially at rest. With no external
// force the total momentum
//   P = P_fluid − Σ_p I_p + Σ_p m_p U_p
// must stay constant: P_fluid = Σ_cells Σ_i c_i f_i (post-collision, i.e. the fluid's Σ ρu plus
// half the last step's force), I_p the lattice fluid's momentum inside grain p (the IB fluid
// fills the grains, Breugem 2012, J. Comput. Phys. 231:4469, Eq. 11), U_p the grain velocities.
// Grain momentum includes the virtual-mass term of motion.hpp (Schwarz et al. 2015). This checks
// that the spread force equals the marker force, that the particle equations use exactly the
// momentum the fluid lost, and that the contacts are pairwise equal and opposite.
//
// Contacts: dem::System has no periodic images, so this case uses a minimal linear soft-sphere
// spring with the minimum-image convention (F = k δ n, k chosen so a binary contact lasts
// π √(m*/k) ≈ 20 fluid steps, as Costa et al. 2015 recommend ≥ 10), local to this file.
// The first 10 grains (5 of the pairs) also get the lubrication loads the coupled driver
// applies (ibm/lubrication_loads.hpp, h_c = 0.75 dx, bounded impulse over the step), internal
// forces that must conserve P as well; its pair search has no periodic images, which only
// misses pairs across the box faces. At this Stokes number (St = (ρ_p/ρ_f) Re/9 ≈ 0.7, far
// below the ~10 where spheres rebound) the film stops those pairs before they touch, so the
// other 5 pairs, without it, keep the contacts in the test.
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include "bridgelb/ibm/coupling.hpp"
#include "bridgelb/ibm/lubrication_loads.hpp"
#include "bridgelb/ibm/motion.hpp"
#include "bridgelb/lbm/fluid.hpp"
#include "bridgelb/validation/registry.hpp"

namespace {
using namespace bridgelb;
using namespace bridgelb::ibm;


V3 total(const lbm::Fluid<>& fl, const std::vector<ibm::Sphere>& s, const ibm::ResolvedCoupling& cp, V3& fluid_part) {
    auto p = fl.total_momentum();
    V3 P{p[0], p[1], p[2]};
    auto F = fl.force_field();
    for (std::size_t i = 0; i < F.size(); i += 3) P += 0.5 * V3{F[i], F[i + 1], F[i + 2]};
    fluid_part = P;
    for (std::size_t k = 0; k < s.size(); ++k) P += s[k].momentum() - cp.enclosed_momentum()[k];
    return P;
}

validation::Result momentum_balance() {
    const int L = 40, N = 20, steps = 1000;
    const double R = 4.0, rho_p = 2.0;
    lbm::Fluid<> fl(L, L, L);
    fl.set_viscosity(0.1);
    fl.set_collision(lbm::CollisionKind::trt, 3.0 / 16.0);
    fl.initialise(1.0, {0, 0, 0});
    fl.enable_force_field();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U01(0.0, 1.0);
    std::vector<ibm::Sphere> s;
    // 10 pairs set on a collision course (gap 0.2 dx, closing speed 0.04) plus a common drift,
    // so contacts happen before the fluid has slowed the grains; pairs do not overlap others.
    while (int(s.size()) < N) {
        const V3 c{L * U01(rng), L * U01(rng), L * U01(rng)};
        V3 e{U01(rng) - 0.5, U01(rng) - 0.5, U01(rng) - 0.5};
        e = (1.0 / norm(e)) * e;
        ibm::Sphere a, b;
        a.radius = b.radius = R, a.density = b.density = rho_p;
        a.x = c - (R + 0.1) * e, b.x = c + (R + 0.1) * e;
        bool ok = true;
        for (const auto& o : s)
            for (const ibm::Sphere* q : {&a, &b}) {
                V3 d = q->x - o.x;
                for (int k = 0; k < 3; ++k) d[k] -= L * std::round(d[k] / L);
                ok = ok && norm(d) > 2 * R + 1.0;
            }
        if (!ok) continue;
        const V3 drift{0.004, 0.001 * (U01(rng) - 0.5), 0.001 * (U01(rng) - 0.5)};
        a.v = drift + 0.02 * e, b.v = drift - 0.02 * e;
        a.w = {0.002 * (U01(rng) - 0.5), 0.002 * (U01(rng) - 0.5), 0.002 * (U01(rng) - 0.5)};
        b.w = {0.002 * (U01(rng) - 0.5), 0.002 * (U01(rng) - 0.5), 0.002 * (U01(rng) - 0.5)};
        s.push_back(a), s.push_back(b);
    }
    // Fluid starts moving with each grain out to R + 1 dx (no impulsive start), at rest elsewhere.
    fl.initialise([&](int x, int y, int z, double& rho, std::array<double, 3>& u) {
        rho = 1.0, u = {0, 0, 0};
        for (const auto& g : s) {
            V3 d = V3{double(x), double(y), double(z)} - g.x;
            for (int k = 0; k < 3; ++k) d[k] -= L * std::round(d[k] / L);
            if (norm(d) < g.radius + 1.0) u = {g.v[0] + cross(g.w, d)[0], g.v[1] + cross(g.w, d)[1], g.v[2] + cross(g.w, d)[2]};
        }
    });
    const double mstar = 0.5 * s[0].mass();
    const double k = mstar * std::pow(std::numbers::pi / 20.0, 2);
    ibm::ResolvedCoupling cp;
    std::vector<ibm::Body> bodies(N);
    auto sync = [&] {
        for (int i = 0; i < N; ++i) bodies[i] = {s[i].x, s[i].v, s[i].w, s[i].radius};
    };
    sync();
    cp.initialise(fl, std::span<const ibm::Body>(bodies));
    V3 fluid0;
    const V3 P0 = total(fl, s, cp, fluid0);
    double pmag = 0;
    for (const auto& c : s) pmag += c.mass() * norm(c.v);
    std::vector<V3> Fh(N), Th(N);
    double worst = 0;
    long long contacts = 0, lubricated = 0;
    LubricationSettings ls;
    ls.cutoff = LubricationParams{}.cutoff, ls.range = LubricationParams{}.range, ls.dt = 1.0;
    LubricationLoads lub(ls, 1.0);
    const GapViscosity mu = [&](const Vec3&, double) { return fl.viscosity(); };  // ρ = 1
    const int NL = N / 2;
    std::vector<Vec3> lx(NL), lv(NL), lf(NL);
    std::vector<double> lr(NL), lm(NL);
    std::ofstream csv;
    if (auto dir = validation::output_dir(); !dir.empty()) {
        csv.open(dir + "/ibm-momentum-balance.csv");
        csv << "step,rel_drift,P_fluid_x,P_grains_x,contacts\n";
    }
    for (int n = 1; n <= steps; ++n) {
        cp.before_fluid(fl, std::span<const ibm::Body>(bodies));
        fl.step();
        cp.after_fluid(fl, std::span<const ibm::Body>(bodies), Fh, Th);
        std::vector<V3> Fc(N, V3{0, 0, 0});
        for (int i = 0; i < N; ++i)
            for (int j = i + 1; j < N; ++j) {
                V3 d = s[i].x - s[j].x;
                for (int a = 0; a < 3; ++a) d[a] -= L * std::round(d[a] / L);
                const double dist = norm(d), ov = s[i].radius + s[j].radius - dist;
                if (ov <= 0) continue;
                ++contacts;
                const V3 f = (k * ov / dist) * d;
                Fc[i] += f, Fc[j] -= f;
            }
        for (int i = 0; i < NL; ++i) {
            lx[i] = Vec3(s[i].x[0], s[i].x[1], s[i].x[2]),
            lv[i] = Vec3(s[i].v[0], s[i].v[1], s[i].v[2]);
            lr[i] = s[i].radius, lm[i] = s[i].mass(), lf[i].setZero();
        }
        lub.add({lx, lv, lr, lm}, {}, mu, lf);
        lubricated += (long long)lub.active_pairs();
        for (int i = 0; i < NL; ++i) Fc[i] += V3{lf[i].x(), lf[i].y(), lf[i].z()};
        for (int i = 0; i < N; ++i) ibm::advance(s[i], Fh[i] + Fc[i], Th[i]);
        sync();
        V3 fl_part;
        const V3 P = total(fl, s, cp, fl_part);
        const double e = norm(P - P0) / norm(P0);
        worst = std::max(worst, e);
        if (csv && n % 10 == 0) csv << n << "," << e << "," << fl_part[0] << "," << (P[0] - fl_part[0]) << "," << contacts << "\n";
    }
    V3 fl_end;
    total(fl, s, cp, fl_end);
    auto r = validation::compare("momentum-balance",
                                 "max over 1000 steps of |P(t) − P(0)|/|P(0)|, P = fluid − enclosed fluid + grains",
                                 worst, 0.0, 1e-8,
                                 "exact conservation (Newton's third law); enclosed-fluid term: Breugem 2012, J. "
                                 "Comput. Phys. 231:4469");
    r.extra["grains"] = N;
    r.extra["box"] = L;
    r.extra["d"] = 2 * R;
    r.extra["density_ratio"] = rho_p;
    r.extra["steps"] = steps;
    r.extra["contact_steps"] = contacts;  // Σ over steps of touching pairs: proves collisions happened
    r.extra["lubricated_pair_steps"] = lubricated;  // Σ over steps of pairs with a lubrication load
    r.extra["P0"] = {P0[0], P0[1], P0[2]};
    r.extra["sum_grain_momentum_magnitudes"] = pmag;
    r.extra["fluid_momentum_end"] = {fl_end[0], fl_end[1], fl_end[2]};
    r.extra["virtual_mass_CV"] = s[0].cv();
    r.extra["contact"] = "linear spring, minimum image, contact time 20 steps (local to this case)";
    return r;
}

BRIDGELB_VALIDATION("momentum-balance",
                    "20 colliding IBM grains in a periodic box: fluid + grains momentum conserved over 1000 steps",
                    momentum_balance);
}  // namespace
