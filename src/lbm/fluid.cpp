// lbm::Fluid: set-up, link tables, boundary sweeps and diagnostics. The stream–collide kernel
// itself is a template in include/bridgelb/lbm/stream_collide.hpp.
#include "bridgelb/lbm/fluid.hpp"

#include <omp.h>
#include <sys/mman.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <unordered_map>

#include "bridgelb/core/error.hpp"

namespace bridgelb::lbm {
using namespace d3q19;

namespace detail {
// Lattice arrays start on a 64-byte line. Large ones are 2 MiB aligned and advised as
// transparent huge pages (THP is commonly in `madvise` mode, so without the advice they get
// 4 KiB pages): the kernel runs up to 19 concurrent streams (local policies: 21), and with
// 4 KiB pages every stream crosses a page, with its TLB miss and prefetch restart, every 64
// lines.
void* allocate_lattice_array(std::size_t bytes) {
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    const bool huge = bytes >= 2 * kHuge;
    const std::size_t align = huge ? kHuge : 64;
    void* p = std::aligned_alloc(align, (bytes + align - 1) / align * align);
    if (!p) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
    if (huge) madvise(p, (bytes + align - 1) / align * align, MADV_HUGEPAGE);  // advice only
#endif
    return p;
}
}  // namespace detail
using detail::allocate_lattice_array;

template <class Real>
void Fluid<Real>::Deleter::operator()(void* p) const {
    std::free(p);
}

template <class Real>
Fluid<Real>::Fluid(int nx, int ny, int nz) : g_(nx, ny, nz) {
    if (nx < 1 || ny < 1 || nz < 1)
        throw InputError("lattice size must be at least 1 cell on each axis (got " +
                         std::to_string(nx) + "×" + std::to_string(ny) + "×" + std::to_string(nz) + ")");
    flag_.assign(std::size_t(g_.interior_cells()), kFluid);
    fluid_count_ = g_.interior_cells();
    allocate();
    initialise(1.0, {0.0, 0.0, 0.0});
}

template <class Real>
void Fluid<Real>::allocate() {
    const std::size_t n = std::size_t(Q) * std::size_t(g_.cells);
    buf_.reset(static_cast<Real*>(allocate_lattice_array(n * sizeof(Real))));
    pop_ = buf_.get();
    for (int q = 0; q < Q; ++q) shift_[q] = g_.offset(cx[q], cy[q], cz[q]);
    // First touch by z-planes with the static schedule the kernel's balanced partition
    // reproduces for a box full of fluid, so pages land near the thread that uses them.
    const std::int64_t plane = g_.sx * g_.sy, C = g_.cells;
#pragma omp parallel for schedule(static)
    for (std::int64_t z = 0; z < g_.sz; ++z) {
        const std::int64_t b = (z == 0 ? 0 : g_.lead + z * plane);
        const std::int64_t e = (z == g_.sz - 1 ? C : g_.lead + (z + 1) * plane);
        for (int q = 0; q < Q; ++q)
            for (std::int64_t i = b; i < e; ++i) pop_[q * C + i] = Real(0);
    }
}

template <class Real>
void Fluid<Real>::set_viscosity(double nu) {
    if (!(nu > 0) || !std::isfinite(nu))
        throw InputError("lattice viscosity must be positive and finite (got " + std::to_string(nu) + ")");
    nu_ = nu;
}

template <class Real>
void Fluid<Real>::set_collision(CollisionKind kind, double magic) {
    if (!(magic > 0)) throw InputError("TRT magic parameter must be positive");
    kind_ = kind;
    magic_ = magic;
}

template <class Real>
void Fluid<Real>::enable_force_field() {
    if (field_.empty()) {
        field_.assign(std::size_t(3 * g_.interior_cells()), 0.0);
        const std::size_t blocks = std::size_t((g_.cells + 7) / 8);
        force_block_.assign(blocks, 0), force_all_.assign(blocks, 1);
        force_blocks_set_.clear();
    }
    force_sparse_ = false;
}
template <class Real>
void Fluid<Real>::disable_force_field() {
    field_.clear();
    field_.shrink_to_fit();
    // The kernels without a force field do not write the momentum field: it goes too (its
    // readers then sum the populations).
    momentum_.clear(), momentum_.shrink_to_fit();
    for (auto* v : {&force_block_, &force_all_}) v->clear(), v->shrink_to_fit();
    force_blocks_set_.clear();
    force_sparse_ = false;
}

template <class Real>
void Fluid<Real>::set_slit_shear_factor(std::span<const double> a) {
    if (a.empty()) {
        slit_factor_.clear(), slit_block_.clear();
        return;
    }
    const std::int64_t n = g_.interior_cells();
    if (std::int64_t(a.size()) != n)
        throw InputError("set_slit_shear_factor: expected " + std::to_string(n) +
                         " factors (one per interior cell), got " + std::to_string(a.size()));
    slit_factor_.assign(a.begin(), a.end());
    slit_block_.assign(std::size_t((g_.cells + 7) / 8), 0);
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const double f = a[std::size_t(g_.linear(x, y, z))];
                if (!(f >= 0.0) || !std::isfinite(f))
                    throw InputError("set_slit_shear_factor: factor " + std::to_string(f) +
                                     " at cell (" + std::to_string(x) + ", " + std::to_string(y) +
                                     ", " + std::to_string(z) + ") is not finite and >= 0");
                if (f > 0.0) slit_block_[std::size_t(g_.index(x, y, z) >> 3)] = 1;
            }
}

