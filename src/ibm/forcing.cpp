#include "bridgelb/ibm/forcing.hpp"

#include <algorithm>
#include <cmath>

#include "bridgelb/core/error.hpp"

namespace bridgelb::ibm {

MultiDirectForcing::MultiDirectForcing(ForcingParams p) : p_(p) {
    if (p_.sweeps < 1) throw InputError("ibm: forcing sweeps must be ≥ 1");
}

void MultiDirectForcing::build_markers(std::span<const Body> bodies) {
    shells_.resize(bodies.size());
    std::size_t n = 0;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
        if (shells_[b].dir.empty() || std::abs(shells_[b].radius + p_.retraction - bodies[b].radius) > 1e-12)
            shells_[b] = sphere_markers(bodies[b].radius, p_.retraction, p_.spacing);
        n += shells_[b].dir.size();
    }
    mx_.resize(n), mub_.resize(n), mf_.assign(n, V3{0, 0, 0}), mdv_.resize(n), mrho_.resize(n);
    mowner_.resize(n);
    std::size_t m = 0;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
        const Body& B = bodies[b];
        const MarkerShell& s = shells_[b];
        for (const V3& d : s.dir) {
            const V3 r = s.radius * d;
            mx_[m] = B.x + r;
            mub_[m] = B.v + cross(B.w, r);
            mdv_[m] = s.volume;
            mowner_[m] = int(b);
            ++m;
        }
    }
}

template <class Real>
void MultiDirectForcing::build_stencil(const lbm::Fluid<Real>& fl) {
    const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
    bool periodic[3];
    for (int a = 0; a < 3; ++a) periodic[a] = fl.face(lbm::Face(2 * a)).type == lbm::FaceType::periodic;
    const std::int64_t cells = fl.grid().interior_cells();
    if (std::int64_t(slot_of_.size()) != cells) slot_of_.assign(std::size_t(cells), -1);
    for (std::int64_t c : cell_) slot_of_[std::size_t(c)] = -1;  // reset last call's map
    cell_.clear();
    const int W = stencil_width(p_.kernel);
    const std::size_t nm = mx_.size();
    m_begin_.assign(nm + 1, 0);
    m_slot_.clear(), m_w_.clear();
    m_slot_.reserve(nm * W * W * W), m_w_.reserve(nm * W * W * W);
    for (std::size_t m = 0; m < nm; ++m) {
        int s0[3];
        double phi[3][4];
        for (int a = 0; a < 3; ++a) {
            s0[a] = stencil_start(p_.kernel, mx_[m][a]);
            for (int k = 0; k < W; ++k) phi[a][k] = delta1d(p_.kernel, mx_[m][a] - (s0[a] + k));
        }
        const std::size_t first = m_w_.size();
        double wsum = 0;
        for (int kz = 0; kz < W; ++kz)
            for (int ky = 0; ky < W; ++ky)
                for (int kx = 0; kx < W; ++kx) {
                    const double w = phi[0][kx] * phi[1][ky] * phi[2][kz];
                    if (w <= 0) continue;
                    int c[3] = {s0[0] + kx, s0[1] + ky, s0[2] + kz};
                    bool inside = true;
                    for (int a = 0; a < 3; ++a) {
                        if (periodic[a]) c[a] = ((c[a] % n[a]) + n[a]) % n[a];
                        else if (c[a] < 0 || c[a] >= n[a]) inside = false;
                    }
                    if (!inside || !fl.is_fluid(c[0], c[1], c[2])) continue;  // wall: drop, renormalise
                    const std::int64_t lin = fl.grid().linear(c[0], c[1], c[2]);
                    int& slot = slot_of_[std::size_t(lin)];
                    if (slot < 0) slot = int(cell_.size()), cell_.push_back(lin);
                    m_slot_.push_back(slot), m_w_.push_back(w);
                    wsum += w;
                }
        if (wsum > 0)
            for (std::size_t k = first; k < m_w_.size(); ++k) m_w_[k] /= wsum;
        m_begin_[m + 1] = int(m_w_.size());
    }
    // Transpose (counting sort by slot): slot → (marker, weight), markers in ascending order.
    const std::size_t ns = cell_.size();
    c_begin_.assign(ns + 1, 0);
    for (int s : m_slot_) ++c_begin_[std::size_t(s) + 1];
    for (std::size_t s = 0; s < ns; ++s) c_begin_[s + 1] += c_begin_[s];
    c_marker_.resize(m_slot_.size()), c_w_.resize(m_slot_.size());
    std::vector<int> fill(c_begin_.begin(), c_begin_.end() - 1);
    for (std::size_t m = 0; m < nm; ++m)
        for (int k = m_begin_[m]; k < m_begin_[m + 1]; ++k) {
            const int at = fill[std::size_t(m_slot_[std::size_t(k)])]++;
            c_marker_[std::size_t(at)] = int(m), c_w_[std::size_t(at)] = m_w_[std::size_t(k)];
        }
}

