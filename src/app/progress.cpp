#include "bridgelb/app/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace bridgelb::app {

Progress::Progress(bool enabled, long long total, double cells, double interval)
    : enabled_(enabled), tty_(isatty(fileno(stderr))), total_(total), cells_(cells), interval_(interval),
      start_(std::chrono::steady_clock::now()), last_print_(start_) {}

double Progress::elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::mlups() const {
    double s = elapsed_s();
    return s > 0 ? cells_ * double(last_step_) / s / 1e6 : 0.0;
}

void Progress::update(long long step, double t, const std::string& extra) {
    last_step_ = step;
    if (!enabled_) return;
    auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_print_).count() < (tty_ ? 0.5 : interval_)) return;
    last_print_ = now;
    print(step, t, extra, false);
}

void Progress::finish(long long step, double t, const std::string& extra) {
    last_step_ = step;
    if (enabled_) print(step, t, extra, true);
}

void Progress::print(long long step, double t, const std::string& extra, bool final) {
    double el = elapsed_s();
    double eta = step > 0 && total_ > step ? el * double(total_ - step) / double(step) : 0.0;
    std::string line = fmt::format("step {}/{}  t = {:.5g} s  {:.1f} MLUPS  elapsed {:.0f} s  ETA {:.0f} s{}{}",
                                   step, total_, t, mlups(), el, eta, extra.empty() ? "" : "  ", extra);
    if (tty_) std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
    else std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
}

}  // namespace bridgelb::app
