#include "bridgelb/app/checkpointing.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bridgelb/core/error.hpp"
#include "bridgelb/io/hdf5.hpp"
#include "bridgelb/io/pvd.hpp"
#include "bridgelb/parallel/comm.hpp"
#include "bridgelb/version.hpp"

namespace bridgelb::app {
namespace {

std::string format_value(const config::Case& c, const config::Key& k, const std::string& path) {
    using config::Type;
    switch (k.type) {
        case Type::Bool:
            return c.flag(path) ? "true" : "false";
        case Type::Int:
            return fmt::format("{}", c.integer(path));
        case Type::Real:
            return fmt::format("{}", c.real(path));  // shortest text that round-trips
        case Type::String:
            return fmt::format("\"{}\"", c.str(path));
        case Type::RealArray: {
            std::string s;
            for (double v : c.reals(path)) s += fmt::format("{}{}", s.empty() ? "" : ", ", v);
            return "[" + s + "]";
        }
        case Type::StringArray: {
            std::string s;
            for (auto& v : c.strings(path)) s += fmt::format("{}\"{}\"", s.empty() ? "" : ", ", v);
            return "[" + s + "]";
        }
    }
    return "?";
}

// "a.b[].c[].d" → every concrete path present in the case.
void expand(const config::Case& c, const std::string& generic, std::vector<std::string>& out,
            std::string done = "") {
    const auto at = generic.find("[]");
    if (at == std::string::npos) {
        out.push_back(done + generic);
        return;
    }
    const std::string array = done + generic.substr(0, at);
    for (std::size_t i = 0; i < c.count(array); ++i)
        expand(c, generic.substr(at + 2), out, fmt::format("{}[{}]", array, i));
}

std::uint64_t fnv1a(const std::string& s) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : s) h = (h ^ ch) * 1099511628211ull;
    return h;
}

std::map<std::string, std::string> parse_values(const std::string& lines) {
    std::map<std::string, std::string> m;
    std::istringstream in(lines);
    std::string line;
    while (std::getline(in, line)) {
        const auto eq = line.find(" = ");
        if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 3);
    }
    return m;
}

}  // namespace

bool restart_may_change(const std::string& p) {
    return p.starts_with("output.") || p.starts_with("checkpoint.") || p.starts_with("study.") ||
           p == "simulation.end_time" || p == "simulation.steps" ||
           p == "simulation.progress_interval" || p == "simulation.steady_tolerance" ||
           p == "dem.end_time" || p == "dem.output_interval";
}

CaseDifferences case_differences(const std::string& then_values, const std::string& now_values,
                                 const std::function<bool(const std::string&)>& set_by_case) {
    const auto then = parse_values(then_values), now = parse_values(now_values);
    CaseDifferences out;
    for (auto& [k, v] : then) {
        auto it = now.find(k);
        if (it == now.end())
            out.differ.push_back(fmt::format("{} (checkpoint {}, now absent)", k, v));
        else if (it->second != v)
            out.differ.push_back(fmt::format("{} (checkpoint {}, now {})", k, v, it->second));
    }
    // A key the checkpoint does not know that this case does not set either came with a later
    // bridgelb: it takes its default, which keeps the behaviour of the version that wrote the
    // file (that is how a key is introduced), so it is no difference.
    for (auto& [k, v] : now)
        if (!then.count(k)) {
            if (set_by_case(k))
                out.differ.push_back(fmt::format("{} (absent in the checkpoint, now {})", k, v));
            else
                out.defaulted.push_back(fmt::format("{} = {}", k, v));
        }
    return out;
}

CaseIdentity case_identity(const config::Case& c) {
    CaseIdentity id;
    for (const auto& k : config::schema().keys()) {
        if (restart_may_change(k.path)) continue;
        std::vector<std::string> paths;
        expand(c, k.path, paths);
        for (auto& p : paths) {
            if (!c.has(p) && std::holds_alternative<std::monostate>(k.default_value)) continue;
            id.values += p + " = " + format_value(c, k, p) + "\n";
        }
    }
    id.hash = fmt::format("{:016x}", fnv1a(id.values));
    return id;
}

