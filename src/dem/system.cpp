#include "bridgelb/dem/system.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>
#include <type_traits>
#include <unordered_map>
#include <utility>

#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/laws.hpp"
#include "bridgelb/dem/neighbour.hpp"

namespace bridgelb::dem {

// Contact lists and per-contact state. Pair k joins pi[k] < or > pj[k] (search order);
// fi[k] is the force on pi[k] (the force on pj[k] is −fi[k]).
struct System::Impl {
    std::vector<int> pi, pj, pc;    // particles and coefficient index
    std::vector<Vec3> shear, roll;  // tangential spring and rolling spring history
    std::vector<Vec3> fi;
    std::vector<Vec3> tq;  // 2k: torque on pi[k], 2k + 1: on pj[k] (indexed like gent entries)
    std::vector<double> fn;
    std::vector<std::uint8_t> touch;
    std::vector<std::array<int, 3>> segs;  // (law index, begin, end)
    std::vector<int> gstart, gent;         // per-particle gather list: 2k + side
    // Wall candidates, grouped by particle (wstart), in (particle, wall, slot) order: wk is
    // the contact slot of the wall (wall_contact.hpp).
    std::vector<int> wp, ww, wk, wstart;
    std::vector<Vec3> wshear, wroll, wpoint;
    std::vector<double> wfn;
    std::vector<Vec3> wft;  // tangential force of a touching wall contact (output only)
    std::vector<std::uint8_t> wtouch;
    std::vector<PairCoeffs> coeff;  // a*ns+b, then ns*ns + a for the wall
    std::vector<LawSet> laws;
    std::vector<Vec3> x_build;
    std::vector<double> r_build;
    double skin = 0, growth = 0;
    // Σ pair + wall force and torque per particle from the last evaluation; the totals
    // Particles::f/t add gravity and the external load to these (total_force/total_torque).
    std::vector<Vec3> fc, tc;
    // Springs for the next list build from outside its lists (carry_history): a grain that
    // came from another rank, or a pair whose ghost was laid out anew.
    std::vector<ContactHistory> carried;
};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Ctx {
    const Vec3 *x, *v, *w;
    const double *r, *m;
    const std::uint8_t* active;
    const int *pi, *pj, *pc;
    const PairCoeffs* coeff;
    Vec3 *shear, *roll, *fi, *tq;
    double* fn;
    std::uint8_t* touch;
};

template <class T, class Tn, class Tr, class Tc>
struct Kernel {
    static void pairs(const Ctx& c, int b, int e, double dt) {
#pragma omp parallel for schedule(static) if (e - b > 4000)
        for (int k = b; k < e; ++k) {
            const int i = c.pi[k], j = c.pj[k];
            const Vec3 d = c.x[i] - c.x[j];
            const double rs = c.r[i] + c.r[j];
            const double d2 = d.squaredNorm();
            if (d2 >= rs * rs) {
                if (c.touch[k]) {
                    c.touch[k] = 0, c.shear[k].setZero(), c.roll[k].setZero();
                    c.fi[k].setZero(), c.tq[2 * k].setZero(), c.tq[2 * k + 1].setZero(),
                        c.fn[k] = 0;
                }
                continue;
            }
            const PairCoeffs& cf = c.coeff[c.pc[k]];
            ContactGeom g;
            g.dist = std::sqrt(d2);
            g.n = d * (1.0 / g.dist);
            g.delta = rs - g.dist;
            g.ri = c.r[i], g.rj = c.r[j];
            g.r_eff = g.ri * g.rj / rs;
            const double mi = c.m[i], mj = c.m[j];
            g.m_eff = mi * mj / (mi + mj);
            const Vec3 vrel = c.v[i] - c.v[j] - (g.ri * c.w[i] + g.rj * c.w[j]).cross(g.n);
            g.vn = vrel.dot(g.n);
            g.vt = vrel - g.vn * g.n;
            g.w_rel = c.w[i] - c.w[j];
            if constexpr (needs_rolling_inertia<Tr>)
                g.ieff = 1.0 / (1.0 / (1.4 * mi * g.ri * g.ri) + 1.0 / (1.4 * mj * g.rj * g.rj));
            const NormalResult nr = T::eval(g, cf);
            const Vec3 ft = Tn::eval(g, cf, nr, c.shear[k], dt);
            double fc = 0;
            if constexpr (!std::is_same_v<Tc, CohesionNone>)
                if (!cf.coh_active_only || (c.active[i] && c.active[j])) fc = Tc::eval(g, cf);
            const Vec3 mr = Tr::eval(g, cf, nr, c.roll[k], dt);
            const double fnt = nr.fn + fc;
            c.fi[k] = fnt * g.n + ft;
            const Vec3 nxf = g.n.cross(ft);
            c.tq[2 * k] = -g.ri * nxf + mr;
            c.tq[2 * k + 1] = -g.rj * nxf - mr;
            c.fn[k] = fnt;
            c.touch[k] = 1;
        }
    }

    // One particle–wall contact at a touching slot (geometry from wall_slot_touch).
    static void wall(const Vec3& v, const Vec3& w, double r, double m, bool active,
                     const WallTouch& t, const Vec3& vwall, const PairCoeffs& cf, Vec3& shear,
                     Vec3& roll, Vec3& F, Vec3& Tq, double& fn, double dt) {
        ContactGeom g;
        g.n = t.normal, g.delta = t.overlap;
        g.dist = t.centre_distance;
        g.ri = r, g.rj = 0, g.r_eff = r, g.m_eff = m;
        const Vec3 vrel = v - r * w.cross(g.n) - vwall;
        g.vn = vrel.dot(g.n);
        g.vt = vrel - g.vn * g.n;
        g.w_rel = w;
        if constexpr (needs_rolling_inertia<Tr>) g.ieff = 1.4 * m * r * r;
        const NormalResult nr = T::eval(g, cf);
        const Vec3 ft = Tn::eval(g, cf, nr, shear, dt);
        double fc = 0;
        if constexpr (!std::is_same_v<Tc, CohesionNone>)
            if (!cf.coh_active_only || active) fc = Tc::eval(g, cf);
        const Vec3 mr = Tr::eval(g, cf, nr, roll, dt);
        fn = nr.fn + fc;
        F = fn * g.n + ft;
        Tq = -r * g.n.cross(ft) + mr;
    }

