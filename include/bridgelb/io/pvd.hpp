#pragma once
// ParaView collection (.pvd) index of a run's time series: each entry points to one VTK XML
// file (image data for the fluid, poly data for particles and contacts) at a time in seconds.
// The index is rewritten atomically after every entry, so a run that dies leaves a readable
// series of everything written so far.
#include <string>
#include <vector>

namespace bridgelb::io {

class PvdSeries {
public:
    /// `path` is the .pvd file; data file names are stored relative to its folder.
    explicit PvdSeries(std::string path);
    /// `part` separates the data sets of one time (0 fluid, 1 particles, 2 contacts, ...).
    void add(double time_s, const std::string& file_relative, int part = 0);
    const std::string& path() const { return path_; }

private:
    void flush() const;
    struct Entry {
        double t;
        std::string file;
        int part;
    };
    std::string path_;
    std::vector<Entry> entries_;
};

/// Writes `text` to `path` through a temporary file and a rename (never a half file).
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace bridgelb::io