template <class Real>
void Fluid<Real>::enable_porous() {
    if (!momentum_.empty())
        throw InputError(
            "lbm: the porous formulation with the momentum field enabled (the field is the plain "
            "formulation's; the resolved mode's immersed boundary enables it)");
    const std::size_t n = std::size_t(g_.interior_cells());
    enable_force_field();
    if (eps_.empty()) {
        eps_.assign(n, 1.0);
        drag_K_.assign(n, 0.0);
        porous_u_.assign(3 * n, 0.0);
        // U of the state the lattice holds now (ε = 1, K = 0: the plain fluid's velocity).
        for (int z = 0; z < g_.nz; ++z)
            for (int y = 0; y < g_.ny; ++y)
                for (int x = 0; x < g_.nx; ++x) {
                    const std::int64_t l = g_.linear(x, y, z);
                    double r, u[3] = {0, 0, 0};
                    if (flag_[l] == kFluid) {
                        r = 0;
                        double j[3] = {0, 0, 0};
                        for (int q = 0; q < Q; ++q) {
                            const double f = value_of(pop_[slot(q, g_.index(x, y, z))], q);
                            r += f, j[0] += cx[q] * f, j[1] += cy[q] * f, j[2] += cz[q] * f;
                        }
                        for (int a = 0; a < 3; ++a) u[a] = (j[a] - 0.5 * force_at(l, a)) / r;
                    }
                    for (int a = 0; a < 3; ++a) porous_u_[3 * l + a] = u[a];
                }
    }
}

template <class Real>
void Fluid<Real>::enable_velocity_field() {
    if (porous() || !velocity_.empty()) return;
    velocity_.assign(std::size_t(3 * g_.interior_cells()), 0.0);
    fill_velocity(velocity_);
}

template <class Real>
void Fluid<Real>::enable_momentum_field() {
    if (porous())
        throw InputError(
            "lbm: the momentum field is the plain formulation's (in porous mode the kernel stores "
            "the superficial velocity U instead: porous_velocity())");
    if (!momentum_.empty()) return;
    enable_force_field();  // the kernels that write the field are the ones with a force field
    momentum_.assign(std::size_t(3 * g_.interior_cells()), 0.0);
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const std::int64_t lin = g_.linear(x, y, z), idx = g_.index(x, y, z);
                if (flag_[lin] != kFluid) continue;
                double j[3] = {0, 0, 0};
                for (int q = 1; q < Q; ++q) {
                    const double f = value_of(pop_[slot(q, idx)], q);
                    j[0] += cx[q] * f, j[1] += cy[q] * f, j[2] += cz[q] * f;
                }
                for (int a = 0; a < 3; ++a)
                    momentum_[std::size_t(3 * lin + a)] = j[a] - 0.5 * force_at(lin, a);
            }
}

template <class Real>
void Fluid<Real>::disable_porous() {
    for (auto* v : {&eps_, &drag_K_, &porous_u_}) v->clear(), v->shrink_to_fit();
}

template <class Real>
void Fluid<Real>::restore_porous(std::span<const double> eps, std::span<const double> K, std::span<const double> U) {
    const std::size_t n = std::size_t(g_.interior_cells());
    if (eps.size() != n || K.size() != n || U.size() != 3 * n)
        throw InputError("restore_porous: expected " + std::to_string(n) + " void fractions and drag coefficients and " +
                         std::to_string(3 * n) + " velocities, got " + std::to_string(eps.size()) + ", " +
                         std::to_string(K.size()) + ", " + std::to_string(U.size()));
    enable_porous();
    std::copy(eps.begin(), eps.end(), eps_.begin());
    std::copy(K.begin(), K.end(), drag_K_.begin());
    std::copy(U.begin(), U.end(), porous_u_.begin());
}

template <class Real>
void Fluid<Real>::declare_force_support(std::span<const std::int64_t> padded_cells) {
    if (field_.empty()) throw InputError("declare_force_support: the force field is not enabled");
    const std::int64_t C = g_.cells;
    for (const std::int64_t b : force_blocks_set_) force_block_[std::size_t(b)] = 0;
    force_blocks_set_.clear();
    force_sparse_ = false;  // until the list has been taken whole
    std::int64_t last = -1;  // sorted lists (the IB forcing's) repeat a block back to back
    for (const std::int64_t i : padded_cells) {
        if (i < 0 || i >= C)
            throw InputError("declare_force_support: padded index " + std::to_string(i) +
                             " outside the lattice [0, " + std::to_string(C) + ")");
        if ((i >> 3) == last) continue;
        last = i >> 3;
        std::uint8_t& f = force_block_[std::size_t(last)];
        if (!f) f = 1, force_blocks_set_.push_back(last);
    }
    force_sparse_ = true;
    // Unique over all fluids, so a writer's remembered version cannot match another fluid's.
    static std::atomic<std::uint64_t> declarations{0};
    force_version_ = ++declarations;
}

template <class Real>
void Fluid<Real>::set_face(Face f, const FaceCondition& c) {
    faces_[f] = c;
    dirty_ = true;
}

template <class Real>
void Fluid<Real>::set_flags(std::span<const std::uint8_t> flags) {
    if (std::int64_t(flags.size()) != g_.interior_cells())
        throw InputError("set_flags: expected " + std::to_string(g_.interior_cells()) + " flags, got " +
                         std::to_string(flags.size()));
    std::int64_t count = 0;
    for (std::size_t i = 0; i < flags.size(); ++i) {
        flag_[i] = flags[i] == kFluid ? kFluid : kSolid;
        count += flag_[i] == kFluid;
    }
    fluid_count_ = count;
    dirty_ = true;
}

template <class Real>
void Fluid<Real>::set_solid(int x, int y, int z, bool solid) {
    std::uint8_t& f = flag_[g_.linear(x, y, z)];
    fluid_count_ += (f == kFluid ? -1 : 0) + (solid ? 0 : 1);
    f = solid ? kSolid : kFluid;
    dirty_ = true;
}

template <class Real>
void Fluid<Real>::set_halo_flags(std::span<const std::uint8_t> padded) {
    if (std::int64_t(padded.size()) != g_.cells)
        throw InputError("set_halo_flags: expected " + std::to_string(g_.cells) +
                         " padded flags, got " + std::to_string(padded.size()));
    halo_flag_.assign(padded.begin(), padded.end());
    dirty_ = true;
}