    static double energy(const ContactGeom& g, const PairCoeffs& cf) {
        return T::energy(g, cf);
    }
};

// Evaluates the wall candidates [b, e) of one particle (grouped by wall, slots ascending):
// on(q, wall, touch) for each touching slot, off(q) for the others. Slots that find the same
// point (the two clamped faces at a primitive's own edge) count once, and a wall's fallback
// (its nearest boundary point) only when none of its other slots touched.
template <class Walls, class On, class Off>
void visit_wall_candidates(const Walls& walls, const int* ww, const int* wk, int b, int e,
                           const Vec3& x, double r, On&& on, Off&& off) {
    constexpr int kMaxPoints = 8;
    for (int q = b; q < e;) {
        const int w = ww[q];
        const auto& wall = walls[std::size_t(w)];
        const double sd = wall.shape->sdf(x);
        std::array<Vec3, kMaxPoints> found;
        int nfound = 0;
        for (; q < e && ww[q] == w; ++q) {
            const int k = wk[q];
            WallTouch t;
            bool hit = !(nfound > 0 && wall.slots.is_nearest_point(k)) &&
                       wall_slot_touch(*wall.shape, wall.slots, k, x, r, sd, t);
            for (int m = 0; hit && m < nfound; ++m)
                if ((found[std::size_t(m)] - t.point).norm() < 1e-6 * r) hit = false;
            if (hit) {
                if (nfound < kMaxPoints) found[std::size_t(nfound++)] = t.point;
                on(q, w, t);
            } else {
                off(q);
            }
        }
    }
}

using PairFn = void (*)(const Ctx&, int, int, double);
using WallFn = void (*)(const Vec3&, const Vec3&, double, double, bool, const WallTouch&,
                        const Vec3&, const PairCoeffs&, Vec3&, Vec3&, Vec3&, Vec3&, double&, double);
using EnergyFn = double (*)(const ContactGeom&, const PairCoeffs&);

// Law index (LawSet::index) → kernel types (dem/laws.hpp).
template <int I>
struct KernelOf {
    using L = LawsOf<I>;
    using K = Kernel<typename L::Normal, typename L::Tangential, typename L::Rolling,
                     typename L::Cohesion>;
};
template <std::size_t... I>
constexpr std::array<PairFn, sizeof...(I)> pair_table(std::index_sequence<I...>) {
    return {&KernelOf<int(I)>::K::pairs...};
}
template <std::size_t... I>
constexpr std::array<WallFn, sizeof...(I)> wall_table(std::index_sequence<I...>) {
    return {&KernelOf<int(I)>::K::wall...};
}
template <std::size_t... I>
constexpr std::array<EnergyFn, sizeof...(I)> energy_table(std::index_sequence<I...>) {
    return {&KernelOf<int(I)>::K::energy...};
}
const auto kPairFns = pair_table(std::make_index_sequence<LawSet::count>{});
const auto kWallFns = wall_table(std::make_index_sequence<LawSet::count>{});
const auto kEnergyFns = energy_table(std::make_index_sequence<LawSet::count>{});

// The one place the totals are formed: forces() and the refresh at the start of advance()
// both use it, so a refreshed total is bitwise the one a force evaluation would give.
inline Vec3 total_force(double m, const Vec3& g, const Vec3& fext, const Vec3& fc) {
    return (m * g + fext) + fc;
}
inline Vec3 total_torque(const Vec3& text, const Vec3& tc) {
    return text + tc;
}

// A pair's share of the diagnostics on this rank: an owned–ghost pair is evaluated on both of
// its ranks and counted on the one whose own grain has the smaller id.
inline bool counted_here(const Particles& p, int i, int j) {
    const bool gi = p.ghost[std::size_t(i)] != 0, gj = p.ghost[std::size_t(j)] != 0;
    if (!gi && !gj) return true;
    return gi ? p.id[std::size_t(j)] < p.id[std::size_t(i)]
              : p.id[std::size_t(i)] < p.id[std::size_t(j)];
}

double rayleigh_time(double r, double rho, double y, double nu) {
    const double g = y / (2 * (1 + nu));
    return M_PI * r * std::sqrt(rho / g) / (0.1631 * nu + 0.8766);
}

}  // namespace

System::System(Params p) : params_(p), impl_(std::make_unique<Impl>()) {}
System::~System() = default;

int System::add_species(const Species& s) {
    validate(s);
    if (species_index(s.name) >= 0) throw InputError("species '" + s.name + "' is defined twice");
    species_.push_back(s);
    dirty_coeffs_ = true;
    return int(species_.size()) - 1;
}

int System::species_index(const std::string& name) const {
    for (std::size_t k = 0; k < species_.size(); ++k)
        if (species_[k].name == name) return int(k);
    return -1;
}

void System::set_pair(int a, int b, const PairSpec& s) {
    validate(s, fmt::format("pair ({}, {})", species_.at(a).name, species_.at(b).name));
    pair_specs_.push_back({{std::min(a, b), std::max(a, b)}, s});
    dirty_coeffs_ = true;
}

void System::set_wall_pair(int a, const PairSpec& s) {
    validate(s, fmt::format("pair ({}, wall)", species_.at(a).name));
    pair_specs_.push_back({{a, -1}, s});
    dirty_coeffs_ = true;
}

int System::add_wall(geometry::ShapePtr shape, const Vec3& velocity) {
    const WallSlots slots(*shape);
    walls_.push_back({std::move(shape), velocity, true, slots});
    need_rebuild_ = true, forces_valid_ = false;
    return int(walls_.size()) - 1;
}

void System::set_wall_enabled(int w, bool on) {
    walls_.at(w).enabled = on;
    need_rebuild_ = true, forces_valid_ = false;
}

std::size_t System::add_particle(const Vec3& x, double radius, int sp, const Vec3& v,
                                 const Vec3& w) {
    if (sp < 0 || sp >= int(species_.size())) throw InputError(fmt::format("no species {}", sp));
    if (!(radius > 0))
        throw InputError(fmt::format("particle radius must be > 0 (got {})", radius));
    const Species& s = species_[sp];
    const double m = s.density * 4.0 / 3.0 * M_PI * radius * radius * radius;
    p_.x.push_back(x), p_.v.push_back(v), p_.w.push_back(w);
    p_.f.push_back(Vec3::Zero()), p_.t.push_back(Vec3::Zero());
    p_.fext.push_back(Vec3::Zero()), p_.text.push_back(Vec3::Zero());
    p_.r.push_back(radius), p_.m.push_back(m), p_.inv_m.push_back(1 / m);
    p_.inv_i.push_back(1 / (0.4 * m * radius * radius));
    p_.r_prog.push_back(radius);
    p_.temperature.push_back(kNaN), p_.t_active.push_back(kNaN);
    p_.species.push_back(sp);
    p_.id.push_back(next_id_++);
    p_.active.push_back(s.expansion.enabled ? 0 : 1);
    p_.fixed.push_back(0);
    p_.ghost.push_back(0);
    p_.coordination.push_back(0);
    need_rebuild_ = true, forces_valid_ = false;
    return p_.size() - 1;
}

std::size_t System::add_row(const ParticleRow& q, bool ghost) {
    if (q.species < 0 || q.species >= int(species_.size()))
        throw InputError(fmt::format("no species {}", q.species));
    p_.x.push_back(q.x), p_.v.push_back(q.v), p_.w.push_back(q.w);
    p_.f.push_back(Vec3::Zero()), p_.t.push_back(Vec3::Zero());
    p_.fext.push_back(q.fext), p_.text.push_back(q.text);
    // The same formulas as add_particle and update_expansion, so the inverses are bitwise equal.
    p_.r.push_back(q.r), p_.m.push_back(q.m), p_.inv_m.push_back(1 / q.m);
    p_.inv_i.push_back(1 / (0.4 * q.m * q.r * q.r));
    p_.r_prog.push_back(q.r_prog);
    p_.temperature.push_back(q.temperature), p_.t_active.push_back(q.t_active);
    p_.species.push_back(q.species);
    p_.id.push_back(q.id);
    next_id_ = std::max(next_id_, q.id + 1);
    p_.active.push_back(q.active);
    p_.fixed.push_back(q.fixed);
    p_.ghost.push_back(ghost ? 1 : 0);
    p_.coordination.push_back(q.coordination);
    need_rebuild_ = true, forces_valid_ = false;
    return p_.size() - 1;
}

ParticleRow System::row(std::size_t i) const {
    ParticleRow q;
    q.x = p_.x.at(i), q.v = p_.v[i], q.w = p_.w[i], q.fext = p_.fext[i], q.text = p_.text[i];
    q.r = p_.r[i], q.m = p_.m[i], q.r_prog = p_.r_prog[i];
    q.temperature = p_.temperature[i], q.t_active = p_.t_active[i];
    q.species = p_.species[i], q.coordination = p_.coordination[i], q.id = p_.id[i];
    q.active = p_.active[i], q.fixed = p_.fixed[i];
    return q;
}