template <class Real>
void MultiDirectForcing::predict(const lbm::Fluid<Real>& fl) {
    using namespace lbm;
    using namespace lbm::d3q19;
    const int n[3] = {fl.nx(), fl.ny(), fl.nz()};
    FaceType lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = fl.face(Face(2 * a)).type, hi[a] = fl.face(Face(2 * a + 1)).type;
    const auto body = fl.body_force();
    const std::int64_t ns = std::int64_t(cell_.size());
    crho_.resize(cell_.size()), cu_.resize(cell_.size()), cf_.assign(cell_.size(), V3{0, 0, 0});
#pragma omp parallel for schedule(static)
    for (std::int64_t s = 0; s < ns; ++s) {
        const std::int64_t lin = cell_[std::size_t(s)];
        const int x = int(lin % n[0]), y = int((lin / n[0]) % n[1]), z = int(lin / (std::int64_t(n[0]) * n[1]));
        double rho = 0, j[3] = {0, 0, 0};
        for (int q = 0; q < Q; ++q) {
            int c[3] = {x - cx[q], y - cy[q], z - cz[q]};
            bool wall = false, open = false;
            for (int a = 0; a < 3; ++a) {
                if (c[a] >= 0 && c[a] < n[a]) continue;
                const FaceType t = c[a] < 0 ? lo[a] : hi[a];
                if (t == FaceType::periodic) c[a] = (c[a] + n[a]) % n[a];
                else if (t == FaceType::wall) wall = true;
                else open = true;
            }
            double f;
            if (wall || (!open && !fl.is_fluid(c[0], c[1], c[2])))
                f = double(fl.population(opp[q], x, y, z));  // halfway bounce-back (resting wall)
            else if (open)
                f = double(fl.population(q, x, y, z));       // open face: zero-gradient estimate
            else
                f = double(fl.population(q, c[0], c[1], c[2]));
            rho += f;
            j[0] += cx[q] * f, j[1] += cy[q] * f, j[2] += cz[q] * f;
        }
        crho_[std::size_t(s)] = rho;
        for (int a = 0; a < 3; ++a) cu_[std::size_t(s)][a] = (j[a] + 0.5 * body[a]) / rho;
    }
}