Checkpointing::Checkpointing(const config::Case& c, const RunOptions& opt, std::string mode)
    : case_(c),
      mode_(std::move(mode)),
      name_(c.str("simulation.name")),
      every_(c.integer("checkpoint.every_steps")),
      keep_(int(c.integer("checkpoint.keep"))),
      id_(case_identity(c)) {
    out_dir_ = opt.out_dir.empty() ? std::string(".") : opt.out_dir;
    folder_ = c.str("checkpoint.folder");
    if (folder_.empty())
        folder_ = (opt.out_dir.empty() ? std::string(".") : opt.out_dir) + "/checkpoints";
    if (opt.restart.empty()) return;

    try {
        reader_ = std::make_unique<io::CheckpointReader>(opt.restart);
        restart_driver_ = io::load_driver(reader_->part("driver"));
    } catch (const InputError& e) {
        throw InputError(std::string("--restart: ") + e.what());
    }
    const auto& d = restart_driver_;
    if (d.case_hash != id_.hash) {
        const auto [diff, added] = case_differences(
            d.case_values, id_.values, [&](const std::string& k) { return case_.has(k); });
        if (diff.empty() && !added.empty()) {
            std::string keys;
            for (std::size_t i = 0; i < added.size(); ++i) keys += (i ? "; " : "") + added[i];
            std::cerr << fmt::format(
                "note: {} predates {} key{} of this bridgelb, taken at the default: {}\n",
                opt.restart, added.size(), added.size() == 1 ? "" : "s", keys);
        }
        std::string listed;
        for (std::size_t i = 0; i < diff.size() && i < 6; ++i) listed += (i ? "; " : "") + diff[i];
        if (diff.size() > 6) listed += fmt::format("; and {} more", diff.size() - 6);
        if (!diff.empty() || added.empty())
            throw InputError(fmt::format(
                "restart file '{}' belongs to another case (written from {}): {} key{} differ{}: "
                "{}. "
                "Restart it with the "
                "case that wrote it (its text is stored in the file: `bridgelb checkpoint case "
                "{}`), "
                "or drop --restart "
                "to start this case afresh. A restart may change only the run length, output and "
                "checkpoint keys "
                "(simulation.end_time, simulation.steps, dem.end_time, output.*, checkpoint.*, "
                "study.*)",
                opt.restart, d.case_file, diff.size(), diff.size() == 1 ? "" : "s",
                diff.size() == 1 ? "s" : "",
                listed.empty() ? "(the key lists agree but the hashes do not: the file is damaged)"
                               : listed,
                opt.restart));
    }
    if (const std::string v = std::string(kVersion) + " (" + kGitVersion + ")"; d.version != v)
        std::cerr << fmt::format(
            "note: {} was written by bridgelb {}, this is {}: the run continues, but not "
            "necessarily "
            "bitwise as if it had not stopped\n",
            opt.restart, d.version, v);
    if (d.mode != mode_)
        throw InputError(
            fmt::format("restart file '{}' was written by a '{}' run, this case runs in mode '{}'",
                        opt.restart, d.mode, mode_));
}

bool Checkpointing::due(long long previous, long long step) const {
    return every_ > 0 && step / every_ > previous / every_;
}

io::DriverState Checkpointing::driver_state(long long step, double time_s) const {
    io::DriverState d;
    d.mode = mode_;
    d.step = step;
    d.time_s = time_s;
    d.case_text = case_.text();
    d.case_file = case_.file();
    for (auto& o : case_.overrides()) d.overrides += o + "\n";
    d.case_hash = id_.hash;
    d.case_values = id_.values;
    d.version = std::string(kVersion) + " (" + kGitVersion + ")";
    return d;
}

std::string Checkpointing::write(const io::DriverState& d,
                                 const std::function<void(io::CheckpointWriter&)>& parts) {
    return write(d, parts, {});
}