std::size_t System::remove_particles(const std::function<bool(std::size_t)>& drop) {
    const std::size_t n = p_.size();
    std::vector<int> map(n, -1);
    std::size_t o = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (!drop(i)) map[i] = int(o++);
    if (o == n) return 0;
    auto compact = [&](auto& a) {
        if (a.size() != n) return;
        for (std::size_t i = 0; i < n; ++i)
            if (map[i] >= 0) a[map[i]] = a[i];
        a.resize(o);
    };
    compact(p_.x), compact(p_.v), compact(p_.w), compact(p_.f), compact(p_.t), compact(p_.fext),
        compact(p_.text), compact(p_.r), compact(p_.m), compact(p_.inv_m), compact(p_.inv_i),
        compact(p_.r_prog), compact(p_.temperature), compact(p_.t_active), compact(p_.species),
        compact(p_.id), compact(p_.active), compact(p_.fixed), compact(p_.ghost),
        compact(p_.coordination);
    Impl& I = *impl_;
    // Renumber the contact lists so their history survives the rebuild, and their last forces
    // with them, so that contacts() reads the right ones until the next evaluation.
    const std::size_t np = I.pi.size(), nw = I.wp.size();
    const bool pair_forces = I.fn.size() == np && I.fi.size() == np;
    const bool wall_forces = I.wfn.size() == nw && I.wpoint.size() == nw && I.wft.size() == nw;
    std::size_t q = 0;
    for (std::size_t k = 0; k < np; ++k) {
        const int a = map[I.pi[k]], b = map[I.pj[k]];
        if (a < 0 || b < 0) continue;
        I.pi[q] = a, I.pj[q] = b, I.shear[q] = I.shear[k], I.roll[q] = I.roll[k],
        I.touch[q] = I.touch[k];
        if (pair_forces) I.fn[q] = I.fn[k], I.fi[q] = I.fi[k];
        ++q;
    }
    I.pi.resize(q), I.pj.resize(q), I.shear.resize(q), I.roll.resize(q), I.touch.resize(q);
    if (pair_forces) I.fn.resize(q), I.fi.resize(q);
    q = 0;
    for (std::size_t k = 0; k < nw; ++k) {
        const int a = map[I.wp[k]];
        if (a < 0) continue;
        I.wp[q] = a, I.ww[q] = I.ww[k], I.wshear[q] = I.wshear[k], I.wroll[q] = I.wroll[k];
        I.wtouch[q] = k < I.wtouch.size() ? I.wtouch[k] : 0;
        if (wall_forces) I.wfn[q] = I.wfn[k], I.wpoint[q] = I.wpoint[k], I.wft[q] = I.wft[k];
        ++q;
    }
    I.wp.resize(q), I.ww.resize(q), I.wshear.resize(q), I.wroll.resize(q), I.wtouch.resize(q);
    if (wall_forces) I.wfn.resize(q), I.wpoint.resize(q), I.wft.resize(q);
    need_rebuild_ = true, forces_valid_ = false;
    return n - o;
}

