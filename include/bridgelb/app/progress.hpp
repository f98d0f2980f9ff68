#pragma once
// The live progress line of long runs: step, simulated time, throughput, ETA, and whatever
// monitors the mode adds. On a terminal it rewrites one line; otherwise it prints a line
// every `interval_s` wall seconds, so logs stay short.
#include <chrono>
#include <string>

namespace bridgelb::app {

class Progress {
public:
    Progress(bool enabled, long long total_steps, double cells_per_step, double interval_s = 2.0);
    /// Call after each step; prints when due. `extra` is appended (monitors).
    void update(long long step, double sim_time_s, const std::string& extra = "");
    void finish(long long step, double sim_time_s, const std::string& extra = "");
    double mlups() const;
    double elapsed_s() const;

private:
    void print(long long step, double t, const std::string& extra, bool final);
    bool enabled_, tty_;
    long long total_;
    double cells_, interval_;
    long long last_step_ = 0;
    std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace bridgelb::app