template <class Real>
const std::vector<typename Fluid<Real>::HaloSlot>& Fluid<Real>::halo_inflow() {
    if (dirty_) finalise();
    return halo_inflow_;
}

template <class Real>
void Fluid<Real>::set_wall_links(std::span<const WallLink> links) {
    wall_links_.assign(links.begin(), links.end());
    dirty_ = true;
}

namespace {
// Equilibrium (second order in u) of direction q.
inline double feq(int q, double rho, const double u[3]) {
    const double cu = cx[q] * u[0] + cy[q] * u[1] + cz[q] * u[2];
    const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    return w[q] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * usq);
}
// The porous equilibrium of Guo & Zhao (2002), their Eq. 13: U superficial, ε the void fraction.
inline double feq_porous(int q, double rho, const double U[3], double eps) {
    const double cu = cx[q] * U[0] + cy[q] * U[1] + cz[q] * U[2];
    const double usq = U[0] * U[0] + U[1] * U[1] + U[2] * U[2];
    return w[q] * rho * (1.0 + 3.0 * cu + (4.5 * cu * cu - 1.5 * usq) / eps);
}
}  // namespace

template <class Real>
void Fluid<Real>::initialise(double rho, const std::array<double, 3>& u) {
    initialise([&](int, int, int, double& r, std::array<double, 3>& v) { r = rho, v = u; });
}

template <class Real>
void Fluid<Real>::initialise(
    const std::function<void(int, int, int, double&, std::array<double, 3>&)>& fn) {
    // The lattice holds post-collision values, whose momentum is ρu + F/2 (Guo forcing), in
    // the places of step 0 (slot()).
    steps_ = 0;
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                double rho = 1.0;
                std::array<double, 3> u{0, 0, 0};
                fn(x, y, z, rho, u);
                const std::int64_t l = g_.linear(x, y, z), i = g_.index(x, y, z);
                double v[3];
                for (int a = 0; a < 3; ++a) v[a] = u[a] + 0.5 * force_at(l, a) / rho;
                if (porous()) {
                    for (int q = 0; q < Q; ++q)
                        pop_[slot(q, i)] = stored_of(feq_porous(q, rho, v, eps_[l]), q);
                    for (int a = 0; a < 3; ++a) porous_u_[3 * l + a] = u[a];
                } else {
                    for (int q = 0; q < Q; ++q) pop_[slot(q, i)] = stored_of(feq(q, rho, v), q);
                }
            }
    if (nu_local_) reset_local_viscosity(nu_);
    shear_rate_valid_ = false;
}

template <class Real>
void Fluid<Real>::reset_local_viscosity(double nu) {
    const std::int64_t C = g_.cells;
    if (!nu_local_) {
        nu_local_.reset(
            static_cast<double*>(allocate_lattice_array(std::size_t(C) * sizeof(double))));
        gamma_.reset(static_cast<double*>(allocate_lattice_array(std::size_t(C) * sizeof(double))));
    }
    double* nu_cell = nu_local_.get();
    double* gam = gamma_.get();
    // First touch (on allocation) by z-planes like the populations.
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < C; ++i) nu_cell[i] = nu, gam[i] = 0.0;
    shear_rate_valid_ = false;
}

template <class Real>
const std::vector<double>& Fluid<Real>::local_viscosity() const {
    nu_export_.clear();
    if (!nu_local_) return nu_export_;
    nu_export_.resize(std::size_t(g_.interior_cells()));
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x)
                nu_export_[g_.linear(x, y, z)] = nu_local_[g_.index(x, y, z)];
    return nu_export_;
}

template <class Real>
void Fluid<Real>::restore_local_viscosity(std::span<const double> nu) {
    reset_local_viscosity(nu_);
    const std::int64_t n = std::min<std::int64_t>(std::int64_t(nu.size()), g_.interior_cells());
    for (std::int64_t l = 0; l < n; ++l) {
        const int x = int(l % g_.nx), y = int((l / g_.nx) % g_.ny), z = int(l / (std::int64_t(g_.nx) * g_.ny));
        nu_local_[g_.index(x, y, z)] = nu[std::size_t(l)];
    }
}

// ---- link tables ---------------------------------------------------------------------------