std::vector<std::size_t> System::sort_spatially() {
    const std::size_t n = p_.size();
    std::vector<std::size_t> order(n);
    for (std::size_t k = 0; k < n; ++k) order[k] = k;
    if (n < 2) return order;
    Vec3 lo = p_.x[0], hi = p_.x[0];
    double rmax = 0;
    for (std::size_t i = 0; i < n; ++i)
        lo = lo.cwiseMin(p_.x[i]), hi = hi.cwiseMax(p_.x[i]), rmax = std::max(rmax, p_.r[i]);
    const double h = 2 * rmax;
    const auto nx = std::uint64_t((hi.x() - lo.x()) / h) + 1,
               ny = std::uint64_t((hi.y() - lo.y()) / h) + 1;
    std::vector<std::uint64_t> key(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 c = (p_.x[i] - lo) / h;
        key[i] = (std::uint64_t(c.z()) * ny + std::uint64_t(c.y())) * nx + std::uint64_t(c.x());
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    bool same = true;
    for (std::size_t k = 0; k < n && same; ++k) same = order[k] == k;
    if (same) return order;
    std::vector<int> map(n);
    for (std::size_t k = 0; k < n; ++k) map[order[k]] = int(k);
    auto permute = [&](auto& a) {
        if (a.size() != n) return;
        auto b = a;
        for (std::size_t k = 0; k < n; ++k) a[k] = b[order[k]];
    };
    permute(p_.x), permute(p_.v), permute(p_.w), permute(p_.f), permute(p_.t), permute(p_.fext),
        permute(p_.text), permute(p_.r), permute(p_.m), permute(p_.inv_m), permute(p_.inv_i),
        permute(p_.r_prog), permute(p_.temperature), permute(p_.t_active), permute(p_.species),
        permute(p_.id), permute(p_.active), permute(p_.fixed), permute(p_.ghost),
        permute(p_.coordination);
    Impl& I = *impl_;
    permute(I.fc), permute(I.tc), permute(I.x_build), permute(I.r_build);
    for (auto& i : I.pi) i = map[i];
    for (auto& j : I.pj) j = map[j];
    // Wall candidates stay grouped by (new) particle index.
    const std::size_t nw = I.wp.size();
    std::vector<std::size_t> wo(nw);
    for (std::size_t q = 0; q < nw; ++q) wo[q] = q;
    std::stable_sort(wo.begin(), wo.end(),
                     [&](std::size_t a, std::size_t b) { return map[I.wp[a]] < map[I.wp[b]]; });
    auto wpermute = [&](auto& a) {
        if (a.size() != nw) return;
        auto b = a;
        for (std::size_t q = 0; q < nw; ++q) a[q] = b[wo[q]];
    };
    wpermute(I.wp), wpermute(I.ww), wpermute(I.wshear), wpermute(I.wroll), wpermute(I.wpoint),
        wpermute(I.wfn), wpermute(I.wft), wpermute(I.wtouch);
    for (auto& i : I.wp) i = map[i];
    // A fresh list in the new order puts each particle's partners next to it in memory.
    if (!need_rebuild_) rebuild();
    return order;
}

PairCoeffs System::coeffs(int a, int b) {
    prepare(-1);
    const int ns = int(species_.size());
    return impl_->coeff[b < 0 ? ns * ns + a : a * ns + b];
}
LawSet System::laws(int a, int b) {
    prepare(-1);
    const int ns = int(species_.size());
    return impl_->laws[b < 0 ? ns * ns + a : a * ns + b];
}

TimeStepReport System::time_step_report() const {
    TimeStepReport rep;
    rep.rayleigh = std::numeric_limits<double>::infinity();
    std::vector<double> rmin(species_.size(), std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < p_.size(); ++i)
        rmin[p_.species[i]] = std::min(rmin[p_.species[i]], p_.r[i]);
    for (std::size_t k = 0; k < species_.size(); ++k) {
        if (!std::isfinite(rmin[k])) continue;
        const Species& s = species_[k];
        const double tr = rayleigh_time(rmin[k], s.density, s.youngs_modulus, s.poisson_ratio);
        if (tr < rep.rayleigh) {
            rep.rayleigh = tr;
            rep.critical = fmt::format("species '{}' at radius {:.4g} m", s.name, rmin[k]);
            const double ys = s.youngs_modulus / (2 * (1 - s.poisson_ratio * s.poisson_ratio));
            const double ms = 0.5 * s.density * 4.0 / 3.0 * M_PI * std::pow(rmin[k], 3);
            const double rs = 0.5 * rmin[k];
            rep.hertz = 2.868 * std::pow(ms * ms / (rs * ys * ys * params_.v_char), 0.2);
        }
    }
    rep.limit = 0.2 * rep.rayleigh;
    return rep;
}

TimeStepReport System::check_time_step(double dt) const {
    TimeStepReport rep = time_step_report();
    if (dt > rep.limit && !params_.dt_override)
        throw InputError(fmt::format(
            "DEM time step {:.4g} s exceeds 0.2 × the Rayleigh time ({:.4g} s, {}): the limit is "
            "dt ≤ {:.4g} s (Hertz contact time at {} m/s: {:.4g} s). Reduce dem.dt or set "
            "dem.dt_override = true",
            dt, rep.rayleigh, rep.critical, rep.limit, params_.v_char, rep.hertz));
    return rep;
}

void System::prepare(double dt, bool collective) {
    Impl& I = *impl_;
    if (dirty_coeffs_) {
        const int ns = int(species_.size());
        I.coeff.assign(ns * ns + ns, PairCoeffs{});
        I.laws.assign(ns * ns + ns, default_pair_.laws);
        auto spec_of = [&](int a, int b) {
            const PairSpec* found = &default_pair_;
            for (auto& [key, s] : pair_specs_)
                if (key.first == (b < 0 ? a : std::min(a, b)) &&
                    key.second == (b < 0 ? -1 : std::max(a, b)))
                    found = &s;  // the last given wins
            return *found;
        };
        for (int a = 0; a < ns; ++a) {
            const Species& A = species_[a];
            for (int b = 0; b < ns; ++b) {
                const Species& B = species_[b];
                const PairSpec s = spec_of(a, b);
                PairCoeffs c = make_coeffs(s, A.youngs_modulus, A.poisson_ratio, B.youngs_modulus,
                                           B.poisson_ratio, 0.5 * (A.restitution + B.restitution),
                                           0.5 * (A.friction + B.friction),
                                           0.5 * (A.rolling_friction + B.rolling_friction),
                                           0.5 * (A.cohesion + B.cohesion));
                c.coh_active_only =
                    A.expansion.cohesive_only_when_active || B.expansion.cohesive_only_when_active;
                I.coeff[a * ns + b] = c;
                I.laws[a * ns + b] = s.laws;
            }
            const PairSpec s = spec_of(a, -1);
            PairCoeffs c = make_coeffs(s, A.youngs_modulus, A.poisson_ratio, wall_.youngs_modulus,
                                       wall_.poisson_ratio, A.restitution, A.friction,
                                       A.rolling_friction, A.cohesion);
            c.coh_active_only = A.expansion.cohesive_only_when_active;
            I.coeff[ns * ns + a] = c;
            I.laws[ns * ns + a] = s.laws;
        }
        dirty_coeffs_ = false;
        need_rebuild_ = true, forces_valid_ = false;
    }
    // On several ranks the smallest radius is the smallest of all ranks' (every rank checks dt
    // and picks the skin alike); only the collective calls (advance, compute_forces) ask.
    double rmin = p_.size() > 0 ? *std::min_element(p_.r.begin(), p_.r.end())
                                : std::numeric_limits<double>::infinity();
    if (exchange_ && collective) rmin = exchange_->min(rmin);
    const bool choose = std::isfinite(rmin) && (collective || !exchange_);
    if (dt > 0 && choose) {
        if (dt != checked_dt_ || rmin < checked_rmin_) {
            check_time_step(dt);
            checked_dt_ = dt, checked_rmin_ = rmin;
        }
    }
    if (I.skin <= 0 && choose) {
        I.skin = skin_for(rmin);
    } else if (params_.skin > 0 && params_.skin != I.skin) {
        I.skin = params_.skin;  // changed between advance() calls: a new list with the new skin
        need_rebuild_ = true;
    }
}

void System::update_expansion() {
    const std::size_t n = p_.size();
    double growth = impl_->growth;
    for (std::size_t i = 0; i < n; ++i) {
        const Expansion& e = species_[p_.species[i]].expansion;
        if (!e.enabled) continue;
        if (!p_.active[i]) {
            const bool go = e.trigger == Expansion::Trigger::Time
                                ? time_ >= e.activation_time
                                : (!std::isnan(p_.temperature[i]) &&
                                   p_.temperature[i] >= e.activation_temperature);
            if (!go) continue;
            p_.active[i] = 1, p_.t_active[i] = time_;
        }
        const double s = time_ - p_.t_active[i];
        const double gfrac = e.law == Expansion::Law::Linear ? std::min(1.0, s / e.duration)
                                                             : 1.0 - std::exp(-s / e.duration);
        const double r = p_.r_prog[i] * (1.0 + (e.ratio - 1.0) * gfrac);
        if (r == p_.r[i]) continue;
        p_.r[i] = r;
        if (!e.conserve_mass) {
            const double m = species_[p_.species[i]].density * 4.0 / 3.0 * M_PI * r * r * r;
            p_.m[i] = m, p_.inv_m[i] = 1 / m;
        }
        p_.inv_i[i] = 1 / (0.4 * p_.m[i] * r * r);
        if (i < impl_->r_build.size()) growth = std::max(growth, r - impl_->r_build[i]);
    }
    impl_->growth = growth;
}

void System::rebuild() {
    Impl& I = *impl_;
    const int n = int(p_.size());
    const int ns = int(species_.size());
    std::vector<int> npi, npj;
    if (params_.pair_contacts) find_pairs(p_.x, p_.r, I.skin, npi, npj);
    if (!p_.ghost.empty()) {  // two ghosts: their owners evaluate the pair
        std::size_t q = 0;
        for (std::size_t k = 0; k < npi.size(); ++k)
            if (!(p_.ghost[npi[k]] && p_.ghost[npj[k]])) npi[q] = npi[k], npj[q] = npj[k], ++q;
        npi.resize(q), npj.resize(q);
    }
    const int np = int(npi.size());
    // Group pairs by law combination (stable counting sort: deterministic order).
    std::vector<int> lidx(np), start(LawSet::count + 1, 0);
    for (int k = 0; k < np; ++k) {
        lidx[k] = I.laws[p_.species[npi[k]] * ns + p_.species[npj[k]]].index();
        ++start[lidx[k] + 1];
    }
    for (int c = 0; c < LawSet::count; ++c) start[c + 1] += start[c];
    std::vector<int> order(np);
    {
        std::vector<int> pos(start.begin(), start.end() - 1);
        for (int k = 0; k < np; ++k) order[pos[lidx[k]]++] = k;
    }
    // History transfer by particle ids: the touching contacts of the old lists, then the
    // carried ones (carry_history); the first of a key wins.
    std::vector<ContactHistory> hist = springs();
    I.carried.clear();
    using PairKey = std::pair<std::int64_t, std::int64_t>;
    std::vector<std::pair<PairKey, int>> old;
    for (std::size_t e = 0; e < hist.size(); ++e)
        if (hist[e].b >= 0)
            old.push_back(
                {{std::min(hist[e].a, hist[e].b), std::max(hist[e].a, hist[e].b)}, int(e)});
    std::stable_sort(old.begin(), old.end(), [](auto& a, auto& b) { return a.first < b.first; });
    std::vector<int> pi(np), pj(np);
    std::vector<Vec3> shear(np, Vec3::Zero()), roll(np, Vec3::Zero());
    std::vector<std::uint8_t> touch(np, 0);
#pragma omp parallel for schedule(static) if (np > 4000)
    for (int q = 0; q < np; ++q) {
        const int k = order[q];
        const int i = npi[k], j = npj[k];
        pi[q] = i, pj[q] = j;
        const std::int64_t a = p_.id[i], b = p_.id[j];
        const PairKey key{std::min(a, b), std::max(a, b)};
        auto it = std::lower_bound(old.begin(), old.end(), key,
                                   [](const auto& e, const PairKey& k) { return e.first < k; });
        if (it != old.end() && it->first == key) {
            const ContactHistory& o = hist[std::size_t(it->second)];
            const double sgn = o.a == a ? 1.0 : -1.0;  // history is antisymmetric in (i, j)
            shear[q] = sgn * o.shear;
            roll[q] = sgn * o.roll;
            touch[q] = 1;
        }
    }
    I.pi = std::move(pi), I.pj = std::move(pj);
    I.shear = std::move(shear), I.roll = std::move(roll), I.touch = std::move(touch);
    I.fn.assign(np, 0.0);
    // Wall candidates: the slots of each near wall that can touch before the next rebuild.
    const int nw = int(walls_.size());
    using WallKey = std::tuple<std::int64_t, std::int64_t, int>;  // (id, −1 − wall, slot)
    std::vector<std::pair<WallKey, int>> wold;
    for (std::size_t e = 0; e < hist.size(); ++e)
        if (hist[e].b < 0) wold.push_back({{hist[e].a, hist[e].b, hist[e].slot}, int(e)});
    std::stable_sort(wold.begin(), wold.end(), [](auto& a, auto& b) { return a.first < b.first; });
    auto slots_of = [&](int i, int w, std::vector<int>& out) {
        out.clear();
        if (p_.ghost[i]) return;  // its owner has its wall contacts
        const double reach = p_.r[i] + I.skin;
        if (walls_[w].enabled && walls_[w].shape->sdf(p_.x[i]) > -reach)
            candidate_wall_slots(*walls_[w].shape, walls_[w].slots, p_.x[i], reach, out);
    };
    std::vector<int> wc(n + 1, 0);
#pragma omp parallel if (n > 2000)
    {
        std::vector<int> ks;
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
            int c = 0;
            for (int w = 0; w < nw; ++w) slots_of(i, w, ks), c += int(ks.size());
            wc[i + 1] = c;
        }
    }
    for (int i = 0; i < n; ++i) wc[i + 1] += wc[i];
    const int nwc = wc[n];
    std::vector<int> wp(nwc), ww(nwc), wk(nwc);
    std::vector<Vec3> wsh(nwc, Vec3::Zero()), wro(nwc, Vec3::Zero());
    std::vector<std::uint8_t> wt(nwc, 0);
#pragma omp parallel if (n > 2000)
    {
        std::vector<int> ks;
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
            int o = wc[i];
            for (int w = 0; w < nw; ++w) {
                slots_of(i, w, ks);
                for (int k : ks) {
                    wp[o] = i, ww[o] = w, wk[o] = k;
                    const WallKey key{p_.id[i], -1 - w, k};
                    auto it = std::lower_bound(
                        wold.begin(), wold.end(), key,
                        [](const auto& e, const WallKey& kk) { return e.first < kk; });
                    if (it != wold.end() && it->first == key) {
                        const ContactHistory& h = hist[std::size_t(it->second)];
                        wsh[o] = h.shear, wro[o] = h.roll, wt[o] = 1;
                    }
                    ++o;
                }
            }
        }
    }
    I.wp = std::move(wp), I.ww = std::move(ww), I.wk = std::move(wk);
    I.wshear = std::move(wsh), I.wroll = std::move(wro);
    I.wtouch = std::move(wt);
    I.wfn.assign(nwc, 0.0), I.wpoint.assign(nwc, Vec3::Zero()), I.wft.assign(nwc, Vec3::Zero());
    index_lists();
    I.x_build = p_.x, I.r_build = p_.r, I.growth = 0;
    need_rebuild_ = false;
    ++builds_;
}