std::string Checkpointing::write(const io::DriverState& d,
                                 const std::function<void(io::CheckpointWriter&)>& parts,
                                 const std::function<void(io::h5::Location&)>& blocks) {
    const int me = blocks ? parallel::rank() : 0, ranks = blocks ? parallel::size() : 1;
    std::unique_ptr<io::CheckpointWriter> w;
    if (me == 0) {
        std::error_code ec;
        std::filesystem::create_directories(folder_, ec);
        if (ec)
            throw RunError(fmt::format(
                "cannot create the checkpoint folder '{}' ({}): set checkpoint.folder to a "
                "writable folder",
                folder_, ec.message()));
        w = std::make_unique<io::CheckpointWriter>(io::checkpoint_path(folder_, name_, d.step),
                                                   mode_);
        auto g = w->part("driver");
        io::save_driver(g, d);
        parts(*w);
        if (blocks) blocks(w->root());
    }
    // The other ranks in turn, each opening the file while no other process has it open.
    if (ranks > 1) {
        // the writer's temporary file, which the other ranks cannot ask rank 0's writer for
        const std::string tmp = io::checkpoint_path(folder_, name_, d.step) + ".tmp";
        if (me == 0) w->suspend();
        for (int r = 1; r < ranks; ++r) {
            parallel::barrier();
            if (me == r) {
                auto f = io::h5::File::open_for_update(tmp);
                blocks(f);
                f.close();
            }
        }
        parallel::barrier();
        if (me == 0) w->resume();
    }
    std::string path;
    if (me == 0) {
        w->commit();
        io::prune_checkpoints(folder_, name_, keep_);
        path = w->path();
    }
    if (ranks > 1) parallel::barrier();  // the file is in place before any rank goes on
    return path;
}

int Checkpointing::stopped(int sig, long long step, double time_s, const std::string& path) const {
    if (path.empty()) {  // a mode that cannot checkpoint
        std::cerr << fmt::format("\nstopped by {} at step {} (t = {:.6g} s); mode '{}' cannot write checkpoints\n",
                                 signal_name(sig), step, time_s, mode_);
        return stop_exit_code(sig);
    }
    std::cerr << fmt::format(
        "\nstopped by {} at step {} (t = {:.6g} s); checkpoint written to {}\n"
        "continue with: bridgelb run {} --out {} --restart {}{}\n",
        signal_name(sig), step, time_s, path, case_.file(), out_dir_, path,
        case_.overrides().empty()
            ? ""
            : fmt::format(" --set {}", fmt::join(case_.overrides(), " --set ")));
    return stop_exit_code(sig);
}

ResumablePvd::ResumablePvd(const std::string& path, const std::string& restored_json)
    : pvd_(path), entries_(restored_json) {
    for (auto& e : nlohmann::json::parse(entries_))
        pvd_.add(e.at(0).get<double>(), e.at(1).get<std::string>(), e.at(2).get<int>());
}

void ResumablePvd::add(double t, const std::string& file, int part) {
    pvd_.add(t, file, part);
    auto j = nlohmann::json::parse(entries_);
    j.push_back({t, file, part});
    entries_ = j.dump();
}

std::string ResumablePvd::entries_json() const {
    return entries_;
}

namespace {
// Inlet 0 keeps the names of the single-inlet format, so older checkpoints still load.
std::string inlet_rng_key(std::size_t k) { return k == 0 ? "dem.inject" : fmt::format("dem.inject.inlet{}", k); }
std::string inlet_json_key(std::size_t k) { return k == 0 ? "inject" : fmt::format("inject_inlet{}", k); }
}  // namespace

void save_injectors(const std::vector<dem::Injector>& inj, io::DriverState& d, std::string& monitors_json) {
    auto m = nlohmann::json::parse(monitors_json);
    for (std::size_t k = 0; k < inj.size(); ++k) {
        const auto st = inj[k].state();
        d.rng[inlet_rng_key(k)] = st.rng;
        m[inlet_json_key(k)] = {{"last_t", st.last_t},       {"debt", st.debt},
                                {"pending_d", st.pending_d}, {"pending_s", st.pending_s},
                                {"injected", st.injected},   {"species_volume", st.species_volume}};
    }
    monitors_json = m.dump();
}

