#include "bridgelb/app/cli.hpp"

#include <omp.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/app/run.hpp"
#include "bridgelb/bench/registry.hpp"
#include "bridgelb/config/schema.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/parallel/decomposition.hpp"
#include "bridgelb/validation/drag_closure.hpp"
#include "bridgelb/validation/registry.hpp"

namespace bridgelb::app {
namespace {

int run_validations(const std::vector<std::string>& names, bool all, bool list, bool json) {
    using namespace validation;
    if (list) {
        for (auto& c : all_cases()) std::cout << c.name << "  —  " << c.summary << "\n";
        return 0;
    }
    std::vector<const Case*> todo;
    if (all) {
        static auto cases = all_cases();
        for (auto& c : cases) todo.push_back(&c);
    }
    for (auto& n : names) {
        const Case* c = find_case(n);
        if (!c) {
            std::string known;
            for (auto& k : all_cases()) known += " " + k.name;
            throw InputError("unknown validation case '" + n + "'; known cases:" + known);
        }
        todo.push_back(c);
    }
    if (todo.empty()) throw InputError("validate: give case names, --all or --list");
    bool ok = true;
    for (const Case* c : todo) {
        Result r = c->run();
        ok = ok && r.pass;
        if (json) {
            std::cout << to_json(r).dump() << std::endl;
        } else {
            std::cout << (r.pass ? "PASS " : "FAIL ") << r.name << ": " << r.quantity << " = "
                      << r.value << " (reference " << r.reference << ", error " << r.rel_error
                      << ", tolerance " << r.tolerance << ") — " << r.source << "\n";
        }
    }
    return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"bridgelb — lattice-Boltzmann + DEM simulator of LCM fracture plugging"};
    app.require_subcommand(1);
    int threads = 0;
    app.add_option("--threads", threads, "OpenMP threads (default: all cores)");

    auto* run = app.add_subcommand("run", "run a case");
    std::string run_case, out_dir, restart;
    std::vector<std::string> sets;
    bool quiet = false;
    run->add_option("case", run_case, "case file (TOML)")->required();
    run->add_option("--set", sets, "override a key: section.key=value (repeatable)");
    run->add_option("--out", out_dir, "output folder (default: output.folder or out/<name>)");
    run->add_option("--restart", restart,
                    "continue from an HDF5 checkpoint (same case; see [checkpoint])");
    run->add_option("--threads", threads, "OpenMP threads (default: all cores)");
    run->add_flag("--quiet", quiet, "no progress line");
    std::string ranks_grid;
    run->add_option("--ranks-grid", ranks_grid,
                    "MPI rank grid AxBxC over the lattice (mpirun -np A·B·C; default: automatic, "
                    "balanced by fluid cells)");
    std::string grains = "replicated";
    run->add_option(
           "--grains", grains,
           "on MPI ranks: \"replicated\" (every rank steps every grain; bitwise one rank's) "
           "or \"divided\" (each rank its block's grains; unresolved and resolved modes)")
        ->check(CLI::IsMember({"replicated", "divided"}));

    auto* check =
        app.add_subcommand("check", "validate a case and print its lattice units, Ma, Re, tau");
    std::string check_case;
    std::vector<std::string> check_sets;
    check->add_option("case", check_case, "case file (TOML)")->required();
    check->add_option("--set", check_sets, "override a key: section.key=value (repeatable)");

    auto* sch = app.add_subcommand("schema", "print every case-file key (Markdown)");

    auto* val =
        app.add_subcommand("validate", "run validation cases against analytic/published data");
    std::vector<std::string> val_names;
    bool val_all = false, val_list = false, val_json = false;
    val->add_option("names", val_names, "case names");
    val->add_flag("--all", val_all, "run every case");
    val->add_flag("--list", val_list, "list the cases");
    val->add_flag("--json", val_json, "print one JSON object per case");