void System::index_lists() {
    Impl& I = *impl_;
    const int n = int(p_.size());
    const int ns = int(species_.size());
    const int np = int(I.pi.size());
    // Coefficient index and law segments: the list is grouped by law combination.
    I.pc.resize(np);
    I.segs.clear();
    for (int k = 0; k < np; ++k) {
        I.pc[k] = p_.species[I.pi[k]] * ns + p_.species[I.pj[k]];
        const int law = I.laws[I.pc[k]].index();
        if (I.segs.empty() || I.segs.back()[0] != law)
            I.segs.push_back({law, k, k + 1});
        else
            I.segs.back()[2] = k + 1;
    }
    I.fi.assign(np, Vec3::Zero()), I.tq.assign(2 * std::size_t(np), Vec3::Zero());
    // Gather lists in pair order.
    I.gstart.assign(n + 1, 0);
    for (int k = 0; k < np; ++k) ++I.gstart[I.pi[k] + 1], ++I.gstart[I.pj[k] + 1];
    for (int i = 0; i < n; ++i) I.gstart[i + 1] += I.gstart[i];
    I.gent.resize(2 * std::size_t(np));
    {
        std::vector<int> pos(I.gstart.begin(), I.gstart.end() - 1);
        for (int k = 0; k < np; ++k)
            I.gent[pos[I.pi[k]]++] = 2 * k, I.gent[pos[I.pj[k]]++] = 2 * k + 1;
    }
    // Wall candidates are grouped by particle.
    I.wstart.assign(n + 1, 0);
    for (int p : I.wp) ++I.wstart[p + 1];
    for (int i = 0; i < n; ++i) I.wstart[i + 1] += I.wstart[i];
}

void System::refresh_totals() {
    Impl& I = *impl_;
    const int n = int(p_.size());
    const Vec3 g = params_.gravity;
#pragma omp parallel for schedule(static) if (n > 2000)
    for (int i = 0; i < n; ++i) {
        p_.f[i] = total_force(p_.m[i], g, p_.fext[i], I.fc[i]);
        p_.t[i] = total_torque(p_.text[i], I.tc[i]);
    }
}

void System::set_external_load(std::size_t i, const Vec3& force, const Vec3& torque) {
    p_.fext.at(i) = force, p_.text.at(i) = torque;
    if (forces_valid_ && i < impl_->fc.size()) {
        p_.f[i] = total_force(p_.m[i], params_.gravity, force, impl_->fc[i]);
        p_.t[i] = total_torque(torque, impl_->tc[i]);
    }
}

void System::forces(double dt, bool kick) {
    Impl& I = *impl_;
    const int n = int(p_.size());
    const int ns = int(species_.size());
    Ctx c{p_.x.data(), p_.v.data(), p_.w.data(), p_.r.data(),    p_.m.data(),    p_.active.data(),
          I.pi.data(), I.pj.data(), I.pc.data(), I.coeff.data(), I.shear.data(), I.roll.data(),
          I.fi.data(), I.tq.data(), I.fn.data(), I.touch.data()};
    for (auto& s : I.segs) kPairFns[s[0]](c, s[1], s[2], dt);
    I.fc.resize(n), I.tc.resize(n);
    const Vec3 g = params_.gravity;
    const double h = 0.5 * dt;
#pragma omp parallel for schedule(static) if (n > 2000)
    for (int i = 0; i < n; ++i) {
        Vec3 F = Vec3::Zero(), T = Vec3::Zero();
        int coord = 0;
        if (p_.ghost[i]) {  // its owner sums its forces
            I.fc[i] = F, I.tc[i] = T, p_.f[i] = F, p_.t[i] = T, p_.coordination[i] = 0;
            continue;
        }
        for (int q = I.gstart[i]; q < I.gstart[i + 1]; ++q) {
            const int e = I.gent[q], k = e >> 1;
            // Branch-free (the side is random): ±1 × f is exact, so F + (−1)f is F − f.
            F += double(1 - 2 * (e & 1)) * I.fi[k];
            T += I.tq[e];
            coord += I.touch[k];
        }
        const int ci = ns * ns + p_.species[i];
        visit_wall_candidates(
            walls_, I.ww.data(), I.wk.data(), I.wstart[i], I.wstart[i + 1], p_.x[i], p_.r[i],
            [&](int q, int w, const WallTouch& t) {
                Vec3 Fw, Tw;
                kWallFns[I.laws[ci].index()](p_.v[i], p_.w[i], p_.r[i], p_.m[i], p_.active[i],
                                             t, walls_[w].velocity, I.coeff[ci], I.wshear[q],
                                             I.wroll[q], Fw, Tw, I.wfn[q], dt);
                I.wpoint[q] = t.point, I.wft[q] = Fw - I.wfn[q] * t.normal;
                F += Fw, T += Tw, ++coord, I.wtouch[q] = 1;
            },
            [&](int q) {
                if (I.wtouch[q])
                    I.wtouch[q] = 0, I.wshear[q].setZero(), I.wroll[q].setZero(), I.wfn[q] = 0,
                    I.wft[q].setZero();
            });
        I.fc[i] = F, I.tc[i] = T;
        F = total_force(p_.m[i], g, p_.fext[i], F);
        T = total_torque(p_.text[i], T);
        p_.f[i] = F, p_.t[i] = T;
        p_.coordination[i] = coord;
        if (kick && !p_.fixed[i]) {  // (ghosts left above)
            p_.v[i] += h * p_.inv_m[i] * F;
            p_.w[i] += h * p_.inv_i[i] * T;
        }
    }
}