template <class Real>
void Fluid<Real>::finalise() {
    const std::int64_t C = g_.cells;
    const int n[3] = {g_.nx, g_.ny, g_.nz};
    static const char* axis_name[3] = {"x", "y", "z"};
    bool periodic[3];
    for (int a = 0; a < 3; ++a) {
        const bool lo = faces_[2 * a].type == FaceType::periodic;
        const bool hi = faces_[2 * a + 1].type == FaceType::periodic;
        if (lo != hi)
            throw InputError(std::string("faces ") + axis_name[a] + "_lo and " + axis_name[a] +
                             "_hi: a periodic face needs a periodic opposite face");
        periodic[a] = lo;
    }
    for (int f = 0; f < 6; ++f) {
        const auto& fc = faces_[f];
        if (fc.type == FaceType::velocity && !fc.profile.empty()) {
            const int a = f / 2;
            const std::int64_t na = n[a == 0 ? 1 : 0], nb = n[a == 2 ? 1 : 2];
            if (std::int64_t(fc.profile.size()) != 3 * na * nb)
                throw InputError("velocity profile of face " + std::to_string(f) + ": expected " +
                                 std::to_string(3 * na * nb) + " values, got " +
                                 std::to_string(fc.profile.size()));
        }
        if (fc.type == FaceType::pressure && !(fc.rho > 0))
            throw InputError("pressure face " + std::to_string(f) + ": density must be positive");
    }

    // Runs of fluid cells along x.
    runs_ = {};
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx;) {
                if (flag_[g_.linear(x, y, z)] != kFluid) {
                    ++x;
                    continue;
                }
                int e = x;
                while (e < g_.nx && flag_[g_.linear(e, y, z)] == kFluid) ++e;
                runs_.runs.push_back({g_.index(x, y, z), g_.linear(x, y, z), e - x});
                runs_.prefix.push_back(runs_.prefix.back() + (e - x));
                x = e;
            }

    std::unordered_map<std::int64_t, double> qmap;
    for (const auto& wl : wall_links_) {
        if (!g_.interior(wl.x, wl.y, wl.z) || wl.dir < 1 || wl.dir >= Q || !(wl.q > 0) || wl.q > 1)
            throw InputError("wall link out of range (cell, direction or q ∉ (0, 1])");
        qmap[g_.linear(wl.x, wl.y, wl.z) * Q + wl.dir] = wl.q;
    }

    auto wrap = [&](int m[3]) {
        for (int a = 0; a < 3; ++a)
            if (periodic[a]) m[a] = (m[a] % n[a] + n[a]) % n[a];
    };
    // Halo faces: the ghost cells behind them are cells of neighbouring blocks, flagged by
    // set_halo_flags(); a fluid one streams into this block through halo_inflow().
    bool halo[6], any_halo = false;
    for (int f = 0; f < 6; ++f) any_halo |= halo[f] = faces_[f].type == FaceType::halo;
    if (any_halo && std::int64_t(halo_flag_.size()) != C)
        throw InputError(
            "a block with halo faces needs the flags of its ghost cells (set_halo_flags)");
    // Outside the box behind halo faces only (and at least one): a neighbouring block's cell.
    auto across_halo = [&](const int m[3]) {
        bool out = false;
        for (int a = 0; a < 3; ++a) {
            if (m[a] >= 0 && m[a] < n[a]) continue;
            if (!halo[2 * a + (m[a] < 0 ? 0 : 1)]) return false;
            out = true;
        }
        return out;
    };
    auto solid = [&](const int m[3]) {
        if (g_.interior(m[0], m[1], m[2])) return flag_[g_.linear(m[0], m[1], m[2])] != kFluid;
        return halo_flag_[std::size_t(g_.index(m[0], m[1], m[2]))] != kFluid;  // across a halo face
    };
    halo_inflow_.clear();

    std::vector<Link> links;  // pull convention: slot = q·cells + index
    mass_fix_.clear();
    // Per fluid cell with links: its range in `links`, whether one of them reads a halo slot.
    struct CellLinks {
        std::int64_t cell, begin, end;
        bool interpolated, reads_halo;
    };
    std::vector<CellLinks> cell_links;
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                if (flag_[g_.linear(x, y, z)] != kFluid) continue;
                const std::int64_t xi = g_.index(x, y, z);
                const std::size_t first_link = links.size();
                bool interpolated = false, reads_halo = false;
                for (int i = 1; i < Q; ++i) {
                    const int nn[3] = {x - cx[i], y - cy[i], z - cz[i]};
                    int m[3] = {nn[0], nn[1], nn[2]};
                    wrap(m);
                    const std::int64_t dst = i * C + g_.index(nn[0], nn[1], nn[2]);
                    const std::int64_t bb_src = opp[i] * C + xi;
                    auto halfway = [&] { links.push_back({dst, bb_src, bb_src, 1.0, 0.0}); };
                    // out: axes left through a non-halo face; across: through a halo face
                    int out = 0, out_axis = -1, across = 0;
                    bool wall = false;
                    for (int a = 0; a < 3; ++a)
                        if (m[a] < 0 || m[a] >= n[a]) {
                            const int f = 2 * a + (m[a] < 0 ? 0 : 1);
                            if (halo[f]) {
                                ++across;
                                continue;
                            }
                            ++out, out_axis = a;
                            wall = wall || faces_[f].type == FaceType::wall;
                        }
                    const bool moved = m[0] != nn[0] || m[1] != nn[1] || m[2] != nn[2];
                    if (out == 0) {
                        if (!solid(m)) {
                            // A neighbouring block's fluid cell: its f*_i is copied into the
                            // ghost slot this cell pulls from (at the unwrapped place).
                            if (across)
                                halo_inflow_.push_back({nn[0], nn[1], nn[2], i});
                            else if (moved)
                                links.push_back(
                                    {dst, i * C + g_.index(m[0], m[1], m[2]), 0, 1.0, 0.0});
                            continue;
                        }
                        auto it = qmap.find(g_.linear(x, y, z) * Q + opp[i]);
                        if (it == qmap.end()) {
                            halfway();
                            continue;
                        }
                        const double q = it->second;
                        interpolated = true;
                        if (q >= 0.5) {
                            links.push_back({dst, bb_src, i * C + xi, 1.0 / (2 * q), (2 * q - 1) / (2 * q)});
                            continue;
                        }
                        // q < ½ needs the next fluid node away from the wall, x + c_i.
                        const int p_raw[3] = {x + cx[i], y + cy[i], z + cz[i]};
                        int p[3] = {p_raw[0], p_raw[1], p_raw[2]};
                        wrap(p);
                        if (g_.interior(p[0], p[1], p[2]) && !solid(p)) {
                            links.push_back({dst, bb_src, opp[i] * C + g_.index(p[0], p[1], p[2]),
                                              2 * q, 1 - 2 * q});
                        } else if (across_halo(p) && !solid(p)) {
                            // On a neighbouring block: the halo brings its f*_ī to the ghost
                            // slot x pulls direction ī from, at the unwrapped place.
                            links.push_back({dst, bb_src,
                                             opp[i] * C + g_.index(p_raw[0], p_raw[1], p_raw[2]),
                                             2 * q, 1 - 2 * q});
                            reads_halo = true;
                        } else {
                            halfway();  // one-cell gap: fall back to halfway bounce-back
                        }
                        continue;
                    }
                    if (wall || out > 1) {  // wall face, or an edge between two open faces
                        halfway();
                        continue;
                    }
                    // One open (velocity/pressure) face: the sweep fills its ghost plane when the
                    // interior cell behind it is fluid.
                    int b[3] = {m[0], m[1], m[2]};
                    b[out_axis] = m[out_axis] < 0 ? 0 : n[out_axis] - 1;
                    if (solid(b)) {
                        halfway();
                    } else if (across) {  // b's face sweep runs on the block that holds b
                        halo_inflow_.push_back({nn[0], nn[1], nn[2], i});
                    } else if (moved) {
                        links.push_back({dst, i * C + g_.index(m[0], m[1], m[2]), 0, 1.0, 0.0});
                    }
                }
                if (links.size() > first_link)
                    cell_links.push_back({xi, std::int64_t(first_link), std::int64_t(links.size()),
                                          interpolated, reads_halo});
            }
    for (auto& l : links)
        if (l.cb == 0.0) l.b = l.a;
    // The overlapped step's second part (set_halo_overlap): cells that pull from a halo slot,
    // cells with a link that reads one, and the cells owning the slots those links read
    // (slot(q, i) is read and rewritten by the collision of cell i + c_q only: AA).
    std::vector<std::uint8_t> late(std::size_t(C), 0), fluid_at(std::size_t(C), 0);
    for (const auto& r : runs_.runs) std::fill_n(fluid_at.begin() + r.idx, r.len, std::uint8_t(1));
    for (const auto& h : halo_inflow_) late[std::size_t(g_.index(h.x, h.y, h.z) + shift_[h.q])] = 1;
    auto owner_late = [&](std::int64_t s) {
        const int q = int(s / C);
        const std::int64_t o = s - q * C + shift_[q];
        if (o >= 0 && o < C && fluid_at[std::size_t(o)]) late[std::size_t(o)] = 1;
    };
    for (const auto& cl : cell_links)
        if (cl.reads_halo) {
            late[std::size_t(cl.cell)] = 1;
            for (std::int64_t k = cl.begin; k < cl.end; ++k)
                owner_late(links[std::size_t(k)].a), owner_late(links[std::size_t(k)].b);
        }
    // Links (and mass fixes) of the first part first; a cell's links stay together.
    {
        std::vector<Link> ordered;
        ordered.reserve(links.size());
        for (int part = 0; part < 2; ++part) {
            for (const auto& cl : cell_links) {
                if (cl.reads_halo != (part == 1)) continue;
                const std::int64_t b = std::int64_t(ordered.size());
                ordered.insert(ordered.end(), links.begin() + cl.begin, links.begin() + cl.end);
                if (cl.interpolated)
                    mass_fix_.push_back({cl.cell, b, std::int64_t(ordered.size())});
            }
            if (part == 0)
                links_after_halo_ = std::int64_t(ordered.size()),
                mass_fix_after_halo_ = std::int64_t(mass_fix_.size());
        }
        links.swap(ordered);
    }
    // The runs cut into the two parts at the aligned 8-cell blocks of the padded index.
    runs_before_halo_ = {}, runs_after_halo_ = {};
    for (const auto& r : runs_.runs) {
        int k = 0;
        while (k < r.len) {
            int e = k;
            bool part = false;
            bool first = true;
            while (e < r.len) {
                const int block_end = std::min<int>(r.len, int(((r.idx + e) / 8 + 1) * 8 - r.idx));
                bool any = false;
                for (int j = e; j < block_end; ++j) any = any || late[std::size_t(r.idx + j)];
                if (first)
                    part = any, first = false;
                else if (any != part)
                    break;
                e = block_end;
            }
            RunSet& set = part ? runs_after_halo_ : runs_before_halo_;
            set.runs.push_back({r.idx + k, r.lin + k, e - k});
            set.prefix.push_back(set.prefix.back() + (e - k));
            k = e;
        }
    }
    // The same links in the places of each step parity (slot()): q·cells + index ↦
    // slot(q, index). Every position a link names is interior or a ghost reached along c_q
    // from the interior, so the mapped slot stays inside the array.
    for (int parity = 0; parity < 2; ++parity) {
        auto map = [&](std::int64_t s) {
            const int q = int(s / C);
            const std::int64_t i = s - q * C;
            return parity ? opp[q] * C + i : q * C + i + shift_[q];
        };
        links_[parity].resize(links.size());
        for (std::size_t k = 0; k < links.size(); ++k) {
            const Link& l = links[k];
            links_[parity][k] = {map(l.dst), map(l.a), map(l.b), l.ca, l.cb};
        }
    }

    for (int f = 0; f < 6; ++f) {
        face_cells_[f].clear();
        const auto t = faces_[f].type;
        if (t != FaceType::velocity && t != FaceType::pressure) continue;
        const int a = f / 2, ta = a == 0 ? 1 : 0, tb = a == 2 ? 1 : 2;
        for (int vb = 0; vb < n[tb]; ++vb)
            for (int va = 0; va < n[ta]; ++va) {
                int c[3];
                c[a] = (f % 2 == 0) ? 0 : n[a] - 1;
                c[ta] = va, c[tb] = vb;
                if (solid(c)) continue;
                int gpos[3] = {c[0], c[1], c[2]};
                gpos[a] = (f % 2 == 0) ? -1 : n[a];
                int b2[3] = {c[0], c[1], c[2]};
                b2[a] += (f % 2 == 0) ? 1 : -1;
                const bool has_next = b2[a] >= 0 && b2[a] < n[a] && !solid(b2);
                face_cells_[f].push_back({g_.index(gpos[0], gpos[1], gpos[2]), g_.index(c[0], c[1], c[2]),
                                          has_next ? g_.index(b2[0], b2[1], b2[2]) : g_.index(c[0], c[1], c[2]),
                                          std::int64_t(va) + std::int64_t(n[ta]) * vb});
            }
    }
    dirty_ = false;
}