    auto* bench = app.add_subcommand("bench", "benchmarks that print throughput and the roofline");
    std::string bench_name;
    bench::Options bo;
    bench->add_option("name", bench_name, "benchmark name")->required();
    bench->add_option("--n", bo.n, "edge length in cells");
    bench->add_option("--steps", bo.steps, "timed steps");
    bench->add_option("--collision", bo.collision, "bgk | trt");
    bench->add_option("--rheology", bo.rheology, "rheology law");
    bench->add_option("--threads", bo.threads, "OpenMP threads");
    bench->add_option("--ranks", bo.ranks,
                      "bench lbm, dem: weak scaling over N MPI ranks (run by mpirun -np N)");
    bench->add_option("--case", bo.case_file, "case file (bench resolved)");
    bench->add_option("--warmup", bo.warmup, "steps before timing (bench resolved)");
    bench->add_option("--precision", bo.precision,
                      "bench lbm: double (FP64 storage) | single (FP32 storage, timed against FP64 "
                      "in the same rounds)");
    bench->add_flag("--thermal", bo.thermal,
                    "bench lbm: the D3Q7 thermal step against the fluid step");
    bench->add_flag("--json", bo.json, "print JSON");

    auto* cdrag = app.add_subcommand(
        "compare-drag",
        "a-priori drag test: resolved against unresolved forces on frozen random configurations");
    validation::closure::StudyOptions co;
    cdrag
        ->add_option("--kind", co.kind,
                     "suspension (periodic, random addition, phi <= 0.35) | packing (periodic, "
                     "collective rearrangement, phi 0.2-0.6) | slot (walls at z = 0 and h)")
        ->capture_default_str();
    cdrag->add_option("--phi", co.phi, "solid fractions (comma-separated)")
        ->delimiter(',')
        ->capture_default_str();
    cdrag->add_option("--d-over-h", co.d_over_h, "grain-to-aperture ratios (slot)")
        ->delimiter(',')
        ->capture_default_str();
    cdrag->add_option("--grains", co.grains, "least number of grains per configuration")
        ->capture_default_str();
    cdrag
        ->add_option("--configs", co.configs,
                     "configurations (seeds 1..N) per solid fraction and d/h")
        ->capture_default_str();
    cdrag->add_option("--first-seed", co.first_seed, "seed of the first configuration")
        ->capture_default_str();
    cdrag
        ->add_option("--base-per-d", co.base_per_d,
                     "base lengths per grain diameter: --resolved and --dx count in d/B, and a "
                     "slot's aperture is a whole number of them (9 for d/h = 0.9)")
        ->capture_default_str();
    cdrag
        ->add_option(
            "--resolved", co.resolved,
            "resolved lattices, cells per base length d/B (B = 3: 2 → 6 cells per d); the finest "
            "is the reference")
        ->delimiter(',')
        ->capture_default_str();
    cdrag->add_option("--dx", co.dx, "unresolved dx in base lengths d/B (B = 3: 3 → dx = d)")
        ->delimiter(',')
        ->capture_default_str();
    cdrag->add_option("--width", co.widths, "unresolved kernel widths, cells")
        ->delimiter(',')
        ->capture_default_str();
    cdrag->add_option("--law", co.laws, "drag laws")->delimiter(',')->capture_default_str();
    cdrag->add_option("--re", co.reynolds, "Reynolds number rho U_s d / mu")->capture_default_str();
    cdrag->add_option("--gap", co.gap, "least grain-grain and grain-wall gap, in d")
        ->capture_default_str();
    cdrag->add_option("--out", co.out, "output folder")->capture_default_str();
    validation::closure::MouthOptions mo;
    cdrag->add_option("--case", mo.resolved_case,
                      "mouth comparison: the resolved case the grains are frozen in");
    cdrag->add_option("--unresolved-case", mo.unresolved_case,
                      "mouth comparison: the unresolved case");
    cdrag->add_option("--grains-csv", mo.grains_csv, "mouth comparison: a run's NAME_grains.csv");
    cdrag->add_option("--time", mo.time,
                      "mouth comparison: the sample time to take (default: the last)");
    cdrag->add_option("--set", mo.resolved_sets,
                      "mouth comparison: override a key of the resolved case");
    cdrag->add_option("--unresolved-set", mo.unresolved_sets,
                      "mouth comparison: override a key of the unresolved case");
    cdrag->add_option("--resolved-from", mo.resolved_from,
                      "mouth comparison: take the resolved side from an earlier --out folder of "
                      "the same sample instead of running it");
    cdrag
        ->add_option("--hold-time", mo.hold_time,
                     "mouth comparison: the longest simulated time of a frozen run, s")
        ->capture_default_str();
    cdrag
        ->add_option(
            "--tolerance", mo.tolerance,
            "mouth comparison: steady when loads and Q change by less than this over --window")
        ->capture_default_str();
    cdrag
        ->add_option("--window", mo.window, "mouth comparison: interval of the steadiness check, s")
        ->capture_default_str();