void MultiDirectForcing::run_sweeps() {
    const std::int64_t nm = std::int64_t(mx_.size()), ns = std::int64_t(cell_.size());
    std::vector<V3> dfm(mx_.size());
    auto interpolate = [&](std::int64_t m) {
        V3 u{0, 0, 0};
        for (int k = m_begin_[std::size_t(m)]; k < m_begin_[std::size_t(m) + 1]; ++k)
            u += m_w_[std::size_t(k)] * cu_[std::size_t(m_slot_[std::size_t(k)])];
        return u;
    };
#pragma omp parallel for schedule(static)
    for (std::int64_t m = 0; m < nm; ++m) {
        double r = 0;
        for (int k = m_begin_[std::size_t(m)]; k < m_begin_[std::size_t(m) + 1]; ++k)
            r += m_w_[std::size_t(k)] * crho_[std::size_t(m_slot_[std::size_t(k)])];
        mrho_[std::size_t(m)] = r > 0 ? r : 1.0;
    }
    auto measure = [&](int at) {
        double s2 = 0, smax = 0;
#pragma omp parallel for schedule(static) reduction(+ : s2) reduction(max : smax)
        for (std::int64_t m = 0; m < nm; ++m) {
            const double e = norm(interpolate(m) - mub_[std::size_t(m)]);
            s2 += e * e, smax = std::max(smax, e);
        }
        slip_.rms[std::size_t(at)] = nm ? std::sqrt(s2 / double(nm)) : 0.0;
        slip_.max[std::size_t(at)] = smax;
    };
    if (p_.measure_slip) slip_.rms.assign(std::size_t(p_.sweeps) + 1, 0.0), slip_.max = slip_.rms;
    else slip_.rms.clear(), slip_.max.clear();
    for (int sweep = 0; sweep < p_.sweeps; ++sweep) {
        if (p_.measure_slip) measure(sweep);
#pragma omp parallel for schedule(static)
        for (std::int64_t m = 0; m < nm; ++m) {
            const V3 u = interpolate(m);
            const V3 df = (2.0 * mrho_[std::size_t(m)]) * (mub_[std::size_t(m)] - u);
            mf_[std::size_t(m)] += df;
            dfm[std::size_t(m)] = mdv_[std::size_t(m)] * df;
        }
        // Spread as a gather over cells: race-free, fixed summation order.
#pragma omp parallel for schedule(static)
        for (std::int64_t s = 0; s < ns; ++s) {
            V3 f{0, 0, 0};
            for (int k = c_begin_[std::size_t(s)]; k < c_begin_[std::size_t(s) + 1]; ++k)
                f += c_w_[std::size_t(k)] * dfm[std::size_t(c_marker_[std::size_t(k)])];
            cf_[std::size_t(s)] += f;
            cu_[std::size_t(s)] += (0.5 / crho_[std::size_t(s)]) * f;
        }
    }
    if (p_.measure_slip) measure(p_.sweeps);
}

template <class Real>
void MultiDirectForcing::apply(lbm::Fluid<Real>& fl, std::span<const Body> bodies) {
    if (!fl.has_force_field()) fl.enable_force_field();
    std::span<double> field = fl.force_field();
    for (std::int64_t c : written_)
        for (int a = 0; a < 3; ++a) field[std::size_t(3 * c + a)] = 0.0;
    build_markers(bodies);
    build_stencil(fl);
    predict(fl);
    run_sweeps();
    const std::int64_t ns = std::int64_t(cell_.size());
#pragma omp parallel for schedule(static)
    for (std::int64_t s = 0; s < ns; ++s)
        for (int a = 0; a < 3; ++a) field[std::size_t(3 * cell_[std::size_t(s)] + a)] += cf_[std::size_t(s)][a];
    written_ = cell_;
    // Per-body sums, markers of a body are contiguous; one thread per body, fixed order.
    body_force_.assign(bodies.size(), V3{0, 0, 0});
    body_torque_.assign(bodies.size(), V3{0, 0, 0});
    std::vector<std::size_t> first(bodies.size() + 1, 0);
    for (std::size_t b = 0; b < bodies.size(); ++b) first[b + 1] = first[b] + shells_[b].dir.size();
    const std::int64_t nb = std::int64_t(bodies.size());
#pragma omp parallel for schedule(dynamic)
    for (std::int64_t b = 0; b < nb; ++b) {
        V3 F{0, 0, 0}, T{0, 0, 0};
        for (std::size_t m = first[std::size_t(b)]; m < first[std::size_t(b) + 1]; ++m) {
            const V3 fm = mdv_[m] * mf_[m];
            F += fm;
            T += cross(mx_[m] - bodies[std::size_t(b)].x, fm);
        }
        body_force_[std::size_t(b)] = F, body_torque_[std::size_t(b)] = T;
    }
}

template void MultiDirectForcing::apply<double>(lbm::Fluid<double>&, std::span<const Body>);
template void MultiDirectForcing::apply<float>(lbm::Fluid<float>&, std::span<const Body>);

}  // namespace bridgelb::ibm