template <class Real>
std::int64_t Fluid<Real>::halo_dependent_cells() {
    if (dirty_) finalise();
    return runs_after_halo_.prefix.back();
}

template <class Real>
void Fluid<Real>::apply_boundaries() {
    sweep_faces();
    // The neighbouring blocks' populations (and the values their face sweeps just wrote)
    // before any link reads them.
    // (A block may have nothing to receive and still send: the fill runs whenever it is set.)
    if (halo_fill_)
        halo_fill_();
    else if (!halo_inflow_.empty())
        throw RunError("a block with halo faces stepped without its halo exchange (set_halo_fill)");
    apply_links(0, std::int64_t(mass_fix_.size()), 0, std::int64_t(links_[steps_ & 1].size()));
}

template <class Real>
void Fluid<Real>::sweep_faces() {
    Real* s = pop_;
    const int nxy = g_.nx * g_.ny;
    for (int f = 0; f < 6; ++f) {
        const auto& fc = faces_[f];
        const auto& cells = face_cells_[f];
        const bool vel = fc.type == FaceType::velocity;
        const std::int64_t ncells = std::int64_t(cells.size());
        if (ncells == 0) continue;
        // Only the ghost's populations that stream into the domain are ever pulled (and only
        // they have a place in the array at every parity; slot()).
        const int a = f / 2, inward = f % 2 == 0 ? 1 : -1;
        int in_q[Q], n_in = 0;
        for (int q = 0; q < Q; ++q)
            if ((a == 0 ? cx[q] : a == 1 ? cy[q] : cz[q]) == inward) in_q[n_in++] = q;
#pragma omp parallel for schedule(static) if (ncells > 2048)
        for (std::int64_t k = 0; k < ncells; ++k) {
            const auto& c = cells[k];
            // Interior linear index of the inner cell, for the force (inverse of index()).
            const std::int64_t r = c.inner - g_.lead;
            const int x = int(r % g_.sx) - 1, y = int((r / g_.sx) % g_.sy) - 1, z = int(r / (g_.sx * g_.sy)) - 1;
            const std::int64_t lin = x + std::int64_t(g_.nx) * y + std::int64_t(nxy) * z;
            double rho_b, u_b[3];
            moments(c.inner, lin, rho_b, u_b);
            double rho_g = rho_b, u_g[3] = {u_b[0], u_b[1], u_b[2]};
            if (vel) {
                for (int a = 0; a < 3; ++a)
                    u_g[a] = fc.profile.empty() ? fc.u[a] : fc.profile[3 * c.prof + a];
                // The ghost's density extrapolated linearly from the two cells behind the face
                // (zero gradient where there is one): behind a resistance (a Darcy bed, a
                // clogged mouth) the pressure gradient per cell is large against the velocity,
                // and the zero-gradient density let 2–6 % of the imposed flux go missing.
                if (c.next != c.inner) {
                    double rho_n = 0;
                    for (int q = 0; q < Q; ++q) rho_n += value_of(s[slot(q, c.next)], q);
                    rho_g = 2.0 * rho_b - rho_n;
                }
            } else {
                rho_g = fc.rho;
            }
            if (porous()) {  // the porous equilibrium at the face cell's ε; U superficial
                const double e = eps_[lin];
                for (int k2 = 0; k2 < n_in; ++k2) {
                    const int q = in_q[k2];
                    s[slot(q, c.ghost)] =
                        stored_of(feq_porous(q, rho_g, u_g, e) + value_of(s[slot(q, c.inner)], q) -
                                      feq_porous(q, rho_b, u_b, e),
                                  q);
                }
                continue;
            }
            for (int k2 = 0; k2 < n_in; ++k2) {
                const int q = in_q[k2];
                s[slot(q, c.ghost)] = stored_of(
                    feq(q, rho_g, u_g) + value_of(s[slot(q, c.inner)], q) - feq(q, rho_b, u_b), q);
            }
        }
    }
}