    auto* ckpt = app.add_subcommand("checkpoint",
                                    "inspect checkpoints: info FILE | case FILE | compare A B");
    std::string ckpt_action;
    std::vector<std::string> ckpt_files;
    ckpt->add_option("action", ckpt_action, "info, case or compare")->required();
    ckpt->add_option("files", ckpt_files, "checkpoint file(s)")->required();
    double ckpt_tolerance = 0;
    ckpt->add_option("--tolerance", ckpt_tolerance,
                     "compare: floating-point values may differ by this fraction of their "
                     "dataset's largest |value| (0: bitwise)");
    std::vector<std::string> ckpt_parts;
    ckpt->add_option("--part", ckpt_parts,
                     "compare: only these parts of the files (driver, dem, coupling, ...)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    try {
        if (threads > 0) omp_set_num_threads(threads);
        if (*run) {
            RunOptions o;
            o.out_dir = out_dir, o.threads = threads, o.progress = !quiet, o.restart = restart;
            if (!ranks_grid.empty()) o.ranks_grid = parallel::parse_ranks_grid(ranks_grid);
            o.divide_grains = grains == "divided";
            return run_case_file(run_case, sets, o);
        }
        if (*check) return check_case_file(check_case, check_sets);
        if (*sch) {
            std::cout << config::to_markdown(config::schema());
            return 0;
        }
        if (*ckpt) return checkpoint_command(ckpt_action, ckpt_files, ckpt_tolerance, ckpt_parts);
        if (*cdrag) {
            // the two forms take different options: one given to the other form would do nothing
            const bool mouth =
                !mo.resolved_case.empty() || !mo.unresolved_case.empty() || !mo.grains_csv.empty();
            const std::vector<std::string> study_only{
                "--kind",       "--phi",        "--d-over-h", "--grains", "--configs",
                "--first-seed", "--base-per-d", "--resolved", "--dx",     "--width",
                "--law",        "--re",         "--gap"};
            const std::vector<std::string> mouth_only{
                "--time",   "--set",       "--unresolved-set", "--hold-time",
                "--window", "--tolerance", "--resolved-from"};
            for (const auto& name : mouth ? study_only : mouth_only)
                if (cdrag->get_option(name)->count() > 0)
                    throw InputError(
                        "compare-drag: " + name + " belongs to the " +
                        (mouth ? "random-configuration form (without --case)"
                               : "mouth form (--case, --unresolved-case, --grains-csv)") +
                        " and would have no effect here; drop it or use that form");
            if (mouth) {
                if (!cdrag->get_option("--out")->empty()) mo.out = co.out;
                return validation::closure::run_mouth(mo);
            }
            return validation::closure::run_study(co);
        }
        if (*val) return run_validations(val_names, val_all, val_list, val_json);
        if (*bench) {
            const bench::Bench* b = bench::find_bench(bench_name);
            if (!b) {
                std::string known;
                for (auto& k : bench::all_benches()) known += " " + k.name;
                throw InputError("unknown benchmark '" + bench_name + "'; known:" + known);
            }
            if (bo.threads > 0) omp_set_num_threads(bo.threads);
            return b->run(bo);
        }
    } catch (const InputError& e) {
        std::cerr << "error: " << e.what() << std::endl;
        return 2;
    } catch (const RunError& e) {
        std::cerr << "run failed: " << e.what() << std::endl;
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "internal error: " << e.what() << std::endl;
        return 1;
    }
    return 0;
}

}  // namespace bridgelb::app
