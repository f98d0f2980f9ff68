#include "bridgelb/io/pvd.hpp"

#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "bridgelb/core/error.hpp"

namespace bridgelb::io {

PvdSeries::PvdSeries(std::string path) : path_(std::move(path)) { flush(); }

void PvdSeries::add(double t, const std::string& file, int part) {
    entries_.push_back({t, file, part});
    flush();
}

void PvdSeries::flush() const {
    std::string s =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
        "byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (auto& e : entries_)
        s += fmt::format("    <DataSet timestep=\"{:.9g}\" part=\"{}\" file=\"{}\"/>\n", e.t,
                         e.part, e.file);
    s += "  </Collection>\n</VTKFile>\n";
    write_file_atomically(path_, s);
}

void write_file_atomically(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw RunError("cannot write '" + tmp + "': check that the output folder exists and is writable");
        f << text;
        f.flush();
        if (!f) throw RunError("writing '" + tmp + "' failed (disk full?)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw RunError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

}  // namespace bridgelb::io