template <class Real>
void Fluid<Real>::apply_links(std::int64_t m0, std::int64_t m1, std::int64_t l0, std::int64_t l1) {
    Real* s = pop_;
    // A link's slots all hold one direction's pair (q, q̄: the same wᵢ), read as fᵢ (value_of).
    const std::int64_t C = g_.cells;
    auto direction = [C](std::int64_t slot_index) { return int(slot_index / C); };
    auto at = [&](std::int64_t slot_index) {
        return value_of(s[slot_index], direction(slot_index));
    };
    const Link* L = links_[steps_ & 1].data();
    if (bouzidi_mass_fix_) {
        // Interpolated bounce-back returns a little more or less than the mass that left the
        // cell (defect = value − f*_ī(x), and a = f*_ī(x) for these links); give the defect back
        // through the cell's rest population, which carries no momentum and streams nowhere.
        const MassFix* M = mass_fix_.data();
#pragma omp parallel for schedule(static) if (m1 - m0 > 4096)
        for (std::int64_t k = m0; k < m1; ++k) {
            double defect = 0;
            for (std::int64_t j = M[k].begin; j < M[k].end; ++j)
                if (L[j].a != L[j].b || L[j].ca != 1.0)
                    defect += (L[j].ca - 1.0) * at(L[j].a) + L[j].cb * at(L[j].b);
            const std::int64_t rest = slot(0, M[k].cell);
            s[rest] = stored_of(value_of(s[rest], 0) - defect, 0);
        }
    }
#pragma omp parallel for schedule(static) if (l1 - l0 > 16384)
    for (std::int64_t k = l0; k < l1; ++k)
        s[L[k].dst] = stored_of(L[k].ca * at(L[k].a) + L[k].cb * at(L[k].b), direction(L[k].dst));
}

// ---- diagnostics ---------------------------------------------------------------------------