void System::exchange_and_rebuild() {
    if (exchange_) exchange_->migrate(*this);
    rebuild();
    if (!forces_kept_) return;
    forces_kept_ = false;
    // keep_share's forces hold again when every owned grain has one (ghosts: their owners').
    Impl& I = *impl_;
    const std::size_t n = p_.size();
    std::vector<Vec3> fc(n, Vec3::Zero()), tc(n, Vec3::Zero());
    bool all = true;
    for (std::size_t i = 0; i < n && all; ++i) {
        if (p_.ghost[i]) continue;
        auto it =
            std::lower_bound(kept_forces_.begin(), kept_forces_.end(), p_.id[i],
                             [](const auto& e, std::int64_t id) { return std::get<0>(e) < id; });
        all = it != kept_forces_.end() && std::get<0>(*it) == p_.id[i];
        if (all) fc[i] = std::get<1>(*it), tc[i] = std::get<2>(*it);
    }
    kept_forces_.clear();
    if (!all) return;
    I.fc = std::move(fc), I.tc = std::move(tc);
    forces_valid_ = true;
    refresh_totals();
}

void System::compute_forces() {
    prepare(-1, true);
    if (exchange_ ? exchange_->any(need_rebuild_) : need_rebuild_) exchange_and_rebuild();
    forces(0.0, false);
    forces_valid_ = true;
}

void System::advance(int nsteps, double dt) {
    if (nsteps <= 0) return;
    if (!(dt > 0)) throw InputError(fmt::format("DEM time step must be > 0 (got {})", dt));
    prepare(dt, true);
    Impl& I = *impl_;
    if (p_.size() == 0 && !exchange_) {
        time_ += nsteps * dt, steps_ += nsteps;
        return;
    }
    // On several ranks every decision that calls the exchange is taken by all ranks alike.
    auto any = [&](bool local) { return exchange_ ? exchange_->any(local) : local; };
    if (any(need_rebuild_)) exchange_and_rebuild();
    if (any(!forces_valid_))
        forces(dt, false), forces_valid_ = true;
    else
        refresh_totals();  // the load, gravity or a mass may have changed since
    bool expandable = false;
    for (auto& s : species_) expandable = expandable || s.expansion.enabled;
    const double h = 0.5 * dt;
    for (int step = 0; step < nsteps; ++step) {
        const int n = int(p_.size());
        double maxd2 = 0;
#pragma omp parallel for schedule(static) reduction(max : maxd2) if (n > 2000)
        for (int i = 0; i < n; ++i) {
            if (p_.fixed[i] || p_.ghost[i]) continue;
            p_.v[i] += h * p_.inv_m[i] * p_.f[i];
            p_.w[i] += h * p_.inv_i[i] * p_.t[i];
            p_.x[i] += dt * p_.v[i];
            maxd2 = std::max(maxd2, (p_.x[i] - I.x_build[i]).squaredNorm());
        }
        time_ += dt;
        ++steps_;
        if (expandable) update_expansion();
        // The list is rebuilt when the largest displacement and growth of all ranks' grains
        // could close the skin: the one-rank criterion, so the lists are built at the same steps.
        std::array<double, 2> moved{std::sqrt(maxd2), I.growth};
        if (exchange_) exchange_->max(moved);
        if (2.0 * (moved[0] + moved[1]) > I.skin)
            exchange_and_rebuild();
        else if (exchange_)
            exchange_->refresh(*this);
        forces(dt, true);
        forces_valid_ = true;  // a migration invalidated them; this evaluation is current
    }
}

double System::kinetic_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < p_.size(); ++i)
        if (!p_.ghost[i])
            e += 0.5 * p_.m[i] * p_.v[i].squaredNorm() + 0.5 / p_.inv_i[i] * p_.w[i].squaredNorm();
    return e;
}

double System::gravity_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < p_.size(); ++i)
        if (!p_.ghost[i]) e -= p_.m[i] * params_.gravity.dot(p_.x[i]);
    return e;
}

double System::elastic_energy() const {
    const Impl& I = *impl_;
    const int ns = int(species_.size());
    double e = 0;
    for (std::size_t k = 0; k < I.pi.size(); ++k) {
        const int i = I.pi[k], j = I.pj[k];
        const double d = (p_.x[i] - p_.x[j]).norm(), rs = p_.r[i] + p_.r[j];
        if (d >= rs || !counted_here(p_, i, j)) continue;
        ContactGeom g;
        g.delta = rs - d, g.r_eff = p_.r[i] * p_.r[j] / rs;
        g.m_eff = p_.m[i] * p_.m[j] / (p_.m[i] + p_.m[j]);
        const int ci = p_.species[i] * ns + p_.species[j];
        e += kEnergyFns[I.laws[ci].index()](g, I.coeff[ci]);
    }
    for (std::size_t i = 0; i < p_.size(); ++i) {
        const int ci = ns * ns + p_.species[i];
        visit_wall_candidates(
            walls_, I.ww.data(), I.wk.data(), I.wstart[i], I.wstart[i + 1], p_.x[i], p_.r[i],
            [&](int, int, const WallTouch& t) {
                ContactGeom g;
                g.delta = t.overlap, g.r_eff = p_.r[i], g.m_eff = p_.m[i];
                e += kEnergyFns[I.laws[ci].index()](g, I.coeff[ci]);
            },
            [](int) {});
    }
    return e;
}

std::size_t System::pair_contacts() const {
    const Impl& I = *impl_;
    std::size_t c = 0;
    for (std::size_t k = 0; k < I.touch.size(); ++k)
        c += I.touch[k] && counted_here(p_, I.pi[k], I.pj[k]);
    return c;
}
std::size_t System::wall_contacts() const {
    std::size_t c = 0;
    for (auto t : impl_->wtouch) c += t;
    return c;
}
double System::mean_coordination() const {
    const std::size_t n = owned_count();
    return n == 0 ? 0 : double(coordination_sum()) / double(n);
}

std::size_t System::owned_count() const {
    std::size_t n = 0;
    for (auto g : p_.ghost) n += g == 0;
    return n;
}

std::size_t System::coordination_sum() const {
    std::size_t s = 0;
    for (std::size_t i = 0; i < p_.size(); ++i)
        if (!p_.ghost[i]) s += std::size_t(p_.coordination[i]);
    return s;
}

double System::largest_radius() const {
    return p_.r.empty() ? 0.0 : *std::max_element(p_.r.begin(), p_.r.end());
}

double System::skin() const {
    return impl_->skin;
}

