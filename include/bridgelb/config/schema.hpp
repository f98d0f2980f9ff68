#pragma once
// The one schema of case-file keys. Every key is typed, with unit, allowed range, default
// and a one-line help. Modules add their keys from a static initialiser:
//
//   BRIDGELB_SCHEMA(add_my_keys);   // void add_my_keys(bridgelb::config::Schema&)
//
// Paths are dotted TOML paths; an array of tables is written with [] —
// e.g. "dem.species[].density" is the density of each [[dem.species]] table.
// docs/user-guide.md is generated from this schema (`bridgelb schema --markdown`), and a
// test keeps the committed file in step.
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace bridgelb::config {

enum class Type {
    Bool,
    Int,
    Real,
    String,     ///< free text, or one of `choices`
    RealArray,  ///< array of numbers, e.g. a vector [x, y, z] or a PSD table column
    StringArray,
};

using Value = std::variant<std::monostate, bool, long long, double, std::string,
                           std::vector<double>, std::vector<std::string>>;

struct Key {
    std::string path;
    Type type = Type::Real;
    std::string unit;  ///< SI unit, "1" for dimensionless, "" for text
    std::string help;  ///< one line
    Value default_value = std::monostate{};  ///< monostate: no default
    bool required = false;                   ///< must be given (no default)
    double min = -std::numeric_limits<double>::infinity();  ///< inclusive, numbers only
    double max = std::numeric_limits<double>::infinity();
    bool min_exclusive = false;
    bool max_exclusive = false;
    std::vector<std::string> choices;  ///< allowed strings, when not free text
    int array_size = -1;               ///< fixed array length (e.g. 3), -1 for any
};

class Schema {
public:
    void add(Key k);
    /// Exact lookup; "a.b[3].c" matches "a.b[].c".
    const Key* find(const std::string& path) const;
    /// The valid key nearest to a misspelt one (edit distance on the dotted path).
    std::string nearest(const std::string& path) const;
    /// Known sub-table prefixes ("fluid", "dem.species[]", ...), for unknown-table errors.
    bool is_table(const std::string& path) const;
    const std::vector<Key>& keys() const { return keys_; }

private:
    std::vector<Key> keys_;
};

/// The process-wide schema, filled by the modules' BRIDGELB_SCHEMA registrations.
Schema& schema();
bool add_schema_section(void (*fn)(Schema&));

/// "a.b[3].c" → "a.b[].c".
std::string generic_path(const std::string& path);

// Convenience constructors used by the modules' key lists.
Key real_key(std::string path, std::string unit, std::string help, std::optional<double> def,
             double min = -std::numeric_limits<double>::infinity(),
             double max = std::numeric_limits<double>::infinity());
/// A real key that must be strictly positive.
Key positive_key(std::string path, std::string unit, std::string help, std::optional<double> def);
Key int_key(std::string path, std::string help, std::optional<long long> def,
            double min = -std::numeric_limits<double>::infinity(),
            double max = std::numeric_limits<double>::infinity());
Key bool_key(std::string path, std::string help, bool def);
Key string_key(std::string path, std::string help, std::optional<std::string> def,
               std::vector<std::string> choices = {});
Key vec3_key(std::string path, std::string unit, std::string help,
             std::optional<std::vector<double>> def);
Key real_array_key(std::string path, std::string unit, std::string help,
                   std::optional<std::vector<double>> def);

/// Markdown table of every key, grouped by top-level section.
std::string to_markdown(const Schema& s);

}  // namespace bridgelb::config

#define BRIDGELB_SCHEMA_CAT2(a, b) a##b
#define BRIDGELB_SCHEMA_CAT(a, b) BRIDGELB_SCHEMA_CAT2(a, b)
#define BRIDGELB_SCHEMA(FN)                                                        \
    static const bool BRIDGELB_SCHEMA_CAT(bridgelb_schema_reg_, __COUNTER__) = \
        ::bridgelb::config::add_schema_section(FN)