template <class Real>
void Fluid<Real>::moments(std::int64_t idx, std::int64_t lin, double& rho, double u[3]) const {
    double r = 0, j[3] = {0, 0, 0};
    for (int q = 0; q < Q; ++q) {
        const double f = value_of(pop_[slot(q, idx)], q);
        r += f;
        j[0] += cx[q] * f, j[1] += cy[q] * f, j[2] += cz[q] * f;
    }
    rho = r;
    if (!porous_u_.empty()) {  // porous: the U the collision used (its force holds −K U/ε)
        for (int a = 0; a < 3; ++a) u[a] = porous_u_[3 * lin + a];
        return;
    }
    // Post-collision momentum is ρu + F/2 (Guo forcing), so u = (Σ c f* − F/2)/ρ.
    for (int a = 0; a < 3; ++a) u[a] = (j[a] - 0.5 * force_at(lin, a)) / r;
}

template <class Real>
double Fluid<Real>::density_at(std::int64_t lin) const {
    const int x = int(lin % g_.nx), y = int((lin / g_.nx) % g_.ny), z = int(lin / (std::int64_t(g_.nx) * g_.ny));
    const std::int64_t i = g_.index(x, y, z);
    double r = 0;
    for (int q = 0; q < Q; ++q) r += value_of(pop_[slot(q, i)], q);
    return r;
}

template <class Real>
double Fluid<Real>::viscosity_at(std::int64_t lin) const {
    if (!nu_local_) return nu_;
    // Two divisions, not three: the unresolved coupling asks this at every kernel cell of every
    // grain, each step (4.6 % of a reference-study member's samples with three).
    const std::int64_t row = lin / g_.nx, z = row / g_.ny;
    const int x = int(lin - row * g_.nx), y = int(row - z * g_.ny);
    return nu_local_[g_.index(x, y, int(z))];
}

template <class Real>
std::array<double, 3> Fluid<Real>::population_momentum() const {
    double px = 0, py = 0, pz = 0;
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                if (flag_[g_.linear(x, y, z)] != kFluid) continue;
                const std::int64_t i = g_.index(x, y, z);
                for (int q = 0; q < Q; ++q) {
                    const double f = value_of(pop_[slot(q, i)], q);
                    px += cx[q] * f, py += cy[q] * f, pz += cz[q] * f;
                }
            }
    return {px, py, pz};
}

template <class Real>
double Fluid<Real>::density(int x, int y, int z) const {
    double r, u[3];
    moments(g_.index(x, y, z), g_.linear(x, y, z), r, u);
    return r;
}

template <class Real>
std::array<double, 3> Fluid<Real>::velocity(int x, int y, int z) const {
    double r, u[3];
    moments(g_.index(x, y, z), g_.linear(x, y, z), r, u);
    return {u[0], u[1], u[2]};
}

template <class Real>
double Fluid<Real>::total_mass() const {
    double m = 0;
    const std::int64_t nz = g_.nz;
#pragma omp parallel for reduction(+ : m) schedule(static)
    for (std::int64_t z = 0; z < nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                if (flag_[g_.linear(x, y, int(z))] != kFluid) continue;
                const std::int64_t i = g_.index(x, y, int(z));
                for (int q = 0; q < Q; ++q) m += value_of(pop_[slot(q, i)], q);
            }
    return m;
}

template <class Real>
std::array<double, 3> Fluid<Real>::total_momentum() const {
    double px = 0, py = 0, pz = 0;
    const std::int64_t nz = g_.nz;
#pragma omp parallel for reduction(+ : px, py, pz) schedule(static)
    for (std::int64_t z = 0; z < nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const std::int64_t l = g_.linear(x, y, int(z));
                if (flag_[l] != kFluid) continue;
                double r, u[3];
                moments(g_.index(x, y, int(z)), l, r, u);
                px += r * u[0], py += r * u[1], pz += r * u[2];
            }
    return {px, py, pz};
}

template <class Real>
MaxSpeed Fluid<Real>::max_speed() const {
    MaxSpeed best;
    best.value = -1;
#pragma omp parallel
    {
        MaxSpeed mine;
        mine.value = -1;
#pragma omp for schedule(static) nowait
        for (int z = 0; z < g_.nz; ++z)
            for (int y = 0; y < g_.ny; ++y)
                for (int x = 0; x < g_.nx; ++x) {
                    const std::int64_t l = g_.linear(x, y, z);
                    if (flag_[l] != kFluid) continue;
                    double r, u[3];
                    moments(g_.index(x, y, z), l, r, u);
                    const double s = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
                    if (s > mine.value) mine = {s, {x, y, z}};
                }
#pragma omp critical
        if (mine.value > best.value ||
            (mine.value == best.value && g_.linear(mine.cell[0], mine.cell[1], mine.cell[2]) <
                                             g_.linear(best.cell[0], best.cell[1], best.cell[2])))
            best = mine;
    }
    if (best.value < 0) best.value = 0;
    return best;
}

template <class Real>
Health Fluid<Real>::check_health(double u_limit) const {
    // The first bad cell in x-fastest order, so the answer does not depend on threading.
    std::int64_t first_nan = std::numeric_limits<std::int64_t>::max();
    std::int64_t first_fast = first_nan;
#pragma omp parallel for reduction(min : first_nan, first_fast) schedule(static)
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const std::int64_t l = g_.linear(x, y, z);
                if (flag_[l] != kFluid) continue;
                double r, u[3];
                moments(g_.index(x, y, z), l, r, u);
                const double s2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                if (!std::isfinite(r) || !std::isfinite(s2)) first_nan = std::min(first_nan, l);
                else if (s2 > u_limit * u_limit) first_fast = std::min(first_fast, l);
            }
    Health h;
    const std::int64_t bad = first_nan != std::numeric_limits<std::int64_t>::max() ? first_nan : first_fast;
    if (bad == std::numeric_limits<std::int64_t>::max()) return h;
    h.ok = false;
    const int x = int(bad % g_.nx), y = int((bad / g_.nx) % g_.ny), z = int(bad / (std::int64_t(g_.nx) * g_.ny));
    h.cell = {x, y, z};
    double r, u[3];
    moments(g_.index(x, y, z), bad, r, u);
    if (!std::isfinite(r)) {
        h.what = "non-finite density";
        h.value = r;
    } else {
        const double s = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        h.value = s;
        h.what = std::isfinite(s) ? "|u| above limit " + std::to_string(u_limit) : "non-finite velocity";
    }
    return h;
}