std::vector<ContactHistory> System::contact_history() const {
    const Impl& I = *impl_;
    std::vector<ContactHistory> h;
    for (std::size_t k = 0; k < I.pi.size(); ++k)
        if (I.touch[k]) h.push_back({p_.id[I.pi[k]], p_.id[I.pj[k]], 0, I.shear[k], I.roll[k]});
    for (std::size_t q = 0; q < I.wp.size(); ++q)
        if (q < I.wtouch.size() && I.wtouch[q])
            h.push_back(
                {p_.id[I.wp[q]], -1 - std::int64_t(I.ww[q]), I.wk[q], I.wshear[q], I.wroll[q]});
    return h;
}

std::vector<ContactHistory> System::springs() const {
    std::vector<ContactHistory> h = contact_history();
    h.insert(h.end(), impl_->carried.begin(), impl_->carried.end());
    return h;
}

void System::carry_history(std::vector<ContactHistory> h) {
    auto& c = impl_->carried;
    if (c.empty())
        c = std::move(h);
    else
        c.insert(c.end(), h.begin(), h.end());
}

void System::keep_share(const std::function<bool(std::size_t)>& keep) {
    Impl& I = *impl_;
    std::vector<ContactHistory> hist = contact_history();
    std::vector<std::tuple<std::int64_t, Vec3, Vec3>> kept;
    const bool valid = forces_valid_ && I.fc.size() == p_.size();
    if (valid)
        for (std::size_t i = 0; i < p_.size(); ++i)
            if (keep(i)) kept.emplace_back(p_.id[i], I.fc[i], I.tc[i]);
    remove_particles([&](std::size_t i) { return !keep(i); });
    carry_history(std::move(hist));
    std::sort(kept.begin(), kept.end(),
              [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
    kept_forces_ = std::move(kept);
    forces_kept_ = valid;  // a block without grains keeps valid (no) forces too
}

std::vector<ContactInfo> System::contacts() const {
    const Impl& I = *impl_;
    std::vector<ContactInfo> out;
    // Cohesive: the pair's law has cohesion, with energy > 0, and it acts now (activation).
    auto cohesive = [&](int c, bool active) {
        return I.laws[c].cohesion != CohesionLaw::None && I.coeff[c].k_coh > 0 &&
               (!I.coeff[c].coh_active_only || active);
    };
    for (std::size_t k = 0; k < I.pi.size(); ++k) {
        if (!I.touch[k] || !counted_here(p_, I.pi[k], I.pj[k])) continue;
        const int i = I.pi[k], j = I.pj[k];
        // The kernel's force on i is fn n + ft with n from j to i (Kernel::pairs).
        const Vec3 n = (p_.x[i] - p_.x[j]).normalized();
        out.push_back({i, j, p_.x[i], p_.x[j], I.fn[k], I.fi[k] - I.fn[k] * n,
                       cohesive(I.pc[k], p_.active[i] && p_.active[j])});
    }
    const int ns = int(species_.size());
    for (std::size_t q = 0; q < I.wp.size(); ++q)
        if (I.wtouch[q]) {
            const int i = I.wp[q];
            out.push_back({i, -1 - I.ww[q], p_.x[i], I.wpoint[q], I.wfn[q],
                           q < I.wft.size() ? I.wft[q] : Vec3::Zero(),
                           cohesive(ns * ns + p_.species[i], p_.active[i] != 0)});
        }
    return out;
}

// ---- checkpoints ---------------------------------------------------------------------

namespace {

std::vector<double> flat3(const std::vector<Vec3>& a) {
    std::vector<double> o(3 * a.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int k = 0; k < 3; ++k) o[3 * i + k] = a[i][k];
    return o;
}
template <class T, class U>
std::vector<T> cast_all(const std::vector<U>& a) {
    return std::vector<T>(a.begin(), a.end());
}

// Size and range checks of import_state, naming the array.
struct StateReader {
    void size(const char* name, std::size_t got, std::size_t want) const {
        if (got != want)
            throw InputError(
                fmt::format("DEM state: array '{}' has {} values, expected {}; the state "
                            "is damaged or from another case",
                            name, got, want));
    }
    std::vector<Vec3> vec3(const char* name, const std::vector<double>& a, std::size_t n) const {
        size(name, a.size(), 3 * n);
        std::vector<Vec3> o(n);
        for (std::size_t i = 0; i < n; ++i) o[i] = Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
        return o;
    }
    std::vector<int> index(const char* name, const std::vector<std::int64_t>& a, std::size_t n,
                           std::int64_t limit, const char* what) const {
        size(name, a.size(), n);
        std::vector<int> o(n);
        for (std::size_t k = 0; k < n; ++k) {
            if (a[k] < 0 || a[k] >= limit)
                throw InputError(
                    fmt::format("DEM state: {}[{}] = {} is not a {} (0..{}); rebuild the "
                                "System from the case the state was written from",
                                name, k, a[k], what, limit - 1));
            o[k] = int(a[k]);
        }
        return o;
    }
};

}  // namespace

SystemState System::export_state() const {
    const Impl& I = *impl_;
    SystemState s;
    s.time = time_, s.steps = steps_, s.next_id = next_id_;
    s.skin = I.skin, s.growth = I.growth;
    s.lists_valid = need_rebuild_ ? 0 : 1;
    s.forces_valid = forces_valid_ && I.fc.size() == p_.size() ? 1 : 0;
    s.x = flat3(p_.x), s.v = flat3(p_.v), s.w = flat3(p_.w);
    if (s.forces_valid) s.contact_force = flat3(I.fc), s.contact_torque = flat3(I.tc);
    s.external_force = flat3(p_.fext), s.external_torque = flat3(p_.text);
    s.radius = p_.r, s.mass = p_.m, s.radius_programmed = p_.r_prog;
    s.temperature = p_.temperature, s.t_active = p_.t_active;
    s.species = cast_all<std::int64_t>(p_.species), s.id = p_.id;
    s.coordination = cast_all<std::int64_t>(p_.coordination);
    s.active = p_.active, s.fixed = p_.fixed;
    if (s.lists_valid) {
        s.x_build = flat3(I.x_build), s.r_build = I.r_build;
        s.pair_i = cast_all<std::int64_t>(I.pi), s.pair_j = cast_all<std::int64_t>(I.pj);
        s.pair_shear = flat3(I.shear), s.pair_roll = flat3(I.roll);
        s.pair_fn = I.fn, s.pair_touch = I.touch;
        s.wall_particle = cast_all<std::int64_t>(I.wp), s.wall_index = cast_all<std::int64_t>(I.ww);
        s.wall_slot = cast_all<std::int64_t>(I.wk);
        s.wall_shear = flat3(I.wshear), s.wall_roll = flat3(I.wroll),
        s.wall_point = flat3(I.wpoint);
        s.wall_fn = I.wfn, s.wall_touch = I.wtouch;
    } else {
        // Lists due for a rebuild (grains added or removed since the last build, a restart's or
        // a migration's state before its first build): the springs that build will take over,
        // as it gathers them (the touching contacts of the old lists, then the carried ones),
        // as the touching contacts import_state reads them back from.
        const std::vector<ContactHistory> hist = springs();
        std::unordered_map<std::int64_t, std::int64_t> at;
        for (std::size_t i = 0; i < p_.size(); ++i) at[p_.id[i]] = std::int64_t(i);
        for (const auto& h : hist) {
            const auto a = at.find(h.a);
            if (a == at.end()) continue;
            if (h.b >= 0) {
                const auto b = at.find(h.b);
                if (b == at.end()) continue;
                s.pair_i.push_back(a->second), s.pair_j.push_back(b->second);
                for (int k = 0; k < 3; ++k)
                    s.pair_shear.push_back(h.shear[k]), s.pair_roll.push_back(h.roll[k]);
                s.pair_fn.push_back(0.0), s.pair_touch.push_back(1);
            } else {
                s.wall_particle.push_back(a->second), s.wall_index.push_back(-1 - h.b);
                s.wall_slot.push_back(h.slot);
                for (int k = 0; k < 3; ++k)
                    s.wall_shear.push_back(h.shear[k]), s.wall_roll.push_back(h.roll[k]),
                        s.wall_point.push_back(0.0);
                s.wall_fn.push_back(0.0), s.wall_touch.push_back(1);
            }
        }
    }
    s.wall_enabled.resize(walls_.size());
    for (std::size_t k = 0; k < walls_.size(); ++k) s.wall_enabled[k] = walls_[k].enabled ? 1 : 0;
    return s;
}

void System::import_state(const SystemState& s) {
    if (s.version != SystemState::current_version)
        throw InputError(
            fmt::format("DEM state: layout version {} is not supported (this build reads "
                        "version {})",
                        s.version, SystemState::current_version));
    prepare(-1);
    const StateReader rd;
    const std::size_t n = s.particle_count();
    const auto nn = std::int64_t(n);
    rd.size("wall_enabled", s.wall_enabled.size(), walls_.size());
    Particles p;
    p.x = rd.vec3("x", s.x, n), p.v = rd.vec3("v", s.v, n), p.w = rd.vec3("w", s.w, n);
    p.fext = rd.vec3("external_force", s.external_force, n);
    p.text = rd.vec3("external_torque", s.external_torque, n);
    const std::pair<const char*, const std::vector<double>*> scalars[] = {
        {"mass", &s.mass},
        {"radius_programmed", &s.radius_programmed},
        {"temperature", &s.temperature},
        {"t_active", &s.t_active}};
    for (auto& [name, a] : scalars) rd.size(name, a->size(), n);
    p.r = s.radius, p.m = s.mass, p.r_prog = s.radius_programmed;
    p.temperature = s.temperature, p.t_active = s.t_active;
    p.species = rd.index("species", s.species, n, std::int64_t(species_.size()), "species index");
    rd.size("id", s.id.size(), n);
    p.id = s.id;
    rd.size("coordination", s.coordination.size(), n);
    p.coordination = cast_all<int>(s.coordination);
    rd.size("active", s.active.size(), n), rd.size("fixed", s.fixed.size(), n);
    p.active = s.active, p.fixed = s.fixed;
    p.ghost.assign(n, 0);
    // The same formulas as add_particle and update_expansion, so the inverses are bitwise equal.
    p.inv_m.resize(n), p.inv_i.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (!(p.r[i] > 0) || !(p.m[i] > 0))
            throw InputError(
                fmt::format("DEM state: particle {} has radius {} and mass {}; both must "
                            "be > 0",
                            i, p.r[i], p.m[i]));
        p.inv_m[i] = 1 / p.m[i];
        p.inv_i[i] = 1 / (0.4 * p.m[i] * p.r[i] * p.r[i]);
    }
    p.f.assign(n, Vec3::Zero()), p.t.assign(n, Vec3::Zero());

    Impl I;
    I.coeff = impl_->coeff, I.laws = impl_->laws;
    I.skin = s.skin, I.growth = s.growth;
    const bool lists = s.lists_valid != 0;
    if (lists) {
        const std::size_t np = s.pair_i.size(), nw = s.wall_particle.size();
        I.x_build = rd.vec3("x_build", s.x_build, n);
        rd.size("r_build", s.r_build.size(), n);
        I.r_build = s.r_build;
        I.pi = rd.index("pair_i", s.pair_i, np, nn, "particle index");
        I.pj = rd.index("pair_j", s.pair_j, np, nn, "particle index");
        I.shear = rd.vec3("pair_shear", s.pair_shear, np),
        I.roll = rd.vec3("pair_roll", s.pair_roll, np);
        rd.size("pair_fn", s.pair_fn.size(), np), rd.size("pair_touch", s.pair_touch.size(), np);
        I.fn = s.pair_fn, I.touch = s.pair_touch;
        I.wp = rd.index("wall_particle", s.wall_particle, nw, nn, "particle index");
        for (std::size_t k = 1; k < nw; ++k)
            if (I.wp[k] < I.wp[k - 1])
                throw InputError(
                    fmt::format("DEM state: wall_particle must be non-decreasing (entry {} "
                                "is {} after {})",
                                k, I.wp[k], I.wp[k - 1]));
        I.ww = rd.index("wall_index", s.wall_index, nw, std::int64_t(walls_.size()), "wall index");
        rd.size("wall_slot", s.wall_slot.size(), nw);
        I.wk.resize(nw);
        for (std::size_t k = 0; k < nw; ++k) {
            const int count = walls_[std::size_t(I.ww[k])].slots.count();
            if (s.wall_slot[k] < 0 || s.wall_slot[k] >= count)
                throw InputError(fmt::format("DEM state: wall_slot entry {} is {}; wall {} has slots 0 … {}",
                                             k, s.wall_slot[k], I.ww[k], count - 1));
            I.wk[k] = int(s.wall_slot[k]);
        }
        I.wshear = rd.vec3("wall_shear", s.wall_shear, nw),
        I.wroll = rd.vec3("wall_roll", s.wall_roll, nw);
        I.wpoint = rd.vec3("wall_point", s.wall_point, nw);
        rd.size("wall_fn", s.wall_fn.size(), nw), rd.size("wall_touch", s.wall_touch.size(), nw);
        I.wfn = s.wall_fn, I.wtouch = s.wall_touch;
        I.wft.assign(nw, Vec3::Zero());  // not in the state: the next force evaluation fills it
    }
    if (!lists) {
        // A state without lists (one gathered from several ranks) holds the touching contacts
        // in the pair and wall arrays: their springs go by ids to the first list build.
        const std::size_t np = s.pair_i.size(), nw = s.wall_particle.size();
        const auto pi = rd.index("pair_i", s.pair_i, np, nn, "particle index");
        const auto pj = rd.index("pair_j", s.pair_j, np, nn, "particle index");
        const auto sh = rd.vec3("pair_shear", s.pair_shear, np);
        const auto ro = rd.vec3("pair_roll", s.pair_roll, np);
        for (std::size_t k = 0; k < np; ++k)
            I.carried.push_back(
                {p.id[std::size_t(pi[k])], p.id[std::size_t(pj[k])], 0, sh[k], ro[k]});
        const auto wp = rd.index("wall_particle", s.wall_particle, nw, nn, "particle index");
        const auto ww =
            rd.index("wall_index", s.wall_index, nw, std::int64_t(walls_.size()), "wall index");
        rd.size("wall_slot", s.wall_slot.size(), nw);
        const auto wsh = rd.vec3("wall_shear", s.wall_shear, nw);
        const auto wro = rd.vec3("wall_roll", s.wall_roll, nw);
        for (std::size_t k = 0; k < nw; ++k)
            I.carried.push_back({p.id[std::size_t(wp[k])], -1 - std::int64_t(ww[k]),
                                 int(s.wall_slot[k]), wsh[k], wro[k]});
    }
    const bool with_forces = s.forces_valid != 0;
    if (with_forces) {
        I.fc = rd.vec3("contact_force", s.contact_force, n);
        I.tc = rd.vec3("contact_torque", s.contact_torque, n);
    }
    // Everything checked: commit.
    p_ = std::move(p);
    *impl_ = std::move(I);
    for (std::size_t k = 0; k < walls_.size(); ++k) walls_[k].enabled = s.wall_enabled[k] != 0;
    time_ = s.time, steps_ = s.steps, next_id_ = s.next_id;
    checked_dt_ = -1, checked_rmin_ = -1;
    kept_forces_.clear(), forces_kept_ = false;
    need_rebuild_ = !lists;
    if (lists) index_lists();
    forces_valid_ = with_forces;
    if (with_forces) refresh_totals();
}

}  // namespace bridgelb::dem