void restore_injectors(std::vector<dem::Injector>& inj, const io::DriverState& d, const std::string& file) {
    const auto m = nlohmann::json::parse(d.monitors_json);
    for (std::size_t k = 0; k < inj.size(); ++k) {
        if (!d.rng.count(inlet_rng_key(k)) || !m.contains(inlet_json_key(k)))
            throw InputError(fmt::format("--restart: '{}' holds no injector state for inlet {}", file, k));
        const auto& j = m.at(inlet_json_key(k));
        // species_volume: absent in checkpoints older than the split by volume.
        inj[k].restore({d.rng.at(inlet_rng_key(k)), j.at("last_t"), j.at("debt"), j.at("pending_d"),
                        j.at("pending_s"), j.at("injected"),
                        j.value("species_volume", std::vector<double>{})});
    }
}

int checkpoint_command(const std::string& action, const std::vector<std::string>& files,
                       double tolerance, const std::vector<std::string>& parts) {
    const std::size_t want = action == "compare" ? 2 : 1;
    if ((tolerance != 0 || !parts.empty()) && action != "compare")
        throw InputError("checkpoint --tolerance and --part: apply to compare only; drop them");
    if (files.size() != want)
        throw InputError(
            fmt::format("checkpoint {}: give {} file{}", action, want, want == 1 ? "" : "s"));
    if (action == "compare") {
        io::CompareReport report;
        auto diff = io::compare_checkpoints(files[0], files[1], tolerance, &report, parts);
        for (auto& d : diff) std::cout << d << "\n";
        if (tolerance > 0)
            std::cout << fmt::format(
                "largest difference: {:.3g} of its dataset's largest |value|{}\n", report.largest,
                report.largest_at.empty() ? "" : " (" + report.largest_at + ")");
        std::cout << (!diff.empty()   ? fmt::format("{} difference(s)\n", diff.size())
                      : tolerance > 0 ? fmt::format("identical within {:g}\n", tolerance)
                                      : std::string("identical (bitwise)\n"));
        return diff.empty() ? 0 : 1;
    }
    io::CheckpointReader r(files[0]);
    const auto d = io::load_driver(r.part("driver"));
    if (action == "case") {
        std::cout << d.case_text;
        if (!d.overrides.empty()) std::cout << "\n# written with --set: " << d.overrides;
        return 0;
    }
    if (action == "info") {
        std::cout << fmt::format(
            "{}: mode {}, step {}, t = {:.9g} s\ncase {} (identity {}), written by bridgelb {}\n",
            files[0], d.mode, d.step, d.time_s, d.case_file, d.case_hash, d.version);
        if (!d.overrides.empty()) std::cout << "overrides: " << d.overrides;
        std::cout << "parts:";
        for (auto& p : r.file().children()) std::cout << " " << p;
        std::cout << "\n";
        return 0;
    }
    throw InputError(
        fmt::format("checkpoint: unknown action '{}': use info, case or compare", action));
}

void keep_csv_rows_upto(const std::string& path, double upto, double slack_rel, int column) {
    std::ifstream in(path);
    if (!in) return;
    std::string line, kept;
    bool header = true;
    while (std::getline(in, line)) {
        if (header) {
            kept += line + "\n", header = false;
            continue;
        }
        std::size_t begin = 0;
        for (int k = 0; k < column && begin != std::string::npos; ++k) {
            begin = line.find(',', begin);
            if (begin != std::string::npos) ++begin;
        }
        try {
            if (begin == std::string::npos) continue;  // a half-written last row of a killed run
            if (std::stod(line.substr(begin, line.find(',', begin) - begin)) <=
                upto + slack_rel * std::abs(upto))
                kept += line + "\n";
        } catch (const std::exception&) {
            // a half-written last row of a killed run
        }
    }
    in.close();
    io::write_file_atomically(path, kept);
}

}  // namespace bridgelb::app
