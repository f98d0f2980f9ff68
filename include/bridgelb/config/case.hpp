#pragma once
// A loaded, validated case file. Values are SI; absent keys take the schema default.
// Loading checks every key against the schema: an unknown key is an InputError naming the
// key, the file and line, and the nearest valid key; a value of the wrong type or outside
// its range names the key, the value, what is allowed and where it came from.
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "bridgelb/config/schema.hpp"
#include "bridgelb/core/vec3.hpp"

namespace bridgelb::config {

class Case {
public:
    /// Parses `file`, applies `overrides` ("section.key=value", TOML value syntax; bare
    /// words are taken as strings), validates everything.
    static Case load(const std::string& file, const std::vector<std::string>& overrides = {});
    /// Same, from text (file name used in messages only).
    static Case parse(const std::string& text, const std::string& file_name,
                      const std::vector<std::string>& overrides = {});

    bool has(const std::string& path) const;  ///< given in the file (not a default)
    double real(const std::string& path) const;
    long long integer(const std::string& path) const;
    bool flag(const std::string& path) const;
    std::string str(const std::string& path) const;
    std::vector<double> reals(const std::string& path) const;
    std::vector<std::string> strings(const std::string& path) const;
    Vec3 vec3(const std::string& path) const;
    /// Number of tables in an array of tables, e.g. count("dem.species").
    std::size_t count(const std::string& array_path) const;

    /// An InputError that names the key, its location in the file, and `what`.
    [[noreturn]] void fail(const std::string& path, const std::string& what) const;
    /// "file:line" of a key (or the file name alone for defaults).
    std::string where(const std::string& path) const;

    const std::string& text() const { return text_; }  ///< the case text as given
    const std::string& file() const { return file_; }
    /// The overrides applied, "k=v" each.
    const std::vector<std::string>& overrides() const { return overrides_; }

private:
    const toml::node* node(const std::string& path) const;
    const Key& key(const std::string& path) const;
    toml::table root_;
    std::string text_, file_;
    std::vector<std::string> overrides_;
};

}  // namespace bridgelb::config