template <class Real>
template <class What>
double Fluid<Real>::plane_sum(const char* who, int axis, int index, What what) const {
    const int n[3] = {g_.nx, g_.ny, g_.nz};
    if (axis < 0 || axis > 2 || index < 0 || index >= n[axis])
        throw InputError(std::string(who) + ": plane out of range (axis " + std::to_string(axis) + ", index " +
                         std::to_string(index) + ")");
    const int ta = axis == 0 ? 1 : 0, tb = axis == 2 ? 1 : 2;
    double sum = 0;
    for (int b = 0; b < n[tb]; ++b)
        for (int a = 0; a < n[ta]; ++a) {
            int c[3];
            c[axis] = index, c[ta] = a, c[tb] = b;
            const std::int64_t l = g_.linear(c[0], c[1], c[2]);
            if (flag_[l] != kFluid) continue;
            double r, u[3];
            moments(g_.index(c[0], c[1], c[2]), l, r, u);
            sum += what(r, u[axis]);
        }
    return sum;
}

template <class Real>
double Fluid<Real>::volume_flux(int axis, int index) const {
    return plane_sum("volume_flux", axis, index, [](double, double u) { return u; });
}

template <class Real>
double Fluid<Real>::mass_flux(int axis, int index) const {
    return plane_sum("mass_flux", axis, index, [](double rho, double u) { return rho * u; });
}

template <class Real>
void Fluid<Real>::fill_density(std::span<double> out) const {
    if (std::int64_t(out.size()) < g_.interior_cells()) throw InputError("fill_density: span too small");
    // Blocks of whole rows of one plane, summed one population array at a time over the
    // block's contiguous padded range (the row padding between is summed and dropped): long
    // unit-stride passes that vectorise and keep the prefetchers going, 3.5× faster than a
    // cell-by-cell walk (whose 19 dependent adds bound it). Each cell still sums q = 0…18 in
    // order from 0, so ρ is bitwise moments()'s.
    std::int64_t base[Q];
    for (int q = 0; q < Q; ++q) base[q] = slot(q, 0);
    constexpr std::int64_t kBlock = 2048;
    const int rows = int(std::max<std::int64_t>(1, kBlock / g_.sx));
    const int nyb = (g_.ny + rows - 1) / rows;
#pragma omp parallel
    {
        std::vector<double> acc(std::size_t(rows * g_.sx));
#pragma omp for collapse(2) schedule(static)
        for (int z = 0; z < g_.nz; ++z)
            for (int yb = 0; yb < nyb; ++yb) {
                const int y0 = yb * rows, y1 = std::min(g_.ny, y0 + rows);
                const std::int64_t s0 = g_.index(0, y0, z);
                const std::int64_t len = g_.index(g_.nx - 1, y1 - 1, z) + 1 - s0;
                double* __restrict a = acc.data();
                for (std::int64_t k = 0; k < len; ++k) a[k] = 0.0;
                for (int q = 0; q < Q; ++q) {
                    const Real* __restrict p = pop_ + base[q] + s0;
#pragma omp simd
                    for (std::int64_t k = 0; k < len; ++k) a[k] += value_of(p[k], q);
                }
                for (int y = y0; y < y1; ++y) {
                    const std::int64_t l0 = g_.linear(0, y, z), r0 = std::int64_t(y - y0) * g_.sx;
                    for (int x = 0; x < g_.nx; ++x)
                        out[l0 + x] = flag_[l0 + x] == kFluid ? a[r0 + x] : 1.0;
                }
            }
    }
}

template <class Real>
void Fluid<Real>::fill_velocity(std::span<double> out) const {
    if (std::int64_t(out.size()) < 3 * g_.interior_cells()) throw InputError("fill_velocity: span too small");
#pragma omp parallel for schedule(static)
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const std::int64_t l = g_.linear(x, y, z);
                double r, u[3] = {0, 0, 0};
                if (flag_[l] == kFluid) moments(g_.index(x, y, z), l, r, u);
                for (int a = 0; a < 3; ++a) out[3 * l + a] = u[a];
            }
}

template <class Real>
void Fluid<Real>::fill_flags(std::span<std::uint8_t> out) const {
    if (std::int64_t(out.size()) < g_.interior_cells()) throw InputError("fill_flags: span too small");
    std::copy(flag_.begin(), flag_.end(), out.begin());
}

template <class Real>
void Fluid<Real>::fill_viscosity(std::span<double> out) const {
    if (std::int64_t(out.size()) < g_.interior_cells()) throw InputError("fill_viscosity: span too small");
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const std::int64_t l = g_.linear(x, y, z);
                out[l] =
                    flag_[l] != kFluid ? 0.0 : (nu_local_ ? nu_local_[g_.index(x, y, z)] : nu_);
            }
}

template <class Real>
void Fluid<Real>::fill_shear_rate(std::span<double> out) const {
    if (std::int64_t(out.size()) < g_.interior_cells()) throw InputError("fill_shear_rate: span too small");
    for (int z = 0; z < g_.nz; ++z)
        for (int y = 0; y < g_.ny; ++y)
            for (int x = 0; x < g_.nx; ++x) {
                const std::int64_t l = g_.linear(x, y, z);
                out[l] = flag_[l] != kFluid || !shear_rate_valid_ ? 0.0 : gamma_[g_.index(x, y, z)];
            }
}

template class Fluid<double>;
template class Fluid<float>;

}  // namespace bridgelb::lbm
